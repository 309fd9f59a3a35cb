//! Per-pixel offsets for the toroidal shift of the shared pattern.

use crate::error::{Error, Result};
use crate::mask::Mask;
use crate::rng::Rng;

/// Where each pixel's toroidal shift comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Offsets {
    /// A blue-noise mask tiled over the image: pixel (x, y) is shifted by the mask's value at
    /// (x mod W, y mod H). Its dimension must equal the scene's.
    Blue(Mask),
    /// Independent uniform offsets per pixel (the traditional decorrelation), from `seed`.
    White {
        /// Seed of the offsets (independent of the pattern's seed).
        seed: u64,
    },
    /// No shift: every pixel uses the same samples, so the error is the same in every pixel
    /// (structured, not noisy).
    None,
}

impl Offsets {
    /// A short name: `blue`, `white` or `none`.
    pub fn label(&self) -> &'static str {
        match self {
            Offsets::Blue(_) => "blue",
            Offsets::White { .. } => "white",
            Offsets::None => "none",
        }
    }

    /// The offsets of a `width × height` image with `dim` values per pixel, row-major with the
    /// dimensions interleaved. Fails if a mask's dimension differs from `dim`.
    pub fn table(&self, width: usize, height: usize, dim: usize) -> Result<Vec<f32>> {
        let n = width * height * dim;
        match self {
            Offsets::Blue(mask) => {
                if mask.dim() != dim {
                    return Err(Error::invalid(
                        "mask dimension",
                        mask.dim(),
                        format!("the scene consumes d = {dim}, so its mask must have d = {dim}"),
                    ));
                }
                let mut table = Vec::with_capacity(n);
                for y in 0..height {
                    for x in 0..width {
                        table.extend_from_slice(mask.at_wrapped(x as i64, y as i64));
                    }
                }
                Ok(table)
            }
            Offsets::White { seed } => {
                let mut rng = Rng::new(*seed);
                Ok((0..n).map(|_| rng.next_f32()).collect())
            }
            Offsets::None => Ok(vec![0.0; n]),
        }
    }
}

/// The sample of a pixel under a shifted sampler: the pattern's `point` toroidally shifted by
/// the pixel's `offset`, written to `out`.
#[inline]
pub(crate) fn shifted_sample(point: &[f32], offset: &[f32], out: &mut [f32]) {
    for ((o, &p), &s) in out.iter_mut().zip(point).zip(offset) {
        *o = super::wrap_add(p, s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blue_offsets_tile_the_mask_and_wrong_dimension_is_rejected() {
        let mask = Mask::white(3, 2, 2, 1).unwrap();
        let t = Offsets::Blue(mask.clone()).table(7, 5, 2).unwrap();
        for y in 0..5 {
            for x in 0..7 {
                let i = (y * 7 + x) * 2;
                assert_eq!(&t[i..i + 2], mask.pixel((y % 2) * 3 + x % 3));
            }
        }
        let e = Offsets::Blue(mask).table(4, 4, 1).unwrap_err().to_string();
        assert!(e.contains("mask dimension = 2"), "{e}");
    }

    #[test]
    fn white_offsets_follow_the_seed_and_none_is_zero() {
        let a = Offsets::White { seed: 4 }.table(8, 8, 3).unwrap();
        assert_eq!(a, Offsets::White { seed: 4 }.table(8, 8, 3).unwrap());
        assert_ne!(a, Offsets::White { seed: 5 }.table(8, 8, 3).unwrap());
        assert!(a.iter().all(|v| (0.0..1.0).contains(v)));
        assert!(Offsets::None
            .table(4, 2, 2)
            .unwrap()
            .iter()
            .all(|&v| v == 0.0));
    }
}
