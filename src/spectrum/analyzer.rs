//! [`SpectrumAnalyzer`]: the full spectral analysis of a mask, with FFT plans and buffers
//! kept between calls so the explorer can refresh it many times a second.

use rustfft::FftPlanner;

use super::fft::Fft2d;
use super::power::{constant_spectrum, from_power, standardise, PowerSpectrum};
use super::radial::{RadialBins, RadialProfile};
use crate::error::{Error, Result};
use crate::mask::Mask;

/// Thresholds of the binary layers analysed by default: sparse (0.1), quarter, half and
/// three-quarter fill. The sparse layers show best whether a mask dithers well at low density.
pub const DEFAULT_THRESHOLDS: [f32; 4] = [0.1, 0.25, 0.5, 0.75];

/// The binary layer `mask < t` of dimension `k`: 1.0 where the value is below `t`, else 0.0,
/// row-major. Dimensions past the mask's last one give an all-zero layer.
pub fn threshold_layer(mask: &Mask, k: usize, t: f32) -> Vec<f32> {
    if k >= mask.dim() {
        return vec![0.0; mask.pixel_count()];
    }
    mask.values()
        .iter()
        .skip(k)
        .step_by(mask.dim())
        .map(|&v| if v < t { 1.0 } else { 0.0 })
        .collect()
}

/// Spectrum, radial profile and low-frequency power of one real channel.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ChannelSpectrum {
    /// The normalised, DC-centred 2D power spectrum.
    pub spectrum: PowerSpectrum,
    /// Its radial average and per-ring anisotropy.
    pub radial: RadialProfile,
    /// [`super::low_frequency_power`] of the spectrum.
    pub low_frequency_power: f64,
}

/// A thresholded binary layer and its spectrum.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LayerSpectrum {
    /// The threshold t: the layer is `value < t`.
    pub threshold: f32,
    /// Fraction of pixels set in the layer.
    pub fill: f64,
    /// The layer's spectrum (flagged constant when no pixel or every pixel is set).
    pub channel: ChannelSpectrum,
}

/// Everything about one dimension of a mask.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DimensionSpectrum {
    /// The dimension's values, analysed as a channel.
    pub values: ChannelSpectrum,
    /// One binary layer per threshold, in the analyser's order.
    pub layers: Vec<LayerSpectrum>,
}

/// The full spectral analysis of a mask: one [`DimensionSpectrum`] per dimension.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MaskSpectra {
    /// Mask width.
    pub width: usize,
    /// Mask height.
    pub height: usize,
    /// Per dimension, in order.
    pub dims: Vec<DimensionSpectrum>,
}

impl MaskSpectra {
    /// The low-frequency power of each dimension, in order.
    pub fn low_frequency_powers(&self) -> Vec<f64> {
        self.dims
            .iter()
            .map(|d| d.values.low_frequency_power)
            .collect()
    }
}

/// The plan and bin table for one grid size.
struct SizedState {
    fft: Fft2d,
    bins: RadialBins,
}

impl SizedState {
    fn new(planner: &mut FftPlanner<f64>, width: usize, height: usize) -> Self {
        SizedState {
            fft: Fft2d::new(planner, width, height),
            bins: RadialBins::new(width, height),
        }
    }

    /// The state for `width × height`, re-planned only when the size changes.
    fn for_size<'a>(
        slot: &'a mut Option<SizedState>,
        planner: &mut FftPlanner<f64>,
        width: usize,
        height: usize,
    ) -> &'a mut SizedState {
        if !slot.as_ref().is_some_and(|s| s.bins.fits(width, height)) {
            *slot = None;
        }
        slot.get_or_insert_with(|| SizedState::new(planner, width, height))
    }
}

/// Plans FFTs once per mask size and reuses every buffer between calls.
pub struct SpectrumAnalyzer {
    planner: FftPlanner<f64>,
    state: Option<SizedState>,
    thresholds: Vec<f32>,
    /// Unit-variance channels waiting for a transform.
    unit: Vec<Vec<f64>>,
}

