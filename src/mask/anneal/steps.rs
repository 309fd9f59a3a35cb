//! The annealer's inner loops: proposals, the Metropolis test, ΔE through the model, and the
//! sequential and tiled runs of attempts.

use std::time::Instant;

use super::{Annealer, Model, COLLAPSE, TEMPERATURE_BLOCK, VALUE_STREAM};
use crate::mask::balance::{Balance, REFRESH_PER_PIXEL};
use crate::mask::config::Proposal;
use crate::mask::delta::{delta_fused, delta_two_pass, wrap_offset};
use crate::mask::parallel::{PhaseInput, ValuePhaseInput};
use crate::mask::planes::Planes;
use crate::mask::terms::TermBuffers;
use crate::mask::value_moves::ValueIndex;
use crate::rng::{derive_seed, Rng};

/// Draws a swap proposal (a, b), a ≠ b, or `None` when the drawn partner is `a` itself.
#[inline(always)]
pub(super) fn propose(
    rng: &mut Rng,
    proposal: Proposal,
    w: usize,
    h: usize,
) -> Option<(usize, usize)> {
    let n = w * h;
    let a = rng.index(n);
    let b = match proposal {
        Proposal::Global => {
            let b = rng.index(n - 1);
            if b >= a {
                b + 1
            } else {
                b
            }
        }
        Proposal::Local { radius } => {
            let side = 2 * radius + 1;
            let centre = side * side / 2;
            let mut k = rng.index(side * side - 1);
            if k >= centre {
                k += 1;
            }
            let ox = (k % side) as i64 - radius as i64;
            let oy = (k / side) as i64 - radius as i64;
            let bx = ((a % w) as i64 + ox).rem_euclid(w as i64) as usize;
            let by = ((a / w) as i64 + oy).rem_euclid(h as i64) as usize;
            by * w + bx
        }
    };
    (a != b).then_some((a, b))
}

/// A value move (a, b): a uniform, b the pixel holding a value drawn near a's (see
/// `mask::value_moves`); `None` when the draw finds no other pixel.
#[inline(always)]
fn propose_value<const D: usize>(
    rng: &mut Rng,
    planes: &Planes,
    values: &ValueIndex,
    w: usize,
    n: usize,
) -> Option<(usize, usize)> {
    let a = rng.index(n);
    let s: [f32; D] = std::array::from_fn(|k| planes.get(k, a % w, a / w));
    let b = values.propose(rng, &s)?;
    (a != b).then_some((a, b))
}

/// A steered value move (see `mask::balance`): a uniform, b the best rated of `candidates`
/// partners drawn as [`propose_value`] draws one; `None` when no draw finds another pixel.
#[inline(always)]
fn propose_value_steered<const D: usize>(
    rng: &mut Rng,
    planes: &Planes,
    values: &ValueIndex,
    (candidates, balance): (usize, &Balance),
    w: usize,
    n: usize,
) -> Option<(usize, usize)> {
    let a = rng.index(n);
    let sa: [f32; D] = std::array::from_fn(|k| planes.get(k, a % w, a / w));
    let mut best: Option<(usize, f32)> = None;
    for _ in 0..candidates {
        let Some(b) = values.propose(rng, &sa) else {
            continue;
        };
        if b == a {
            continue;
        }
        let sb: [f32; D] = std::array::from_fn(|k| planes.get(k, b % w, b / w));
        let score = balance.score::<D>(a, b, &sa, &sb);
        if best.is_none_or(|(_, s)| score < s) {
            best = Some((b, score));
        }
    }
    best.map(|(b, _)| (a, b))
}

/// A value move, steered when the annealer keeps a low-pass field.
#[inline(always)]
fn propose_value_move<const D: usize>(
    rng: &mut Rng,
    planes: &Planes,
    values: &ValueIndex,
    steering: Option<(usize, &Balance)>,
    w: usize,
    n: usize,
) -> Option<(usize, usize)> {
    match steering {
        Some(steering) => propose_value_steered::<D>(rng, planes, values, steering, w, n),
        None => propose_value::<D>(rng, planes, values, w, n),
    }
}

/// Recomputes the low-pass field of steered value moves when it is due (every
/// [`REFRESH_PER_PIXEL`] attempts per pixel; never when the moves are not steered).
#[inline(always)]
fn refresh_balance(ann: &mut Annealer) {
    if let Some(balance) = ann.balance.as_mut() {
        if ann.attempts >= ann.next_balance {
            balance.refresh(&ann.model.planes);
            ann.next_balance = ann.attempts + REFRESH_PER_PIXEL * ann.mask.pixel_count() as u64;
        }
    }
}

