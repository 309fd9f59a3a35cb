//! One case of the sweep and its checks.

use std::time::Instant;

use crate::error::Error;
use crate::mask::{
    energy_exact, energy_fast, AnnealConfig, Annealer, Budget, EnergyEstimate, EnergyParams,
    FastEnergy, ImageKernel, Init, Mask, Proposal, Schedule, ValueMoves, DEFAULT_ANNEAL_TOLERANCE,
};

/// Largest relative difference allowed between the running energy (a sum of ΔE's) and a full
/// recompute of the same truncated energy.
pub const DRIFT_LIMIT: f64 = 1e-9;

/// Seed of every case's start mask and anneal.
const SEED: u64 = 0x5EED;

/// One set of parameters to check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Case {
    /// Which part of the sweep the case belongs to (a short label).
    pub group: &'static str,
    /// Mask width.
    pub width: usize,
    /// Mask height.
    pub height: usize,
    /// Sample dimension d.
    pub dim: usize,
    /// The energy.
    pub params: EnergyParams,
    /// The start mask.
    pub init: Init,
    /// Swap attempts wanted; fewer are made where the per-case work limit says so.
    pub swaps: u64,
    /// Most kernel-term evaluations (padded lanes of the window rows) the swaps of this case
    /// may cost.
    pub work_limit: u64,
    /// Largest pixel count for which the O(N²) exact energy is computed.
    pub exact_limit: usize,
}

/// How a case ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Every check passed.
    Pass,
    /// The library refused the parameters with this error (a specific, expected rejection).
    Rejected(String),
    /// The annealer reports the energy degenerate (no swap changes it), with its reason.
    Degenerate(String),
    /// A check failed: what failed, in words. This is a bug.
    Fail(Vec<String>),
}

/// What one case measured. Fields are `None` where the check could not run (rejected earlier,
/// or not affordable).
#[derive(Clone, Debug)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// Exact O(N²) energy, for masks up to the exact limit.
    pub exact: Option<f64>,
    /// Fast (truncated) energy at the default tolerance, with its bounds.
    pub fast: Option<EnergyEstimate>,
    /// Whether the exact energy lies in the fast energy's interval.
    pub fast_in_bound: Option<bool>,
    /// Swap attempts made.
    pub swaps: u64,
    /// Swaps accepted.
    pub accepted: u64,
    /// (running − recomputed) / (largest energy of the run) after the swaps, the running
    /// energy continued across the annealer's periodic resets.
    pub drift: Option<f64>,
    /// Whether the final mask holds the same multiset of values as its start.
    pub permutation: Option<bool>,
    /// The annealer's calibrated start temperature.
    pub start_temperature: Option<f64>,
    /// How it ended.
    pub outcome: Outcome,
    /// Wall time of the case, seconds.
    pub seconds: f64,
}

impl Case {
    /// `width×height` (e.g. `3x5`).
    pub fn size(&self) -> String {
        format!("{}x{}", self.width, self.height)
    }

    /// The annealer configuration of the drift check: local partners, a constant temperature
    /// at which an average uphill swap is accepted half the time, so that many swaps are
    /// accepted and the running energy takes many updates.
    pub fn anneal_config(&self) -> AnnealConfig {
        AnnealConfig {
            params: self.params,
            proposal: Proposal::Local { radius: 3 },
            value_moves: ValueMoves::default(),
            schedule: Schedule::Geometric {
                swaps_per_pixel: 1e9,
                start_acceptance: 0.5,
                end_ratio: 1.0,
            },
            seed: SEED,
            tolerance: DEFAULT_ANNEAL_TOLERANCE,
            threads: 1,
        }
    }
}

fn sorted_values(mask: &Mask) -> Vec<f32> {
    let mut v = mask.values().to_vec();
    v.sort_by(f32::total_cmp);
    v
}

fn is_rejection(e: &Error) -> Outcome {
    match e {
        Error::Degenerate(m) => Outcome::Degenerate(format!("degenerate energy: {m}")),
        other => Outcome::Rejected(other.to_string()),
    }
}

/// Runs every check of `case`.
pub fn run_case(case: &Case) -> CaseResult {
    let start = Instant::now();
    let mut result = CaseResult {
        case: *case,
        exact: None,
        fast: None,
        fast_in_bound: None,
        swaps: 0,
        accepted: 0,
        drift: None,
        permutation: None,
        start_temperature: None,
        outcome: Outcome::Pass,
        seconds: 0.0,
    };
    result.outcome = checks(case, &mut result);
    result.seconds = start.elapsed().as_secs_f64();
    result
}

