//! The two factors of each energy term: the image-space Gaussian, precomputed as a table of
//! toroidal offsets truncated at a tolerance, and the sample-space term
//! g(s, t) = exp(−‖s − t‖^{d/2} / σ_s²).
//!
//! The fast evaluator and the annealer use [`ImageKernel`] and the `f32` functions here; the
//! exact evaluator uses [`sample_term_f64`] and computes the image factor directly.

use crate::error::{Error, Result};
use crate::mask::energy::params::SampleDistance;

/// Default truncation tolerance of [`crate::mask::energy_fast`]: image-kernel terms below it are
/// dropped. At σ_i = 2.1 this keeps a disk of radius 11 px; the neglected energy is reported.
pub const DEFAULT_TOLERANCE: f64 = 1e-12;

/// Default truncation tolerance of the annealer. The neglected kernel mass is about this
/// fraction of the whole (for a Gaussian the tail beyond the radius where it drops to τ holds a
/// fraction τ of its integral), and the far terms it drops barely depend on the arrangement.
/// At σ_i = 2.1, τ = 1e-2 keeps a disk of radius 4.5 px (61 offsets, against 127 at 1e-4):
/// masks annealed at 1e-2 reach the same exact energy as at 1e-4 in about half the time, while
/// looser tolerances end higher (docs/notes/schedule.md, "Tuning the annealer").
pub const DEFAULT_ANNEAL_TOLERANCE: f64 = 1e-2;

/// Most kernel-term evaluations a full energy may need (pixels × kept offsets); larger σ_i for
/// the mask size is rejected rather than left to run for hours.
pub const MAX_KERNEL_WORK: u64 = 1 << 34;

/// SIMD width the inner loops are written for: row spans are padded to multiples of it.
pub(crate) const LANES: usize = 8;

/// The window of offsets along one axis of the torus.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct AxisWindow {
    /// Smallest offset (≤ 0).
    pub lo: i32,
    /// Largest offset (≥ 0).
    pub hi: i32,
}

impl AxisWindow {
    /// Offsets −r..=r, or, when that would reach round the torus, every residue exactly once
    /// (−⌊(n−1)/2⌋..=⌊n/2⌋, whose absolute values are the minimum-image distances).
    fn new(size: usize, radius: usize) -> Self {
        if 2 * radius + 1 >= size {
            AxisWindow {
                lo: -(((size - 1) / 2) as i32),
                hi: (size / 2) as i32,
            }
        } else {
            AxisWindow {
                lo: -(radius as i32),
                hi: radius as i32,
            }
        }
    }

    /// Number of offsets in the window.
    pub fn len(&self) -> usize {
        (self.hi - self.lo + 1) as usize
    }
}

/// One row of kept offsets: dy, the first dx, and a length padded to a multiple of [`LANES`]
/// (the padding has weight zero).
#[derive(Clone, Copy, Debug)]
pub(crate) struct KernelRow {
    pub dy: i32,
    pub dx_start: i32,
    pub len: usize,
}

/// The image-space kernel k(o) = exp(−‖o‖²/σ_i²) on the offsets o of a W×H torus, truncated
/// where it drops below a tolerance τ: offsets with ‖o‖² > max(σ_i²·ln(1/τ), 1) are left out,
/// so every dropped term is < τ (the nearest ring is always kept, see `with_margin`), and
/// offsets whose weight underflows `f32` are dropped too (their sum is in the neglected bound). The window never holds the same torus offset twice (on small masks it
/// covers the whole torus once) and excludes o = 0 (the sum is over p ≠ q).
#[derive(Clone, Debug)]
pub struct ImageKernel {
    width: usize,
    height: usize,
    sigma: f64,
    tolerance: f64,
    pub(crate) x: AxisWindow,
    pub(crate) y: AxisWindow,
    /// The table covers dx in −reach_x..=reach_x (+LANES on the right), dy in −reach_y..=reach_y.
    pub(crate) reach_x: i32,
    pub(crate) reach_y: i32,
    table_width: usize,
    table: Vec<f32>,
    table_f64: Vec<f64>,
    pub(crate) rows: Vec<KernelRow>,
    kept_sum: f64,
    kept_count: usize,
    neglected_sum: f64,
}

impl ImageKernel {
    /// The kernel of σ_i = `sigma` on a `width × height` torus, truncated at `tolerance`
    /// (0 < τ < 1).
    pub fn new(width: usize, height: usize, sigma: f64, tolerance: f64) -> Result<Self> {
        Self::with_margin(width, height, sigma, tolerance, 0)
    }