impl Default for SpectrumAnalyzer {
    fn default() -> Self {
        Self::new()
    }
}

impl SpectrumAnalyzer {
    /// An analyser with the [`DEFAULT_THRESHOLDS`].
    pub fn new() -> Self {
        SpectrumAnalyzer {
            planner: FftPlanner::new(),
            state: None,
            thresholds: DEFAULT_THRESHOLDS.to_vec(),
            unit: Vec::new(),
        }
    }

    /// An analyser with its own thresholds, each a finite number in (0, 1].
    pub fn with_thresholds(thresholds: &[f32]) -> Result<Self> {
        if let Some(&t) = thresholds.iter().find(|t| !(**t > 0.0 && **t <= 1.0)) {
            return Err(Error::invalid("threshold", t, "must be a number in (0, 1]"));
        }
        let mut a = Self::new();
        a.thresholds = thresholds.to_vec();
        Ok(a)
    }

    /// The thresholds of the binary layers.
    pub fn thresholds(&self) -> &[f32] {
        &self.thresholds
    }

    /// The full analysis of `mask`: per dimension the values' spectrum and one binary layer per
    /// threshold. Two channels share each complex FFT.
    pub fn analyze(&mut self, mask: &Mask) -> MaskSpectra {
        let (w, h) = (mask.width(), mask.height());
        let state = SizedState::for_size(&mut self.state, &mut self.planner, w, h);
        // Channels in order: per dimension, the values then each layer.
        let per_dim = 1 + self.thresholds.len();
        let total = mask.dim() * per_dim;
        if self.unit.len() < total {
            self.unit.resize_with(total, Vec::new);
        }
        let mut live = Vec::with_capacity(total);
        let mut fills = Vec::with_capacity(total);
        for k in 0..mask.dim() {
            let values = mask.channel(k);
            live.push(standardise(&values, &mut self.unit[k * per_dim]).is_some());
            fills.push(0.0);
            for (j, &t) in self.thresholds.iter().enumerate() {
                let slot = k * per_dim + 1 + j;
                let fill = standardise_layer(&values, t, &mut self.unit[slot]);
                fills.push(fill);
                live.push(fill > 0.0 && fill < 1.0);
            }
        }
        let mut spectra: Vec<Option<ChannelSpectrum>> = vec![None; total];
        let order: Vec<usize> = (0..total).filter(|&i| live[i]).collect();
        for pair in order.chunks(2) {
            let mut pa = vec![0.0; w * h];
            match *pair {
                [a, b] => {
                    let mut pb = vec![0.0; w * h];
                    state
                        .fft
                        .power_pair(&self.unit[a], &self.unit[b], &mut pa, &mut pb);
                    spectra[a] = Some(finish(from_power(pa, w, h), &state.bins));
                    spectra[b] = Some(finish(from_power(pb, w, h), &state.bins));
                }
                [a] => {
                    state.fft.power_real(&self.unit[a], &mut pa);
                    spectra[a] = Some(finish(from_power(pa, w, h), &state.bins));
                }
                _ => {}
            }
        }
        let bins = &state.bins;
        let mut spectra = spectra.into_iter();
        let mut next = || {
            spectra
                .next()
                .flatten()
                .unwrap_or_else(|| finish(constant_spectrum(w, h), bins))
        };
        let mut dims = Vec::with_capacity(mask.dim());
        for k in 0..mask.dim() {
            let values = next();
            let layers = self
                .thresholds
                .iter()
                .enumerate()
                .map(|(j, &t)| LayerSpectrum {
                    threshold: t,
                    fill: fills[k * per_dim + 1 + j],
                    channel: next(),
                })
                .collect();
            dims.push(DimensionSpectrum { values, layers });
        }
        MaskSpectra {
            width: w,
            height: h,
            dims,
        }
    }

