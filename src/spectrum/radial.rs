//! Radial averages, Ulichney's anisotropy and the scalar low-frequency power of a
//! [`PowerSpectrum`].

use super::power::PowerSpectrum;

/// Radius, in cycles per pixel, below which [`low_frequency_power`] averages: 1/8 cycle per
/// pixel, a quarter of the Nyquist frequency (1/2).
///
/// Why here: a blue-noise mask made with the paper's σ_i = 2.1 has its power concentrated
/// between about 0.25 and 0.7 cycles/pixel and almost none below 1/8, where white noise has
/// as much as anywhere else. The disc r ≤ 1/8 holds π·(N/8)² bins (≈ 200 for 64×64, ≈ 800 for
/// 128×128), so the mean is statistically stable even for small masks, and it is the band
/// that shows up as visible low-frequency structure in rendered images.
pub const LOW_FREQUENCY_RADIUS: f64 = 0.125;

/// The radial average of a power spectrum, with Ulichney's anisotropy per ring.
///
/// Ring `i` (i = 1, 2, …, ⌊M/2⌋, M = max(W, H)) holds the bins whose radial frequency
/// r = √((kx/W)² + (ky/H)²) rounds to i/M: annuli of width 1/M cycles/pixel centred on i/M.
/// The DC bin and the corner frequencies beyond the Nyquist radius 1/2 are left out, so every
/// ring is a full circle. The finer axis steps by exactly 1/M, so no ring is empty.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RadialProfile {
    /// Ring centres, cycles per pixel (i/M).
    pub frequency: Vec<f64>,
    /// Mean normalised power in each ring (1 for white noise on average).
    pub power: Vec<f64>,
    /// Ulichney's anisotropy per ring: the ring's sample variance over its squared mean,
    /// s²/P̄² with s² = Σ(P − P̄)²/(n − 1). About 1 (0 dB) for white noise; 0 where the ring
    /// has one bin or no power (a constant input).
    pub anisotropy: Vec<f64>,
    /// Number of spectrum bins in each ring.
    pub count: Vec<usize>,
}

impl RadialProfile {
    /// Anisotropy in decibels (10·log10), with rings of zero anisotropy clamped to −100 dB so
    /// the result is always finite.
    pub fn anisotropy_db(&self) -> Vec<f64> {
        self.anisotropy
            .iter()
            .map(|&a| if a > 1e-10 { 10.0 * a.log10() } else { -100.0 })
            .collect()
    }

    /// Mean anisotropy over all rings (0 when there are none).
    pub fn mean_anisotropy(&self) -> f64 {
        if self.anisotropy.is_empty() {
            0.0
        } else {
            self.anisotropy.iter().sum::<f64>() / self.anisotropy.len() as f64
        }
    }
}

/// Ring membership of every bin of a DC-centred `W × H` spectrum, computed once per size.
#[derive(Clone, Debug)]
pub(crate) struct RadialBins {
    width: usize,
    height: usize,
    /// Ring index of each centred bin, or `usize::MAX` for DC and the corners.
    ring: Vec<usize>,
    frequency: Vec<f64>,
    count: Vec<usize>,
    /// Centred indices of the bins averaged by the low-frequency power.
    low: Vec<usize>,
}

impl RadialBins {
    /// Bins for a `width × height` spectrum.
    pub(crate) fn new(width: usize, height: usize) -> Self {
        let m = width.max(height);
        let rings = m / 2;
        let mut ring = vec![usize::MAX; width * height];
        let mut count = vec![0usize; rings];
        let mut low = Vec::new();
        let mut lowest: Vec<usize> = Vec::new();
        let mut lowest_r2 = f64::INFINITY;
        let (cx, cy) = (width / 2, height / 2);
        for oy in 0..height {
            let fy = (oy as f64 - cy as f64) / height as f64;
            for ox in 0..width {
                let fx = (ox as f64 - cx as f64) / width as f64;
                let r2 = fx * fx + fy * fy;
                let i = oy * width + ox;
                if r2 == 0.0 {
                    continue;
                }
                // A tiny slack so that radii landing exactly on 1/8 or 1/2 count in both
                // orders of rounding.
                if r2 <= LOW_FREQUENCY_RADIUS * LOW_FREQUENCY_RADIUS * (1.0 + 1e-12) {
                    low.push(i);
                }
                if r2 < lowest_r2 * (1.0 - 1e-12) {
                    lowest_r2 = r2;
                    lowest.clear();
                }
                if r2 <= lowest_r2 * (1.0 + 1e-12) {
                    lowest.push(i);
                }
                if r2 <= 0.25 * (1.0 + 1e-12) {
                    let k = (r2.sqrt() * m as f64).round() as usize;
                    if (1..=rings).contains(&k) {
                        ring[i] = k - 1;
                        count[k - 1] += 1;
                    }
                }
            }
        }
        if low.is_empty() {
            // Both sides are below 8 pixels: no bin lies within 1/8 cycle per pixel, so the
            // lowest nonzero frequencies stand in for the band.
            low = lowest;
        }
        let frequency = (1..=rings).map(|k| k as f64 / m as f64).collect();
        RadialBins {
            width,
            height,
            ring,
            frequency,
            count,
            low,
        }
    }