    /// As [`ImageKernel::new`], with a table extended by `margin` zero offsets on every side so
    /// that offsets shifted by a local swap's partner offset (|o| ≤ margin) can be looked up.
    pub(crate) fn with_margin(
        width: usize,
        height: usize,
        sigma: f64,
        tolerance: f64,
        margin: usize,
    ) -> Result<Self> {
        crate::mask::sample_mask::check_shape(width, height, 1)?;
        crate::error::check_positive("sigma_i", sigma)?;
        if !(tolerance > 0.0 && tolerance < 1.0) {
            return Err(Error::invalid(
                "tolerance",
                tolerance,
                "must be between 0 and 1 (exclusive)",
            ));
        }
        // The nearest ring (‖o‖ = 1) is always a candidate: below σ_i = 1/√ln(1/τ) it is the
        // only ring whose terms exceed τ times its own (the next ring, ‖o‖² = 2, is smaller by
        // exp(−1/σ_i²) < τ), so a small σ_i keeps a nearest-neighbour energy instead of none.
        let cutoff_sq = (sigma * sigma * (1.0 / tolerance).ln()).max(1.0);
        let radius = cutoff_sq.sqrt().floor().min(MAX_SIDE_F) as usize;
        let x = AxisWindow::new(width, radius);
        let y = AxisWindow::new(height, radius);
        let work = (x.len() as u64) * (y.len() as u64) * (width * height) as u64;
        if work > MAX_KERNEL_WORK {
            return Err(Error::invalid(
                "sigma_i",
                sigma,
                format!(
                    "its kernel window ({}x{} px) makes a full energy of a {width}x{height} mask \
                     cost {work} terms (limit {MAX_KERNEL_WORK})",
                    x.len(),
                    y.len()
                ),
            ));
        }
        let margin = margin as i32;
        let reach_x = x.lo.abs().max(x.hi) + margin;
        let reach_y = y.lo.abs().max(y.hi) + margin;
        let table_width = (2 * reach_x + 1) as usize + LANES;
        let table_height = (2 * reach_y + 1) as usize;
        let mut table = vec![0.0f32; table_width * table_height];
        let mut table_f64 = vec![0.0f64; table_width * table_height];
        let inv_s2 = 1.0 / (sigma * sigma);
        let mut kept_sum = 0.0;
        let mut kept_exact = 0.0f64;
        let mut kept_count = 0;
        let mut rows = Vec::new();
        for dy in y.lo..=y.hi {
            let mut span: Option<(i32, i32)> = None;
            for dx in x.lo..=x.hi {
                let r2 = (dx * dx + dy * dy) as f64;
                if (dx == 0 && dy == 0) || r2 > cutoff_sq {
                    continue;
                }
                let k = (-r2 * inv_s2).exp();
                let k32 = k as f32;
                if k32 == 0.0 {
                    continue;
                }
                let i = (dy + reach_y) as usize * table_width + (dx + reach_x) as usize;
                table[i] = k32;
                table_f64[i] = k;
                kept_sum += k32 as f64;
                kept_exact += k;
                kept_count += 1;
                span = Some(match span {
                    None => (dx, dx),
                    Some((a, b)) => (a.min(dx), b.max(dx)),
                });
            }
            if let Some((a, b)) = span {
                let len = ((b - a + 1) as usize).div_ceil(LANES) * LANES;
                rows.push(KernelRow {
                    dy,
                    dx_start: a,
                    len,
                });
            }
        }
        // Sum of k over every non-zero torus offset: separable over the axes,
        // (1 + a_x)(1 + a_y) − 1 with a = Σ_{d≠0} exp(−d²/σ²) per axis. Written as
        // a_x + a_y + a_x·a_y so that terms far below 1 (tiny σ_i) are not lost to rounding.
        let axis_sum = |n: usize| -> f64 {
            let lo = -(((n - 1) / 2) as i64);
            let hi = (n / 2) as i64;
            (lo..=hi)
                .filter(|&d| d != 0)
                .map(|d| (-(d * d) as f64 * inv_s2).exp())
                .sum()
        };
        let (ax, ay) = (axis_sum(width), axis_sum(height));
        let total = ax + ay + ax * ay;
        // Rounding in the subtraction is covered by a few ulps of the total.
        let neglected_sum = (total - kept_exact).max(0.0) + 8.0 * f64::EPSILON * total;
        Ok(ImageKernel {
            width,
            height,
            sigma,
            tolerance,
            x,
            y,
            reach_x,
            reach_y,
            table_width,
            table,
            table_f64,
            rows,
            kept_sum,
            kept_count,
            neglected_sum,
        })
    }

