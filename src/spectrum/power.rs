//! The normalised 2D power spectrum of one real channel.

use super::fft::Fft2d;

/// Label shown for the spectrum of a channel with zero variance.
pub const CONSTANT_LABEL: &str = "constant (zero variance): no spectrum";

/// The normalised power spectrum of one real `width × height` channel.
///
/// **Normalisation.** With m the mean and σ² = (1/N)Σ(v − m)² the variance of the N values,
/// `P(k) = |Σ_x (v(x) − m) e^{−2πi k·x}|² / (N σ²)`. By Parseval the mean of P over all N bins
/// is exactly 1 for every non-constant input; for white noise each bin's expected value is 1,
/// so departures from 1 show where a mask puts more or less power than white noise. The DC
/// bin is 0 (the mean is removed).
///
/// **Layout (DC-centred, like numpy's `fftshift`).** `power[oy * width + ox]` is the bin at
/// integer frequency `(ox − ⌊W/2⌋, oy − ⌊H/2⌋)`, i.e. `((ox − ⌊W/2⌋)/W, (oy − ⌊H/2⌋)/H)`
/// cycles per pixel; DC sits at `(⌊W/2⌋, ⌊H/2⌋)`. Odd and non-square sizes work the same way.
///
/// **Constant input.** When every value is the same there is no spectrum: `constant` is true,
/// every bin is 0 (never NaN), and [`PowerSpectrum::label`] says so.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PowerSpectrum {
    /// Width in bins (= the channel's width in pixels).
    pub width: usize,
    /// Height in bins.
    pub height: usize,
    /// Normalised power, DC-centred, row-major.
    pub power: Vec<f64>,
    /// True when the input had zero variance (all bins are then 0).
    pub constant: bool,
}

impl PowerSpectrum {
    /// Position of the DC bin in `power`, as (column, row).
    pub fn dc(&self) -> (usize, usize) {
        (self.width / 2, self.height / 2)
    }

    /// The bin at integer frequency (fx, fy), wrapped into range (so −1 and W − 1 agree).
    pub fn at(&self, fx: i64, fy: i64) -> f64 {
        let (w, h) = (self.width as i64, self.height as i64);
        let ox = (fx + w / 2).rem_euclid(w) as usize;
        let oy = (fy + h / 2).rem_euclid(h) as usize;
        self.power[oy * self.width + ox]
    }

    /// Mean power over all bins (1 unless the input was constant, then 0).
    pub fn mean(&self) -> f64 {
        self.power.iter().sum::<f64>() / self.power.len().max(1) as f64
    }

    /// A short label for displays: [`CONSTANT_LABEL`] for a constant input, else `None`.
    pub fn label(&self) -> Option<&'static str> {
        self.constant.then_some(CONSTANT_LABEL)
    }
}

/// Subtracts the mean and divides by the standard deviation, in f64. Returns `None` when the
/// values are all equal (or the variance is not a positive finite number).
pub(crate) fn standardise(values: &[f32], out: &mut Vec<f64>) -> Option<()> {
    out.clear();
    let first = *values.first()?;
    if values.iter().all(|&v| v == first) {
        return None;
    }
    let n = values.len() as f64;
    let mean = values.iter().map(|&v| v as f64).sum::<f64>() / n;
    let var = values
        .iter()
        .map(|&v| {
            let d = v as f64 - mean;
            d * d
        })
        .sum::<f64>()
        / n;
    if !(var > 0.0 && var.is_finite()) {
        return None;
    }
    let inv_std = 1.0 / var.sqrt();
    out.extend(values.iter().map(|&v| (v as f64 - mean) * inv_std));
    Some(())
}

/// Wraps |F|²/N of a unit-variance signal (DC-centred) as a [`PowerSpectrum`].
pub(crate) fn from_power(mut power: Vec<f64>, width: usize, height: usize) -> PowerSpectrum {
    // The mean was removed: DC holds only rounding noise, so state it exactly.
    power[(height / 2) * width + width / 2] = 0.0;
    PowerSpectrum {
        width,
        height,
        power,
        constant: false,
    }
}

/// The spectrum of a constant channel: all zeros, flagged.
pub(crate) fn constant_spectrum(width: usize, height: usize) -> PowerSpectrum {
    PowerSpectrum {
        width,
        height,
        power: vec![0.0; width * height],
        constant: true,
    }
}