    /// Whether these bins fit a spectrum of this size.
    pub(crate) fn fits(&self, width: usize, height: usize) -> bool {
        self.width == width && self.height == height
    }

    /// The radial profile and anisotropy of a DC-centred power array.
    pub(crate) fn profile(&self, power: &[f64]) -> RadialProfile {
        let rings = self.count.len();
        let mut sum = vec![0.0f64; rings];
        for (&k, &p) in self.ring.iter().zip(power) {
            if k != usize::MAX {
                sum[k] += p;
            }
        }
        let mean: Vec<f64> = sum
            .iter()
            .zip(&self.count)
            .map(|(&s, &n)| if n > 0 { s / n as f64 } else { 0.0 })
            .collect();
        // Second pass about the mean: no cancellation of large sums.
        let mut sq = vec![0.0f64; rings];
        for (&k, &p) in self.ring.iter().zip(power) {
            if k != usize::MAX {
                let d = p - mean[k];
                sq[k] += d * d;
            }
        }
        let anisotropy = (0..rings)
            .map(|k| {
                let n = self.count[k];
                if n < 2 || mean[k] <= 0.0 {
                    0.0
                } else {
                    sq[k] / (n - 1) as f64 / (mean[k] * mean[k])
                }
            })
            .collect();
        RadialProfile {
            frequency: self.frequency.clone(),
            power: mean,
            anisotropy,
            count: self.count.clone(),
        }
    }

    /// Mean power over the low-frequency bins (0 < r ≤ [`LOW_FREQUENCY_RADIUS`]).
    pub(crate) fn low_frequency_power(&self, power: &[f64]) -> f64 {
        if self.low.is_empty() {
            return 0.0;
        }
        self.low.iter().map(|&i| power[i]).sum::<f64>() / self.low.len() as f64
    }
}

/// The radial average and anisotropy of `spectrum` (see [`RadialProfile`] for the rings).
pub fn radial_profile(spectrum: &PowerSpectrum) -> RadialProfile {
    RadialBins::new(spectrum.width, spectrum.height).profile(&spectrum.power)
}

/// The scalar low-frequency power: the mean normalised power over the bins with radial
/// frequency 0 < r ≤ [`LOW_FREQUENCY_RADIUS`] = 1/8 cycle per pixel (the DC bin excluded;
/// each 2D bin weighs the same). White noise gives about 1; a good blue-noise mask far less.
/// When both sides are below 8 pixels no bin lies in that disc and the bins at the lowest
/// nonzero frequency are used instead. A constant input gives 0 (see
/// [`PowerSpectrum::constant`]).
pub fn low_frequency_power(spectrum: &PowerSpectrum) -> f64 {
    RadialBins::new(spectrum.width, spectrum.height).low_frequency_power(&spectrum.power)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_ring_is_populated_and_counts_add_up() {
        for &(w, h) in &[(16, 16), (17, 9), (1, 12), (32, 5), (2, 1)] {
            let bins = RadialBins::new(w, h);
            assert_eq!(bins.count.len(), w.max(h) / 2);
            assert!(
                bins.count.iter().all(|&n| n >= 1),
                "{w}x{h}: {:?}",
                bins.count
            );
            let in_rings = bins.ring.iter().filter(|&&k| k != usize::MAX).count();
            assert_eq!(in_rings, bins.count.iter().sum::<usize>());
            // The DC bin is never in a ring nor in the low band.
            let dc = (h / 2) * w + w / 2;
            assert_eq!(bins.ring[dc], usize::MAX);
            assert!(!bins.low.contains(&dc));
        }
    }

    #[test]
    fn low_band_is_the_disc_of_radius_one_eighth() {
        // 16x16: bins (kx, ky) with kx² + ky² ≤ 2² minus DC: 12 bins.
        assert_eq!(RadialBins::new(16, 16).low.len(), 12);
        // 4x4 has no bin within 1/8: the four nearest (±1/4 on each axis) stand in.
        assert_eq!(RadialBins::new(4, 4).low.len(), 4);
    }

    #[test]
    fn anisotropy_is_zero_for_a_flat_ring_and_positive_otherwise() {
        let bins = RadialBins::new(8, 8);
        let flat = vec![1.0; 64];
        let p = bins.profile(&flat);
        assert!(p.anisotropy.iter().all(|&a| a == 0.0));
        assert!(p.power.iter().all(|&m| (m - 1.0).abs() < 1e-15));
        let mut bumpy = flat.clone();
        bumpy[4 * 8 + 5] = 3.0; // (kx, ky) = (1, 0): ring 1
        let p = bins.profile(&bumpy);
        assert!(
            p.anisotropy[0] > 0.0 && p.anisotropy[1] == 0.0,
            "{:?}",
            p.anisotropy
        );
        assert!(p.anisotropy_db().iter().all(|a| a.is_finite()));
    }
}
