//! Figures of a volume over time: every pixel's temporal power spectrum (averaged over the
//! pixels) with its low-frequency power, and how evenly each pixel's T values spread over [0, 1).
//!
//! Each pixel's sequence (one dimension at a time) has its mean removed and is transformed
//! over its T frames (wrapped, as the volume loops); its power at frequency k/T is divided by
//! its mean power over the T − 1 non-zero frequencies, so white noise scores 1 at every
//! frequency whatever its variance. The *low-frequency power* is the mean over the frequencies
//! below 1/8 of the temporal Nyquist (k/T < 1/16; at least k = 1 on short volumes). Constant
//! sequences have no spectrum and are left out.

use crate::mask::Volume;

/// The low-frequency band: frequencies below this many cycles per frame (1/8 of Nyquist).
pub const TEMPORAL_LOW_FREQUENCY: f64 = 1.0 / 16.0;

/// The temporal figures of one dimension of a volume.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TemporalSpectrum {
    /// Frequencies k/T in cycles per frame, k = 1..=T/2.
    pub frequency: Vec<f64>,
    /// Mean normalised power at each frequency over the pixels (white noise ≈ 1).
    pub power: Vec<f64>,
    /// Mean power over the low-frequency band (white noise ≈ 1).
    pub low_frequency_power: f64,
    /// Pixels with a constant sequence (left out).
    pub constant_pixels: usize,
    /// Mean over the pixels of the star discrepancy of their T values (sup |F_T − F|): 1/(2T)
    /// for T values evenly spread, about 0.87/√T for independent uniform ones.
    pub discrepancy: f64,
}

/// The highest k of the low-frequency band for T frames (k/T < 1/16, at least 1).
pub fn low_frequency_bins(frames: usize) -> usize {
    let below = (0..=frames / 2)
        .filter(|&k| k >= 1 && (k as f64) < TEMPORAL_LOW_FREQUENCY * frames as f64)
        .count();
    below.max(1).min(frames / 2)
}

/// The temporal figures of every dimension of `volume` (needs T ≥ 2 for a spectrum).
pub fn temporal_spectra(volume: &Volume) -> Vec<TemporalSpectrum> {
    let (t, d, n) = (volume.frames(), volume.dim(), volume.slice_pixels());
    let half = t / 2;
    let cos: Vec<f64> = (0..t)
        .map(|i| (2.0 * std::f64::consts::PI * i as f64 / t as f64).cos())
        .collect();
    let sin: Vec<f64> = (0..t)
        .map(|i| (2.0 * std::f64::consts::PI * i as f64 / t as f64).sin())
        .collect();
    let bins = low_frequency_bins(t);
    let values = volume.values();
    (0..d)
        .map(|k| {
            let mut power = vec![0.0f64; half + 1];
            let (mut counted, mut constant, mut discrepancy) = (0usize, 0usize, 0.0f64);
            let mut seq = vec![0.0f64; t];
            let mut sorted = vec![0.0f64; t];
            let mut spectrum = vec![0.0f64; t];
            for p in 0..n {
                for f in 0..t {
                    seq[f] = values[(f * n + p) * d + k] as f64;
                }
                sorted.copy_from_slice(&seq);
                sorted.sort_by(f64::total_cmp);
                discrepancy += sorted
                    .iter()
                    .enumerate()
                    .map(|(i, &x)| ((i + 1) as f64 / t as f64 - x).max(x - i as f64 / t as f64))
                    .fold(0.0, f64::max);
                let mean = seq.iter().sum::<f64>() / t as f64;
                for s in seq.iter_mut() {
                    *s -= mean;
                }
                for (j, out) in spectrum.iter_mut().enumerate().take(half + 1).skip(1) {
                    let (mut re, mut im) = (0.0, 0.0);
                    for (f, &s) in seq.iter().enumerate() {
                        let i = (j * f) % t;
                        re += s * cos[i];
                        im -= s * sin[i];
                    }
                    *out = re * re + im * im;
                }
                // Σ over the T − 1 non-zero frequencies = T Σ s² (Parseval).
                let total = t as f64 * seq.iter().map(|s| s * s).sum::<f64>();
                if total <= 0.0 || t < 2 {
                    constant += 1;
                    continue;
                }
                let mean_power = total / (t - 1) as f64;
                for j in 1..=half {
                    power[j] += spectrum[j] / mean_power;
                }
                counted += 1;
            }
            let scale = if counted > 0 {
                1.0 / counted as f64
            } else {
                0.0
            };
            let power: Vec<f64> = power[1..].iter().map(|p| p * scale).collect();
            let low = if power.is_empty() {
                0.0
            } else {
                power[..bins].iter().sum::<f64>() / bins as f64
            };
            TemporalSpectrum {
                frequency: (1..=half).map(|j| j as f64 / t as f64).collect(),
                power,
                low_frequency_power: low,
                constant_pixels: constant,
                discrepancy: discrepancy / n as f64,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::Mask;

    #[test]
    fn white_scores_one_and_a_sine_sits_at_its_frequency() {
        // 64×64 pixels of 32 iid frames: each normalised bin averages 4096 pixels' χ²₂/2
        // values (variance 1 each, up to the normalisation), so the mean is 1 ± 0.05 (3σ).
        let slices: Vec<Mask> = (0..32)
            .map(|s| Mask::white(64, 64, 1, s).unwrap())
            .collect();
        let v = Volume::from_slices(&slices).unwrap();
        let s = &temporal_spectra(&v)[0];
        assert_eq!(s.frequency.len(), 16);
        for p in &s.power[..15] {
            assert!((p - 1.0).abs() < 0.05, "{p}");
        }
        // Independent uniform values: mean discrepancy ≈ 0.87/√32 = 0.15.
        assert!(
            (s.discrepancy - 0.87 / 32f64.sqrt()).abs() < 0.03,
            "{}",
            s.discrepancy
        );
        // One pixel, a pure cosine at k = 3 of 16 frames: all power there.
        let t = 16;
        let vals: Vec<f32> = (0..t)
            .map(|f| {
                (0.5 + 0.4 * (2.0 * std::f64::consts::PI * 3.0 * f as f64 / 16.0).cos()) as f32
            })
            .collect();
        let v = Volume::new(1, 1, t, 1, vals).unwrap();
        let s = &temporal_spectra(&v)[0];
        // Power (T−1)/2 at k = 3 (its mirror k = 13 holds the other half).
        assert!((s.power[2] - 7.5).abs() < 1e-9, "{:?}", s.power);
        assert!(s.power[0].abs() < 1e-9);
        assert_eq!(low_frequency_bins(64), 3);
        assert_eq!(low_frequency_bins(16), 1);
    }
}
