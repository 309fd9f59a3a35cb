//! The key optimiser's parameters ([`KeySpec`]) and the periodised image kernel of a tile.

use super::keys::check_tile;
use crate::error::{check_positive, Error, Result};

/// Image-kernel weights below this are dropped (the window is the disc where it is above).
const KERNEL_TOLERANCE: f64 = 1e-3;

/// Everything that decides an optimised key table.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct KeySpec {
    /// Tile width in pixels.
    pub width: usize,
    /// Tile height in pixels.
    pub height: usize,
    /// Dimensions per sample (the scene's).
    pub dim: usize,
    /// Samples per pixel the keys are optimised for (rounded up to a power of two).
    pub spp: usize,
    /// Seed of the sequence's scrambling, the integrands and the annealer.
    pub seed: u64,
    /// Number of test integrands T.
    pub integrands: usize,
    /// Width of the integrands' edges (linear ramps; 0 = hard heavisides).
    pub edge_width: f64,
    /// σ_i, the image kernel's width in pixels.
    pub sigma_image: f64,
    /// Length of the schedule, in swap attempts per pixel.
    pub attempts_per_pixel: f64,
    /// Share of attempts whose partner is within `local_radius` pixels (the rest: anywhere).
    pub local_fraction: f64,
    /// Largest offset of a local partner, per axis.
    pub local_radius: usize,
    /// Uphill acceptance at the start of the schedule.
    pub start_acceptance: f64,
    /// Temperature at the end, as a fraction of the start's.
    pub end_ratio: f64,
    /// Optimise every power-of-two prefix of the pixels' blocks (1, 2, 4, …, `spp` samples)
    /// at once, each weighing the same, so that one table serves every spp up to `spp`
    /// (the error vectors get one set of T lanes per prefix).
    pub progressive: bool,
}

impl Default for KeySpec {
    fn default() -> Self {
        KeySpec {
            width: 128,
            height: 128,
            dim: 2,
            spp: 1,
            seed: 1,
            integrands: 64,
            edge_width: 0.3,
            sigma_image: crate::mask::DEFAULT_SIGMA_IMAGE,
            attempts_per_pixel: 256.0,
            local_fraction: 0.5,
            local_radius: 2,
            start_acceptance: 0.1,
            end_ratio: 1e-3,
            progressive: false,
        }
    }
}

impl KeySpec {
    /// Checks every parameter, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        check_tile(self.width, self.height, self.dim, self.spp)?;
        if self.integrands == 0 || self.integrands > 4096 {
            return Err(Error::invalid(
                "integrands",
                self.integrands,
                "must be between 1 and 4096",
            ));
        }
        if !(self.sigma_image.is_finite() && (0.05..=64.0).contains(&self.sigma_image)) {
            return Err(Error::invalid(
                "sigma_i",
                self.sigma_image,
                "must be between 0.05 and 64 pixels for key optimisation",
            ));
        }
        if !(self.edge_width.is_finite() && (0.0..=1.0).contains(&self.edge_width)) {
            return Err(Error::invalid(
                "edge width",
                self.edge_width,
                "must be in [0, 1]",
            ));
        }
        check_positive("attempts per pixel", self.attempts_per_pixel)?;
        if self.attempts_per_pixel > 1e6 {
            return Err(Error::invalid(
                "attempts per pixel",
                self.attempts_per_pixel,
                "must be at most 1e6",
            ));
        }
        if !(0.0..=1.0).contains(&self.local_fraction) {
            return Err(Error::invalid(
                "local fraction",
                self.local_fraction,
                "must be in [0, 1]",
            ));
        }
        if self.local_radius == 0 || self.local_radius > 64 {
            return Err(Error::invalid(
                "local radius",
                self.local_radius,
                "must be between 1 and 64",
            ));
        }
        if !(self.start_acceptance > 0.0 && self.start_acceptance < 1.0) {
            return Err(Error::invalid(
                "start acceptance",
                self.start_acceptance,
                "must be in (0, 1)",
            ));
        }
        if !(self.end_ratio > 0.0 && self.end_ratio <= 1.0) {
            return Err(Error::invalid(
                "end ratio",
                self.end_ratio,
                "must be in (0, 1]",
            ));
        }
        Ok(())
    }

    /// The prefixes (sample counts) whose errors the optimiser spreads: `spp` alone, or every
    /// power of two up to the block size (`spp` rounded up to one) when progressive.
    pub fn prefixes(&self) -> Vec<usize> {
        if self.progressive {
            let block = self.spp.max(1).next_power_of_two();
            (0..=block.trailing_zeros()).map(|j| 1 << j).collect()
        } else {
            vec![self.spp]
        }
    }

    /// Swap attempts of the whole schedule.
    pub fn total_attempts(&self) -> u64 {
        ((self.attempts_per_pixel * (self.width * self.height) as f64).round() as u64).max(1)
    }
}

/// The periodised, truncated image kernel of a tile: weights per wrapped offset and the list
/// of offsets where they are not zero.
#[derive(Clone, Debug)]
pub(crate) struct TileKernel {
    width: usize,
    /// Weight per wrapped offset (ox, oy), row-major.
    pub(crate) weights: Vec<f32>,
    /// The offsets (ox, oy) with a weight, and the weight.
    pub(crate) window: Vec<(usize, usize, f32)>,
}

impl TileKernel {
    pub(crate) fn new(width: usize, height: usize, sigma: f64) -> Self {
        let radius = (sigma * (1.0 / KERNEL_TOLERANCE).ln().sqrt()).floor() as i64;
        let mut weights = vec![0.0f64; width * height];
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                let w = (-((dx * dx + dy * dy) as f64) / (sigma * sigma)).exp();
                if w >= KERNEL_TOLERANCE {
                    let ox = dx.rem_euclid(width as i64) as usize;
                    let oy = dy.rem_euclid(height as i64) as usize;
                    weights[oy * width + ox] += w;
                }
            }
        }
        let window = weights
            .iter()
            .enumerate()
            .filter(|&(_, &w)| w > 0.0)
            .map(|(i, &w)| (i % width, i / width, w as f32))
            .collect();
        TileKernel {
            width,
            weights: weights.into_iter().map(|w| w as f32).collect(),
            window,
        }
    }

    #[inline]
    pub(crate) fn at(&self, ox: usize, oy: usize) -> f32 {
        self.weights[oy * self.width + ox]
    }

    /// Sum of the weights at offsets other than 0.
    pub(crate) fn off_diagonal_sum(&self) -> f64 {
        self.weights.iter().map(|&w| w as f64).sum::<f64>() - self.weights[0] as f64
    }
}
