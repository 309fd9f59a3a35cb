//! The mask annealer's view of the crate's annealing rule (`crate::metropolis`): the
//! schedule's length and temperature from its `Schedule`.

use crate::mask::anneal::config::Schedule;
use crate::metropolis::geometric_temperature;

pub(crate) use crate::metropolis::{accepts, TEMPERATURE_BLOCK};

/// The schedule's length in swap attempts for a mask of `pixels` pixels (at least 1).
pub(crate) fn schedule_length(schedule: &Schedule, pixels: usize) -> u64 {
    ((schedule.swaps_per_pixel() * pixels as f64).round() as u64).max(1)
}

/// T at attempt `t`: geometric from T₀ to end_ratio·T₀ over the schedule, held per block.
pub(crate) fn temperature_at(t: u64, total: u64, t0: f64, schedule: &Schedule) -> f64 {
    match *schedule {
        Schedule::Geometric { end_ratio, .. } => geometric_temperature(t, total, t0, end_ratio),
        _ => 0.0,
    }
}
