//! Heitz, Belcour, Ostromoukhov, Coeurjolly & Iehl 2019, "A Low-Discrepancy Sampler that
//! Distributes Monte Carlo Errors as a Blue Noise in Screen Space": the published 128 × 128
//! tables (one per spp, 1 to 256), from the `blue-noise-sampler` crate (MIT), built in as a
//! comparison.
//!
//! Sample `s` of pixel (i, j) in dimension d (d < 8) is
//! `(0.5 + (SOBOL[d + (s ^ rank) · 256] ^ scramble)) / 256`, with `rank` and `scramble` the
//! pixel's entries of the ranking and scrambling tiles: an Owen-scrambled Sobol sequence of 256
//! points whose per-pixel index and value XOR keys were optimised for the table's spp.

use blue_noise_sampler as bns;

use super::registry::SamplerKind;
use super::sobol::{fraction_to_f32, hash3};
use crate::error::{Error, Result};

/// Side of the published tiles.
pub const HEITZ_TILE: usize = 128;
/// Dimensions the tables hold.
pub const HEITZ_DIMS: usize = 8;
/// Sample indices of the underlying sequence.
pub const HEITZ_SAMPLES: usize = 256;

/// One of the published tables.
#[derive(Clone, Copy, Debug)]
pub struct Heitz2019 {
    spp: usize,
    sobol: &'static [i32],
    scrambling: &'static [i32],
    ranking: &'static [i32],
}

impl PartialEq for Heitz2019 {
    fn eq(&self, other: &Self) -> bool {
        self.spp == other.spp
    }
}

impl Heitz2019 {
    /// The table optimised for `spp` samples per pixel (a power of two from 1 to 256).
    pub fn new(spp: usize) -> Result<Self> {
        let (sobol, scrambling, ranking): (&[i32], &[i32], &[i32]) =
            match spp {
                1 => (
                    bns::spp1::SOBOL,
                    bns::spp1::SCRAMBLING_TILE,
                    bns::spp1::RANKING_TILE,
                ),
                2 => (
                    bns::spp2::SOBOL,
                    bns::spp2::SCRAMBLING_TILE,
                    bns::spp2::RANKING_TILE,
                ),
                4 => (
                    bns::spp4::SOBOL,
                    bns::spp4::SCRAMBLING_TILE,
                    bns::spp4::RANKING_TILE,
                ),
                8 => (
                    bns::spp8::SOBOL,
                    bns::spp8::SCRAMBLING_TILE,
                    bns::spp8::RANKING_TILE,
                ),
                16 => (
                    bns::spp16::SOBOL,
                    bns::spp16::SCRAMBLING_TILE,
                    bns::spp16::RANKING_TILE,
                ),
                32 => (
                    bns::spp32::SOBOL,
                    bns::spp32::SCRAMBLING_TILE,
                    bns::spp32::RANKING_TILE,
                ),
                64 => (
                    bns::spp64::SOBOL,
                    bns::spp64::SCRAMBLING_TILE,
                    bns::spp64::RANKING_TILE,
                ),
                128 => (
                    bns::spp128::SOBOL,
                    bns::spp128::SCRAMBLING_TILE,
                    bns::spp128::RANKING_TILE,
                ),
                256 => (
                    bns::spp256::SOBOL,
                    bns::spp256::SCRAMBLING_TILE,
                    bns::spp256::RANKING_TILE,
                ),
                _ => return Err(Error::invalid(
                    "spp",
                    spp,
                    "Heitz et al. 2019 publish tables for 1, 2, 4, 8, 16, 32, 64, 128 and 256 spp \
                     only",
                )),
            };
        Ok(Heitz2019 {
            spp,
            sobol,
            scrambling,
            ranking,
        })
    }

    /// The spp the table was optimised for.
    pub fn spp(&self) -> usize {
        self.spp
    }

    /// Checks that `dim` dimensions fit in the tables (the registry's check of
    /// [`SamplerKind::Heitz2019`], kept under this name).
    pub fn check_dim(dim: usize) -> Result<()> {
        SamplerKind::Heitz2019.check_dim(dim)
    }

