//! The filters of the filter-adapted energy (Donnelly et al. 2024, "FAST"): a spatial filter
//! applied to every frame and a temporal filter applied to every pixel's sequence, combined as
//! a weighted sum ("separate") or as their product over (x, y, t).
//!
//! Every filter is normalised to sum 1 and wrapped (periodised) onto the volume's length along
//! its axis, so the volume tiles space and loops in time. What the energy uses is each axis's
//! wrapped autocorrelation a(δ) = Σ_x k(x) k(x + δ) (the 2-D spatial one is a_x(δx)·a_y(δy));
//! entries below [`AUTOCORRELATION_TOLERANCE`] of a(0) are dropped, which bounds the work of a
//! swap and is part of the energy's definition (the full energy uses the same tables).

use crate::error::{check_positive, Error, Result};

/// Entries of an axis's autocorrelation below this fraction of its centre are dropped.
pub const AUTOCORRELATION_TOLERANCE: f64 = 1e-6;

/// Largest σ of a Gaussian filter and width of a box filter, in pixels or frames.
pub const MAX_FILTER_WIDTH: usize = 4096;

/// Largest order of a binomial filter.
pub const MAX_BINOMIAL_ORDER: usize = 64;

/// One axis's low-pass filter.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Filter {
    /// A Gaussian of standard deviation `sigma` (`gauss:σ`).
    Gauss {
        /// Standard deviation in pixels (or frames).
        sigma: f64,
    },
    /// A box of `width` taps (`box:n`).
    Box {
        /// Number of taps.
        width: usize,
    },
    /// Binomial coefficients C(n, k)/2ⁿ, k = 0..n (`binomial:n`).
    Binomial {
        /// The order n (n + 1 taps).
        order: usize,
    },
    /// An exponential moving average y_t = α x_t + (1 − α) y_{t−1} (`ema:α`), time only: the
    /// causal kernel α(1 − α)^t, t ≥ 0.
    Ema {
        /// The blend factor α in (0, 1].
        alpha: f64,
    },
}