/// Beyond this ΔE/T the acceptance probability exp(−ΔE/T) < 2⁻⁵³ is below the resolution of
/// the uniform draw it is compared with: such swaps are rejected without drawing (or `exp`).
pub(crate) const METROPOLIS_CUTOFF: f64 = 37.0;

/// The Metropolis test of an uphill ΔE = `d` > 0 at temperature `t` > 0. Swaps with
/// d/t > [`METROPOLIS_CUTOFF`] are rejected without a draw (exp(−37) ≈ 8.5e-17 < 2⁻⁵³, the
/// smallest non-zero draw), a saving measured at 3% of the run at low temperatures.
#[inline(always)]
pub(crate) fn metropolis(rng: &mut Rng, d: f64, t: f64) -> bool {
    let x = d / t;
    x <= METROPOLIS_CUTOFF && rng.next_f64() < (-x).exp()
}

/// Whether a swap of energy change `d` is accepted at temperature `t`: always downhill, never
/// uphill (or flat) at T = 0, else by [`metropolis`].
#[inline(always)]
pub(crate) fn accepts(rng: &mut Rng, d: f64, t: f64) -> bool {
    d < 0.0 || (t > 0.0 && metropolis(rng, d, t))
}

/// ΔE of swapping a and b in the current state.
#[inline(always)]
pub(super) fn delta<const D: usize, const TOR: bool>(
    model: &Model,
    scratch: &mut Vec<f32>,
    terms: &mut TermBuffers,
    a: usize,
    b: usize,
) -> f64 {
    let (w, h) = (model.kernel.width(), model.kernel.height());
    let (pa, pb) = ((a % w, a / w), (b % w, b / w));
    let sa: [f32; D] = std::array::from_fn(|k| model.planes.get(k, pa.0, pa.1));
    let sb: [f32; D] = std::array::from_fn(|k| model.planes.get(k, pb.0, pb.1));
    let (ox, oy) = (wrap_offset(pa.0, pb.0, w), wrap_offset(pa.1, pb.1, h));
    if let Some(table) = model.local.get(ox, oy) {
        return delta_fused::<D, TOR, _>(&model.planes, table, pa, &sa, &sb, model.inv_s2, terms);
    }
    match model.local.window() {
        // b outside a's window (and so a outside b's): ΔE is the sum over a's window of
        // k(a,q)·(g(s_b,q) − g(s_a,q)) plus the same over b's window with a and b exchanged
        // (q = a, b carry weight 0), two packed passes.
        Some(window) if model.kernel.weight(ox, oy) == 0.0 => {
            let planes = &model.planes;
            delta_fused::<D, TOR, _>(planes, window, pa, &sa, &sb, model.inv_s2, terms)
                + delta_fused::<D, TOR, _>(planes, window, pb, &sb, &sa, model.inv_s2, terms)
        }
        _ => delta_two_pass::<D, TOR>(
            &model.planes,
            &model.kernel,
            pa,
            pb,
            &sa,
            &sb,
            model.inv_s2,
            scratch,
            terms,
        ),
    }
}

/// (Σ ΔE, count) over the sampled proposals with ΔE > 0, and (Σ |ΔE|, count) over those with
/// ΔE ≠ 0.
pub(super) fn sample_uphill<const D: usize, const TOR: bool>(
    ann: &mut Annealer,
    seed: u64,
) -> ((f64, u64), (f64, u64)) {
    let mut rng = Rng::new(seed);
    let (w, h) = (ann.mask.width(), ann.mask.height());
    let samples = ann.mask.pixel_count().clamp(256, 4096);
    let (mut up, mut changed) = ((0.0, 0u64), (0.0, 0u64));
    for _ in 0..samples {
        if let Some((a, b)) = propose(&mut rng, ann.config.proposal, w, h) {
            let d = delta::<D, TOR>(&ann.model, &mut ann.scratch, &mut ann.terms, a, b);
            if d > 0.0 {
                up.0 += d;
                up.1 += 1;
            }
            if d != 0.0 {
                changed.0 += d.abs();
                changed.1 += 1;
            }
        }
    }
    (up, changed)
}

crate::mask::simd::with_simd! {
    /// Serial attempts for `count` (or until `deadline`).
    pub(super) fn run_attempts = run_attempts_body(
        ann: &mut Annealer,
        count: u64,
        deadline: Option<Instant>,
    ) -> (u64, u64)
}

