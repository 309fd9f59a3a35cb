//! Masks annealed on the render's error (after Belcour & Heitz 2021): the paper's shape, one
//! pattern shared by every pixel and shifted per pixel by a mask value, with the mask's values
//! arranged by the error the shifted pattern makes rather than by the distance between values.
//!
//! The mask's values are the paper's stratified start (so the histogram is uniform and every
//! pixel's shift is uniformly distributed over seeds: each pixel's estimator is unbiased). Value
//! v shifts the [`Pattern`] P of N points; on T test integrands f_t ([`TestIntegrands`]) it
//! makes the error vector e_t(v) = (1/N) Σ_i f_t(P_i ⊕ v) − mean over the values. Swapping two
//! pixels' values minimises the key optimiser's energy
//!
//! ```text
//!     E = Σ_p Σ_q exp(−‖p − q‖² / σ_i²) ⟨e(p), e(q)⟩
//! ```
//!
//! with the same annealer (`error_anneal.rs`): the squared low-pass error over the test
//! integrands. A progressive mask spreads every power-of-two prefix of the pattern (and N) at
//! once, each weighing the same.

use serde::{Deserialize, Serialize};

use super::error_anneal::{ErrorAnnealer, LANES};
use super::integrands::TestIntegrands;
use super::key_spec::KeySpec;
use super::offsets::shifted_sample;
use super::optimise::{prefix_errors, INTEGRAND_STREAM};
use super::pattern::{Pattern, PatternKind};
use super::KeyStats;
use crate::error::Result;
use crate::mask::Mask;
use crate::rng::derive_seed;

/// Versions the masks an [`ErrorMaskSpec`] gives: caches and sidecars hold it. Bump it when a
/// change makes a spec's mask differ (2: lattices of up to 8192 points searched for their own N
/// rather than reduced from the extensible vector).
pub const ERROR_MASK_VERSION: u32 = 2;

const VALUES_STREAM: u64 = 0xE55A_1DE5;
const PATTERN_STREAM: u64 = 0x9A77_E2A5;

/// Everything that decides an error-annealed mask: the pattern it shifts and the annealer's
/// parameters (the tile, d, the pattern's size N as `spp`, the test integrands, σ_i and the
/// schedule, as for the key optimiser).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ErrorMaskSpec {
    /// The pattern the mask shifts (N = `anneal.spp` points).
    pub pattern: PatternKind,
    /// Tile, dimension, N, seed, integrands, σ_i and schedule.
    #[serde(flatten)]
    pub anneal: KeySpec,
}

impl Default for ErrorMaskSpec {
    fn default() -> Self {
        ErrorMaskSpec {
            pattern: PatternKind::Lattice,
            anneal: KeySpec {
                spp: 16,
                ..KeySpec::default()
            },
        }
    }
}

impl ErrorMaskSpec {
    /// The spec of a mask for `pattern` of `n` points over the annealer's settings `anneal`
    /// (its `spp` is replaced by `n`).
    pub fn new(pattern: PatternKind, n: usize, anneal: KeySpec) -> Self {
        ErrorMaskSpec {
            pattern,
            anneal: KeySpec { spp: n, ..anneal },
        }
    }

    /// Checks every parameter, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        self.anneal.validate()?;
        self.pattern().map(|_| ())
    }

    /// The pattern the mask is annealed for (and must be rendered with).
    pub fn pattern(&self) -> Result<Pattern> {
        Pattern::of_kind(
            self.pattern,
            self.anneal.spp,
            self.anneal.dim,
            derive_seed(self.anneal.seed, PATTERN_STREAM),
        )
    }

    /// The prefixes whose errors are spread: N alone, or every power of two below N and N.
    pub fn prefixes(&self) -> Vec<usize> {
        let n = self.anneal.spp.max(1);
        if self.anneal.progressive {
            let mut p: Vec<usize> = (0..usize::BITS)
                .map(|j| 1usize << j)
                .take_while(|&m| m < n)
                .collect();
            p.push(n);
            p
        } else {
            vec![n]
        }
    }
}

/// Simulated annealing of a mask's values on the error of the pattern they shift, step by step
/// (see the module docs). Like the key optimiser's, the result depends on the seed and the
/// parameters only, not on threads or on how the schedule is cut into steps.
#[derive(Clone, Debug)]
pub struct ErrorMaskOptimiser {
    core: ErrorAnnealer,
    spec: ErrorMaskSpec,
    /// The values, in their starting arrangement (item v is pixel v's start).
    values: Mask,
    pattern: Pattern,
}

