//! The sequential annealer's runs of attempts (one thread): local or global proposals mixed
//! with value moves, each accepted by the Metropolis rule; also the calibration's sample of
//! proposals and the batches of value moves between tiled phases on masks too small for strips.

use std::time::Instant;

use crate::mask::anneal::metropolis::{accepts, TEMPERATURE_BLOCK};
use crate::mask::anneal::model::delta;
use crate::mask::anneal::proposals::{propose, propose_value_move};
use crate::mask::anneal::state::{apply_swap, refresh_balance, State};
use crate::rng::Rng;

/// (Σ ΔE, count) over the sampled proposals with ΔE > 0, and (Σ |ΔE|, count) over those with
/// ΔE ≠ 0.
pub(crate) fn sample_uphill<const D: usize, const TOR: bool>(
    state: &mut State,
    seed: u64,
) -> ((f64, u64), (f64, u64)) {
    let mut rng = Rng::new(seed);
    let (w, h) = (state.mask.width(), state.mask.height());
    let samples = state.mask.pixel_count().clamp(256, 4096);
    let (mut up, mut changed) = ((0.0, 0u64), (0.0, 0u64));
    for _ in 0..samples {
        if let Some((a, b)) = propose(&mut rng, state.config.proposal, w, h) {
            let d = delta::<D, TOR>(&state.model, &mut state.scratch, &mut state.terms, a, b);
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

crate::simd::with_simd! {
    /// Serial attempts for `count` (or until `deadline`).
    pub(crate) fn run_attempts = run_attempts_body(
        state: &mut State,
        count: u64,
        deadline: Option<Instant>,
    ) -> (u64, u64)
}

#[inline(always)]
fn run_attempts_body<const D: usize, const TOR: bool>(
    state: &mut State,
    count: u64,
    deadline: Option<Instant>,
) -> (u64, u64) {
    let (w, h) = (state.mask.width(), state.mask.height());
    let proposal = state.config.proposal;
    let fraction = state.config.value_moves.fraction;
    let candidates = state.config.value_moves.candidates;
    let mut temperature = state.temperature();
    let (mut tried, mut accepted) = (0u64, 0u64);
    while tried < count {
        if let Some(end) = deadline {
            if tried.is_multiple_of(128) && Instant::now() >= end {
                break;
            }
        }
        let t = state.attempts;
        if t.is_multiple_of(TEMPERATURE_BLOCK) || t == state.schedule_attempts {
            temperature = state.temperature();
        }
        if t == state.next_recompute || t == state.schedule_attempts {
            state.recompute();
            if t == state.next_recompute {
                state.next_recompute += state.recompute_interval();
            }
        }
        refresh_balance(state);
        state.attempts += 1;
        tried += 1;
        let pair = match &state.values {
            Some(values) if state.rng.next_f64() < fraction => {
                let steering = state.balance.as_ref().map(|b| (candidates, b));
                propose_value_move::<D>(
                    &mut state.rng,
                    &state.model.planes,
                    values,
                    steering,
                    w,
                    w * h,
                )
            }
            _ => propose(&mut state.rng, proposal, w, h),
        };
        let Some((a, b)) = pair else {
            continue;
        };
        let d = delta::<D, TOR>(&state.model, &mut state.scratch, &mut state.terms, a, b);
        if accepts(&mut state.rng, d, temperature) {
            apply_swap(state, a, b, d);
            accepted += 1;
        }
    }
    state.accepted += accepted;
    (tried, accepted)
}

crate::simd::with_simd! {
    /// `count` value-move attempts at `temperature`, one after another (between the tiled
    /// phases of a mask too small for strips); returns the swaps accepted.
    pub(crate) fn run_value_batch = run_value_batch_body(
        state: &mut State,
        count: u64,
        temperature: f64,
        rng: &mut Rng,
    ) -> u64
}

#[inline(always)]
fn run_value_batch_body<const D: usize, const TOR: bool>(
    state: &mut State,
    count: u64,
    temperature: f64,
    rng: &mut Rng,
) -> u64 {
    let (w, h) = (state.mask.width(), state.mask.height());
    let candidates = state.config.value_moves.candidates;
    let mut accepted = 0;
    for _ in 0..count {
        let Some(values) = state.values.as_ref() else {
            break;
        };
        let steering = state.balance.as_ref().map(|b| (candidates, b));
        let planes = &state.model.planes;
        let Some((a, b)) = propose_value_move::<D>(rng, planes, values, steering, w, w * h) else {
            continue;
        };
        let d = delta::<D, TOR>(&state.model, &mut state.scratch, &mut state.terms, a, b);
        if accepts(rng, d, temperature) {
            apply_swap(state, a, b, d);
            accepted += 1;
        }
    }
    accepted
}
