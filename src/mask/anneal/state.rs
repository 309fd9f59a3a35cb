//! The state of an anneal that the runs of attempts read and change: the mask, its model, the
//! random stream, the running energy and the schedule's progress.

use crate::mask::anneal::config::AnnealConfig;
use crate::mask::anneal::metropolis::temperature_at;
use crate::mask::anneal::model::Model;
use crate::mask::anneal::steering::{Balance, REFRESH_PER_PIXEL};
use crate::mask::anneal::value_moves::ValueIndex;
use crate::mask::energy::terms::TermBuffers;
use crate::mask::sample_mask::Mask;
use crate::rng::Rng;

/// The running energy is recomputed once it falls below this fraction of the highest value it
/// had since its last full evaluation: each update rounds by ~2⁻⁵³ of the energies summed so
/// far, so after the energy has fallen by orders of magnitude (tiny σ_s, where annealing can
/// drive E towards 0, or where E ≈ 1e-30 rises to 1e-20 through one accepted uphill swap and
/// falls back) the running sum would carry an error large relative to E, or even go negative.
/// Acceptance does not depend on the running value, so this changes no mask.
pub(crate) const COLLAPSE: f64 = 1e-3;

/// An anneal in progress (see [`crate::mask::Annealer`], which owns one).
#[derive(Clone, Debug)]
pub(crate) struct State {
    /// The mask, swapped in step with the model's planes.
    pub mask: Mask,
    /// The configuration, with the current energy parameters.
    pub config: AnnealConfig,
    /// The energy machinery of the current parameters.
    pub model: Model,
    /// The sequential runs' random stream (the tiled ones derive theirs per phase).
    pub rng: Rng,
    /// The running energy: the last full evaluation plus the accepted ΔE's since.
    pub energy: f64,
    /// The calibrated start temperature T₀.
    pub start_temperature: f64,
    /// Swap attempts made so far.
    pub attempts: u64,
    /// Swaps accepted so far.
    pub accepted: u64,
    /// Attempts asked for by all budgets in swaps so far (tiled steps stop at the first phase
    /// boundary past it, so how budgets are split does not change the result).
    pub requested: u64,
    /// Tiled phases run so far.
    pub phase: u64,
    /// Whether the tiled run has recomputed the energy at the schedule's end.
    pub end_recomputed: bool,
    /// Length of the schedule, in swap attempts.
    pub schedule_attempts: u64,
    /// The attempt at which the energy is next recomputed in full.
    pub next_recompute: u64,
    /// Relative drift of the running energy found by the last full recompute.
    pub drift: f64,
    /// The highest running energy since the last full evaluation (see [`COLLAPSE`]).
    pub peak_since_full: f64,
    /// Whether no sampled swap changes the energy (steps then return at once).
    pub degenerate: bool,
    /// Scratch row of kernel weights for the two-pass ΔE.
    pub scratch: Vec<f32>,
    /// Scratch rows of sample terms.
    pub terms: TermBuffers,
    /// The value-space index of value moves (`None` when they are off).
    pub values: Option<ValueIndex>,
    /// The low-pass field of steered value moves (`None` when they are off or unsteered).
    pub balance: Option<Balance>,
    /// The attempt at or after which the field is next recomputed.
    pub next_balance: u64,
}

impl State {
    /// The temperature at the current attempt.
    pub fn temperature(&self) -> f64 {
        temperature_at(
            self.attempts,
            self.schedule_attempts,
            self.start_temperature,
            &self.config.schedule,
        )
    }

    /// Swap attempts between two periodic full recomputes (each resets the running energy).
    pub fn recompute_interval(&self) -> u64 {
        (64 * self.mask.pixel_count() as u64).max(1 << 16)
    }

    /// Recomputes the energy from scratch, resets the running value and returns the relative
    /// drift (running − recomputed) / recomputed.
    pub fn recompute(&mut self) -> f64 {
        let fresh = self.model.energy(self.mask.dim());
        // Relative to the larger of the two, so that an energy annealed down to 0 (every term
        // underflowing) gives a finite drift, never 0/0 or x/0.
        let scale = fresh.max(self.energy.abs());
        self.drift = if scale > 0.0 {
            (self.energy - fresh) / scale
        } else {
            0.0
        };
        self.energy = fresh;
        self.peak_since_full = fresh;
        self.drift
    }
}

/// Recomputes the low-pass field of steered value moves when it is due (every
/// [`REFRESH_PER_PIXEL`] attempts per pixel; never when the moves are not steered).
#[inline(always)]
pub(crate) fn refresh_balance(state: &mut State) {
    if let Some(balance) = state.balance.as_mut() {
        if state.attempts >= state.next_balance {
            let planes = &state.model.planes;
            match state.model.tiling.as_ref() {
                // The rows on the tiled run's threads: the same field.
                Some(tiling) => tiling.install(|| balance.refresh_parallel(planes)),
                None => balance.refresh(planes),
            }
            state.next_balance =
                state.attempts + REFRESH_PER_PIXEL * state.mask.pixel_count() as u64;
        }
    }
}

/// Swaps the values of a and b in the mask, the model's planes and the value index.
#[inline(always)]
pub(crate) fn swap_values(state: &mut State, a: usize, b: usize) {
    state.model.planes.swap(a, b);
    state.mask.swap_pixels(a, b);
    if let Some(values) = state.values.as_mut() {
        values.swap(a, b);
    }
}

/// Swaps the values of every pair of `swaps`, in order, as [`swap_values`] does one by one; on a
/// tiled run the planes on one thread and the mask (and value index) on another.
pub(crate) fn swap_all(state: &mut State, swaps: &[(usize, usize)]) {
    let Some(tiling) = state.model.tiling.as_ref() else {
        for &(a, b) in swaps {
            swap_values(state, a, b);
        }
        return;
    };
    let (planes, mask, values) = (&mut state.model.planes, &mut state.mask, &mut state.values);
    tiling.install(|| {
        rayon::join(
            || swaps.iter().for_each(|&(a, b)| planes.swap(a, b)),
            || {
                for &(a, b) in swaps {
                    mask.swap_pixels(a, b);
                    if let Some(values) = values.as_mut() {
                        values.swap(a, b);
                    }
                }
            },
        )
    });
}

/// Makes the accepted swap a ↔ b of energy change `d`.
#[inline(always)]
pub(crate) fn apply_swap(state: &mut State, a: usize, b: usize, d: f64) {
    swap_values(state, a, b);
    state.energy += d;
    state.peak_since_full = state.peak_since_full.max(state.energy);
    if state.energy < COLLAPSE * state.peak_since_full {
        state.recompute();
    }
}
