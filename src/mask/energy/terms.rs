//! The vectorisable inner loops shared by the fast energy and the ΔE of a swap, in two passes:
//! the sample terms are computed in `f32` into a scratch row (an all-`f32` loop storing
//! [`LANES`] values at a time, which the compiler keeps in SIMD registers, 8 lanes per
//! instruction with AVX2); the products and sums are a second pass in `f64`, in [`LANES`]
//! independent accumulators added in a fixed order. (One fused loop mixing both makes the
//! compiler pick the `f64` vector width, 4 lanes, for the `f32` work too, at half the speed.)
//! A ΔE runs over one packed window of a pixel ([`row_terms2`]); the full energy runs along
//! image rows, one kernel offset at a time ([`pair_terms`]: the lanes are neighbouring pixels
//! and their partners at that offset). So the running energy (a sum of ΔE's) and a full
//! recompute are two `f64` evaluations of sums of the same `f32` terms, and agree to `f64`
//! rounding.

#[cfg(test)]
use crate::mask::energy::kernel::sample_term;
use crate::mask::energy::kernel::{coord_diff, exp_neg, norm_power, LANES};

/// Scratch rows of sample terms, reused from one evaluation to the next.
#[derive(Clone, Debug, Default)]
pub(crate) struct TermBuffers {
    /// Terms of the first point (or the only one).
    pub a: Vec<f32>,
    /// Terms of the second point.
    pub b: Vec<f32>,
    /// Gathered sample values, one packed row per dimension.
    pub packed: Vec<f32>,
}

impl TermBuffers {
    /// Makes both buffers at least `len` long.
    #[inline]
    pub fn reserve(&mut self, len: usize) {
        if self.a.len() < len {
            self.a.resize(len, 0.0);
            self.b.resize(len, 0.0);
        }
    }

    /// As [`TermBuffers::reserve`], with room for `dim` packed rows of `len` values.
    #[inline]
    pub fn reserve_packed(&mut self, len: usize, dim: usize) {
        self.reserve(len);
        if self.packed.len() < len * dim {
            self.packed.resize(len * dim, 0.0);
        }
    }
}

/// ‖s − t‖^{d/2}, the sample term's argument before the 1/σ_s² factor, as `kernel::sample_term`
/// computes it, for the points whose coordinates k are `s(k)` and `t(k)`.
#[inline(always)]
fn point_arg<const D: usize, const TOR: bool>(
    s: impl Fn(usize) -> f32,
    t: impl Fn(usize) -> f32,
) -> f32 {
    if D == 1 {
        return coord_diff::<TOR>(s(0), t(0)).sqrt();
    }
    let mut n2 = 0.0f32;
    for k in 0..D {
        let d = coord_diff::<TOR>(s(k), t(k));
        n2 += d * d;
    }
    norm_power::<D>(n2)
}

/// [`point_arg`] of `s` and the point q_j of `rows`.
#[inline(always)]
fn lane_arg<const D: usize, const TOR: bool>(rows: &[&[f32]; D], j: usize, s: &[f32; D]) -> f32 {
    point_arg::<D, TOR>(|k| s[k], |k| rows[k][j])
}

/// g(s_a, q_j) into `ga[j]` and g(s_b, q_j) into `gb[j]` for the q's of one padded row
/// (`rows[k]` holds dimension k, at least `ga.len()` values; `ga.len()` is a multiple of
/// [`LANES`]). The same operations as `kernel::sample_term`, bit for bit. One plain loop of `f32`
/// arithmetic over the row, which the compiler vectorises at the `f32` width (8 lanes with
/// AVX2); the `f64` sums are a separate pass ([`dot_delta_into`]).
#[inline(always)]
pub(crate) fn row_terms2<const D: usize, const TOR: bool>(
    rows: &[&[f32]; D],
    sa: &[f32; D],
    sb: &[f32; D],
    inv_s2: f32,
    ga: &mut [f32],
    gb: &mut [f32],
) {
    // A multiple of LANES, so that no scalar remainder loop runs.
    let n = ga.len() / LANES * LANES;
    let (ga, gb) = (&mut ga[..n], &mut gb[..n]);
    let rows: [&[f32]; D] = std::array::from_fn(|k| &rows[k][..n]);
    for j in 0..n {
        ga[j] = exp_neg(lane_arg::<D, TOR>(&rows, j, sa) * inv_s2);
        gb[j] = exp_neg(lane_arg::<D, TOR>(&rows, j, sb) * inv_s2);
    }
}

/// g(p_j, q_j) into `g[j]` for two rows of points (`p[k]`, `q[k]` hold dimension k, at least
/// `g.len()` values; `g.len()` a multiple of [`LANES`]): the same operations as
/// [`row_terms2`], pairwise, which the compiler vectorises the same way.
#[inline(always)]
pub(crate) fn pair_terms<const D: usize, const TOR: bool>(
    p: &[&[f32]; D],
    q: &[&[f32]; D],
    inv_s2: f32,
    g: &mut [f32],
) {
    let n = g.len() / LANES * LANES;
    let g = &mut g[..n];
    let p: [&[f32]; D] = std::array::from_fn(|k| &p[k][..n]);
    let q: [&[f32]; D] = std::array::from_fn(|k| &q[k][..n]);
    for (j, v) in g.iter_mut().enumerate() {
        *v = exp_neg(point_arg::<D, TOR>(|k| p[k][j], |k| q[k][j]) * inv_s2);
    }
}