impl ErrorMaskOptimiser {
    /// Validates `spec`, makes the values' error vectors and the starting arrangement.
    pub fn new(spec: &ErrorMaskSpec) -> Result<Self> {
        spec.validate()?;
        let start = std::time::Instant::now();
        let a = &spec.anneal;
        let pattern = spec.pattern()?;
        let values =
            Mask::stratified(a.width, a.height, a.dim, derive_seed(a.seed, VALUES_STREAM))?;
        let integrands = TestIntegrands::with_edge_width(
            a.dim,
            a.integrands,
            derive_seed(a.seed, INTEGRAND_STREAM),
            a.edge_width,
        );
        let prefixes = spec.prefixes();
        let lanes = (a.integrands * prefixes.len()).div_ceil(LANES) * LANES;
        let errors = prefix_errors(
            values.pixel_count(),
            a.dim,
            &integrands,
            &prefixes,
            lanes,
            |v, k, x| shifted_sample(pattern.point(k), values.pixel(v), x),
        );
        let perm = (0..values.pixel_count() as u32).collect();
        let core = ErrorAnnealer::new(a, errors, lanes, prefixes.len(), perm, start);
        Ok(ErrorMaskOptimiser {
            core,
            spec: spec.clone(),
            values,
            pattern,
        })
    }

    /// The specification.
    pub fn spec(&self) -> &ErrorMaskSpec {
        &self.spec
    }

    /// The pattern the mask shifts.
    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    /// Whether the whole schedule has run.
    pub fn finished(&self) -> bool {
        self.core.finished()
    }

    /// The current energy.
    pub fn energy(&self) -> f64 {
        self.core.energy()
    }

    /// The energy recomputed from scratch, without changing the optimiser.
    pub fn full_energy(&self) -> f64 {
        self.core.full_energy()
    }

    /// E / E_random (1 for white noise).
    pub fn energy_ratio(&self) -> f64 {
        self.core.energy_ratio()
    }

    /// Runs whole phases until at least `budget` more attempts are done or the schedule ends.
    pub fn step(&mut self, budget: u64) -> KeyStats {
        self.core.step(budget)
    }

    /// Runs the whole remaining schedule.
    pub fn run(&mut self) -> KeyStats {
        self.core.run()
    }

    /// Each pixel's error on test integrand `t` at N points, row-major over the tile.
    pub fn error_image(&self, t: usize) -> Vec<f32> {
        self.core.error_image(t)
    }

