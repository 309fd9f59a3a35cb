//! The paper's energy E(M) = Σ_{p≠q} exp(−‖p_i−q_i‖²/σ_i² − ‖p_s−q_s‖^{d/2}/σ_s²), over
//! ordered pairs (each unordered pair counts twice), image distances toroidal (minimum image).
//!
//! [`energy_exact`] is the O(N²) `f64` reference. [`FastEnergy`] drops image-kernel terms below
//! a tolerance and reports a bound on what that and its `f32` term arithmetic can change.

use crate::error::{Error, Result};
use crate::mask::energy::dispatch::dispatch;
use crate::mask::energy::kernel::{sample_term_f64, ImageKernel, DEFAULT_TOLERANCE, LANES};
use crate::mask::energy::params::{EnergyParams, SampleDistance};
use crate::mask::energy::planes::wrap_row;
use crate::mask::energy::planes::Planes;
use crate::mask::energy::terms::{lane_sum, pair_terms};
use crate::mask::sample_mask::Mask;

/// The exact energy, O(N²) pairs in `f64`: the reference for small masks. `params` must be
/// valid ([`EnergyParams::validate`]).
pub fn energy_exact(mask: &Mask, params: &EnergyParams) -> f64 {
    let (w, h) = (mask.width(), mask.height());
    let n = mask.pixel_count();
    let inv_i = 1.0 / (params.sigma_image * params.sigma_image);
    let mut total = 0.0f64;
    for p in 0..n {
        let (px, py) = (p % w, p / w);
        let sp = mask.pixel(p);
        let mut row_total = 0.0f64;
        for q in p + 1..n {
            let (qx, qy) = (q % w, q / w);
            let dx = px.abs_diff(qx);
            let dy = py.abs_diff(qy);
            let dx = dx.min(w - dx) as f64;
            let dy = dy.min(h - dy) as f64;
            let g = sample_term_f64(
                sp,
                mask.pixel(q),
                params.sigma_sample,
                params.sample_distance,
            );
            row_total += (-(dx * dx + dy * dy) * inv_i).exp() * g;
        }
        total += row_total;
    }
    // Ordered pairs: (p, q) and (q, p) give the same term.
    2.0 * total
}

/// A fast energy value and the bounds on its difference from the exact energy.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnergyEstimate {
    /// The truncated energy.
    pub value: f64,
    /// Bound on the dropped terms: the exact energy is at least `value − rounding_bound` and at
    /// most `value + neglected_bound + rounding_bound` (dropped terms are all positive, each
    /// below the tolerance; their sum is ≤ N · Σ_dropped k, as the sample factor is ≤ 1).
    pub neglected_bound: f64,
    /// Bound on the error of the `f32` term arithmetic (kernel weights rounded to `f32`, the
    /// `f32` exponential with relative error < 3e-7) and of terms below the smallest normal
    /// `f32` that are flushed to 0; products and sums are `f64`.
    pub rounding_bound: f64,
}

impl EnergyEstimate {
    /// The interval that holds the exact energy.
    pub fn interval(&self) -> (f64, f64) {
        (
            self.value - self.rounding_bound,
            self.value + self.neglected_bound + self.rounding_bound,
        )
    }
}

/// The fast evaluator for masks of one shape: the kernel table is built once.
#[derive(Clone, Debug)]
pub struct FastEnergy {
    kernel: ImageKernel,
    params: EnergyParams,
    dim: usize,
}

impl FastEnergy {
    /// An evaluator for `width × height` masks of dimension `dim`, dropping image-kernel terms
    /// below `tolerance`.
    pub fn new(
        width: usize,
        height: usize,
        dim: usize,
        params: &EnergyParams,
        tolerance: f64,
    ) -> Result<Self> {
        crate::mask::sample_mask::check_shape(width, height, dim)?;
        params.validate()?;
        let kernel = ImageKernel::new(width, height, params.sigma_image, tolerance)?;
        Ok(FastEnergy {
            kernel,
            params: *params,
            dim,
        })
    }

    /// The image kernel in use.
    pub fn kernel(&self) -> &ImageKernel {
        &self.kernel
    }

    /// The energy of `mask`, which must have the evaluator's shape.
    pub fn evaluate(&self, mask: &Mask) -> Result<EnergyEstimate> {
        if (mask.width(), mask.height(), mask.dim())
            != (self.kernel.width(), self.kernel.height(), self.dim)
        {
            return Err(Error::invalid(
                "mask",
                format!("{}x{} d = {}", mask.width(), mask.height(), mask.dim()),
                format!(
                    "the evaluator was built for {}x{} d = {}",
                    self.kernel.width(),
                    self.kernel.height(),
                    self.dim
                ),
            ));
        }
        let (left, right) = planes_padding(&self.kernel, 0);
        let planes = Planes::new(mask, left, right);
        let value = planes_energy(&planes, &self.kernel, &self.params, mask.dim());
        Ok(estimate(value, &self.kernel, mask.pixel_count()))
    }
}

