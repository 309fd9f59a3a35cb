//! The per-frame methods: which samples every pixel gets at every frame of a sequence.
//!
//! Frame t renders k samples per pixel. For the four *offset* methods sample j (0 ≤ j < k) of
//! pixel p at frame t is
//!
//! ```text
//! s = wrap_add(o_t(p), q_j)      per dimension, q_j = frac(j · α)   (q_0 = 0)
//! ```
//!
//! with α = (α_1, …, α_d) the R_d sequence's generator (see [`rd_alpha`]): the k samples of a
//! frame are the first k points of the R_d (Kronecker) sequence shifted by the pixel's offset
//! o_t(p), which is, per method:
//!
//! | method | o_t(p) |
//! |---|---|
//! | [`FrameMethod::White`] | iid uniform per pixel, frame and dimension |
//! | [`FrameMethod::Static`] | m(p): the 2-D mask, the same every frame |
//! | [`FrameMethod::Golden`] | wrap_add(m(p), frac(t · k · α)): the mask shifted each frame by the golden ratio (d = 1), R2 (d = 2) or R_d |
//! | [`FrameMethod::Volume`] | V(p, t mod T): slice t of the volume |
//!
//! At k = 1 a frame's sample is the offset itself, and the golden shift adds t · α at frame t
//! (t / φ at d = 1); at k > 1 it adds t · k · α, so that the frames continue one Kronecker
//! sequence per pixel (frac(m(p) + n · α), n = t·k + j) instead of repeating points. The
//! shifts frac(n · α) are computed in f64 and rounded to f32 below 1 (`unit_f32`).
//!
//! [`FrameMethod::Sampler`] takes a per-pixel sampler's own sequence: sample j of frame t is
//! the pixel's sample t · k + j ([`crate::sampling::PixelSamples`] at pass t · k + j, with
//! the renderer's pattern size [`crate::render::DEFAULT_PATTERN_SIZE`]), so the frames
//! together walk through the sequence the still renderer would take pass by pass.
//!
//! Masks and volumes tile the image (pixel (x, y) reads (x mod W, y mod H)); white offsets are
//! drawn for the image itself: frame t's are the first W·H·d values of
//! `Rng::new(derive_seed(seed, t))` in row-major, dimension-interleaved order.

use crate::error::{Error, Result};
pub(crate) use crate::mask::rd_point;
pub use crate::mask::{generalised_golden, rd_alpha};
use crate::mask::{Mask, Volume, MAX_DIM};
use crate::sampling::{wrap_add, Sampler};

/// How the samples of each frame are chosen (see the module docs for the formulas).
#[derive(Clone, Debug, PartialEq)]
pub enum FrameMethod {
    /// Independent uniform offsets per pixel and frame (white noise in space and time).
    White {
        /// Seed of the offsets (frame t uses the stream `derive_seed(seed, t)`).
        seed: u64,
    },
    /// The paper's 2-D mask, unchanged every frame: the same samples each frame.
    Static(Mask),
    /// The 2-D mask shifted toroidally each frame by the golden ratio (d = 1), R2 (d = 2) or
    /// their generalisation R_d: the common practice of real-time renderers.
    Golden(Mask),
    /// A spatiotemporal volume: slice t mod T at frame t.
    Volume(Volume),
    /// A per-pixel sampler: frame t takes the pixel's samples t·k … t·k + k − 1.
    Sampler(Sampler),
}

impl FrameMethod {
    /// A short name: `white`, `static`, `golden`, `volume` or the sampler's label.
    pub fn label(&self) -> &'static str {
        match self {
            FrameMethod::White { .. } => "white",
            FrameMethod::Static(_) => "static",
            FrameMethod::Golden(_) => "golden",
            FrameMethod::Volume(_) => "volume",
            FrameMethod::Sampler(s) => s.label(),
        }
    }

    /// Checks that the method can give `dim` dimensions, naming a mask or volume whose d
    /// differs.
    pub fn check_dim(&self, dim: usize) -> Result<()> {
        let (name, d) = match self {
            FrameMethod::Static(m) | FrameMethod::Golden(m) => ("mask dimension", m.dim()),
            FrameMethod::Volume(v) => ("volume dimension", v.dim()),
            FrameMethod::Sampler(s) => return s.check_dim(dim),
            FrameMethod::White { .. } => return Ok(()),
        };
        if d != dim {
            return Err(Error::invalid(
                name,
                d,
                format!("the scene consumes d = {dim}, so it must have d = {dim}"),
            ));
        }
        Ok(())
    }

    /// Whether the method shifts the R_d points of a frame by per-pixel offsets (all but
    /// [`FrameMethod::Sampler`]).
    pub fn uses_offsets(&self) -> bool {
        !matches!(self, FrameMethod::Sampler(_))
    }
}

