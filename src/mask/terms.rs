//! The vectorisable inner loops shared by the fast energy and the ΔE of a swap: sums over one
//! padded window row of weight × sample term. The sample terms are computed in `f32`,
//! [`LANES`] at a time (so the compiler keeps them in SIMD registers); products and sums are
//! taken in `f64`, in [`LANES`] independent accumulators added in a fixed order. So the running
//! energy (a sum of ΔE's) and a full recompute are two `f64` evaluations of sums of the same
//! `f32` terms, and agree to `f64` rounding.

use crate::mask::kernel::{coord_diff, exp_neg_lanes, norm_power, LANES};

/// Calls `$f::<D, TOR>(args)` for the run-time `dim` (1..=8) and toroidal flag.
macro_rules! dispatch {
    ($dim:expr, $tor:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        match ($dim, $tor) {
            (1, false) => $f::<1, false>($($arg),*),
            (1, true) => $f::<1, true>($($arg),*),
            (2, false) => $f::<2, false>($($arg),*),
            (2, true) => $f::<2, true>($($arg),*),
            (3, false) => $f::<3, false>($($arg),*),
            (3, true) => $f::<3, true>($($arg),*),
            (4, false) => $f::<4, false>($($arg),*),
            (4, true) => $f::<4, true>($($arg),*),
            (5, false) => $f::<5, false>($($arg),*),
            (5, true) => $f::<5, true>($($arg),*),
            (6, false) => $f::<6, false>($($arg),*),
            (6, true) => $f::<6, true>($($arg),*),
            (7, false) => $f::<7, false>($($arg),*),
            (7, true) => $f::<7, true>($($arg),*),
            (8, false) => $f::<8, false>($($arg),*),
            (8, true) => $f::<8, true>($($arg),*),
            // Invariant: every Mask has 1 ≤ dim ≤ MAX_DIM = 8 (checked by check_shape).
            _ => unreachable!("mask dimension outside 1..=8"),
        }
    };
}
pub(crate) use dispatch;

/// The sample term g(s, q) for the [`LANES`] values in `cols` (one array per dimension).
#[inline(always)]
fn g_lanes<const D: usize, const TOR: bool>(
    cols: &[[f32; LANES]; D],
    s: &[f32; D],
    inv_s2: f32,
) -> [f32; LANES] {
    let mut arg = [0.0f32; LANES];
    if D == 1 {
        for l in 0..LANES {
            arg[l] = coord_diff::<TOR>(cols[0][l], s[0]).sqrt() * inv_s2;
        }
        return exp_neg_lanes(arg);
    }
    let mut n2 = [0.0f32; LANES];
    for k in 0..D {
        for l in 0..LANES {
            let d = coord_diff::<TOR>(cols[k][l], s[k]);
            n2[l] += d * d;
        }
    }
    for l in 0..LANES {
        arg[l] = norm_power::<D>(n2[l]) * inv_s2;
    }
    exp_neg_lanes(arg)
}

/// Loads `LANES` values of every dimension, starting at `at` in each row.
#[inline(always)]
fn load<const D: usize>(rows: &[&[f32]; D], at: usize) -> [[f32; LANES]; D] {
    let mut cols = [[0.0f32; LANES]; D];
    for k in 0..D {
        cols[k].copy_from_slice(&rows[k][at..at + LANES]);
    }
    cols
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

/// Σ_j w[j] · g(s, q_j) over one row; `rows[k]` holds dimension k of the q's, `w.len()` is a
/// multiple of [`LANES`].
#[inline(always)]
pub(crate) fn row_energy<const D: usize, const TOR: bool>(
    rows: &[&[f32]; D],
    w: &[f32],
    s: &[f32; D],
    inv_s2: f32,
) -> f64 {
    let mut acc = [0.0f64; LANES];
    for (c, wc) in w.chunks_exact(LANES).enumerate() {
        let cols = load(rows, c * LANES);
        let g = g_lanes::<D, TOR>(&cols, s, inv_s2);
        for l in 0..LANES {
            acc[l] += wc[l] as f64 * g[l] as f64;
        }
    }
    lane_sum(acc)
}

/// Σ_j w[j] · (g(s_b, q_j) − g(s_a, q_j)) over one row: the swap's change of the terms with
/// each q, as a sum of differences. Weights are `f32` kernel values or `f64` differences of
/// them (exact).
#[inline(always)]
pub(crate) fn row_delta<const D: usize, const TOR: bool, W: Copy + Into<f64>>(
    rows: &[&[f32]; D],
    w: &[W],
    sa: &[f32; D],
    sb: &[f32; D],
    inv_s2: f32,
) -> f64 {
    let mut acc = [0.0f64; LANES];
    row_delta_into::<D, TOR, W>(&mut acc, rows, w, sa, sb, inv_s2);
    lane_sum(acc)
}

/// As [`row_delta`], adding into the lane accumulators `acc` (so that a whole window is summed
/// with one final [`lane_sum`]).
#[inline(always)]
pub(crate) fn row_delta_into<const D: usize, const TOR: bool, W: Copy + Into<f64>>(
    acc: &mut [f64; LANES],
    rows: &[&[f32]; D],
    w: &[W],
    sa: &[f32; D],
    sb: &[f32; D],
    inv_s2: f32,
) {
    for (c, wc) in w.chunks_exact(LANES).enumerate() {
        let cols = load(rows, c * LANES);
        let ga = g_lanes::<D, TOR>(&cols, sa, inv_s2);
        let gb = g_lanes::<D, TOR>(&cols, sb, inv_s2);
        for l in 0..LANES {
            acc[l] += wc[l].into() * (gb[l] as f64 - ga[l] as f64);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::kernel::sample_term;

    #[test]
    fn row_sums_equal_the_scalar_terms() {
        let mut rng = crate::rng::Rng::new(5);
        let n = 3 * LANES;
        let r0: Vec<f32> = (0..n).map(|_| rng.next_f32()).collect();
        let r1: Vec<f32> = (0..n).map(|_| rng.next_f32()).collect();
        let w: Vec<f32> = (0..n).map(|_| rng.next_f32()).collect();
        let rows = [&r0[..], &r1[..]];
        let (sa, sb) = ([0.3f32, 0.9], [0.71f32, 0.05]);
        let mut e = 0.0f64;
        let mut d = 0.0f64;
        for j in 0..n {
            let q = [r0[j], r1[j]];
            let ga = sample_term::<2, true>(&sa, &q, 1.3) as f64;
            let gb = sample_term::<2, true>(&sb, &q, 1.3) as f64;
            e += w[j] as f64 * ga;
            d += w[j] as f64 * (gb - ga);
        }
        let got_e = row_energy::<2, true>(&rows, &w, &sa, 1.3);
        let got_d = row_delta::<2, true, f32>(&rows, &w, &sa, &sb, 1.3);
        // Same f32 terms, f64 sums of 24 of them in another order: error ≤ 24 · 2⁻⁵³ · Σ|terms|.
        assert!((got_e - e).abs() < 1e-13, "{got_e} vs {e}");
        assert!((got_d - d).abs() < 1e-13, "{got_d} vs {d}");
    }
}