    /// Torus width the kernel was built for.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Torus height the kernel was built for.
    pub fn height(&self) -> usize {
        self.height
    }

    /// σ_i.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The truncation tolerance τ.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Number of offsets kept per pixel.
    pub fn kept_count(&self) -> usize {
        self.kept_count
    }

    /// Σ k over the kept offsets (as stored, in `f32`).
    pub fn kept_sum(&self) -> f64 {
        self.kept_sum
    }

    /// Σ k over the dropped torus offsets: each pixel's neglected energy is at most this, since
    /// the sample factor g ≤ 1.
    pub fn neglected_sum(&self) -> f64 {
        self.neglected_sum
    }

    /// Whether the window covers every torus offset (the radius reaches half the mask).
    pub fn covers_torus(&self) -> bool {
        self.x.len() == self.width && self.y.len() == self.height
    }

    /// The stored weight at offset (dx, dy); 0 outside the window, beyond the cutoff and at 0.
    #[inline]
    pub fn weight(&self, dx: i32, dy: i32) -> f32 {
        if dx < -self.reach_x || dx > self.reach_x || dy < -self.reach_y || dy > self.reach_y {
            return 0.0;
        }
        self.table[self.index(dx, dy)]
    }

    /// The weight at offset (dx, dy) in `f64` (0 where [`ImageKernel::weight`] is 0).
    pub fn weight_f64(&self, dx: i32, dy: i32) -> f64 {
        if dx < -self.reach_x || dx > self.reach_x || dy < -self.reach_y || dy > self.reach_y {
            return 0.0;
        }
        self.table_f64[self.index(dx, dy)]
    }

    /// Index into the table of offset (dx, dy) (within the reach).
    #[inline]
    pub(crate) fn index(&self, dx: i32, dy: i32) -> usize {
        (dy + self.reach_y) as usize * self.table_width + (dx + self.reach_x) as usize
    }

    /// `len` weights of row `dy` starting at `dx_start` (zero-padded beyond the window).
    #[inline]
    pub(crate) fn row(&self, dy: i32, dx_start: i32, len: usize) -> &[f32] {
        let i = self.index(dx_start, dy);
        &self.table[i..i + len]
    }
}

const MAX_SIDE_F: f64 = crate::mask::sample_mask::MAX_SIDE as f64;

