//! The one annealing rule of the crate: the Metropolis acceptance test and the geometric
//! cooling schedule. The mask annealer (2-D and volumes), the key optimiser and the oracle's
//! key arrangement all accept and cool by these functions, so a change to the rule is made
//! once and changes all three alike.

use crate::rng::Rng;

/// The temperature is held for blocks of this many attempts (so it depends only on the attempt
/// index, not on how the work is split into steps).
pub(crate) const TEMPERATURE_BLOCK: u64 = 1024;

/// Beyond this ΔE/T the acceptance probability exp(−ΔE/T) < 2⁻⁵³ is below the resolution of
/// the uniform draw it is compared with: such swaps are rejected without drawing (or `exp`).
pub(crate) const METROPOLIS_CUTOFF: f64 = 37.0;

/// The Metropolis test of an uphill ΔE = `d` > 0 at temperature `t` > 0. Swaps with
/// d/t > [`METROPOLIS_CUTOFF`] are rejected without a draw (exp(−37) ≈ 8.5e-17 < 2⁻⁵³, the
/// smallest non-zero draw), which saves a draw and an `exp` for most attempts once cold.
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

/// T at attempt `t` of `total`: geometric from `t0` down to `end_ratio`·`t0` over the
/// schedule, held per [`TEMPERATURE_BLOCK`]; 0 at and after the end (greedy), and for t0 ≤ 0.
#[inline]
pub(crate) fn geometric_temperature(t: u64, total: u64, t0: f64, end_ratio: f64) -> f64 {
    if t >= total || t0 <= 0.0 {
        return 0.0;
    }
    let block = t - t % TEMPERATURE_BLOCK;
    t0 * end_ratio.powf(block as f64 / total as f64)
}

/// The start temperature at which an uphill swap of the mean sampled uphill ΔE
/// (`uphill_sum` / `uphill_count`) is accepted with probability `start_acceptance`; 0 when
/// none was sampled.
pub(crate) fn start_temperature(uphill_sum: f64, uphill_count: u64, start_acceptance: f64) -> f64 {
    if uphill_count == 0 {
        return 0.0;
    }
    (uphill_sum / uphill_count as f64) / (1.0 / start_acceptance).ln()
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

    #[test]
    fn the_schedule_cools_geometrically_in_blocks_and_ends_greedy() {
        let total = 10 * TEMPERATURE_BLOCK;
        assert_eq!(geometric_temperature(0, total, 2.0, 1e-3), 2.0);
        assert_eq!(
            geometric_temperature(TEMPERATURE_BLOCK - 1, total, 2.0, 1e-3),
            2.0
        );
        let half = geometric_temperature(total / 2, total, 2.0, 1e-3);
        assert!((half - 2.0 * 1e-3f64.sqrt()).abs() < 1e-12, "{half}");
        assert_eq!(geometric_temperature(total, total, 2.0, 1e-3), 0.0);
        assert_eq!(geometric_temperature(0, total, 0.0, 1e-3), 0.0);
        // exp(−ΔE/T₀) = acceptance at the mean uphill ΔE.
        let t0 = start_temperature(6.0, 3, 0.02);
        assert!(((-2.0 / t0).exp() - 0.02).abs() < 1e-12);
        assert_eq!(start_temperature(1.0, 0, 0.02), 0.0);
    }
}
