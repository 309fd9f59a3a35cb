//! What decides each pixel's samples: the paper's shifted pattern, per-pixel Sobol keys, or
//! Heitz et al. 2019's tables.

use super::heitz::{Heitz2019, HEITZ_SAMPLES};
use super::keys::SobolKeys;
use super::offsets::Offsets;
use super::sobol::{fraction_to_f32, hash3};
use crate::error::{Error, Result};

/// A per-pixel sampler of the renderer.
#[derive(Clone, Debug, PartialEq)]
pub enum Sampler {
    /// The paper's: a stratified pattern shared by all pixels, toroidally shifted per pixel
    /// (a blue mask, white offsets or none).
    Shifted(Offsets),
    /// Per-pixel blocks of one Owen-scrambled Sobol sequence (keys optimised by
    /// [`super::KeyOptimiser`], or in random order).
    Sobol(SobolKeys),
    /// Heitz et al. 2019's table for one spp. Past its 256 samples each further block of 256
    /// passes is shifted by a random vector shared by all pixels (unbiased, unoptimised).
    Heitz2019(Heitz2019),
}

impl Sampler {
    /// A short name: `blue`, `white`, `none`, `sobol` or `heitz2019`.
    pub fn label(&self) -> &'static str {
        match self {
            Sampler::Shifted(o) => o.label(),
            Sampler::Sobol(_) => "sobol",
            Sampler::Heitz2019(_) => "heitz2019",
        }
    }

    /// Checks that the sampler can give `dim` dimensions.
    pub fn check_dim(&self, dim: usize) -> Result<()> {
        match self {
            Sampler::Shifted(Offsets::Blue(mask)) if mask.dim() != dim => Err(Error::invalid(
                "mask dimension",
                mask.dim(),
                format!("the scene consumes d = {dim}, so its mask must have d = {dim}"),
            )),
            Sampler::Sobol(keys) if keys.dim() != dim => Err(Error::invalid(
                "key table dimension",
                keys.dim(),
                format!("the scene consumes d = {dim}, so its key table must have d = {dim}"),
            )),
            Sampler::Heitz2019(_) => Heitz2019::check_dim(dim),
            _ => Ok(()),
        }
    }
}

impl From<Offsets> for Sampler {
    fn from(offsets: Offsets) -> Self {
        Sampler::Shifted(offsets)
    }
}

/// Sample `pass` of pixel (x, y) from a Heitz table, shifted per block of 256 passes after the
/// first by a vector derived from `seed`.
#[inline]
pub(crate) fn heitz_sample(
    table: &Heitz2019,
    seed: u64,
    x: usize,
    y: usize,
    pass: u64,
    out: &mut [f32],
) {
    let block = pass / HEITZ_SAMPLES as u64;
    let index = (pass % HEITZ_SAMPLES as u64) as usize;
    for (d, v) in out.iter_mut().enumerate() {
        let value = table.value(x, y, index, d);
        *v = if block == 0 {
            value
        } else {
            let shift = fraction_to_f32(hash3(seed, block, d as u64));
            super::wrap_add(value, shift)
        };
    }
}