impl Filter {
    /// Parses `gauss:σ`, `box:n`, `binomial:n` or (when `temporal`) `ema:α`, checking the number.
    pub fn parse(text: &str, temporal: bool) -> Result<Filter> {
        let axis = if temporal { "temporal" } else { "spatial" };
        let (kind, number) = text.split_once(':').ok_or_else(|| {
            Error::invalid(
                "filter",
                text,
                format!("a {axis} filter is kind:number, e.g. gauss:1.5 or box:4"),
            )
        })?;
        let count = |name: &'static str| -> Result<usize> {
            number.trim().parse::<usize>().map_err(|_| {
                Error::invalid(name, number, format!("must be a whole number ({text})"))
            })
        };
        let real = |name: &'static str| -> Result<f64> {
            number
                .trim()
                .parse::<f64>()
                .map_err(|_| Error::invalid(name, number, format!("must be a number ({text})")))
        };
        let filter = match kind.trim().to_ascii_lowercase().as_str() {
            "gauss" | "gaussian" => Filter::Gauss {
                sigma: real("sigma")?,
            },
            "box" => Filter::Box {
                width: count("width")?,
            },
            "binomial" => Filter::Binomial {
                order: count("order")?,
            },
            "ema" if temporal => Filter::Ema {
                alpha: real("alpha")?,
            },
            _ => {
                let kinds = if temporal {
                    "gauss, box, binomial or ema"
                } else {
                    "gauss, box or binomial"
                };
                return Err(Error::invalid(
                    "filter",
                    text,
                    format!("a {axis} filter is {kinds}"),
                ));
            }
        };
        filter.validate(temporal)?;
        Ok(filter)
    }

    /// Checks the filter's number, naming it (`alpha` outside (0, 1], a σ ≤ 0 or NaN, ...).
    pub fn validate(&self, temporal: bool) -> Result<()> {
        match *self {
            Filter::Gauss { sigma } => {
                check_positive("sigma", sigma)?;
                if sigma > MAX_FILTER_WIDTH as f64 {
                    return Err(Error::invalid(
                        "sigma",
                        sigma,
                        format!("must be at most {MAX_FILTER_WIDTH}"),
                    ));
                }
            }
            Filter::Box { width } => {
                if width == 0 || width > MAX_FILTER_WIDTH {
                    return Err(Error::invalid(
                        "width",
                        width,
                        format!("must be between 1 and {MAX_FILTER_WIDTH}"),
                    ));
                }
            }
            Filter::Binomial { order } => {
                if order == 0 || order > MAX_BINOMIAL_ORDER {
                    return Err(Error::invalid(
                        "order",
                        order,
                        format!("must be between 1 and {MAX_BINOMIAL_ORDER}"),
                    ));
                }
            }
            Filter::Ema { alpha } => {
                if !temporal {
                    return Err(Error::invalid(
                        "filter",
                        "ema",
                        "an exponential moving average filters time only",
                    ));
                }
                if !(alpha > 0.0 && alpha <= 1.0) {
                    return Err(Error::invalid("alpha", alpha, "must be in (0, 1]"));
                }
            }
        }
        Ok(())
    }

    /// The filter's taps wrapped onto `len` positions (index x holds every tap at x mod len),
    /// summing to 1.
    pub fn wrapped(&self, len: usize) -> Vec<f64> {
        let mut out = vec![0.0f64; len];
        let mut add = |x: i64, v: f64| out[x.rem_euclid(len as i64) as usize] += v;
        match *self {
            Filter::Gauss { sigma } => {
                let r = (6.0 * sigma).ceil() as i64;
                for x in -r..=r {
                    add(x, (-((x * x) as f64) / (2.0 * sigma * sigma)).exp());
                }
            }
            Filter::Box { width } => {
                for x in 0..width as i64 {
                    add(x, 1.0);
                }
            }
            Filter::Binomial { order } => {
                let mut c = 1.0f64;
                for k in 0..=order {
                    add(k as i64, c);
                    c = c * (order - k) as f64 / (k + 1) as f64;
                }
            }
            Filter::Ema { alpha } => {
                // α(1−α)^t summed over the loop's turns: α(1−α)^t / (1 − (1−α)^len).
                let keep = 1.0 - alpha;
                let mut v = 1.0f64;
                for x in 0..len {
                    add(x as i64, v);
                    v *= keep;
                }
            }
        }
        let total: f64 = out.iter().sum();
        out.iter().map(|v| v / total).collect()
    }

    /// The wrapped autocorrelation a(δ), δ = 0..len, entries below
    /// [`AUTOCORRELATION_TOLERANCE`]·a(0) set to 0.
    pub fn autocorrelation(&self, len: usize) -> Vec<f64> {
        let k = self.wrapped(len);
        let mut a: Vec<f64> = (0..len)
            .map(|d| (0..len).map(|x| k[x] * k[(x + d) % len]).sum())
            .collect();
        let floor = AUTOCORRELATION_TOLERANCE * a[0];
        for v in a.iter_mut() {
            if *v < floor {
                *v = 0.0;
            }
        }
        a
    }
}

impl std::fmt::Display for Filter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Filter::Gauss { sigma } => write!(f, "gauss:{sigma}"),
            Filter::Box { width } => write!(f, "box:{width}"),
            Filter::Binomial { order } => write!(f, "binomial:{order}"),
            Filter::Ema { alpha } => write!(f, "ema:{alpha}"),
        }
    }
}

/// How the spatial and temporal filters make one energy.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Combine {
    /// `spatial_weight`·(every frame's squared spatial response) + (1 − `spatial_weight`)·(every
    /// pixel's squared temporal response) (`separate:w`).
    Separate {
        /// The spatial share w in [0, 1].
        spatial_weight: f64,
    },
    /// The squared response to the product filter k_s(x, y)·k_t(t) (`product`).
    Product,
}

