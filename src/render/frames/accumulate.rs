//! Temporal filters: how the frames of a sequence are accumulated into the image shown.

use crate::error::{Error, Result};

/// How a frame sequence is accumulated. With r_t the raw frame t (the mean of its k samples per
/// pixel) and a_t the accumulated image:
///
/// - `Ema { alpha }`: a_0 = r_0, a_t = (1 − α) · a_{t−1} + α · r_t (a real-time renderer's
///   TAA without reprojection: the scene is still). The first frame has no history and is
///   shown as it is, so a sequence that is constant from frame 1 on approaches that constant
///   as (1 − α)^t.
/// - `Mean`: a_t = the mean of every sample of frames 0..=t, accumulated exactly as the
///   progressive renderer ([`crate::render::Renderer`]) does (a running f64 sum of every
///   sample, divided by the sample count), so it equals that renderer's image bit for bit.
/// - `None`: a_t = r_t, the raw frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Accumulate {
    /// Exponential moving average with weight `alpha` ∈ (0, 1] on the new frame.
    Ema {
        /// Weight of the new frame.
        alpha: f64,
    },
    /// The mean of all frames so far (the progressive preview's accumulation).
    Mean,
    /// No accumulation: the raw frame.
    None,
}

impl Accumulate {
    /// The EMA of `alpha`, checked to lie in (0, 1].
    pub fn ema(alpha: f64) -> Result<Self> {
        let a = Accumulate::Ema { alpha };
        a.validate()?;
        Ok(a)
    }

    /// Checks the parameters: an EMA's α must be a number in (0, 1].
    pub fn validate(&self) -> Result<()> {
        match *self {
            Accumulate::Ema { alpha } if !(alpha > 0.0 && alpha <= 1.0) => Err(Error::invalid(
                "alpha",
                alpha,
                "the EMA's weight on the new frame must be in (0, 1]",
            )),
            _ => Ok(()),
        }
    }
}

impl std::fmt::Display for Accumulate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Accumulate::Ema { alpha } => write!(f, "ema:{alpha}"),
            Accumulate::Mean => f.write_str("mean"),
            Accumulate::None => f.write_str("none"),
        }
    }
}

impl std::str::FromStr for Accumulate {
    type Err = Error;
    /// `ema:ALPHA` (α in (0, 1]), `mean` or `none`.
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "mean" => Ok(Accumulate::Mean),
            "none" => Ok(Accumulate::None),
            _ => {
                let Some(alpha) = s.strip_prefix("ema:") else {
                    return Err(Error::invalid(
                        "accumulate",
                        s,
                        "must be ema:ALPHA (e.g. ema:0.1), mean or none",
                    ));
                };
                let alpha: f64 = alpha.parse().map_err(|_| {
                    Error::invalid("alpha", alpha, "must be a number in (0, 1], e.g. ema:0.1")
                })?;
                Accumulate::ema(alpha)
            }
        }
    }
}

/// Folds raw frames into the accumulated image, in f64 (see [`Accumulate`]).
#[derive(Clone, Debug)]
pub(crate) struct History {
    filter: Accumulate,
    /// EMA or raw: the accumulated values; mean: the running sum of every sample.
    values: Vec<f64>,
    /// Frames folded in.
    frames: u64,
    /// Samples per pixel folded in (mean).
    samples: u64,
}

impl History {
    pub(crate) fn new(filter: Accumulate, len: usize) -> Self {
        History {
            filter,
            values: vec![0.0; len],
            frames: 0,
            samples: 0,
        }
    }

    pub(crate) fn filter(&self) -> Accumulate {
        self.filter
    }

    /// Whether [`Self::push`] needs every sample as well as the frame (mean).
    pub(crate) fn wants_samples(&self) -> bool {
        self.filter == Accumulate::Mean
    }