    /// Sample `pass` of pixel (x, y), written to `out` (one value per dimension): the table's
    /// values for the first 256 passes; each further block of 256 is shifted toroidally by a
    /// vector derived from `seed`, shared by all pixels.
    #[inline]
    pub fn sample(&self, seed: u64, x: usize, y: usize, pass: u64, out: &mut [f32]) {
        let block = pass / HEITZ_SAMPLES as u64;
        let index = (pass % HEITZ_SAMPLES as u64) as usize;
        for (d, v) in out.iter_mut().enumerate() {
            let value = self.value(x, y, index, d);
            *v = if block == 0 {
                value
            } else {
                let shift = fraction_to_f32(hash3(seed, block, d as u64));
                super::wrap_add(value, shift)
            };
        }
    }

    /// The table's value for pixel (x, y) (wrapped on the 128 × 128 tile), sample `index`
    /// (wrapped at 256) and dimension `dim` (< 8), in (0, 1).
    #[inline]
    pub fn value(&self, x: usize, y: usize, index: usize, dim: usize) -> f32 {
        let (i, j) = (x % HEITZ_TILE, y % HEITZ_TILE);
        let s = index % HEITZ_SAMPLES;
        let d = dim % HEITZ_DIMS;
        let pixel = (i + j * HEITZ_TILE) * HEITZ_DIMS;
        let ranked = (s as i32 ^ self.ranking[d + pixel]) as usize % HEITZ_SAMPLES;
        let value = self.sobol[d + ranked * HEITZ_SAMPLES] ^ self.scrambling[d + pixel];
        (0.5 + value as f32) / 256.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The formula read straight off the crate's arrays for a few (pixel, index, dimension)
    /// triples of two tables.
    #[test]
    fn values_follow_the_published_formula() {
        for (spp, sobol, scr, rank) in [
            (
                1,
                bns::spp1::SOBOL,
                bns::spp1::SCRAMBLING_TILE,
                bns::spp1::RANKING_TILE,
            ),
            (
                16,
                bns::spp16::SOBOL,
                bns::spp16::SCRAMBLING_TILE,
                bns::spp16::RANKING_TILE,
            ),
        ] {
            let t = Heitz2019::new(spp).unwrap();
            for (x, y, s, d) in [
                (0, 0, 0, 0),
                (5, 77, 3, 1),
                (127, 127, 15, 7),
                (64, 3, 0, 4),
            ] {
                let p = (x + y * 128) * 8;
                let ranked = (s as i32 ^ rank[d + p]) as usize;
                let v = sobol[d + ranked * 256] ^ scr[d + p];
                assert_eq!(t.value(x, y, s, d), (0.5 + v as f32) / 256.0);
                assert_eq!(t.value(x + 128, y + 256, s, d), t.value(x, y, s, d));
            }
        }
    }

    /// At its spp, each pixel's samples are a stratified set in the first dimension (the
    /// Sobol sequence's 1-D projections are (0, m, 1)-nets under XOR keys).
    #[test]
    fn a_pixel_is_stratified_at_its_spp() {
        let t = Heitz2019::new(16).unwrap();
        for (x, y) in [(0, 0), (17, 90)] {
            let mut cells: Vec<usize> = (0..16)
                .map(|s| (t.value(x, y, s, 0) * 16.0) as usize)
                .collect();
            cells.sort_unstable();
            assert_eq!(cells, (0..16).collect::<Vec<_>>());
        }
    }

    #[test]
    fn other_spp_and_dims_are_refused_by_name() {
        assert!(Heitz2019::new(3)
            .unwrap_err()
            .to_string()
            .starts_with("spp = 3"));
        assert!(Heitz2019::new(512).is_err());
        assert!(Heitz2019::check_dim(9)
            .unwrap_err()
            .to_string()
            .starts_with("dims = 9"));
        assert!(Heitz2019::check_dim(8).is_ok());
    }
}