/// The offsets of frame t for an offset method, row-major over the `width × height` image with
/// the dimensions interleaved, read `shift` pixels away (pixel (x, y) takes the offset of
/// (x + dx, y + dy), masks and volumes wrapped at their own size, white offsets at the
/// image's). `spp` is k. Writes `out[..width * height * dim]`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn frame_offsets(
    method: &FrameMethod,
    width: usize,
    height: usize,
    dim: usize,
    spp: usize,
    t: u64,
    shift: (usize, usize),
    alpha: &[f64],
    out: &mut [f32],
) {
    let (dx, dy) = shift;
    match method {
        FrameMethod::White { seed } => {
            // Drawn for the unshifted image, then read shifted: pixel (x, y) takes the value of
            // ((x + dx) mod W, (y + dy) mod H).
            let mut rng = crate::rng::Rng::new(crate::rng::derive_seed(*seed, t));
            let table: Vec<f32> = (0..width * height * dim).map(|_| rng.next_f32()).collect();
            for y in 0..height {
                let ys = (y + dy) % height;
                for x in 0..width {
                    let xs = (x + dx) % width;
                    let (i, j) = ((y * width + x) * dim, (ys * width + xs) * dim);
                    out[i..i + dim].copy_from_slice(&table[j..j + dim]);
                }
            }
        }
        FrameMethod::Static(mask) | FrameMethod::Golden(mask) => {
            let mut s = [0.0f32; MAX_DIM];
            if matches!(method, FrameMethod::Golden(_)) {
                rd_point(t * spp as u64, alpha, &mut s[..dim]);
            }
            for y in 0..height {
                for x in 0..width {
                    let m = mask.at_wrapped((x + dx) as i64, (y + dy) as i64);
                    let i = (y * width + x) * dim;
                    for k in 0..dim {
                        out[i + k] = wrap_add(m[k], s[k]);
                    }
                }
            }
        }
        FrameMethod::Volume(volume) => {
            for y in 0..height {
                for x in 0..width {
                    let v = volume.at_wrapped((x + dx) as i64, (y + dy) as i64, t as i64);
                    let i = (y * width + x) * dim;
                    out[i..i + dim].copy_from_slice(v);
                }
            }
        }
        FrameMethod::Sampler(_) => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generalised_golden_ratios_solve_their_equation() {
        let phi = (1.0 + 5f64.sqrt()) / 2.0;
        assert!((generalised_golden(1) - phi).abs() < 1e-15);
        // The plastic number, 1.324717957244746...
        assert!((generalised_golden(2) - 1.324_717_957_244_746).abs() < 1e-15);
        for d in 1..=8 {
            let g = generalised_golden(d);
            assert!((g.powi(d as i32 + 1) - g - 1.0).abs() < 1e-13, "d = {d}");
        }
        let a = rd_alpha(2);
        assert!((a[0] - 0.754_877_666_246_692_7).abs() < 1e-15);
        assert!((a[1] - 0.569_840_290_998_053_3).abs() < 1e-15);
        assert!((rd_alpha(1)[0] - 1.0 / phi).abs() < 1e-15);
    }

    #[test]
    fn rd_points_stay_below_one() {
        let alpha = rd_alpha(4);
        let mut p = [0.0f32; 4];
        for n in 0..10_000 {
            rd_point(n, &alpha, &mut p);
            assert!(p.iter().all(|v| (0.0..1.0).contains(v)), "{n}: {p:?}");
        }
        rd_point(0, &alpha, &mut p);
        assert_eq!(p, [0.0; 4]);
    }

    #[test]
    fn a_mask_or_volume_of_another_d_is_named() {
        let m = Mask::white(4, 4, 1, 1).unwrap();
        let e = FrameMethod::Golden(m.clone()).check_dim(2).unwrap_err();
        assert!(e.to_string().contains("mask dimension = 1"), "{e}");
        let v = Volume::from_slices(&[m.clone(), m]).unwrap();
        let e = FrameMethod::Volume(v).check_dim(2).unwrap_err();
        assert!(e.to_string().contains("volume dimension = 1"), "{e}");
        assert!(FrameMethod::White { seed: 1 }.check_dim(3).is_ok());
    }
}
