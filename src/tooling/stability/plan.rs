//! Which cases the sweep runs: a sub-grid of the parameter space, not its Cartesian product.

use crate::mask::{EnergyParams, Init, SampleDistance};
use crate::tooling::stability::case::Case;

/// The cases of a sweep and how it was described.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Name of the plan (`full` or `quick`).
    pub name: &'static str,
    /// The cases, in order.
    pub cases: Vec<Case>,
}

/// Sizes of one plan.
struct Sizes {
    /// Side of the square mask of the d, σ_i and σ_s sweeps.
    medium: usize,
    /// Large square sides (none in the quick plan).
    large: &'static [usize],
    swaps: u64,
    work_limit: u64,
    exact_limit: usize,
}

const CORNER_SIGMA_I: [f64; 3] = [0.05, 2.1, 1000.0];
const CORNER_SIGMA_S: [f64; 3] = [1e-4, 1.0, 1000.0];
const SIGMA_I: [f64; 12] = [
    0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 2.1, 5.0, 10.0, 32.0, 100.0, 1000.0,
];
const SIGMA_S: [f64; 8] = [1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1000.0];

fn params(sigma_image: f64, sigma_sample: f64, toroidal: bool) -> EnergyParams {
    EnergyParams {
        sigma_image,
        sigma_sample,
        sample_distance: if toroidal {
            SampleDistance::Toroidal
        } else {
            SampleDistance::Plain
        },
    }
}

impl Plan {
    /// What `bluenoise stability` runs (about 100 cases, minutes in release):
    ///
    /// 1. *corners*: 1×1, 1×64, 2×2 and 3×5 masks × σ_i ∈ {0.05, 2.1, 1000} × σ_s ∈ {1e-4, 1,
    ///    1000}, d cycling through 1..8 and the distance toroidal every third case;
    /// 2. *d*: 64×64 at the default σ's, d = 1..8 × both distances;
    /// 3. *σ_i*: 64×64, d = 2, σ_s = 1, σ_i from 0.05 to 1000 (12 values);
    /// 4. *σ_s*: 64×64, σ_i = 2.1, white start, d ∈ {1, 2, 8} × σ_s from 1e-4 to 1000 (8
    ///    values), d = 2 toroidal;
    /// 5. *large*: 256² (d = 1 plain, d = 8 toroidal) and 512² (d = 2 plain, d = 4 toroidal) at
    ///    the default σ's, then at d = 2: σ_i = 0.05, σ_s ∈ {1e-4, 1000} on both, and σ_i = 1000
    ///    on 512² (rejected: its full energy would cost more than 2³⁴ terms).
    ///
    /// At most 10⁶ swap attempts per case, fewer where they would cost more than 4·10⁷ kernel
    /// terms (so that the sweep takes minutes on two busy cores; [`Plan::with_budget`] changes
    /// both); the exact energy up to 64×64.
    pub fn full() -> Self {
        Self::build(
            "full",
            &Sizes {
                medium: 64,
                large: &[256, 512],
                swaps: 1_000_000,
                work_limit: 40_000_000,
                exact_limit: 64 * 64,
            },
        )
    }

    /// The same groups with 16×16 in place of 64×64, no large masks and 10⁴ swap attempts
    /// per case: seconds even unoptimised, for the tests and `--quick`.
    pub fn quick() -> Self {
        Self::build(
            "quick",
            &Sizes {
                medium: 16,
                large: &[],
                swaps: 10_000,
                work_limit: 5_000_000,
                exact_limit: 64 * 64,
            },
        )
    }

    /// The same cases with at most `swaps` swap attempts and `work_limit` kernel terms each.
    pub fn with_budget(mut self, swaps: u64, work_limit: u64) -> Self {
        for case in &mut self.cases {
            case.swaps = swaps;
            case.work_limit = work_limit;
        }
        self
    }

    fn build(name: &'static str, s: &Sizes) -> Self {
        let mut cases = Vec::new();
        let mut push = |group, (width, height), dim, params, init| {
            cases.push(Case {
                group,
                width,
                height,
                dim,
                params,
                init,
                swaps: s.swaps,
                work_limit: s.work_limit,
                exact_limit: s.exact_limit,
            })
        };
        let mut i = 0usize;
        for size in [(1, 1), (1, 64), (2, 2), (3, 5)] {
            for si in CORNER_SIGMA_I {
                for ss in CORNER_SIGMA_S {
                    let dim = 1 + i % 8;
                    let p = params(si, ss, i % 3 == 2);
                    push("corners", size, dim, p, Init::Stratified);
                    i += 1;
                }
            }
        }
        let m = (s.medium, s.medium);
        for dim in 1..=8 {
            for toroidal in [false, true] {
                push("d", m, dim, params(2.1, 1.0, toroidal), Init::Stratified);
            }
        }
        for si in SIGMA_I {
            push("sigma_i", m, 2, params(si, 1.0, false), Init::Stratified);
        }
        for dim in [1, 2, 8] {
            for ss in SIGMA_S {
                push("sigma_s", m, dim, params(2.1, ss, dim == 2), Init::White);
            }
        }
        for &side in s.large {
            let l = (side, side);
            let dims = if side <= 256 { [1, 8] } else { [2, 4] };
            for (j, dim) in dims.into_iter().enumerate() {
                push("large", l, dim, params(2.1, 1.0, j == 1), Init::Stratified);
            }
            let mut extremes = vec![(0.05, 1.0), (2.1, 1e-4), (2.1, 1000.0)];
            if side > 256 {
                extremes.push((1000.0, 1.0));
            }
            for (si, ss) in extremes {
                push("large", l, 2, params(si, ss, false), Init::Stratified);
            }
        }
        Plan { name, cases }
    }
}