/// Adds the lanes in a fixed order.
#[inline(always)]
pub(crate) fn lane_sum(acc: [f64; LANES]) -> f64 {
    let mut s = [0.0f64; LANES / 2];
    for l in 0..LANES / 2 {
        s[l] = acc[l] + acc[l + LANES / 2];
    }
    (s[0] + s[2]) + (s[1] + s[3])
}

/// `acc[l] += Σ_c w[cL + l] · (gb[cL + l] − ga[cL + l])` in `f64`: a swap's change of the
/// terms, as a sum of differences. Weights are `f32` kernel values or `f64` differences of
/// them (exact).
#[inline(always)]
pub(crate) fn dot_delta_into<W: Copy + Into<f64>>(
    acc: &mut [f64; LANES],
    w: &[W],
    ga: &[f32],
    gb: &[f32],
) {
    for ((wc, ac), bc) in w
        .chunks_exact(LANES)
        .zip(ga.chunks_exact(LANES))
        .zip(gb.chunks_exact(LANES))
    {
        for l in 0..LANES {
            acc[l] += wc[l].into() * (bc[l] as f64 - ac[l] as f64);
        }
    }
}

/// Σ_j w[j] · (g(s_b, q_j) − g(s_a, q_j)) over one row.
#[inline(always)]
pub(crate) fn row_delta<const D: usize, const TOR: bool, W: Copy + Into<f64>>(
    rows: &[&[f32]; D],
    w: &[W],
    sa: &[f32; D],
    sb: &[f32; D],
    inv_s2: f32,
    buf: &mut TermBuffers,
) -> f64 {
    let n = w.len();
    buf.reserve(n);
    let (ga, gb) = (&mut buf.a[..n], &mut buf.b[..n]);
    row_terms2::<D, TOR>(rows, sa, sb, inv_s2, ga, gb);
    let mut acc = [0.0f64; LANES];
    dot_delta_into(&mut acc, w, ga, gb);
    lane_sum(acc)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_sums_equal_the_scalar_terms() {
        let mut rng = crate::rng::Rng::new(5);
        let n = 3 * LANES;
        let r0: Vec<f32> = (0..n).map(|_| rng.next_f32()).collect();
        let r1: Vec<f32> = (0..n).map(|_| rng.next_f32()).collect();
        let w: Vec<f32> = (0..n).map(|_| rng.next_f32()).collect();
        let rows = [&r0[..], &r1[..]];
        let (sa, sb) = ([0.3f32, 0.9], [0.71f32, 0.05]);
        let mut d = 0.0f64;
        for j in 0..n {
            let q = [r0[j], r1[j]];
            let ga = sample_term::<2, true>(&sa, &q, 1.3) as f64;
            let gb = sample_term::<2, true>(&sb, &q, 1.3) as f64;
            d += w[j] as f64 * (gb - ga);
        }
        let mut buf = TermBuffers::default();
        let got_d = row_delta::<2, true, f32>(&rows, &w, &sa, &sb, 1.3, &mut buf);
        // Same f32 terms, f64 sums of 24 of them in another order: error ≤ 24 · 2⁻⁵³ · Σ|terms|.
        assert!((got_d - d).abs() < 1e-13, "{got_d} vs {d}");
    }

    #[test]
    fn pair_terms_are_the_scalar_terms_bit_for_bit() {
        let mut rng = crate::rng::Rng::new(6);
        let n = 2 * LANES;
        let p: Vec<Vec<f32>> = (0..3)
            .map(|_| (0..n).map(|_| rng.next_f32()).collect())
            .collect();
        let q: Vec<Vec<f32>> = (0..3)
            .map(|_| (0..n).map(|_| rng.next_f32()).collect())
            .collect();
        let mut g = vec![0.0f32; n];
        fn check<const D: usize, const TOR: bool>(p: &[Vec<f32>], q: &[Vec<f32>], g: &mut [f32]) {
            let (pr, qr): ([&[f32]; D], [&[f32]; D]) = (
                std::array::from_fn(|k| &p[k][..]),
                std::array::from_fn(|k| &q[k][..]),
            );
            pair_terms::<D, TOR>(&pr, &qr, 0.7, g);
            for (j, &v) in g.iter().enumerate() {
                let (a, b): ([f32; D], [f32; D]) = (
                    std::array::from_fn(|k| p[k][j]),
                    std::array::from_fn(|k| q[k][j]),
                );
                assert_eq!(
                    v,
                    sample_term::<D, TOR>(&a, &b, 0.7),
                    "d {D} tor {TOR} lane {j}"
                );
            }
        }
        check::<1, false>(&p, &q, &mut g);
        check::<2, true>(&p, &q, &mut g);
        check::<3, false>(&p, &q, &mut g);
    }
}