/// The energy of `mask` with the default tolerance ([`DEFAULT_TOLERANCE`]).
pub fn energy_fast(mask: &Mask, params: &EnergyParams) -> Result<EnergyEstimate> {
    FastEnergy::new(
        mask.width(),
        mask.height(),
        mask.dim(),
        params,
        DEFAULT_TOLERANCE,
    )?
    .evaluate(mask)
}

/// Padding (left, right) a row of [`Planes`] needs for the kernel's rows shifted by up to
/// `shift` pixels.
pub(crate) fn planes_padding(kernel: &ImageKernel, shift: usize) -> (usize, usize) {
    let left = kernel.x.lo.unsigned_abs() as usize + shift;
    let right = kernel.x.hi as usize + shift + LANES;
    (left, right)
}

/// Bounds of a fast energy `value` over `pixels` pixels (see [`EnergyEstimate`]).
pub(crate) fn estimate(value: f64, kernel: &ImageKernel, pixels: usize) -> EnergyEstimate {
    let n = pixels as f64;
    let u = f32::EPSILON as f64 / 2.0;
    // Per term: weight rounding (u) and exponential (3e-7) relative to the term, plus an error
    // of the exponent's argument of ≤ 1e-6 relative, which moves exp(−x) by ≤ 1e-6 · x·e^(−x)
    // ≤ 3.7e-7 absolute; f64 products and sums add < 1e-12 relative.
    let relative = 3e-7 + u + 1e-12;
    let rounding_bound = value * relative
        + n * kernel.kept_sum() * 3.7e-7
        + n * kernel.kept_count() as f64 * 1.7e-38;
    EnergyEstimate {
        value,
        neglected_bound: n * kernel.neglected_sum(),
        rounding_bound,
    }
}

/// The truncated energy of the mask held in `planes` (rows padded per [`planes_padding`]).
pub(crate) fn planes_energy(
    planes: &Planes,
    kernel: &ImageKernel,
    params: &EnergyParams,
    dim: usize,
) -> f64 {
    let toroidal = params.sample_distance == SampleDistance::Toroidal;
    let inv_s2 = (1.0 / (params.sigma_sample * params.sigma_sample)) as f32;
    dispatch!(dim, toroidal, planes_energy_d(planes, kernel, inv_s2))
}

crate::simd::with_simd! {
    /// The truncated energy for a fixed dimension and distance.
    fn planes_energy_d = planes_energy_body(
        planes: &Planes,
        kernel: &ImageKernel,
        inv_s2: f32,
    ) -> f64
}

#[inline(always)]
fn planes_energy_body<const D: usize, const TOR: bool>(
    planes: &Planes,
    kernel: &ImageKernel,
    inv_s2: f32,
) -> f64 {
    let (w, h) = (kernel.width(), kernel.height());
    let offsets = energy_offsets(kernel);
    // Whole chunks of LANES pixels; the row padding (≥ the window's reach + LANES on the
    // right) keeps the reads of the last, partly outside chunk inside the row, and the terms
    // of its pixels beyond the width are left out of the sums.
    let chunks = w.div_ceil(LANES);
    let full = w / LANES * LANES;
    let mut g = vec![0.0f32; chunks * LANES];
    let mut acc = [0.0f64; LANES];
    let mut rest = 0.0f64;
    let left = planes.pad_left;
    for y in 0..h {
        let here: [&[f32]; D] =
            std::array::from_fn(|k| &planes.row(k, y)[left..left + chunks * LANES]);
        for &(dx, dy, weight) in &offsets {
            let yr = wrap_row(y, dy, h);
            let start = (left as i32 + dx) as usize;
            let there: [&[f32]; D] =
                std::array::from_fn(|k| &planes.row(k, yr)[start..start + chunks * LANES]);
            pair_terms::<D, TOR>(&here, &there, inv_s2, &mut g);
            for c in g[..full].chunks_exact(LANES) {
                for l in 0..LANES {
                    acc[l] += weight * c[l] as f64;
                }
            }
            for &v in &g[full..w] {
                rest += weight * v as f64;
            }
        }
    }
    lane_sum(acc) + rest
}

