//! The temporal term of the paper's energy carried to volumes: every pixel is paired with
//! itself at the other frames, weighted by exp(−Δt²/σ_t²) with Δt wrapped in t, and the pair
//! scores exp(−‖Δs‖^{d/2}/σ_s²) as the paper's in-frame pairs do.
//!
//! E_t = Σ_p Σ_t Σ_{o ∈ O} w(o) g(s(p, t), s(p, t + o)) over ordered pairs, where O holds the
//! offsets 1..T−1 whose weight w(o) = exp(−min(o, T−o)²/σ_t²) reaches the tolerance (so a pair
//! of frames is counted once in each order, as the in-frame term counts pixel pairs). A swap of
//! pixels a, b within frame t changes only the pairs (a, t)–(a, t + o) and (b, t)–(b, t + o).

use crate::error::{check_positive, Error, Result};
use crate::mask::energy::kernel::{coord_diff, exp_neg, norm_power, LANES};
use crate::mask::energy::terms::{dot_delta_into, lane_sum, row_terms2};

/// Largest σ_t, in frames (beyond it every frame pair weighs the same to f32 precision).
pub const MAX_SIGMA_TIME: f64 = 1e4;

/// The temporal weights of one frame count and σ_t.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TemporalKernel {
    /// Number of frames T.
    frames: usize,
    /// The kept offsets o (1..T−1) and their weights, `f32` as the in-frame kernel's.
    pub taps: Vec<(usize, f32)>,
    /// The weights of a swap's lanes ([`swap_delta`]): w(o) for pixel a's partner at every tap,
    /// then −w(o) for pixel b's, then zeros up to a multiple of [`LANES`].
    lane_weights: Vec<f32>,
}

/// A swap's temporal partners packed lane by lane ([`swap_delta`]), reused from one swap to the
/// next.
#[derive(Clone, Debug, Default)]
pub(crate) struct TemporalLanes {
    /// Dimension k of lane j at `k * lanes + j`; lanes past the partners hold finite values.
    packed: Vec<f32>,
    ga: Vec<f32>,
    gb: Vec<f32>,
}

/// Checks σ_t: finite, positive and at most [`MAX_SIGMA_TIME`].
pub fn check_sigma_time(sigma_time: f64) -> Result<()> {
    check_positive("sigma_t", sigma_time)?;
    if sigma_time > MAX_SIGMA_TIME {
        return Err(Error::invalid(
            "sigma_t",
            sigma_time,
            format!("must be at most {MAX_SIGMA_TIME}"),
        ));
    }
    Ok(())
}

impl TemporalKernel {
    /// The offsets of `frames` frames whose weight exp(−Δt²/σ_t²) is at least `tolerance`.
    pub fn new(frames: usize, sigma_time: f64, tolerance: f64) -> Result<Self> {
        check_sigma_time(sigma_time)?;
        let taps: Vec<(usize, f32)> = (1..frames)
            .filter_map(|o| {
                let dt = o.min(frames - o) as f64;
                let w = (-(dt * dt) / (sigma_time * sigma_time)).exp();
                (w >= tolerance && w as f32 > 0.0).then_some((o, w as f32))
            })
            .collect();
        let mut lane_weights: Vec<f32> = taps.iter().map(|&(_, w)| w).collect();
        lane_weights.extend(taps.iter().map(|&(_, w)| -w));
        lane_weights.resize(lane_weights.len().div_ceil(LANES) * LANES, 0.0);
        Ok(TemporalKernel {
            frames,
            taps,
            lane_weights,
        })
    }

    /// Whether frames `s` and `t` share a pair (a swap in one reads the other).
    pub fn couples(&self, s: usize, t: usize) -> bool {
        let o = (t + self.frames - s) % self.frames;
        self.taps.iter().any(|&(k, _)| k == o)
    }

    /// Groups of frames that share no pair, each in increasing order, frames in order of their
    /// first member: a greedy colouring in frame order, the same for every thread count.
    pub fn phases(&self) -> Vec<Vec<usize>> {
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for t in 0..self.frames {
            let c = (0..)
                .find(|&c| {
                    groups
                        .get(c)
                        .is_none_or(|g: &Vec<usize>| g.iter().all(|&s| !self.couples(s, t)))
                })
                .unwrap_or(0);
            if c == groups.len() {
                groups.push(Vec::new());
            }
            groups[c].push(t);
        }
        groups
    }
}