    /// The running sums a mean adds each sample to (mean only; see [`Self::push`]).
    pub(crate) fn sums_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    /// Folds in a raw frame of `spp` samples per pixel (`raw` its mean per value). For a
    /// mean, the samples must already be in [`Self::sums_mut`].
    pub(crate) fn push(&mut self, raw: &[f64], spp: u64) {
        match self.filter {
            Accumulate::Ema { alpha } if self.frames > 0 => {
                for (a, &r) in self.values.iter_mut().zip(raw) {
                    *a = (1.0 - alpha) * *a + alpha * r;
                }
            }
            Accumulate::Ema { .. } | Accumulate::None => self.values.copy_from_slice(raw),
            Accumulate::Mean => {}
        }
        self.frames += 1;
        self.samples += spp;
    }

    /// The accumulated image's values as f32 (black before the first frame).
    pub(crate) fn image_values(&self) -> Vec<f32> {
        match self.filter {
            Accumulate::Mean => {
                // The progressive renderer's `image()`, to the bit.
                let scale = if self.samples == 0 {
                    0.0
                } else {
                    1.0 / self.samples as f64
                };
                self.values.iter().map(|&v| (v * scale) as f32).collect()
            }
            _ => self.values.iter().map(|&v| v as f32).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filters_parse_and_bad_alpha_is_named() {
        assert_eq!(
            "ema:0.1".parse::<Accumulate>().unwrap(),
            Accumulate::Ema { alpha: 0.1 }
        );
        assert_eq!("ema:1".parse::<Accumulate>().unwrap().to_string(), "ema:1");
        assert_eq!("mean".parse::<Accumulate>().unwrap(), Accumulate::Mean);
        assert_eq!("none".parse::<Accumulate>().unwrap(), Accumulate::None);
        for bad in ["ema:0", "ema:1.5", "ema:-0.1", "ema:NaN", "ema:inf"] {
            let e = bad.parse::<Accumulate>().unwrap_err().to_string();
            assert!(e.contains("alpha = "), "{bad}: {e}");
        }
        let e = "ema:x".parse::<Accumulate>().unwrap_err().to_string();
        assert!(e.contains("alpha = x"), "{e}");
        let e = "taa".parse::<Accumulate>().unwrap_err().to_string();
        assert!(e.contains("accumulate = taa"), "{e}");
    }

    #[test]
    fn ema_approaches_a_constant_sequence_at_the_rate_one_minus_alpha_to_the_t() {
        // First frame h, then the constant c: a_t − c = (1 − α)^t (h − c) exactly in real
        // arithmetic; in f64 each step adds at most a few ulps of |h − c| (≤ 1e-15 relative),
        // so 1e-12 of the gap over 200 frames is a safe bound.
        for alpha in [0.1, 0.25, 1.0] {
            let (h, c) = ([3.0, -1.0, 0.5], [0.5, 0.5, 0.5]);
            let mut hist = History::new(Accumulate::Ema { alpha }, 3);
            hist.push(&h, 1);
            for t in 1..200 {
                hist.push(&c, 1);
                let rate = (1.0 - alpha).powi(t);
                for k in 0..3 {
                    let gap = hist.values[k] - c[k];
                    let want = rate * (h[k] - c[k]);
                    assert!(
                        (gap - want).abs() <= 1e-12 * (h[k] - c[k]).abs(),
                        "α = {alpha}, t = {t}: {gap} vs {want}"
                    );
                }
            }
        }
        // A constant sequence from frame 0 is the constant at every frame.
        let mut hist = History::new(Accumulate::Ema { alpha: 0.1 }, 2);
        for _ in 0..50 {
            hist.push(&[0.25, 2.0], 1);
            assert_eq!(hist.image_values(), [0.25, 2.0]);
        }
    }

    #[test]
    fn none_shows_the_raw_frame_and_mean_divides_the_sums() {
        let mut hist = History::new(Accumulate::None, 2);
        hist.push(&[1.0, 2.0], 1);
        hist.push(&[3.0, 5.0], 1);
        assert_eq!(hist.image_values(), [3.0, 5.0]);
        let mut hist = History::new(Accumulate::Mean, 1);
        assert_eq!(hist.image_values(), [0.0]);
        hist.sums_mut()[0] += 1.0;
        hist.sums_mut()[0] += 2.0;
        hist.push(&[1.5], 2);
        hist.sums_mut()[0] += 6.0;
        hist.push(&[6.0], 1);
        assert_eq!(hist.image_values(), [3.0]);
    }
}