    /// The mask as it stands: pixel p holds the value the annealer placed there.
    pub fn mask(&self) -> Mask {
        self.core.arranged(&self.values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small(pattern: PatternKind, n: usize, dim: usize) -> ErrorMaskSpec {
        ErrorMaskSpec::new(
            pattern,
            n,
            KeySpec {
                width: 16,
                height: 12,
                dim,
                seed: 3,
                integrands: 20,
                attempts_per_pixel: 48.0,
                ..KeySpec::default()
            },
        )
    }

    /// ΔE of swapping two pixels' mask values equals the change of the recomputed energy.
    #[test]
    fn delta_energy_over_mask_swaps_matches_a_recompute() {
        for spec in [
            small(PatternKind::Lattice, 8, 2),
            small(PatternKind::Sobol, 4, 3),
            small(PatternKind::Grid, 9, 2),
        ] {
            let mut opt = ErrorMaskOptimiser::new(&spec).unwrap();
            opt.core
                .assert_delta_matches_recompute(&[(0, 1), (5, 17), (3, 150), (191, 0)]);
        }
    }

    /// Annealing lowers E/E_random well below a random arrangement's 1, keeps the values
    /// (the histogram) and follows the seed whatever the steps.
    #[test]
    fn annealing_lowers_the_error_energy_and_keeps_the_values() {
        let spec = small(PatternKind::Lattice, 8, 2);
        let mut opt = ErrorMaskOptimiser::new(&spec).unwrap();
        let start = opt.energy_ratio();
        opt.run();
        assert!(
            opt.energy_ratio() < 0.6 * start,
            "{start} → {}",
            opt.energy_ratio()
        );
        let sorted = |m: &Mask| {
            let mut v: Vec<u32> = m.values().iter().map(|x| x.to_bits()).collect();
            v.sort_unstable();
            v
        };
        assert_eq!(sorted(&opt.mask()), sorted(&opt.values));
        let mut again = ErrorMaskOptimiser::new(&spec).unwrap();
        again.step(500);
        again.step(u64::MAX);
        assert_eq!(again.mask(), opt.mask());
        let mut other = spec.clone();
        other.anneal.seed += 1;
        let mut o = ErrorMaskOptimiser::new(&other).unwrap();
        o.run();
        assert_ne!(o.mask(), opt.mask());
    }

    /// The annealed mask's error images are blue: the test integrand errors of neighbouring
    /// pixels are anti-correlated, where a random arrangement's are not. The mean product of
    /// horizontal neighbours' errors over their mean square falls below −0.1 (a random
    /// arrangement's is about 0 ± 1/√(pixels · T) ≈ ±0.016).
    #[test]
    fn neighbouring_errors_are_anti_correlated() {
        let mut spec = small(PatternKind::Lattice, 16, 2);
        spec.anneal.width = 32;
        spec.anneal.height = 32;
        let mut opt = ErrorMaskOptimiser::new(&spec).unwrap();
        opt.run();
        let (mut cross, mut square) = (0.0f64, 0.0f64);
        for t in 0..spec.anneal.integrands {
            let e = opt.error_image(t);
            for y in 0..32 {
                for x in 0..32 {
                    let a = e[y * 32 + x] as f64;
                    let b = e[y * 32 + (x + 1) % 32] as f64;
                    cross += a * b;
                    square += a * a;
                }
            }
        }
        let c = cross / square;
        assert!(c < -0.1, "neighbour correlation {c}");
    }

    /// Every pixel's estimator is unbiased over seeds: at a fixed pixel, the N-point estimate
    /// of ∫ x₀ x₁ (1/4) with the lattice shifted by the annealed mask's value averages to 1/4
    /// within four standard errors over 48 seeds.
    #[test]
    fn the_shifted_lattice_estimator_is_unbiased_over_seeds() {
        let estimates: Vec<f64> = (0..48)
            .map(|seed| {
                let mut spec = small(PatternKind::Lattice, 4, 2);
                spec.anneal.width = 8;
                spec.anneal.height = 8;
                spec.anneal.attempts_per_pixel = 16.0;
                spec.anneal.seed = seed;
                let mut opt = ErrorMaskOptimiser::new(&spec).unwrap();
                opt.run();
                let mask = opt.mask();
                let mut x = [0.0f32; 2];
                (0..4)
                    .map(|i| {
                        shifted_sample(opt.pattern().point(i), mask.pixel(9), &mut x);
                        x[0] as f64 * x[1] as f64
                    })
                    .sum::<f64>()
                    / 4.0
            })
            .collect();
        let n = estimates.len() as f64;
        let mean = estimates.iter().sum::<f64>() / n;
        let sd = (estimates.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        assert!(
            (mean - 0.25).abs() < 4.0 * sd / n.sqrt(),
            "mean {mean}, sd {sd}"
        );
    }

    #[test]
    fn bad_specs_are_named() {
        let e = ErrorMaskOptimiser::new(&small(PatternKind::Lattice, 9000, 3))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("lattice size = 9000"), "{e}");
        let e = ErrorMaskOptimiser::new(&small(PatternKind::Lattice, 8, 9))
            .unwrap_err()
            .to_string();
        assert!(e.contains("9"), "{e}");
        let mut spec = small(PatternKind::Lattice, 8, 2);
        spec.anneal.integrands = 0;
        let e = ErrorMaskOptimiser::new(&spec).unwrap_err().to_string();
        assert!(e.starts_with("integrands"), "{e}");
    }

    #[test]
    fn progressive_prefixes_end_at_n() {
        let mut spec = small(PatternKind::Lattice, 12, 2);
        assert_eq!(spec.prefixes(), vec![12]);
        spec.anneal.progressive = true;
        assert_eq!(spec.prefixes(), vec![1, 2, 4, 8, 12]);
        spec.anneal.spp = 16;
        assert_eq!(spec.prefixes(), vec![1, 2, 4, 8, 16]);
    }
}