/// g(s, t) = exp(−‖s−t‖^{d/2}/σ_s²) in `f32` with the same lane functions as the in-frame term.
#[inline(always)]
pub(crate) fn pair_term<const D: usize, const TOR: bool>(s: &[f32], t: &[f32], inv_s2: f32) -> f32 {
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

/// ΔE_t of swapping the values `sa` (pixel a) and `sb` (pixel b) of frame t, given the other
/// frames' values of a and b at each tap (`other(tap index, pixel)`): each ordered pair counted
/// in both orders, hence the factor 2.
///
/// The partners are packed into lanes, a's at every tap then b's, and their terms against both
/// values computed in one vectorised pass ([`row_terms2`]): lane j adds w_j (g(s_b, q_j) −
/// g(s_a, q_j)), with w_j = −w(o) on b's lanes, whose change is the opposite one. The same `f32`
/// terms as [`frame_energy`]'s, summed in `f64`.
#[inline(always)]
pub(crate) fn swap_delta<'a, const D: usize, const TOR: bool>(
    kernel: &TemporalKernel,
    lanes: &mut TemporalLanes,
    (sa, sb): (&[f32; D], &[f32; D]),
    (a, b): (usize, usize),
    inv_s2: f32,
    other: impl Fn(usize, usize) -> &'a [f32],
) -> f64 {
    let (n, m) = (kernel.taps.len(), kernel.lane_weights.len());
    if n == 0 {
        return 0.0;
    }
    if lanes.ga.len() < m || lanes.packed.len() < m * D {
        lanes.packed = vec![0.0; m * D];
        lanes.ga = vec![0.0; m];
        lanes.gb = vec![0.0; m];
    }
    let TemporalLanes { packed, ga, gb } = lanes;
    for i in 0..n {
        let (na, nb) = (other(i, a), other(i, b));
        for k in 0..D {
            packed[k * m + i] = na[k];
            packed[k * m + n + i] = nb[k];
        }
    }
    let q: [&[f32]; D] = std::array::from_fn(|k| &packed[k * m..(k + 1) * m]);
    let (ga, gb) = (&mut ga[..m], &mut gb[..m]);
    row_terms2::<D, TOR>(&q, sa, sb, inv_s2, ga, gb);
    let mut acc = [0.0f64; LANES];
    dot_delta_into(&mut acc, &kernel.lane_weights, ga, gb);
    2.0 * lane_sum(acc)
}

/// E_t of all pairs that start in frame `t`: Σ_p Σ_o w(o) g(s(p, t), s(p, t + o)), with
/// `frame(t)` the values of frame t.
pub(crate) fn frame_energy<'a, const D: usize, const TOR: bool>(
    kernel: &TemporalKernel,
    t: usize,
    pixels: usize,
    inv_s2: f32,
    frame: impl Fn(usize) -> &'a [f32],
) -> f64 {
    let here = frame(t);
    let mut total = 0.0f64;
    for &(o, w) in &kernel.taps {
        let there = frame((t + o) % kernel.frames);
        let mut sum = 0.0f64;
        for p in 0..pixels {
            let r = p * D..(p + 1) * D;
            sum += pair_term::<D, TOR>(&here[r.clone()], &there[r], inv_s2) as f64;
        }
        total += w as f64 * sum;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taps_wrap_and_phases_never_couple() {
        let k = TemporalKernel::new(10, 1.5, 1e-2).unwrap();
        // exp(−Δt²/2.25) ≥ 1e-2 for Δt ≤ 3 (Δt = 4: 8.1e-4).
        let offsets: Vec<usize> = k.taps.iter().map(|t| t.0).collect();
        assert_eq!(offsets, vec![1, 2, 3, 7, 8, 9]);
        let phases = k.phases();
        let mut seen: Vec<usize> = phases.iter().flatten().copied().collect();
        seen.sort();
        assert_eq!(seen, (0..10).collect::<Vec<_>>());
        for g in &phases {
            for &s in g {
                for &t in g {
                    assert!(s == t || !k.couples(s, t), "{s} {t} in {g:?}");
                }
            }
        }
        // Two frames: the one other frame, once.
        let k2 = TemporalKernel::new(2, 1.5, 1e-2).unwrap();
        assert_eq!(k2.taps.len(), 1);
        assert!(TemporalKernel::new(1, 1.5, 1e-2).unwrap().taps.is_empty());
    }

    #[test]
    fn bad_sigma_t_is_refused_by_name() {
        for s in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e5] {
            let e = TemporalKernel::new(4, s, 1e-2).unwrap_err().to_string();
            assert!(e.contains("sigma_t"), "{e}");
        }
    }
}