/// The kernel's offsets (dx, dy) with their weights as the energy sums them: where the window
/// is symmetric and no offset is its own opposite on the torus, one of each pair ±o at twice
/// the weight (g is symmetric, so p's term with p + o is p + o's with p); else every offset.
fn energy_offsets(kernel: &ImageKernel) -> Vec<(i32, i32, f64)> {
    let (xw, yw) = (kernel.x, kernel.y);
    let halve = xw.lo == -xw.hi
        && yw.lo == -yw.hi
        && 2 * (xw.hi as usize) < kernel.width()
        && 2 * (yw.hi as usize) < kernel.height();
    let mut out = Vec::new();
    for row in &kernel.rows {
        let weights = kernel.row(row.dy, row.dx_start, row.len);
        for (i, &k) in weights.iter().enumerate() {
            let dx = row.dx_start + i as i32;
            if k == 0.0 {
                continue;
            }
            if !halve {
                out.push((dx, row.dy, k as f64));
            } else if row.dy > 0 || (row.dy == 0 && dx > 0) {
                out.push((dx, row.dy, 2.0 * k as f64));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_energy_of_two_pixels_is_twice_the_one_term() {
        // 2x1 torus: the pixels are 1 apart (both ways round, but the minimum image counts once).
        let m = Mask::new(2, 1, 1, vec![0.125, 0.5]).unwrap();
        let p = EnergyParams::default();
        let want = 2.0 * (-1.0 / (2.1f64 * 2.1) - 0.375f64.sqrt()).exp();
        let got = energy_exact(&m, &p);
        assert!((got - want).abs() < 1e-12 * want, "{got} vs {want}");
    }

    #[test]
    fn fast_energy_is_within_its_bound_of_the_exact_one() {
        let p = EnergyParams::default();
        let m = Mask::white(13, 9, 2, 3).unwrap();
        let exact = energy_exact(&m, &p);
        for tol in [1e-12, 1e-3, 0.1] {
            let est = FastEnergy::new(13, 9, 2, &p, tol)
                .unwrap()
                .evaluate(&m)
                .unwrap();
            let (lo, hi) = est.interval();
            assert!(
                lo <= exact && exact <= hi,
                "tol {tol}: {exact} not in [{lo}, {hi}]"
            );
        }
        // Truncating at 0.1 drops a visible part of the energy, and the bound says so.
        let coarse = FastEnergy::new(13, 9, 2, &p, 0.1)
            .unwrap()
            .evaluate(&m)
            .unwrap();
        assert!(
            exact - coarse.value > 0.01 * exact && coarse.neglected_bound >= exact - coarse.value
        );
    }

    #[test]
    fn row_sums_over_half_the_offsets_equal_the_sum_over_every_pixel_and_offset() {
        // Widths off the SIMD width (the last chunk's extra lanes must be left out), windows
        // that halve (37×20 at τ = 1e-3) and one that covers the whole torus (9×7 at 1e-12).
        for (w, h, tol) in [(37, 20, 1e-3), (9, 7, 1e-12), (16, 11, 0.1)] {
            for (dim, distance) in [(1, SampleDistance::Plain), (3, SampleDistance::Toroidal)] {
                let params = EnergyParams {
                    sample_distance: distance,
                    ..EnergyParams::default()
                };
                let mask = Mask::white(w, h, dim, 11).unwrap();
                let kernel = ImageKernel::new(w, h, params.sigma_image, tol).unwrap();
                let (left, right) = planes_padding(&kernel, 0);
                let planes = Planes::new(&mask, left, right);
                let got = planes_energy(&planes, &kernel, &params, dim);
                let mut want = 0.0f64;
                for y in 0..h {
                    for x in 0..w {
                        for row in &kernel.rows {
                            let weights = kernel.row(row.dy, row.dx_start, row.len);
                            for (i, &k) in weights.iter().enumerate() {
                                let dx = row.dx_start + i as i32;
                                let qx = (x as i32 + dx).rem_euclid(w as i32) as usize;
                                let qy = (y as i32 + row.dy).rem_euclid(h as i32) as usize;
                                let g = scalar_term(
                                    mask.pixel(y * w + x),
                                    mask.pixel(qy * w + qx),
                                    distance,
                                );
                                want += k as f64 * g as f64;
                            }
                        }
                    }
                }
                // The same f32 terms summed in f64 in another order.
                assert!(
                    (got - want).abs() <= 1e-12 * want,
                    "{w}×{h} τ {tol} d {dim}: {got} vs {want}"
                );
            }
        }
    }

    /// The f32 sample term at σ_s = 1 for a run-time dimension.
    fn scalar_term(s: &[f32], t: &[f32], distance: SampleDistance) -> f32 {
        use crate::mask::energy::kernel::sample_term;
        let tor = distance == SampleDistance::Toroidal;
        match (s.len(), tor) {
            (1, false) => sample_term::<1, false>(&[s[0]], &[t[0]], 1.0),
            (3, true) => sample_term::<3, true>(&[s[0], s[1], s[2]], &[t[0], t[1], t[2]], 1.0),
            _ => unreachable!("only the cases of the test"),
        }
    }
}