    /// The spectrum set of one real channel (`values` row-major, `width × height` long; a
    /// wrong length gives a constant, flagged result rather than a panic).
    pub fn analyze_channel(
        &mut self,
        values: &[f32],
        width: usize,
        height: usize,
    ) -> ChannelSpectrum {
        if width == 0 || height == 0 || values.len() != width * height {
            return finish(
                constant_spectrum(width, height),
                &RadialBins::new(width, height),
            );
        }
        let state = SizedState::for_size(&mut self.state, &mut self.planner, width, height);
        if self.unit.is_empty() {
            self.unit.push(Vec::new());
        }
        if standardise(values, &mut self.unit[0]).is_none() {
            return finish(constant_spectrum(width, height), &state.bins);
        }
        let mut power = vec![0.0; width * height];
        state.fft.power_real(&self.unit[0], &mut power);
        finish(from_power(power, width, height), &state.bins)
    }
}

/// Writes the standardised binary layer `values < t` into `out` and returns its fill fraction
/// p. A layer of fill p has mean p and variance p(1 − p), so set pixels become
/// (1 − p)/σ and clear ones −p/σ. Nothing is written when p is 0 or 1 (a constant layer).
fn standardise_layer(values: &[f32], t: f32, out: &mut Vec<f64>) -> f64 {
    out.clear();
    let set = values.iter().filter(|&&v| v < t).count();
    let p = set as f64 / values.len().max(1) as f64;
    if set == 0 || set == values.len() {
        return p;
    }
    let sigma = (p * (1.0 - p)).sqrt();
    let (one, zero) = ((1.0 - p) / sigma, -p / sigma);
    out.extend(values.iter().map(|&v| if v < t { one } else { zero }));
    p
}

