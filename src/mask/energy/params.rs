//! Parameters of the paper's energy, validated at the edge.

use crate::error::{check_positive, Error, Result};

/// Default σ_i (image-space kernel width, pixels), from the paper.
pub const DEFAULT_SIGMA_IMAGE: f64 = 2.1;
/// Default σ_s (sample-space kernel width), from the paper.
pub const DEFAULT_SIGMA_SAMPLE: f64 = 1.0;

/// How the distance between two sample values is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum SampleDistance {
    /// Plain Euclidean distance in [0,1)^d, as in the paper.
    #[default]
    Plain,
    /// Toroidal (wrapped) distance: each coordinate difference is taken modulo 1, which matches
    /// the toroidal shift that applies the mask.
    Toroidal,
}

impl std::fmt::Display for SampleDistance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SampleDistance::Plain => "plain",
            SampleDistance::Toroidal => "toroidal",
        })
    }
}

/// The energy E(M) = Σ_{p≠q} exp(−‖p_i−q_i‖²/σ_i² − ‖p_s−q_s‖^{d/2}/σ_s²).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct EnergyParams {
    /// σ_i: width of the image-space Gaussian, in pixels.
    pub sigma_image: f64,
    /// σ_s: width of the sample-space kernel.
    pub sigma_sample: f64,
    /// Plain or wrapped sample-space distance.
    pub sample_distance: SampleDistance,
}

impl Default for EnergyParams {
    fn default() -> Self {
        EnergyParams {
            sigma_image: DEFAULT_SIGMA_IMAGE,
            sigma_sample: DEFAULT_SIGMA_SAMPLE,
            sample_distance: SampleDistance::Plain,
        }
    }
}

/// Smallest σ accepted: below it even neighbouring pixels' terms are exp(−1e8) = 0.
pub const MIN_SIGMA: f64 = 1e-4;
/// Largest σ accepted.
pub const MAX_SIGMA: f64 = 1e6;

impl EnergyParams {
    /// Checks both σ's are finite and within [`MIN_SIGMA`, `MAX_SIGMA`].
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("sigma_i", self.sigma_image),
            ("sigma_s", self.sigma_sample),
        ] {
            check_positive(name, v)?;
            if !(MIN_SIGMA..=MAX_SIGMA).contains(&v) {
                return Err(Error::invalid(
                    name,
                    v,
                    format!("must be between {MIN_SIGMA:e} and {MAX_SIGMA:e}"),
                ));
            }
        }
        Ok(())
    }
}