#[inline(always)]
fn run_attempts_body<const D: usize, const TOR: bool>(
    ann: &mut Annealer,
    count: u64,
    deadline: Option<Instant>,
) -> (u64, u64) {
    let (w, h) = (ann.mask.width(), ann.mask.height());
    let proposal = ann.config.proposal;
    let fraction = ann.config.value_moves.fraction;
    let candidates = ann.config.value_moves.candidates;
    let mut temperature = ann.temperature();
    let (mut tried, mut accepted) = (0u64, 0u64);
    while tried < count {
        if let Some(end) = deadline {
            if tried.is_multiple_of(128) && Instant::now() >= end {
                break;
            }
        }
        let t = ann.attempts;
        if t.is_multiple_of(TEMPERATURE_BLOCK) || t == ann.schedule_attempts {
            temperature = ann.temperature();
        }
        if t == ann.next_recompute || t == ann.schedule_attempts {
            ann.recompute();
            if t == ann.next_recompute {
                ann.next_recompute += ann.recompute_interval();
            }
        }
        refresh_balance(ann);
        ann.attempts += 1;
        tried += 1;
        let pair = match &ann.values {
            Some(values) if ann.rng.next_f64() < fraction => {
                let steering = ann.balance.as_ref().map(|b| (candidates, b));
                propose_value_move::<D>(&mut ann.rng, &ann.model.planes, values, steering, w, w * h)
            }
            _ => propose(&mut ann.rng, proposal, w, h),
        };
        let Some((a, b)) = pair else {
            continue;
        };
        let d = delta::<D, TOR>(&ann.model, &mut ann.scratch, &mut ann.terms, a, b);
        if accepts(&mut ann.rng, d, temperature) {
            apply_swap(ann, a, b, d);
            accepted += 1;
        }
    }
    ann.accepted += accepted;
    (tried, accepted)
}

/// Swaps the values of a and b in the mask, the model's planes and the value index.
#[inline(always)]
fn swap_values(ann: &mut Annealer, a: usize, b: usize) {
    ann.model.planes.swap(a, b);
    ann.mask.swap_pixels(a, b);
    if let Some(values) = ann.values.as_mut() {
        values.swap(a, b);
    }
}

/// Makes the accepted swap a ↔ b of energy change `d`.
#[inline(always)]
fn apply_swap(ann: &mut Annealer, a: usize, b: usize, d: f64) {
    swap_values(ann, a, b);
    ann.energy += d;
    ann.peak_since_full = ann.peak_since_full.max(ann.energy);
    if ann.energy < COLLAPSE * ann.peak_since_full {
        ann.recompute();
    }
}

crate::mask::simd::with_simd! {
    /// `count` value-move attempts at `temperature`, one after another (between the tiled
    /// phases of a mask too small for strips); returns the swaps accepted.
    fn run_value_batch = run_value_batch_body(
        ann: &mut Annealer,
        count: u64,
        temperature: f64,
        rng: &mut Rng,
    ) -> u64
}

#[inline(always)]
fn run_value_batch_body<const D: usize, const TOR: bool>(
    ann: &mut Annealer,
    count: u64,
    temperature: f64,
    rng: &mut Rng,
) -> u64 {
    let (w, h) = (ann.mask.width(), ann.mask.height());
    let candidates = ann.config.value_moves.candidates;
    let mut accepted = 0;
    for _ in 0..count {
        let Some(values) = ann.values.as_ref() else {
            break;
        };
        let steering = ann.balance.as_ref().map(|b| (candidates, b));
        let planes = &ann.model.planes;
        let Some((a, b)) = propose_value_move::<D>(rng, planes, values, steering, w, w * h) else {
            continue;
        };
        let d = delta::<D, TOR>(&ann.model, &mut ann.scratch, &mut ann.terms, a, b);
        if accepts(rng, d, temperature) {
            apply_swap(ann, a, b, d);
            accepted += 1;
        }
    }
    accepted
}

