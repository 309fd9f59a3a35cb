//! The Metropolis rule and the cooling schedule's temperature.

use crate::mask::anneal::config::Schedule;
use crate::rng::Rng;

/// The temperature is held for blocks of this many attempts (so it depends only on the attempt
/// index, not on how the work is split into steps).
pub(crate) const TEMPERATURE_BLOCK: u64 = 1024;

/// Beyond this ΔE/T the acceptance probability exp(−ΔE/T) < 2⁻⁵³ is below the resolution of
/// the uniform draw it is compared with: such swaps are rejected without drawing (or `exp`).
pub(crate) const METROPOLIS_CUTOFF: f64 = 37.0;

/// The Metropolis test of an uphill ΔE = `d` > 0 at temperature `t` > 0. Swaps with
/// d/t > [`METROPOLIS_CUTOFF`] are rejected without a draw (exp(−37) ≈ 8.5e-17 < 2⁻⁵³, the
/// smallest non-zero draw), which saves a draw and an `exp` for most attempts once the mask is
/// cold.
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

/// The schedule's length in swap attempts for a mask of `pixels` pixels (at least 1).
pub(crate) fn schedule_length(schedule: &Schedule, pixels: usize) -> u64 {
    ((schedule.swaps_per_pixel() * pixels as f64).round() as u64).max(1)
}

/// T at attempt `t`: geometric from T₀ to end_ratio·T₀ over the schedule, held per block.
pub(crate) fn temperature_at(t: u64, total: u64, t0: f64, schedule: &Schedule) -> f64 {
    match *schedule {
        Schedule::Geometric { end_ratio, .. } if t < total && t0 > 0.0 => {
            let block = t - t % TEMPERATURE_BLOCK;
            t0 * end_ratio.powf(block as f64 / total as f64)
        }
        _ => 0.0,
    }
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
