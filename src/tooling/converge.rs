//! The benchmark convergence rule, so anyone can rerun it.
//!
//! The energy's scale is compressed (the best masks sit about 3.4% below a random arrangement
//! of the same values), so progress is judged by the *excess* over the best known energy: a
//! mask is converged when
//!
//! (E − E_best) ≤ 2% · (E_random − E_best)  and  LF ≤ 1.1 · LF_best,
//!
//! where E_best and LF_best (mean low-frequency power over the dimensions) come from a run 100×
//! longer with the same parameters, and E_random is the mean energy of random permutations of
//! the same values ([`random_energy`]). All energies are taken with the same evaluator (the
//! fast one at [`crate::mask::DEFAULT_TOLERANCE`], whose bound is far below these margins).

use crate::error::{Error, Result};
use crate::mask::{
    generate_with_progress, EnergyParams, FastEnergy, GenerateSpec, Mask, DEFAULT_TOLERANCE,
};
use crate::rng::{derive_seed, Rng};
use crate::spectrum::SpectrumAnalyzer;

/// How much longer than the run judged the reference run is.
pub const LONG_RUN_FACTOR: f64 = 100.0;

/// Largest excess over E_best, as a fraction of E_random − E_best, of a converged mask.
pub const EXCESS_FRACTION: f64 = 0.02;
/// Largest low-frequency power of a converged mask, relative to the long run's.
pub const LF_RATIO: f64 = 1.10;

/// Reference figures of one size, d and parameter set.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ConvergenceReference {
    /// Energy of the 100× longer run.
    pub e_best: f64,
    /// Mean energy of random permutations of the values.
    pub e_random: f64,
    /// Mean low-frequency power (over the dimensions) of the 100× longer run.
    pub lf_best: f64,
}

impl ConvergenceReference {
    /// (E − E_best) / (E_random − E_best): 1 for a random arrangement, 0 for the best run.
    pub fn excess(&self, energy: f64) -> f64 {
        (energy - self.e_best) / (self.e_random - self.e_best)
    }

    /// Whether a mask of energy `energy` and mean low-frequency power `lf` is converged.
    pub fn is_converged(&self, energy: f64, lf: f64) -> bool {
        self.excess(energy) <= EXCESS_FRACTION && lf <= LF_RATIO * self.lf_best
    }
}

/// The two figures the rule looks at.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MaskFigures {
    /// E (fast evaluator at [`DEFAULT_TOLERANCE`]).
    pub energy: f64,
    /// Mean low-frequency power over the dimensions (white noise ≈ 1).
    pub low_frequency_power: f64,
}

/// The energy and mean low-frequency power of `mask`.
pub fn mask_figures(mask: &Mask, params: &EnergyParams) -> Result<MaskFigures> {
    let energy = crate::mask::energy_fast(mask, params)?.value;
    let spectra = SpectrumAnalyzer::new().analyze(mask);
    let lf = spectra.low_frequency_powers().iter().sum::<f64>() / spectra.dims.len() as f64;
    Ok(MaskFigures {
        energy,
        low_frequency_power: lf,
    })
}

/// The reference figures for `spec` (an annealing spec without a budget): E_random over
/// `permutations` shuffles of the starting values, and E_best, LF_best from one run with the
/// schedule `factor` times longer (use [`LONG_RUN_FACTOR`]). Slow by design.
pub fn measure_reference(
    spec: &GenerateSpec,
    factor: f64,
    permutations: usize,
) -> Result<ConvergenceReference> {
    crate::error::check_positive("factor", factor)?;
    let start = Mask::from_init(spec.init, spec.width, spec.height, spec.dim, spec.seed)?;
    let e_random = random_energy(
        &start,
        &spec.params,
        permutations,
        derive_seed(spec.seed, 0xE4A),
    )?;
    let schedule = spec
        .schedule
        .with_swaps_per_pixel(spec.schedule.swaps_per_pixel() * factor);
    let long = GenerateSpec {
        schedule,
        budget: None,
        ..*spec
    };
    let best = mask_figures(&generate_with_progress(&long, |_| {})?.mask, &spec.params)?;
    Ok(ConvergenceReference {
        e_best: best.energy,
        e_random,
        lf_best: best.low_frequency_power,
    })
}

/// The mean energy of `count` uniformly random permutations of `mask`'s pixel values (the
/// same values, so the same histogram), each drawn from `seed`: E_random of the rule.
pub fn random_energy(mask: &Mask, params: &EnergyParams, count: usize, seed: u64) -> Result<f64> {
    if count == 0 {
        return Err(Error::invalid("count", count, "must be at least 1"));
    }
    let evaluator = FastEnergy::new(
        mask.width(),
        mask.height(),
        mask.dim(),
        params,
        DEFAULT_TOLERANCE,
    )?;
    let mut rng = Rng::new(seed);
    let mut total = 0.0;
    let mut shuffled = mask.clone();
    for _ in 0..count {
        let n = shuffled.pixel_count();
        for i in (1..n).rev() {
            let j = rng.index(i + 1);
            shuffled.swap_pixels(i, j);
        }
        total += evaluator.evaluate(&shuffled)?.value;
    }
    Ok(total / count as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_needs_both_the_energy_and_the_spectrum() {
        let r = ConvergenceReference {
            e_best: 96.6,
            e_random: 100.0,
            lf_best: 0.01,
        };
        assert!((r.excess(100.0) - 1.0).abs() < 1e-12 && r.excess(96.6).abs() < 1e-12);
        assert!(r.is_converged(96.66, 0.0105));
        assert!(!r.is_converged(96.7, 0.0105), "excess 2.9%");
        assert!(!r.is_converged(96.66, 0.0115), "spectrum 15% above");
    }

    #[test]
    fn random_energy_of_white_noise_is_close_to_its_own_energy() {
        // A white mask is itself a random arrangement: its energy is one draw of E_random.
        // Over 64x64 pixels the spread of that draw is ~0.1% (sums of ~10^5 weakly dependent
        // terms), so 1% cannot fail by chance and still catches a wrong mean.
        let m = Mask::white(64, 64, 2, 8).unwrap();
        let p = EnergyParams::default();
        let own = crate::mask::energy_fast(&m, &p).unwrap().value;
        let mean = random_energy(&m, &p, 4, 1).unwrap();
        assert!((mean / own - 1.0).abs() < 0.01, "{mean} vs {own}");
    }
}
