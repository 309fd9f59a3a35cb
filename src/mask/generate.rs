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

/// A generation driven step by step: what [`generate`] runs for a spec without a budget, one
/// chunk at a time, so that the explorer and the CLI make the same mask from the same spec.
///
/// [`GenerateSpec::begin`] validates the spec and builds the start (the same seed derivation
/// as [`generate`]); baselines (white, void-and-cluster) are finished at once. Steps never run
/// past the schedule's end, and the annealer's result depends on the attempts made, not on how
/// they were cut into steps, so any chunk sizes give the mask [`generate`] gives.
#[derive(Clone, Debug)]
pub struct Generation {
    spec: GenerateSpec,
    body: Body,
}

#[derive(Clone, Debug)]
enum Body {
    Annealing(Box<Annealer>),
    Finished(Mask),
}

impl GenerateSpec {
    /// Validates the spec and builds its start: an annealer on the start mask, or the finished
    /// mask of a baseline method.
    pub fn begin(&self) -> Result<Generation> {
        crate::mask::sample_mask::check_shape(self.width, self.height, self.dim)?;
        self.params.validate()?;
        let body = match self.method {
            Method::White => {
                Body::Finished(Mask::white(self.width, self.height, self.dim, self.seed)?)
            }
            Method::VoidAndCluster => {
                if self.dim != 1 {
                    return Err(Error::invalid(
                        "dim",
                        self.dim,
                        "void-and-cluster makes d = 1 masks",
                    ));
                }
                Body::Finished(void_and_cluster(
                    self.width,
                    self.height,
                    self.vac_sigma,
                    self.seed,
                )?)
            }
            Method::Anneal => {
                let init_seed = derive_seed(self.seed, INIT_STREAM);
                let mask =
                    Mask::from_init(self.init, self.width, self.height, self.dim, init_seed)?;
                Body::Annealing(Box::new(Annealer::new(mask, self.anneal_config())?))
            }
        };
        Ok(Generation { spec: *self, body })
    }
}

impl Generation {
    /// The spec it was begun from.
    pub fn spec(&self) -> &GenerateSpec {
        &self.spec
    }

    /// The mask now.
    pub fn mask(&self) -> &Mask {
        match &self.body {
            Body::Annealing(a) => a.mask(),
            Body::Finished(m) => m,
        }
    }

    /// The annealer (`None` for baselines).
    pub fn annealer(&self) -> Option<&Annealer> {
        match &self.body {
            Body::Annealing(a) => Some(a),
            Body::Finished(_) => None,
        }
    }

    /// The annealer, to change its energy or schedule (such a run is no longer the spec's).
    pub fn annealer_mut(&mut self) -> Option<&mut Annealer> {
        match &mut self.body {
            Body::Annealing(a) => Some(a),
            Body::Finished(_) => None,
        }
    }

    /// Whether the schedule has ended (always, for baselines).
    pub fn is_finished(&self) -> bool {
        self.annealer().is_none_or(Annealer::converged)
    }

    /// Runs up to `chunk` swap attempts (at least 1), never past the schedule's end; returns
    /// at once, with zero attempts, when finished.
    pub fn step(&mut self, chunk: u64) -> StepStats {
        match &mut self.body {
            Body::Annealing(a) => {
                let left = a.schedule_attempts().saturating_sub(a.attempts());
                let n = if a.converged() {
                    0
                } else {
                    chunk.clamp(1, left.max(1))
                };
                a.step(Budget::Swaps(n))
            }
            Body::Finished(_) => StepStats {
                converged: true,
                progress: 1.0,
                ..StepStats::default()
            },
        }
    }

    /// Consumes the generation, returning its mask.
    pub fn into_mask(self) -> Mask {
        match self.body {
            Body::Annealing(a) => a.into_mask(),
            Body::Finished(m) => m,
        }
    }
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
    let mut generation = spec.begin()?;
    let n = spec.width * spec.height;
    let chunk = (4 * n as u64).max(1 << 15);
    let Some(annealer) = generation.annealer_mut() else {
        return Ok(Generated {
            mask: generation.into_mask(),
            stats: StepStats::default(),
            accepted: 0,
            seconds: start.elapsed().as_secs_f64(),
        });
    };
    let mut stats = annealer.step(Budget::Swaps(0));
    match spec.budget {
        None => {
            // Chunks end at the schedule's end (a whole chunk past it would be spent greedy:
            // 128 attempts per pixel instead of 8 for a 16×16 mask).
            while !stats.converged {
                stats = generation.step(chunk);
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
    let accepted = generation.annealer().map_or(0, Annealer::accepted);
    let mut annealer = match generation.body {
        Body::Annealing(a) => a,
        // Invariant: `annealer_mut` above returned Some.
        Body::Finished(mask) => {
            return Ok(Generated {
                mask,
                stats: StepStats::default(),
                accepted: 0,
                seconds: start.elapsed().as_secs_f64(),
            })
        }
    };
    annealer.recompute();
    let mut stats = annealer.step(Budget::Swaps(0));
    stats.elapsed_seconds = start.elapsed().as_secs_f64();
    Ok(Generated {
        seconds: stats.elapsed_seconds,
        accepted,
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
