//! One call from a description to a finished mask: the annealer run to the end of its
//! schedule, or a baseline.
//!
//! **Stopping rule** (no budget given): the schedule (by default
//! [`crate::mask::Schedule::default`], geometric cooling over 64 swap attempts per pixel with
//! local partners and [`crate::mask::ValueMoves`]) runs to its end, then the energy is
//! recomputed. The default is sized for the explorer; BENCHMARKS.md measures it against the
//! benchmark criterion of `tooling::converge`; at d = 1 [`crate::mask::Init::Ordered`] with
//! greedy swaps meets the criterion in a few hundredths of a second.

use std::time::Instant;

use crate::error::{Error, Result};
use crate::mask::anneal::{
    AnnealConfig, Annealer, Budget, Proposal, Schedule, StepStats, ValueMoves,
};
use crate::mask::energy::kernel::DEFAULT_ANNEAL_TOLERANCE;
use crate::mask::energy::params::EnergyParams;
use crate::mask::sample_mask::Mask;
use crate::mask::starts::{void_and_cluster, Init, DEFAULT_VAC_SIGMA};
use crate::rng::derive_seed;

/// Stream of the starting mask's random choices.
const INIT_STREAM: u64 = 0x1417;

/// How a mask is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Method {
    /// Simulated annealing of the paper's energy (any d).
    #[default]
    Anneal,
    /// Ulichney's void-and-cluster (d = 1 only).
    VoidAndCluster,
    /// Independent uniform values.
    White,
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Method::Anneal => "anneal",
            Method::VoidAndCluster => "void-and-cluster",
            Method::White => "white",
        })
    }
}

/// A full description of a mask to make.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct GenerateSpec {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Sample dimension d.
    pub dim: usize,
    /// How the mask is made.
    pub method: Method,
    /// The energy annealed.
    pub params: EnergyParams,
    /// Seed of every random choice.
    pub seed: u64,
    /// The annealer's starting mask.
    pub init: Init,
    /// The annealer's partner choice.
    pub proposal: Proposal,
    /// The annealer's value moves.
    pub value_moves: ValueMoves,
    /// The annealer's schedule; its length is replaced by the budget when one is given.
    pub schedule: Schedule,
    /// Work to do: `None` runs the schedule to its end (the stopping rule).
    #[serde(skip)]
    pub budget: Option<Budget>,
    /// σ of void-and-cluster's filter.
    pub vac_sigma: f64,
    /// The annealer's kernel truncation tolerance.
    pub tolerance: f64,
    /// The annealer's worker threads.
    pub threads: usize,
}

impl Default for GenerateSpec {
    fn default() -> Self {
        GenerateSpec {
            width: 64,
            height: 64,
            dim: 2,
            method: Method::Anneal,
            params: EnergyParams::default(),
            seed: 1,
            init: Init::default(),
            proposal: Proposal::default(),
            value_moves: ValueMoves::default(),
            schedule: Schedule::default(),
            budget: None,
            vac_sigma: DEFAULT_VAC_SIGMA,
            tolerance: DEFAULT_ANNEAL_TOLERANCE,
            threads: 1,
        }
    }
}

impl GenerateSpec {
    /// The annealer configuration this spec describes.
    pub fn anneal_config(&self) -> AnnealConfig {
        AnnealConfig {
            params: self.params,
            proposal: self.proposal,
            value_moves: self.value_moves,
            schedule: self.schedule,
            seed: self.seed,
            tolerance: self.tolerance,
            threads: self.threads,
        }
    }
}

/// A finished mask and how it was made.
#[derive(Clone, Debug)]
pub struct Generated {
    /// The mask.
    pub mask: Mask,
    /// The annealer's last statistics (for baselines: zero swaps, energy 0 unless annealed).
    pub stats: StepStats,
    /// Swaps accepted in all (0 for baselines).
    pub accepted: u64,
    /// Wall time, seconds.
    pub seconds: f64,
}

/// Makes the mask `spec` describes (see the module's stopping rule).
pub fn generate(spec: &GenerateSpec) -> Result<Mask> {
    generate_with_progress(spec, |_| {}).map(|g| g.mask)
}