/// `count` value-move attempts at `temperature` in the tiling's parallel strips (see
/// `parallel`); returns the swaps accepted.
fn run_value_strips<const D: usize, const TOR: bool>(
    ann: &mut Annealer,
    count: u64,
    temperature: f64,
) -> u64 {
    let model = &ann.model;
    let (Some(tiling), Some(values)) = (model.tiling.as_ref(), ann.values.as_ref()) else {
        return 0;
    };
    let outcomes = tiling.run_value_phase::<D, TOR>(&ValuePhaseInput {
        planes: &model.planes,
        kernel: &model.kernel,
        local: &model.local,
        values,
        inv_s2: model.inv_s2,
        temperature,
        seed: ann.config.seed,
        phase: ann.phase,
        attempts: count,
        steering: ann
            .balance
            .as_ref()
            .map(|b| (ann.config.value_moves.candidates, b)),
    });
    let mut accepted = 0;
    for outcome in outcomes {
        ann.energy += outcome.delta;
        ann.peak_since_full = ann.peak_since_full.max(ann.energy);
        accepted += outcome.swaps.len() as u64;
        for (a, b) in outcome.swaps {
            swap_values(ann, a, b);
        }
    }
    if ann.energy < COLLAPSE * ann.peak_since_full {
        ann.recompute();
    }
    accepted
}

pub(super) fn run_tiled<const D: usize, const TOR: bool>(
    ann: &mut Annealer,
    count: u64,
    deadline: Option<Instant>,
) -> (u64, u64) {
    let start_attempts = ann.attempts;
    let target = match deadline {
        Some(_) => u64::MAX,
        None => ann.requested.saturating_add(count),
    };
    let mut accepted = 0u64;
    while ann.attempts < target {
        if deadline.is_some_and(|end| Instant::now() >= end) {
            break;
        }
        if ann.attempts >= ann.next_recompute {
            ann.recompute();
            while ann.next_recompute <= ann.attempts {
                ann.next_recompute += ann.recompute_interval();
            }
        }
        if ann.attempts >= ann.schedule_attempts && !ann.end_recomputed {
            ann.recompute();
            ann.end_recomputed = true;
        }
        refresh_balance(ann);
        let model = &ann.model;
        let radius = match ann.config.proposal {
            Proposal::Local { radius } => radius,
            Proposal::Global => 0,
        };
        // Invariant: run_tiled is only called when the model has a tiling.
        let Some(tiling) = model.tiling.as_ref() else {
            break;
        };
        let temperature = ann.temperature();
        let input = PhaseInput {
            planes: &model.planes,
            local: &model.local,
            radius,
            inv_s2: model.inv_s2,
            temperature,
            seed: ann.config.seed,
            phase: ann.phase,
        };
        let outcomes = tiling.run_phase::<D, TOR>(&input);
        let strips = tiling.has_strips();
        let mut local_attempts = 0;
        for outcome in outcomes {
            ann.energy += outcome.delta;
            ann.peak_since_full = ann.peak_since_full.max(ann.energy);
            ann.attempts += outcome.attempts;
            local_attempts += outcome.attempts;
            accepted += outcome.swaps.len() as u64;
            for (a, b) in outcome.swaps {
                swap_values(ann, a, b);
            }
        }
        if ann.energy < COLLAPSE * ann.peak_since_full {
            ann.recompute();
        }
        // The value moves of the phase, in proportion to its local attempts (step() only
        // tiles when the fraction is below 1): in parallel strips where the mask has them,
        // else one after another.
        let fraction = ann.config.value_moves.fraction;
        if ann.values.is_some() && fraction > 0.0 {
            let count = (local_attempts as f64 * fraction / (1.0 - fraction)).round() as u64;
            if strips {
                accepted += run_value_strips::<D, TOR>(ann, count, temperature);
            } else {
                let mut rng = Rng::new(derive_seed(
                    derive_seed(ann.config.seed, VALUE_STREAM),
                    ann.phase,
                ));
                accepted += run_value_batch::<D, TOR>(ann, count, temperature, &mut rng);
            }
            ann.attempts += count;
        }
        ann.phase += 1;
    }
    ann.requested = if deadline.is_some() {
        ann.attempts
    } else {
        target
    };
    ann.accepted += accepted;
    (ann.attempts - start_attempts, accepted)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metropolis_rejects_beyond_the_cutoff_and_accepts_at_the_boltzmann_rate() {
        let mut rng = Rng::new(3);
        assert!((0..10_000).all(|_| !metropolis(&mut rng, 37.5, 1.0)));
        assert!((0..10_000).all(|_| metropolis(&mut rng, 1e-12, 1.0)));
        // exp(−ln 2) = 1/2: over 40 000 draws the rate's standard deviation is 0.0025.
        let n = 40_000;
        let hits = (0..n)
            .filter(|_| metropolis(&mut rng, std::f64::consts::LN_2 * 3.0, 3.0))
            .count();
        let rate = hits as f64 / n as f64;
        assert!((rate - 0.5).abs() < 0.0125, "{rate}");
    }
}