fn checks(case: &Case, r: &mut CaseResult) -> Outcome {
    let mut failures = Vec::new();
    let mask = match Mask::from_init(case.init, case.width, case.height, case.dim, SEED) {
        Ok(m) => m,
        Err(e) => return is_rejection(&e),
    };
    if let Err(e) = case.params.validate() {
        return is_rejection(&e);
    }
    if mask.pixel_count() <= case.exact_limit {
        let e = energy_exact(&mask, &case.params);
        if !(e.is_finite() && e >= 0.0) {
            failures.push(format!("exact energy {e} is not finite and ≥ 0"));
        }
        r.exact = Some(e);
    }
    match energy_fast(&mask, &case.params) {
        Ok(est) => {
            let finite = [est.value, est.neglected_bound, est.rounding_bound]
                .iter()
                .all(|v| v.is_finite() && *v >= 0.0);
            if !finite {
                failures.push(format!(
                    "fast energy or its bounds not finite and ≥ 0: {est:?}"
                ));
            }
            if let Some(exact) = r.exact {
                let (lo, hi) = est.interval();
                let inside = lo <= exact && exact <= hi;
                if !inside {
                    failures.push(format!(
                        "exact {exact:e} outside the fast bound [{lo:e}, {hi:e}]"
                    ));
                }
                r.fast_in_bound = Some(inside);
            }
            r.fast = Some(est);
        }
        Err(e) => return is_rejection(&e),
    }
    let config = case.anneal_config();
    let mut annealer = match Annealer::new(mask.clone(), config) {
        Ok(a) => a,
        Err(e) => return failed_or(failures, is_rejection(&e)),
    };
    let t0 = annealer.start_temperature();
    r.start_temperature = Some(t0);
    let first = annealer.step(Budget::Swaps(0));
    if first.degenerate {
        let why = annealer
            .degenerate_reason()
            .unwrap_or_else(|| "flagged degenerate without a reason".to_string());
        if first.swaps_tried != 0 {
            failures.push("a degenerate annealer still made swap attempts".to_string());
        }
        return failed_or(failures, Outcome::Degenerate(why));
    }
    if !(t0.is_finite() && t0 > 0.0) {
        failures.push(format!("calibrated temperature {t0} is not finite and > 0"));
    }
    drift_check(case, &mask, &mut annealer, r, &mut failures);
    failed_or(failures, Outcome::Pass)
}

fn failed_or(failures: Vec<String>, otherwise: Outcome) -> Outcome {
    if failures.is_empty() {
        otherwise
    } else {
        Outcome::Fail(failures)
    }
}

/// Makes the swaps and compares the running energy, never reset, with a recompute.
///
/// The annealer resets its running energy to a full recompute every
/// [`Annealer::recompute_interval`] attempts. To measure the drift of one long sum of ΔE's,
/// the swaps are made in chunks that end on those resets, and the running sum is continued
/// across each reset with the change the annealer made after it: the running value R is
/// `E₀ + Σ_chunks (energy at the chunk's end − energy the chunk started from)`, where a chunk
/// that starts with a reset starts from a full evaluation of the same mask with the same
/// kernel (what the reset computes).
fn drift_check(
    case: &Case,
    start: &Mask,
    annealer: &mut Annealer,
    r: &mut CaseResult,
    failures: &mut Vec<String>,
) {
    let config = annealer.config().params;
    let (w, h, d) = (start.width(), start.height(), start.dim());
    let evaluator = match FastEnergy::new(w, h, d, &config, annealer.config().tolerance) {
        Ok(e) => e,
        Err(e) => {
            failures.push(format!("the annealer's own kernel is refused: {e}"));
            return;
        }
    };
    let evaluate = |m: &Mask| evaluator.evaluate(m).map(|e| e.value).unwrap_or(f64::NAN);
    // Work per attempt: the padded rows of the two windows of a swap (at most; a local
    // partner's union window is a little smaller).
    let per_swap = ImageKernel::new(w, h, config.sigma_image, annealer.config().tolerance)
        .map(|k| 2 * k.rows.iter().map(|row| row.len as u64).sum::<u64>() + 1)
        .unwrap_or(1);
    let swaps = case.swaps.min((case.work_limit / per_swap).max(1000));
    let interval = annealer.recompute_interval();
    let mut running = annealer.energy();
    let mut done = 0u64;
    let mut lowest = running;
    let mut peak = running;
    while done < swaps {
        let chunk = (interval - done % interval).min(swaps - done);
        let from = if done > 0 && done.is_multiple_of(interval) {
            evaluate(annealer.mask())
        } else {
            annealer.energy()
        };
        let stats = annealer.step(Budget::Swaps(chunk));
        r.accepted += stats.swaps_accepted;
        if !(stats.energy.is_finite() && stats.temperature.is_finite() && stats.drift.is_finite()) {
            failures.push(format!("non-finite step statistics: {stats:?}"));
        }
        lowest = lowest.min(stats.energy);
        peak = peak.max(stats.energy);
        running += annealer.energy() - from;
        done += chunk;
    }
    r.swaps = done;
    let fresh = evaluate(annealer.mask());
    // Relative to the largest energy of the run: a sum's rounding is relative to its largest
    // partial sums. This is the final energy unless annealing lowered E by orders of magnitude
    // (tiny σ_s), where the annealer's own recompute on collapse keeps its running value exact.
    let scale = fresh.max(running.abs()).max(peak);
    let drift = if scale > 0.0 {
        (running - fresh) / scale
    } else {
        0.0
    };
    r.drift = Some(drift);
    if drift.is_nan() || drift.abs() > DRIFT_LIMIT {
        failures.push(format!(
            "running energy {running:e} vs recomputed {fresh:e}: drift {drift:e}"
        ));
    }
    if !(fresh.is_finite() && fresh >= 0.0) {
        failures.push(format!("recomputed energy {fresh} is not finite and ≥ 0"));
    }
    if lowest < 0.0 {
        failures.push(format!("the running energy went negative ({lowest:e})"));
    }
    let kept = sorted_values(annealer.mask()) == sorted_values(start);
    if !kept {
        failures.push("the mask is no longer a permutation of its start".to_string());
    }
    r.permutation = Some(kept);
}