fn finish(spectrum: PowerSpectrum, bins: &RadialBins) -> ChannelSpectrum {
    let radial = bins.profile(&spectrum.power);
    let low_frequency_power = bins.low_frequency_power(&spectrum.power);
    ChannelSpectrum {
        spectrum,
        radial,
        low_frequency_power,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::{low_frequency_power, power_spectrum, radial_profile};

    fn assert_spectra_close(a: &PowerSpectrum, b: &PowerSpectrum, what: &str) {
        assert_eq!(
            (a.width, a.height, a.constant),
            (b.width, b.height, b.constant),
            "{what}"
        );
        // Both are unit-mean; packed and single transforms differ only by rounding (~1e-15).
        for (i, (x, y)) in a.power.iter().zip(&b.power).enumerate() {
            assert!((x - y).abs() < 1e-9, "{what} bin {i}: {x} vs {y}");
        }
    }

    #[test]
    fn analysis_agrees_with_the_one_shot_functions_on_every_channel() {
        let mut analyzer = SpectrumAnalyzer::new();
        for &(w, h, d) in &[(16, 16, 2), (9, 5, 3), (1, 12, 1), (12, 7, 4)] {
            let mask = Mask::white(w, h, d, 5).unwrap();
            let all = analyzer.analyze(&mask);
            assert_eq!(all.dims.len(), d);
            for (k, dim) in all.dims.iter().enumerate() {
                let single = power_spectrum(&mask.channel(k), w, h);
                assert_spectra_close(&dim.values.spectrum, &single, &format!("{w}x{h} dim {k}"));
                let r = radial_profile(&single);
                for (x, y) in dim.values.radial.power.iter().zip(&r.power) {
                    assert!((x - y).abs() < 1e-9);
                }
                let lf = low_frequency_power(&single);
                assert!((dim.values.low_frequency_power - lf).abs() < 1e-9);
                assert_eq!(dim.layers.len(), DEFAULT_THRESHOLDS.len());
                for layer in &dim.layers {
                    let bits = threshold_layer(&mask, k, layer.threshold);
                    let fill = bits.iter().sum::<f32>() as f64 / (w * h) as f64;
                    assert!((layer.fill - fill).abs() < 1e-12);
                    let s = power_spectrum(&bits, w, h);
                    assert_spectra_close(&layer.channel.spectrum, &s, "layer");
                }
            }
        }
    }

    #[test]
    fn constant_mask_is_flagged_and_finite() {
        let mask = Mask::new(8, 6, 2, vec![0.3; 96]).unwrap();
        let all = SpectrumAnalyzer::new().analyze(&mask);
        for dim in &all.dims {
            assert!(dim.values.spectrum.constant);
            assert!(dim.values.spectrum.label().is_some());
            assert_eq!(dim.values.low_frequency_power, 0.0);
            for layer in &dim.layers {
                // 0.3 < t for t = 0.5, 0.75 (all set) and not for 0.1, 0.25 (none set).
                assert!(layer.channel.spectrum.constant);
                assert!(layer.fill == 0.0 || layer.fill == 1.0);
            }
            let numbers = dim
                .values
                .radial
                .power
                .iter()
                .chain(&dim.values.radial.anisotropy);
            assert!(numbers.clone().all(|x| x.is_finite()));
        }
    }

    #[test]
    fn white_noise_is_flat_at_one() {
        // 256x256 white noise. Each normalised bin is ≈ Exp(1) (mean 1, sd 1), and a real
        // input's bins come in equal conjugate pairs, so a mean over n bins has sd ≈ √(2/n).
        // The low band holds ≈ π·32² ≈ 3200 bins: sd ≈ 0.025, so 5 sd = 0.125.
        let mask = Mask::white(256, 256, 1, 2024).unwrap();
        let all = SpectrumAnalyzer::new().analyze(&mask);
        let v = &all.dims[0].values;
        assert!(
            (v.low_frequency_power - 1.0).abs() < 0.125,
            "{}",
            v.low_frequency_power
        );
        // Every ring within 5 sd of 1 (ring i holds ≈ 2π·i bins).
        for (i, (&p, &n)) in v.radial.power.iter().zip(&v.radial.count).enumerate() {
            let tol = 5.0 * (2.0 / n as f64).sqrt();
            assert!((p - 1.0).abs() < tol, "ring {i}: {p} with {n} bins");
        }
        // Anisotropy of Exp(1) bins is var/mean² = 1. The ring estimates are noisy (the
        // variance of a sample variance of Exp(1) is 8/m for m independent bins), but their
        // mean over 128 rings, ≈ 32 000 bins, has sd well under 0.05: 0.15 is 3+ sd.
        let a = v.radial.mean_anisotropy();
        assert!((a - 1.0).abs() < 0.15, "mean anisotropy {a}");
        // A layer at t = 0.5 of white noise is white too.
        let half = &all.dims[0].layers[2];
        assert!((half.fill - 0.5).abs() < 0.01);
        assert!((half.channel.low_frequency_power - 1.0).abs() < 0.125);
    }

    #[test]
    fn reuse_across_sizes_gives_the_same_results_as_a_fresh_analyser() {
        let a = Mask::white(16, 8, 2, 1).unwrap();
        let b = Mask::white(7, 11, 1, 2).unwrap();
        let mut reused = SpectrumAnalyzer::new();
        let first = reused.analyze(&a);
        let _ = reused.analyze(&b);
        assert_eq!(reused.analyze(&a), first);
        assert_eq!(SpectrumAnalyzer::new().analyze(&b), reused.analyze(&b));
        // The single transform and the packed pair differ only by rounding.
        let one = reused.analyze_channel(&a.channel(1), 16, 8);
        assert_spectra_close(&one.spectrum, &first.dims[1].values.spectrum, "single");
        assert!((one.low_frequency_power - first.dims[1].values.low_frequency_power).abs() < 1e-9);
    }

    #[test]
    fn thresholds_are_validated() {
        assert!(SpectrumAnalyzer::with_thresholds(&[0.5, 1.0]).is_ok());
        for bad in [0.0, -0.1, 1.5, f32::NAN] {
            let e = SpectrumAnalyzer::with_thresholds(&[bad])
                .err()
                .map(|e| e.to_string());
            assert!(e.is_some_and(|e| e.contains("threshold")), "{bad}");
        }
    }
}
