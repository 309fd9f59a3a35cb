//! The tiled annealer's runs (two or more threads): phases of local attempts in parallel tiles,
//! each followed by its share of value moves in parallel strips (one after another where the
//! mask has no strips). See `mask::anneal::tiling` for why the outcome depends on the seed only.

use std::time::Instant;

use crate::mask::anneal::config::Proposal;
use crate::mask::anneal::sequential::run_value_batch;
use crate::mask::anneal::state::{refresh_balance, swap_all, State, COLLAPSE};
use crate::mask::anneal::tiling::{PhaseInput, ValuePhaseInput};
use crate::rng::{derive_seed, Rng};

/// Stream of the value moves between tiled phases.
const VALUE_STREAM: u64 = 0x7A1E;

/// `count` value-move attempts at `temperature` in the tiling's parallel strips (see
/// `mask::anneal::tiling`); returns the swaps accepted.
fn run_value_strips<const D: usize, const TOR: bool>(
    state: &mut State,
    count: u64,
    temperature: f64,
) -> u64 {
    let model = &state.model;
    let (Some(tiling), Some(values)) = (model.tiling.as_ref(), state.values.as_ref()) else {
        return 0;
    };
    let outcomes = tiling.run_value_phase::<D, TOR>(&ValuePhaseInput {
        planes: &model.planes,
        kernel: &model.kernel,
        local: &model.local,
        values,
        inv_s2: model.inv_s2,
        temperature,
        seed: state.config.seed,
        phase: state.phase,
        attempts: count,
        steering: state
            .balance
            .as_ref()
            .map(|b| (state.config.value_moves.candidates, b)),
    });
    let mut accepted = 0;
    let mut swaps = Vec::new();
    for outcome in outcomes {
        state.energy += outcome.delta;
        state.peak_since_full = state.peak_since_full.max(state.energy);
        accepted += outcome.swaps.len() as u64;
        swaps.extend(outcome.swaps);
    }
    swap_all(state, &swaps);
    if state.energy < COLLAPSE * state.peak_since_full {
        state.recompute();
    }
    accepted
}

/// Local attempts in tiled phases for `count` (met cumulatively over the budgets, see
/// [`crate::mask::Annealer`]) or until `deadline`, each phase followed by its value moves.
pub(crate) fn run_tiled<const D: usize, const TOR: bool>(
    state: &mut State,
    count: u64,
    deadline: Option<Instant>,
) -> (u64, u64) {
    let start_attempts = state.attempts;
    let target = match deadline {
        Some(_) => u64::MAX,
        None => state.requested.saturating_add(count),
    };
    let mut accepted = 0u64;
    while state.attempts < target {
        if deadline.is_some_and(|end| Instant::now() >= end) {
            break;
        }
        if state.attempts >= state.next_recompute {
            state.recompute();
            while state.next_recompute <= state.attempts {
                state.next_recompute += state.recompute_interval();
            }
        }
        if state.attempts >= state.schedule_attempts && !state.end_recomputed {
            state.recompute();
            state.end_recomputed = true;
        }
        refresh_balance(state);
        let model = &state.model;
        let radius = match state.config.proposal {
            Proposal::Local { radius } => radius,
            Proposal::Global => 0,
        };
        // Invariant: run_tiled is only called when the model has a tiling.
        let Some(tiling) = model.tiling.as_ref() else {
            break;
        };
        let temperature = state.temperature();
        let input = PhaseInput {
            planes: &model.planes,
            local: &model.local,
            radius,
            inv_s2: model.inv_s2,
            temperature,
            seed: state.config.seed,
            phase: state.phase,
        };
        let outcomes = tiling.run_phase::<D, TOR>(&input);
        let strips = tiling.has_strips();
        let mut local_attempts = 0;
        let mut swaps = Vec::new();
        for outcome in outcomes {
            state.energy += outcome.delta;
            state.peak_since_full = state.peak_since_full.max(state.energy);
            state.attempts += outcome.attempts;
            local_attempts += outcome.attempts;
            accepted += outcome.swaps.len() as u64;
            swaps.extend(outcome.swaps);
        }
        swap_all(state, &swaps);
        if state.energy < COLLAPSE * state.peak_since_full {
            state.recompute();
        }
        // The value moves of the phase, in proportion to its local attempts (step() only
        // tiles when the fraction is below 1): in parallel strips where the mask has them,
        // else one after another.
        let fraction = state.config.value_moves.fraction;
        if state.values.is_some() && fraction > 0.0 {
            let count = (local_attempts as f64 * fraction / (1.0 - fraction)).round() as u64;
            if strips {
                accepted += run_value_strips::<D, TOR>(state, count, temperature);
            } else {
                let mut rng = Rng::new(derive_seed(
                    derive_seed(state.config.seed, VALUE_STREAM),
                    state.phase,
                ));
                accepted += run_value_batch::<D, TOR>(state, count, temperature, &mut rng);
            }
            state.attempts += count;
        }
        state.phase += 1;
    }
    state.requested = if deadline.is_some() {
        state.attempts
    } else {
        target
    };
    state.accepted += accepted;
    (state.attempts - start_attempts, accepted)
}