/// exp(−x) for x ≥ 0 in `f32` (Cephes' expf polynomial, relative error below 3e-7; results
/// below the smallest normal `f32`, x > 87, are 0). Free of branches and float-to-int
/// conversions, so that a loop over lanes of it turns into SIMD instructions; every evaluator
/// that must agree with another uses it.
#[inline(always)]
pub(crate) fn exp_neg(x: f32) -> f32 {
    const LOG2E: f32 = std::f32::consts::LOG2_E;
    const C1: f32 = 0.693_359_4;
    const C2: f32 = -2.121_944_4e-4;
    // Adding 1.5·2²³ rounds to an integer n held in the low mantissa bits.
    const MAGIC: f32 = 12_582_912.0;
    let y = -(x.min(87.0));
    let j = y * LOG2E + MAGIC;
    let n = j - MAGIC;
    let r = y - n * C1 - n * C2;
    let p = ((((1.987_569_1e-4 * r + 1.398_199_9e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2) * r
        + 1.666_666_5e-1)
        * r
        + 0.5;
    let e = p * (r * r) + r + 1.0;
    // 2ⁿ from n's bits: n + 127 into the exponent field.
    let scale = f32::from_bits(j.to_bits().wrapping_sub(0x4B40_0000 - 127) << 23);
    let out = e * scale;
    if x > 87.0 {
        0.0
    } else {
        out
    }
}

/// ‖Δ‖^{d/2} from the squared norm n2 = ‖Δ‖², i.e. n2^{d/4}, with square roots only.
#[inline(always)]
pub(crate) fn norm_power<const D: usize>(n2: f32) -> f32 {
    match D {
        1 => n2.sqrt().sqrt(),
        2 => n2.sqrt(),
        3 => {
            let r = n2.sqrt();
            r * r.sqrt()
        }
        4 => n2,
        5 => n2 * n2.sqrt().sqrt(),
        6 => n2 * n2.sqrt(),
        7 => {
            let r = n2.sqrt();
            n2 * r * r.sqrt()
        }
        _ => n2 * n2,
    }
}

/// One coordinate's difference, wrapped (toroidal) or plain.
#[inline(always)]
pub(crate) fn coord_diff<const TOR: bool>(a: f32, b: f32) -> f32 {
    let d = (a - b).abs();
    if TOR {
        d.min(1.0 - d)
    } else {
        d
    }
}

/// g(s, t) = exp(−‖s−t‖^{d/2} · inv_s2) in `f32`: one lane of what the fast evaluator, the
/// ΔE of a swap and the annealer's recompute share (see `terms`), for the tests.
#[cfg(test)]
pub(crate) fn sample_term<const D: usize, const TOR: bool>(
    s: &[f32; D],
    t: &[f32; D],
    inv_s2: f32,
) -> f32 {
    if D == 1 {
        return exp_neg(coord_diff::<TOR>(s[0], t[0]).sqrt() * inv_s2);
    }
    let mut n2 = 0.0f32;
    for k in 0..D {
        let d = coord_diff::<TOR>(s[k], t[k]);
        n2 += d * d;
    }
    exp_neg(norm_power::<D>(n2) * inv_s2)
}

/// g(s, t) in `f64` with the standard library's `exp` and `powf`: the reference.
pub fn sample_term_f64(s: &[f32], t: &[f32], sigma_sample: f64, distance: SampleDistance) -> f64 {
    let d = s.len();
    let mut n2 = 0.0f64;
    for k in 0..d {
        let mut diff = (s[k] as f64 - t[k] as f64).abs();
        if distance == SampleDistance::Toroidal {
            diff = diff.min(1.0 - diff);
        }
        n2 += diff * diff;
    }
    (-n2.powf(d as f64 / 4.0) / (sigma_sample * sigma_sample)).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_neg_matches_std_within_its_stated_error() {
        let mut x = 0.0f32;
        while x < 87.0 {
            let want = (-(x as f64)).exp();
            let got = exp_neg(x) as f64;
            assert!(
                ((got - want) / want).abs() < 3e-7,
                "x = {x}: {got} vs {want}"
            );
            x += 0.0137;
        }
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(88.0), 0.0);
        assert_eq!(exp_neg(f32::INFINITY), 0.0);
    }

    #[test]
    fn norm_power_is_the_d_over_4_power_of_the_squared_norm() {
        fn check<const D: usize>() {
            for &n2 in &[0.0f32, 1e-6, 0.03, 0.5, 1.0, 2.7] {
                let want = (n2 as f64).powf(D as f64 / 4.0);
                let got = norm_power::<D>(n2) as f64;
                assert!(
                    (got - want).abs() <= 1e-6 * want.max(1e-30),
                    "d={D} n2={n2}"
                );
            }
        }
        check::<1>();
        check::<2>();
        check::<3>();
        check::<4>();
        check::<5>();
        check::<6>();
        check::<7>();
        check::<8>();
    }

    #[test]
    fn small_tori_are_covered_once_and_large_ones_truncated() {
        let k = ImageKernel::new(4, 5, 2.1, 1e-12).unwrap();
        assert!(k.covers_torus());
        assert_eq!((k.x.lo, k.x.hi, k.y.lo, k.y.hi), (-1, 2, -2, 2));
        assert_eq!(k.kept_count(), 4 * 5 - 1);
        let k = ImageKernel::new(64, 64, 2.1, 1e-4).unwrap();
        assert!(!k.covers_torus());
        // Every kept weight is ≥ τ and every dropped one in the window < τ.
        for dy in k.y.lo..=k.y.hi {
            for dx in k.x.lo..=k.x.hi {
                let exact = (-((dx * dx + dy * dy) as f64) / (2.1 * 2.1)).exp();
                let w = k.weight(dx, dy) as f64;
                if dx == 0 && dy == 0 {
                    assert_eq!(w, 0.0);
                } else if w == 0.0 {
                    assert!(exact < 1e-4);
                } else {
                    assert!(exact >= 1e-4 && (w - exact).abs() < 1e-7 * exact);
                }
            }
        }
        // The neglected mass of a 2-D Gaussian beyond radius r is ≈ πσ² exp(−r²/σ²) = πσ²τ.
        let tail = std::f64::consts::PI * 2.1 * 2.1 * 1e-4;
        assert!(
            k.neglected_sum() > 0.2 * tail && k.neglected_sum() < 5.0 * tail,
            "{}",
            k.neglected_sum()
        );
    }

    #[test]
    fn huge_sigma_on_a_huge_mask_is_rejected_by_name() {
        let e = ImageKernel::new(4096, 4096, 1e5, 1e-4)
            .unwrap_err()
            .to_string();
        assert!(e.contains("sigma_i"), "{e}");
    }
}
