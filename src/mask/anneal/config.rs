//! What the annealer is asked to do: proposals, cooling schedule, budgets, and what it reports.

use crate::error::{check_positive, Error, Result};
use crate::mask::anneal::value_moves::ValueMoves;
use crate::mask::energy::kernel::DEFAULT_ANNEAL_TOLERANCE;
use crate::mask::energy::params::EnergyParams;

/// Most worker threads an annealer may use.
pub const MAX_THREADS: usize = 64;

/// Largest partner radius of local proposals.
pub const MAX_LOCAL_RADIUS: usize = 16;

/// The default partner radius of local proposals: the 8 neighbours. With value moves carrying
/// values across the mask, the local swaps only need to settle neighbours, and radius 1 ends
/// lower than 2 or 3 with cheaper attempts (smaller union windows; docs/notes/schedule.md,
/// "Local radius").
pub const DEFAULT_LOCAL_RADIUS: usize = 1;

/// How swap partners are chosen. The first pixel is uniform over the mask in both cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Proposal {
    /// The partner is any other pixel, uniformly (the paper).
    Global,
    /// The partner is at an offset (ox, oy) ≠ 0 with |ox|, |oy| ≤ `radius`, uniformly. Far
    /// swaps are almost always rejected late in the anneal; local ones are not, so this
    /// converges much faster (the default, radius [`DEFAULT_LOCAL_RADIUS`]).
    Local {
        /// Largest |ox| and |oy| of the partner offset (1..=16).
        radius: usize,
    },
}

impl Default for Proposal {
    fn default() -> Self {
        Proposal::Local {
            radius: DEFAULT_LOCAL_RADIUS,
        }
    }
}

/// The temperature over the course of an anneal of `swaps_per_pixel × N` swap attempts.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Schedule {
    /// Metropolis acceptance with geometric cooling: the start temperature T₀ is set so that an
    /// average uphill swap (mean of positive ΔE over sampled proposals) is accepted with
    /// probability `start_acceptance`; T falls geometrically to `end_ratio · T₀` at the end of
    /// the schedule, after which the annealer is greedy.
    Geometric {
        /// Length of the schedule in swap attempts per pixel.
        swaps_per_pixel: f64,
        /// Acceptance probability of an average uphill swap at the start (0 < p < 1).
        start_acceptance: f64,
        /// Final temperature over start temperature (0 < r ≤ 1).
        end_ratio: f64,
    },
    /// Only swaps that lower the energy are accepted (T = 0); the schedule's length is
    /// `swaps_per_pixel × N` attempts.
    Greedy {
        /// Length of the schedule in swap attempts per pixel.
        swaps_per_pixel: f64,
    },
}

/// The default: 64 attempts per pixel (sized for the explorer), from an acceptance of 0.02 down
/// to 3e-4 of the start temperature. Value moves are accepted far more often than local swaps,
/// so a cool start pays: it ends lower, with less low-frequency power, than a hotter one
/// (docs/notes/schedule.md, "Schedule: a cool start").
impl Default for Schedule {
    fn default() -> Self {
        Schedule::Geometric {
            swaps_per_pixel: 64.0,
            start_acceptance: 0.02,
            end_ratio: 3e-4,
        }
    }
}

impl Schedule {
    /// Length of the schedule in swap attempts per pixel.
    pub fn swaps_per_pixel(&self) -> f64 {
        match *self {
            Schedule::Geometric {
                swaps_per_pixel, ..
            }
            | Schedule::Greedy { swaps_per_pixel } => swaps_per_pixel,
        }
    }

    /// The same schedule with its length set to `spp` swap attempts per pixel.
    pub fn with_swaps_per_pixel(self, spp: f64) -> Self {
        match self {
            Schedule::Geometric {
                start_acceptance,
                end_ratio,
                ..
            } => Schedule::Geometric {
                swaps_per_pixel: spp,
                start_acceptance,
                end_ratio,
            },
            Schedule::Greedy { .. } => Schedule::Greedy {
                swaps_per_pixel: spp,
            },
        }
    }

    /// Checks the numbers, naming a bad one.
    pub fn validate(&self) -> Result<()> {
        let spp = self.swaps_per_pixel();
        check_positive("swaps_per_pixel", spp)?;
        if spp > 1e9 {
            return Err(Error::invalid(
                "swaps_per_pixel",
                spp,
                "must be at most 1e9",
            ));
        }
        if let Schedule::Geometric {
            start_acceptance,
            end_ratio,
            ..
        } = *self
        {
            if !(start_acceptance > 0.0 && start_acceptance < 1.0) {
                return Err(Error::invalid(
                    "start_acceptance",
                    start_acceptance,
                    "must be between 0 and 1 (exclusive)",
                ));
            }
            if !(end_ratio > 0.0 && end_ratio <= 1.0) {
                return Err(Error::invalid("end_ratio", end_ratio, "must be in (0, 1]"));
            }
        }
        Ok(())
    }
}