/// The normalised, DC-centred power spectrum of one real channel (`values` row-major,
/// `width × height` long; see [`PowerSpectrum`] for the conventions). Plans a transform for
/// this one call: use [`super::SpectrumAnalyzer`] to analyse many masks of one size.
///
/// If `values.len()` is not `width × height` (or a side is 0) the result is the empty,
/// constant spectrum of the size given, rather than a panic.
pub fn power_spectrum(values: &[f32], width: usize, height: usize) -> PowerSpectrum {
    if width == 0 || height == 0 || values.len() != width * height {
        return constant_spectrum(width, height);
    }
    let mut unit = Vec::with_capacity(values.len());
    if standardise(values, &mut unit).is_none() {
        return constant_spectrum(width, height);
    }
    let mut planner = rustfft::FftPlanner::new();
    let mut fft = Fft2d::new(&mut planner, width, height);
    let mut power = vec![0.0; values.len()];
    fft.power_real(&unit, &mut power);
    from_power(power, width, height)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// The normalised, centred spectrum straight from the definitions in [`PowerSpectrum`].
    fn naive_spectrum(v: &[f32], w: usize, h: usize) -> Vec<f64> {
        let n = (w * h) as f64;
        let mean = v.iter().map(|&x| x as f64).sum::<f64>() / n;
        let var = v.iter().map(|&x| (x as f64 - mean).powi(2)).sum::<f64>() / n;
        let mut out = vec![0.0; w * h];
        for oy in 0..h {
            for ox in 0..w {
                let fx = ox as f64 - (w / 2) as f64;
                let fy = oy as f64 - (h / 2) as f64;
                let (mut re, mut im) = (0.0, 0.0);
                for y in 0..h {
                    for x in 0..w {
                        let phase = -2.0
                            * std::f64::consts::PI
                            * (fx * x as f64 / w as f64 + fy * y as f64 / h as f64);
                        let a = v[y * w + x] as f64 - mean;
                        re += a * phase.cos();
                        im += a * phase.sin();
                    }
                }
                out[oy * w + ox] = (re * re + im * im) / (n * var);
            }
        }
        out
    }

    #[test]
    fn spectrum_matches_the_naive_definition_on_8x8_and_odd_sizes() {
        // Powers are O(1) (unit mean); FFT and naive sums agree to ~1e-14, so 1e-9 catches any
        // wrong bin, shift or normalisation.
        for &(w, h) in &[(8, 8), (5, 3), (4, 7)] {
            let mut rng = Rng::new(99 + w as u64);
            let v: Vec<f32> = (0..w * h).map(|_| rng.next_f32()).collect();
            let fast = power_spectrum(&v, w, h);
            for (i, (a, b)) in fast.power.iter().zip(naive_spectrum(&v, w, h)).enumerate() {
                assert!((a - b).abs() < 1e-9, "{w}x{h} bin {i}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn mean_over_all_bins_is_one_by_parseval() {
        // Σ_k |F(k)|² = N Σ_x u(x)² = N² for unit-variance u, so the mean is 1 up to
        // rounding (≈ 1e-15 relative); 1e-12 catches any wrong normalisation.
        for &(w, h) in &[(8, 8), (13, 6), (1, 7)] {
            let mut rng = Rng::new(3);
            let v: Vec<f32> = (0..w * h).map(|_| rng.next_f32()).collect();
            let s = power_spectrum(&v, w, h);
            assert!(!s.constant);
            assert!((s.mean() - 1.0).abs() < 1e-12, "{w}x{h}: {}", s.mean());
            let (dx, dy) = s.dc();
            assert_eq!(s.power[dy * w + dx], 0.0);
            assert_eq!(s.at(0, 0), 0.0);
        }
    }

    #[test]
    fn a_pure_cosine_lands_in_its_two_bins_in_the_centred_layout() {
        // cos(2π·3x/16) along x: all power at fx = ±3, fy = 0, each bin N/2 = 64.
        let (w, h) = (16, 4);
        let v: Vec<f32> = (0..w * h)
            .map(|i| {
                let x = (i % w) as f64;
                (0.5 + 0.25 * (2.0 * std::f64::consts::PI * 3.0 * x / w as f64).cos()) as f32
            })
            .collect();
        let s = power_spectrum(&v, w, h);
        let half = (w * h) as f64 / 2.0;
        assert!((s.at(3, 0) - half).abs() < 1e-6 * half, "{}", s.at(3, 0));
        assert!((s.at(-3, 0) - half).abs() < 1e-6 * half);
        // Centred index: column 8 + 3, row 2.
        assert_eq!(s.power[2 * w + 11], s.at(3, 0));
        let elsewhere: f64 = s.power.iter().sum::<f64>() - s.at(3, 0) - s.at(-3, 0);
        assert!(elsewhere.abs() < 1e-6 * half, "{elsewhere}");
    }

    #[test]
    fn constant_and_malformed_inputs_give_flagged_zero_spectra() {
        let s = power_spectrum(&[0.25; 12], 4, 3);
        assert!(s.constant && s.power.iter().all(|&p| p == 0.0));
        assert_eq!(s.label(), Some(CONSTANT_LABEL));
        let s = power_spectrum(&[0.1, 0.2], 4, 3);
        assert!(s.constant && s.power.len() == 12);
        assert!(power_spectrum(&[], 0, 0).power.is_empty());
        // Nearly constant (two neighbouring f32 values) is a real spectrum, not NaN.
        let v = [0.5f32, 0.5, 0.5, 0.5 + f32::EPSILON];
        let s = power_spectrum(&v, 2, 2);
        assert!(!s.constant && s.power.iter().all(|p| p.is_finite()));
        assert!((s.mean() - 1.0).abs() < 1e-9);
    }
}
