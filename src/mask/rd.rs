//! The R_d (Kronecker) sequences of Roberts' generalised golden ratios: the per-frame shifts of
//! the golden-shifted mask (R1 at d = 1, R2 at d = 2) and the golden start of volumes.

use super::unit_f32;

/// g_d, the unique positive root of x^{d+1} = x + 1: the golden ratio φ at d = 1, the plastic
/// number at d = 2 (Roberts' generalised golden ratios).
pub fn generalised_golden(d: usize) -> f64 {
    // x ↦ (1 + x)^{1/(d+1)} is a contraction on [1, 2] whose fixed point is g_d; 128
    // iterations from 2 reach it to the last bit for every d ≤ 64.
    let mut x = 2.0f64;
    for _ in 0..128 {
        x = (1.0 + x).powf(1.0 / (d as f64 + 1.0));
    }
    x
}

/// The R_d sequence's generator α = (1/g, 1/g², …, 1/g^d), g = [`generalised_golden`]`(d)`:
/// (1/φ) at d = 1, R2's (1/g, 1/g²) with g the plastic number at d = 2.
pub fn rd_alpha(d: usize) -> Vec<f64> {
    let g = generalised_golden(d);
    (1..=d).map(|k| g.powi(-(k as i32))).collect()
}

/// frac(n · α_k) for every dimension, in f64 then rounded to f32 below 1.
pub(crate) fn rd_point(n: u64, alpha: &[f64], out: &mut [f32]) {
    for (o, a) in out.iter_mut().zip(alpha) {
        o.clone_from(&unit_f32((n as f64 * a).fract()));
    }
}

/// Toroidal shift (Cranley-Patterson rotation) of one coordinate: (a + b) mod 1 for a, b in
/// [0, 1), always in [0, 1).
#[inline]
pub fn wrap_add(a: f32, b: f32) -> f32 {
    let s = a + b;
    if s >= 1.0 {
        // a, b < 1 so s < 2; s − 1 is exact (Sterbenz) and below 1.
        s - 1.0
    } else {
        s
    }
}