/// Everything that decides an anneal: with the same starting mask and config the result is
/// the same, bit for bit, whenever the budgets are given in swaps.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct AnnealConfig {
    /// The energy minimised.
    pub params: EnergyParams,
    /// How swap partners are chosen.
    pub proposal: Proposal,
    /// Partners drawn in value space, mixed with the proposals.
    pub value_moves: ValueMoves,
    /// The temperature schedule.
    pub schedule: Schedule,
    /// Seed of every random choice of the anneal.
    pub seed: u64,
    /// Image-kernel terms below this are dropped from the annealed energy (see
    /// [`crate::mask::ImageKernel`]).
    pub tolerance: f64,
    /// Worker threads: 1 runs the plain sequential anneal; more run local swaps in
    /// non-overlapping tiles and value moves in non-overlapping strips in parallel (local
    /// proposals only), with results that do not depend on the thread count (≥ 2).
    pub threads: usize,
}

impl Default for AnnealConfig {
    fn default() -> Self {
        AnnealConfig {
            params: EnergyParams::default(),
            proposal: Proposal::default(),
            value_moves: ValueMoves::default(),
            schedule: Schedule::default(),
            seed: 1,
            tolerance: DEFAULT_ANNEAL_TOLERANCE,
            threads: 1,
        }
    }
}

impl AnnealConfig {
    /// Checks every field, naming a bad value.
    pub fn validate(&self) -> Result<()> {
        self.params.validate()?;
        self.schedule.validate()?;
        self.value_moves.validate()?;
        if let Proposal::Local { radius } = self.proposal {
            if !(1..=MAX_LOCAL_RADIUS).contains(&radius) {
                return Err(Error::invalid(
                    "radius",
                    radius,
                    format!("must be between 1 and {MAX_LOCAL_RADIUS}"),
                ));
            }
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(Error::invalid(
                "tolerance",
                self.tolerance,
                "must be between 0 and 1 (exclusive)",
            ));
        }
        if !(1..=MAX_THREADS).contains(&self.threads) {
            return Err(Error::invalid(
                "threads",
                self.threads,
                format!("must be between 1 and {MAX_THREADS}"),
            ));
        }
        Ok(())
    }
}

/// How much work one [`crate::mask::Annealer::step`] does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    /// This many swap attempts (deterministic).
    Swaps(u64),
    /// Swap attempts until this many seconds have passed (checked every 128 attempts; not
    /// deterministic). A negative or non-finite value does nothing.
    Seconds(f64),
}

/// What one step did, and where the anneal stands.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepStats {
    /// Swap attempts in this step.
    pub swaps_tried: u64,
    /// Swaps accepted in this step.
    pub swaps_accepted: u64,
    /// Swap attempts since the start of the anneal.
    pub total_swaps: u64,
    /// The running energy (the annealed, truncated energy) after the step.
    pub energy: f64,
    /// Wall time of the step.
    pub elapsed_seconds: f64,
    /// The temperature at the end of the step (0 when greedy).
    pub temperature: f64,
    /// Relative difference (running − recomputed) / recomputed at the last periodic full
    /// recompute; 0 before the first.
    pub drift: f64,
    /// The schedule is complete (the documented convergence rule of
    /// [`crate::mask::generate`]); later steps are greedy.
    pub converged: bool,
    /// No sampled swap changes the energy (e.g. σ_s so small that every sample term
    /// underflows): nothing can be optimised, so steps return at once.
    pub degenerate: bool,
    /// Fraction of the schedule done, in [0, 1].
    pub progress: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn with_swaps_per_pixel_changes_only_the_length() {
        let g = Schedule::Geometric {
            swaps_per_pixel: 256.0,
            start_acceptance: 0.05,
            end_ratio: 1e-2,
        };
        assert_eq!(
            g.with_swaps_per_pixel(1024.0),
            Schedule::Geometric {
                swaps_per_pixel: 1024.0,
                start_acceptance: 0.05,
                end_ratio: 1e-2,
            }
        );
        let greedy = Schedule::Greedy {
            swaps_per_pixel: 8.0,
        };
        assert_eq!(
            greedy.with_swaps_per_pixel(32.0),
            Schedule::Greedy {
                swaps_per_pixel: 32.0
            }
        );
    }
}