/// As [`generate`], calling `progress` after every chunk of annealing (a few per second).
pub fn generate_with_progress(
    spec: &GenerateSpec,
    mut progress: impl FnMut(&StepStats),
) -> Result<Generated> {
    let start = Instant::now();
    crate::mask::sample_mask::check_shape(spec.width, spec.height, spec.dim)?;
    spec.params.validate()?;
    let baseline = |mask: Mask| Generated {
        mask,
        stats: StepStats::default(),
        accepted: 0,
        seconds: start.elapsed().as_secs_f64(),
    };
    match spec.method {
        Method::White => {
            return Ok(baseline(Mask::white(
                spec.width,
                spec.height,
                spec.dim,
                spec.seed,
            )?))
        }
        Method::VoidAndCluster => {
            if spec.dim != 1 {
                return Err(Error::invalid(
                    "dim",
                    spec.dim,
                    "void-and-cluster makes d = 1 masks",
                ));
            }
            return Ok(baseline(void_and_cluster(
                spec.width,
                spec.height,
                spec.vac_sigma,
                spec.seed,
            )?));
        }
        Method::Anneal => {}
    }
    let init_seed = derive_seed(spec.seed, INIT_STREAM);
    let mask = Mask::from_init(spec.init, spec.width, spec.height, spec.dim, init_seed)?;
    let mut annealer = Annealer::new(mask, spec.anneal_config())?;
    let n = spec.width * spec.height;
    let chunk = (4 * n as u64).max(1 << 15);
    let mut stats = annealer.step(Budget::Swaps(0));
    match spec.budget {
        None => {
            // Chunks end at the schedule's end (a whole chunk past it would be spent greedy:
            // 128 attempts per pixel instead of 8 for a 16×16 mask).
            while !stats.converged {
                let left = annealer
                    .schedule_attempts()
                    .saturating_sub(annealer.attempts());
                stats = annealer.step(Budget::Swaps(chunk.min(left.max(1))));
                progress(&stats);
            }
        }
        Some(Budget::Swaps(total)) => {
            annealer.set_schedule_attempts(total);
            while annealer.attempts() < total && !stats.degenerate {
                stats = annealer.step(Budget::Swaps(chunk.min(total - annealer.attempts())));
                progress(&stats);
            }
        }
        Some(Budget::Seconds(seconds)) => {
            if !(seconds.is_finite() && seconds > 0.0) {
                return Err(Error::invalid(
                    "seconds",
                    seconds,
                    "must be a positive number",
                ));
            }
            // Measure the speed on a first chunk, then fit the schedule to the time left.
            let first = (n as u64).max(4096);
            stats = annealer.step(Budget::Swaps(first));
            progress(&stats);
            let rate = first as f64 / stats.elapsed_seconds.max(1e-9);
            let fitted = (rate * seconds) as u64;
            annealer.set_schedule_attempts(fitted.max(annealer.attempts() + 1));
            while !stats.converged && !stats.degenerate && start.elapsed().as_secs_f64() < seconds {
                let left = seconds - start.elapsed().as_secs_f64();
                stats = annealer.step(Budget::Seconds(left.min(0.25)));
                progress(&stats);
            }
        }
    }
    annealer.recompute();
    let mut stats = annealer.step(Budget::Swaps(0));
    stats.elapsed_seconds = start.elapsed().as_secs_f64();
    Ok(Generated {
        seconds: stats.elapsed_seconds,
        accepted: annealer.accepted(),
        stats,
        mask: annealer.into_mask(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_without_budget_ends_with_its_schedule() {
        // 16×16 at 8 attempts per pixel: 2048 attempts, far less than one progress chunk.
        let length = 8.0;
        for greedy in [false, true] {
            let spec = GenerateSpec {
                width: 16,
                height: 16,
                threads: 1,
                schedule: if greedy {
                    Schedule::Greedy {
                        swaps_per_pixel: length,
                    }
                } else {
                    Schedule::default().with_swaps_per_pixel(length)
                },
                ..GenerateSpec::default()
            };
            let g = generate_with_progress(&spec, |_| {}).unwrap();
            assert_eq!(g.stats.total_swaps, length as u64 * 256, "greedy {greedy}");
            assert!(g.stats.converged);
        }
    }
}
