//! `bluenoise analyze` on a volume (a (T, H, W, d) .npy or a slice set such as a published
//! STBN or FAST download): every slice's E/E_random and low-frequency power, and the per-pixel
//! temporal power spectrum (averaged over the pixels) with its low-frequency power.

use crate::mask::{energy_fast, EnergyParams, Volume};
use crate::spectrum::{
    temporal_spectra, SpectrumAnalyzer, TemporalSpectrum, TEMPORAL_LOW_FREQUENCY,
};
use crate::tooling::converge::random_energy;

/// The figures of one slice.
#[derive(Debug, serde::Serialize)]
pub struct SliceFigures {
    /// E of the slice (fast evaluator, default tolerance).
    pub energy: f64,
    /// Mean energy of random permutations of its values, if computed.
    pub energy_random: Option<f64>,
    /// E / E_random.
    pub energy_ratio: Option<f64>,
    /// Low-frequency power of each dimension (white noise ≈ 1).
    pub low_frequency_power: Vec<f64>,
}

/// The figures `analyze` prints for a volume.
#[derive(Debug, serde::Serialize)]
pub struct VolumeAnalysis {
    /// The file analysed (a slice set: the slice named).
    pub file: String,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Frames T.
    pub frames: usize,
    /// Sample dimension.
    pub dim: usize,
    /// The in-slice energy's parameters.
    pub params: EnergyParams,
    /// Every slice's figures, frame 0 first.
    pub slices: Vec<SliceFigures>,
    /// Mean of the slices' E / E_random.
    pub mean_energy_ratio: Option<f64>,
    /// Largest of the slices' E / E_random.
    pub max_energy_ratio: Option<f64>,
    /// Per dimension, the mean of the slices' low-frequency power.
    pub mean_slice_low_frequency_power: Vec<f64>,
    /// The temporal band's upper frequency (cycles per frame, exclusive).
    pub temporal_band: f64,
    /// Per dimension: the pixels' mean temporal spectrum, its low-frequency power and the
    /// spread of every pixel's values.
    pub temporal: Vec<TemporalSpectrum>,
}

/// The figures of `volume`.
pub fn analyze_volume(
    file: &str,
    volume: &Volume,
    params: &EnergyParams,
    permutations: usize,
) -> anyhow::Result<VolumeAnalysis> {
    let mut analyzer = SpectrumAnalyzer::with_thresholds(&[])?;
    let mut slices = Vec::with_capacity(volume.frames());
    for t in 0..volume.frames() {
        let mask = volume.slice(t);
        let energy = energy_fast(&mask, params)?.value;
        let energy_random = match permutations {
            0 => None,
            n => Some(random_energy(&mask, params, n, 1 + t as u64)?),
        };
        let spectra = analyzer.analyze(&mask);
        slices.push(SliceFigures {
            energy,
            energy_random,
            energy_ratio: energy_random.map(|r| energy / r),
            low_frequency_power: spectra.low_frequency_powers(),
        });
    }
    let ratios: Vec<f64> = slices.iter().filter_map(|s| s.energy_ratio).collect();
    let n = slices.len() as f64;
    Ok(VolumeAnalysis {
        file: file.to_string(),
        width: volume.width(),
        height: volume.height(),
        frames: volume.frames(),
        dim: volume.dim(),
        params: *params,
        mean_energy_ratio: (!ratios.is_empty())
            .then(|| ratios.iter().sum::<f64>() / ratios.len() as f64),
        max_energy_ratio: ratios.iter().copied().reduce(f64::max),
        mean_slice_low_frequency_power: (0..volume.dim())
            .map(|k| slices.iter().map(|s| s.low_frequency_power[k]).sum::<f64>() / n)
            .collect(),
        slices,
        temporal_band: TEMPORAL_LOW_FREQUENCY,
        temporal: if volume.frames() >= 2 {
            temporal_spectra(volume)
        } else {
            Vec::new()
        },
    })
}

/// The analysis as text.
pub fn text(a: &VolumeAnalysis) -> String {
    let mut out = String::new();
    out += &format!("file: {}\n", a.file);
    out += &format!(
        "volume: {}x{}x{} (W x H x T), d = {}\n",
        a.width, a.height, a.frames, a.dim
    );
    if let (Some(mean), Some(max)) = (a.mean_energy_ratio, a.max_energy_ratio) {
        out += &format!(
            "slices: E / E_random mean {mean:.5}, max {max:.5} (sigma_i = {}, sigma_s = {})\n",
            a.params.sigma_image, a.params.sigma_sample
        );
    }
    for (k, lf) in a.mean_slice_low_frequency_power.iter().enumerate() {
        out += &format!("slices: dim {k} low-frequency power (white = 1) mean {lf:.5}\n");
    }
    for (k, s) in a.temporal.iter().enumerate() {
        out += &format!(
            "time: dim {k} low-frequency power (below {} cycles/frame; white = 1) {:.5}; \
             per-pixel discrepancy {:.5} (even 1/(2T) = {:.5}, white ~ {:.5})\n",
            a.temporal_band,
            s.low_frequency_power,
            s.discrepancy,
            0.5 / a.frames as f64,
            0.8687 / (a.frames as f64).sqrt()
        );
    }
    out
}