impl Combine {
    /// Parses `separate:w` (w in [0, 1]; `separate` alone is w = 0.5) or `product`.
    pub fn parse(text: &str) -> Result<Combine> {
        let (kind, number) = match text.split_once(':') {
            Some((k, n)) => (k.trim().to_ascii_lowercase(), Some(n.trim())),
            None => (text.trim().to_ascii_lowercase(), None),
        };
        let combine = match (kind.as_str(), number) {
            ("product", None) => Combine::Product,
            ("separate", None) => Combine::Separate {
                spatial_weight: 0.5,
            },
            ("separate", Some(n)) => Combine::Separate {
                spatial_weight: n.parse::<f64>().map_err(|_| {
                    Error::invalid("spatial_weight", n, "must be a number in [0, 1]")
                })?,
            },
            _ => {
                return Err(Error::invalid(
                    "combine",
                    text,
                    "is separate:w (w in [0, 1]) or product",
                ))
            }
        };
        combine.validate()?;
        Ok(combine)
    }

    /// Checks the weight, naming it.
    pub fn validate(&self) -> Result<()> {
        if let Combine::Separate { spatial_weight } = *self {
            if !(0.0..=1.0).contains(&spatial_weight) {
                return Err(Error::invalid(
                    "spatial_weight",
                    spatial_weight,
                    "must be a number in [0, 1]",
                ));
            }
        }
        Ok(())
    }
}

impl std::fmt::Display for Combine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Combine::Separate { spatial_weight } => write!(f, "separate:{spatial_weight}"),
            Combine::Product => f.write_str("product"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filters_parse_and_bad_numbers_are_refused_by_name() {
        assert_eq!(
            Filter::parse("ema:0.1", true).unwrap(),
            Filter::Ema { alpha: 0.1 }
        );
        assert_eq!(
            Filter::parse("gauss:1.5", true).unwrap(),
            Filter::Gauss { sigma: 1.5 }
        );
        assert_eq!(
            Filter::parse("box:4", false).unwrap(),
            Filter::Box { width: 4 }
        );
        for (text, temporal, name) in [
            ("ema:0", true, "alpha"),
            ("ema:1.5", true, "alpha"),
            ("ema:nan", true, "alpha"),
            ("ema:0.1", false, "filter"),
            ("gauss:0", false, "sigma"),
            ("gauss:-1", true, "sigma"),
            ("box:0", false, "width"),
            ("binomial:x", false, "order"),
            ("tent:3", true, "filter"),
            ("gauss", true, "filter"),
        ] {
            let e = Filter::parse(text, temporal).unwrap_err().to_string();
            assert!(e.contains(name), "{text}: {e}");
        }
        assert_eq!(Combine::parse("product").unwrap(), Combine::Product);
        assert_eq!(
            Combine::parse("separate:0.25").unwrap(),
            Combine::Separate {
                spatial_weight: 0.25
            }
        );
        assert!(Combine::parse("separate:2").is_err());
        assert!(Combine::parse("sum").is_err());
    }

    #[test]
    fn wrapped_filters_sum_to_one_and_the_autocorrelation_is_symmetric() {
        for f in [
            Filter::Gauss { sigma: 1.5 },
            Filter::Box { width: 4 },
            Filter::Binomial { order: 4 },
            Filter::Ema { alpha: 0.1 },
        ] {
            for len in [1, 5, 16, 64] {
                let k = f.wrapped(len);
                assert!((k.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{f} {len}");
                let a = f.autocorrelation(len);
                for d in 1..len {
                    assert!((a[d] - a[len - d]).abs() <= 1e-15, "{f} {len} {d}");
                }
                // Σ_δ a(δ) = (Σ k)² = 1, less what the tolerance dropped.
                let total: f64 = a.iter().sum();
                assert!(
                    total <= 1.0 + 1e-12 && total > 1.0 - 1e-4,
                    "{f} {len} {total}"
                );
            }
        }
        // EMA of α on a loop of T: the wrapped taps α(1−α)^t / (1 − (1−α)^T).
        let k = Filter::Ema { alpha: 0.5 }.wrapped(3);
        let norm = 1.0 - 0.125;
        assert!((k[0] - 0.5 / norm).abs() < 1e-15 && (k[2] - 0.125 / norm).abs() < 1e-15);
    }
}
