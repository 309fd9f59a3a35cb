//! The key optimiser: the paper's annealer applied to per-pixel keys, with the sample-space
//! term replaced by the errors the keys make.
//!
//! Each key b of a [`SobolKeys`] tile gives its pixel N samples; on T test integrands
//! ([`TestIntegrands`]) they make an error vector e_b (the N-sample estimate minus the mean of
//! all keys' estimates). Swapping keys between pixels minimises
//!
//! ```text
//!     E = Σ_p Σ_q exp(−‖p − q‖² / σ_i²) ⟨e(p), e(q)⟩
//! ```
//!
//! over the torus: the paper's image kernel, with the sample term replaced by the inner
//! product of the two pixels' errors. Since exp(−‖o‖²/σ_i²) is a Gaussian of σ_i/√2, itself
//! the autocorrelation of a Gaussian g of σ_i/2, E = Σ_t ‖g ∗ e_t‖²: the squared low-pass
//! error over the test integrands, the quantity a blue-noise sampler should make small.
//! (Heitz et al. 2019 use exp(−‖e(p) − e(q)‖/σ_s²) inside the paper's energy instead; the
//! inner product measured better, see docs/notes/samplers.md.) Terms independent of the permutation
//! (p = q, and the mean of the errors) drop out of every difference.
//!
//! With F(p) = Σ_q K(p − q) e(q) kept per pixel, swapping the keys of a and b (δ = e(b) − e(a))
//! changes E by `2 δ·(F(a) − F(b)) + 2 ‖δ‖² (K(0) − K(a − b))`: O(T) per attempt, and an
//! accepted swap updates F in the two kernel windows. Swaps only permute keys, so every
//! pixel's estimator stays unbiased (see [`SobolKeys`]).

use rayon::prelude::*;

use super::error_anneal::{subtract_lane_means, ErrorAnnealer, LANES};
use super::integrands::TestIntegrands;
use super::key_spec::KeySpec;
use super::keys::SobolKeys;
use super::KeyStats;
use crate::error::Result;
use crate::rng::derive_seed;

/// Versions the keys a [`KeySpec`] gives: caches of key tables hold it in their names. Bump it
/// when a change makes a spec's swaps differ (3: the crate's one annealing rule, whose
/// temperature is held per block of attempts and whose cut-off rejects hopeless uphill swaps
/// without a draw).
pub const KEY_OPTIMISER_VERSION: u32 = 3;

pub(super) const INTEGRAND_STREAM: u64 = 0x1D7E_6A4D;

/// Simulated annealing of a key permutation, driven step by step (see the module docs).
///
/// The schedule runs in phases of a few attempts per pixel, each cut into row bands annealed
/// in parallel (`error_anneal`'s docs). The keys depend on the seed and the parameters, not on
/// the thread count or on how the schedule is cut into [`KeyOptimiser::step`] calls (a step
/// runs whole phases).
#[derive(Clone, Debug)]
pub struct KeyOptimiser {
    core: ErrorAnnealer,
    keys: SobolKeys,
}

impl KeyOptimiser {
    /// Validates `spec`, makes the keys' error vectors and the starting (random) arrangement.
    pub fn new(spec: &KeySpec) -> Result<Self> {
        spec.validate()?;
        let start = std::time::Instant::now();
        let keys = SobolKeys::new(spec.width, spec.height, spec.dim, spec.spp, spec.seed)?;
        let integrands = TestIntegrands::with_edge_width(
            spec.dim,
            spec.integrands,
            derive_seed(spec.seed, INTEGRAND_STREAM),
            spec.edge_width,
        );
        let prefixes = spec.prefixes();
        let lanes = (spec.integrands * prefixes.len()).div_ceil(LANES) * LANES;
        let errors = prefix_errors(
            keys.width() * keys.height(),
            spec.dim,
            &integrands,
            &prefixes,
            lanes,
            |key, k, x| keys.sample_of_key(key as u32, k as u64, x),
        );
        let perm = keys.keys().to_vec();
        let core = ErrorAnnealer::new(spec, errors, lanes, prefixes.len(), perm, start);
        Ok(KeyOptimiser { core, keys })
    }

    /// The specification.
    pub fn spec(&self) -> &KeySpec {
        self.core.spec()
    }

    /// Whether the whole schedule has run.
    pub fn finished(&self) -> bool {
        self.core.finished()
    }

    /// The current energy.
    pub fn energy(&self) -> f64 {
        self.core.energy()
    }

    /// Row bands a phase is cut into (1: the tile is too low to split).
    pub fn bands(&self) -> usize {
        self.core.bands()
    }

    /// The energy recomputed from scratch (the kernel-window sums F in f32, Σ_p ⟨e(p), F(p)⟩
    /// in f64), without changing the optimiser.
    pub fn full_energy(&self) -> f64 {
        self.core.full_energy()
    }

    /// Runs the schedule in whole phases until at least `budget` more attempts are done or it
    /// ends, and returns the progress. The energy is recomputed from scratch every 64 attempts
    /// per pixel and at the schedule's end.
    pub fn step(&mut self, budget: u64) -> KeyStats {
        self.core.step(budget)
    }

    /// E / E_random (1 for white noise; 0 if the errors are all zero).
    pub fn energy_ratio(&self) -> f64 {
        self.core.energy_ratio()
    }

    /// Runs the whole remaining schedule.
    pub fn run(&mut self) -> KeyStats {
        self.core.run()
    }

    /// Number of test integrands T.
    pub fn integrands(&self) -> usize {
        self.core.integrands()
    }

    /// Each pixel's error on test integrand `t` (< T) at the full spp (the longest prefix of
    /// a progressive table) with the keys as they stand, row-major over the tile: the image
    /// whose spectrum the optimiser makes blue.
    pub fn error_image(&self, t: usize) -> Vec<f32> {
        self.core.error_image(t)
    }

    /// The key table as it stands.
    pub fn keys(&self) -> SobolKeys {
        // The permutation is kept a permutation by swaps only.
        self.keys
            .clone()
            .with_keys(self.core.tile_perm())
            .expect("swaps keep a permutation")
    }
}

/// The error vector of each of `items` items whose sample k (in `dim` dimensions) `sample(item,
/// k, out)` writes: for each prefix n of `prefixes` (ascending), its n-sample estimate of each
/// integrand minus the mean of all items' estimates, each prefix's lanes scaled to the same
/// root-mean-square so that every prefix weighs the same; padded with zeros to `lanes` values.
pub(super) fn prefix_errors(
    items: usize,
    dim: usize,
    integrands: &TestIntegrands,
    prefixes: &[usize],
    lanes: usize,
    sample: impl Fn(usize, usize, &mut [f32]) + Sync,
) -> Vec<f32> {
    let pixels = items;
    let count = integrands.len();
    let used = count * prefixes.len();
    let last = prefixes.last().copied().unwrap_or(1);
    let mut errors = vec![0.0f32; pixels * lanes];
    errors
        .par_chunks_mut(lanes)
        .enumerate()
        .for_each(|(key, e)| {
            let mut x = [0.0f32; crate::mask::MAX_DIM];
            let mut sums = vec![0.0f32; count];
            let mut level = 0;
            for k in 0..last {
                sample(key, k, &mut x[..dim]);
                integrands.accumulate(&x[..dim], &mut sums);
                while level < prefixes.len() && prefixes[level] == k + 1 {
                    let inv = 1.0 / prefixes[level] as f32;
                    for (v, &s) in e[level * count..(level + 1) * count].iter_mut().zip(&sums) {
                        *v = s * inv;
                    }
                    level += 1;
                }
            }
        });
    subtract_lane_means(&mut errors, lanes, used);
    let mut square = vec![0.0f64; prefixes.len()];
    for e in errors.chunks(lanes) {
        for (i, &v) in e[..used].iter().enumerate() {
            square[i / count] += v as f64 * v as f64;
        }
    }
    if prefixes.len() > 1 {
        // Equal weight per prefix: each block of lanes to unit mean square per value.
        let scale: Vec<f32> = square
            .iter()
            .map(|&s| {
                let ms = s / (pixels * count) as f64;
                if ms > 0.0 {
                    (1.0 / ms.sqrt()) as f32
                } else {
                    0.0
                }
            })
            .collect();
        for e in errors.chunks_mut(lanes) {
            for (i, v) in e[..used].iter_mut().enumerate() {
                *v *= scale[i / count];
            }
        }
    }
    errors
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::error_anneal::PHASE_ATTEMPTS_PER_PIXEL;

    fn small(spp: usize, dim: usize) -> KeySpec {
        KeySpec {
            width: 16,
            height: 12,
            dim,
            spp,
            seed: 7,
            integrands: 20,
            attempts_per_pixel: 40.0,
            ..KeySpec::default()
        }
    }

    /// The incremental ΔE of a swap equals the change of the full energy, for local and far
    /// partners, on a tile smaller than the kernel window in one direction.
    #[test]
    fn delta_energy_matches_a_full_recompute() {
        for (spec, pairs) in [
            (small(4, 2), [(0usize, 1usize), (5, 17), (3, 150)]),
            (
                KeySpec {
                    width: 5,
                    height: 32,
                    ..small(2, 3)
                },
                [(0, 4), (7, 40), (1, 2)],
            ),
        ] {
            let mut opt = KeyOptimiser::new(&spec).unwrap();
            for (a, b) in pairs {
                let before = opt.full_energy();
                let d = opt.core.delta_energy(a, b);
                opt.core.apply(a, b);
                let after = opt.full_energy();
                let scale = before.abs().max(1e-3);
                assert!(
                    ((after - before) - d).abs() < 1e-4 * scale,
                    "swap {a},{b}: ΔE {d} vs {}",
                    after - before
                );
                let f_before = opt.core.field.clone();
                opt.core.recompute();
                let worst = f_before
                    .iter()
                    .zip(&opt.core.field)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0f32, f32::max);
                assert!(worst < 1e-4, "F drifted by {worst}");
            }
        }
    }

    #[test]
    fn annealing_lowers_the_energy_keeps_a_permutation_and_follows_the_seed() {
        let spec = small(4, 2);
        let mut opt = KeyOptimiser::new(&spec).unwrap();
        let start = opt.energy_ratio();
        let stats = opt.run();
        assert!(opt.finished());
        assert!(
            stats.energy_ratio < 0.8 * start,
            "{start} → {}",
            stats.energy_ratio
        );
        assert!((opt.energy() - opt.full_energy()).abs() < 1e-9 * opt.energy().abs().max(1.0));
        let mut keys = opt.keys().keys().to_vec();
        keys.sort_unstable();
        assert_eq!(keys, (0..16 * 12).collect::<Vec<u32>>());
        let mut again = KeyOptimiser::new(&spec).unwrap();
        again.step(1000);
        again.step(u64::MAX);
        assert_eq!(
            again.keys(),
            opt.keys(),
            "same seed, same keys, whatever the steps"
        );
    }

    /// A tile tall enough to be cut into two row bands.
    fn banded() -> KeySpec {
        KeySpec {
            width: 24,
            height: 128,
            integrands: 16,
            attempts_per_pixel: 24.0,
            ..small(2, 2)
        }
    }

    /// In row bands (rotated each phase) the running energy stays the recomputed one, F stays
    /// the window sums of the keys, and the keys stay a permutation of the tile's.
    #[test]
    fn banded_phases_keep_energy_field_and_permutation_exact() {
        let mut opt = KeyOptimiser::new(&banded()).unwrap();
        assert_eq!(opt.bands(), 2);
        let pixels = 24 * 128;
        // Three phases, fewer attempts than the recompute interval.
        opt.step(3 * PHASE_ATTEMPTS_PER_PIXEL * pixels as u64);
        assert!(opt.core.shift != 0, "the frame was rotated");
        let exact = opt.full_energy();
        assert!(
            (opt.energy() - exact).abs() < 1e-4 * exact.abs(),
            "running {} vs recomputed {exact}",
            opt.energy()
        );
        let mut field = vec![0.0f32; opt.core.field.len()];
        opt.core.window_sums(&mut field);
        let worst = field
            .iter()
            .zip(&opt.core.field)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-4, "F drifted by {worst}");
        let mut keys = opt.keys().keys().to_vec();
        keys.sort_unstable();
        assert_eq!(keys, (0..pixels as u32).collect::<Vec<u32>>());
    }

    /// The keys depend on the seed, not on the threads the bands run on nor on the
    /// instruction set of the hot loops.
    #[test]
    fn keys_do_not_depend_on_threads_or_instruction_set() {
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    let mut opt = KeyOptimiser::new(&banded()).unwrap();
                    opt.run();
                    opt.keys()
                })
        };
        let one = run(1);
        assert_eq!(one, run(2));
        assert_eq!(one, run(3));
        crate::simd::set_simd_max(crate::simd::SimdLevel::Baseline);
        let baseline = run(2);
        crate::simd::set_simd_max(crate::simd::SimdLevel::Avx512);
        assert_eq!(one, baseline);
        let mut other = banded();
        other.seed += 1;
        let mut opt = KeyOptimiser::new(&other).unwrap();
        opt.run();
        assert_ne!(opt.keys(), one, "another seed, other keys");
    }

    /// A random arrangement's energy is about E_random: over many seeds the mean ratio of the
    /// starting (shuffled) arrangement is 1 within a few standard errors.
    #[test]
    fn the_random_energy_is_the_mean_of_random_arrangements() {
        let ratios: Vec<f64> = (0..40)
            .map(|s| {
                KeyOptimiser::new(&KeySpec {
                    seed: s,
                    ..small(2, 2)
                })
                .unwrap()
                .energy_ratio()
            })
            .collect();
        let n = ratios.len() as f64;
        let mean = ratios.iter().sum::<f64>() / n;
        let sd = (ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        assert!(
            (mean - 1.0).abs() < 4.0 * sd / n.sqrt(),
            "mean {mean}, sd {sd}"
        );
    }

    /// The error images are the keys' errors in tile order: a swap of two pixels' keys swaps
    /// their values in every image, whatever the frame's rotation.
    #[test]
    fn error_images_follow_the_keys() {
        let mut opt = KeyOptimiser::new(&banded()).unwrap();
        opt.step(2 * PHASE_ATTEMPTS_PER_PIXEL * 24 * 128);
        let keys = opt.keys();
        for t in [0, 7, 15] {
            let image = opt.error_image(t);
            assert_eq!(image.len(), 24 * 128);
            for p in [0usize, 100, 3000] {
                let k = keys.keys()[p] as usize;
                assert_eq!(image[p], opt.core.errors[k * opt.core.lanes + t]);
            }
            let mean = image.iter().map(|&v| v as f64).sum::<f64>() / image.len() as f64;
            assert!(mean.abs() < 1e-5, "errors are centred: {mean}");
        }
    }

    /// A progressive table optimises every prefix: its 1-spp and 4-spp errors both fall well
    /// below white noise (ratio 1), while a table optimised for 4 spp alone leaves its pixels'
    /// 1-spp errors about white.
    #[test]
    fn a_progressive_table_is_blue_at_every_prefix() {
        let base = KeySpec {
            width: 32,
            height: 32,
            integrands: 24,
            attempts_per_pixel: 64.0,
            ..small(4, 2)
        };
        let prefix_ratio = |opt: &KeyOptimiser, spec: &KeySpec, level: usize| {
            // The energy of one prefix's lanes relative to a random arrangement's, computed
            // from the keys' error vectors with the energy's own kernel.
            let prog = KeySpec {
                progressive: true,
                ..spec.clone()
            };
            let mut probe = KeyOptimiser::new(&prog).unwrap();
            probe.core.perm = opt.keys().keys().to_vec();
            probe.core.shift = 0;
            let count = prog.integrands;
            let keep = |v: &mut Vec<f32>| {
                for e in v.chunks_mut(probe.core.lanes) {
                    for (i, x) in e.iter_mut().enumerate() {
                        if i / count != level {
                            *x = 0.0;
                        }
                    }
                }
            };
            keep(&mut probe.core.errors);
            let energy = probe.full_energy();
            let norm2: f64 = probe.core.errors.iter().map(|&e| e as f64 * e as f64).sum();
            let k = &probe.core.kernel;
            let pixels = (spec.width * spec.height) as f64;
            energy / (norm2 * (k.weights[0] as f64 - k.off_diagonal_sum() / (pixels - 1.0)))
        };
        let mut plain = KeyOptimiser::new(&base).unwrap();
        plain.run();
        let progressive_spec = KeySpec {
            progressive: true,
            ..base.clone()
        };
        assert_eq!(progressive_spec.prefixes(), vec![1, 2, 4]);
        let mut progressive = KeyOptimiser::new(&progressive_spec).unwrap();
        progressive.run();
        let (p1, p4) = (
            prefix_ratio(&progressive, &base, 0),
            prefix_ratio(&progressive, &base, 2),
        );
        let (q1, q4) = (
            prefix_ratio(&plain, &base, 0),
            prefix_ratio(&plain, &base, 2),
        );
        // Measured: progressive 0.18 and 0.23, plain 0.99 at 1 spp and 0.12 at its 4.
        assert!(p1 < 0.5 && p4 < 0.5, "progressive: 1 spp {p1}, 4 spp {p4}");
        assert!(q4 < 0.5, "plain at its own spp: {q4}");
        assert!(
            q1 > 0.7 && p1 < 0.5 * q1,
            "the 1-spp prefix: progressive {p1} vs plain {q1}"
        );
    }

    #[test]
    fn bad_parameters_are_named() {
        for (spec, name) in [
            (
                KeySpec {
                    integrands: 0,
                    ..small(1, 2)
                },
                "integrands",
            ),
            (
                KeySpec {
                    sigma_image: f64::NAN,
                    ..small(1, 2)
                },
                "sigma_i",
            ),
            (
                KeySpec {
                    local_radius: 0,
                    ..small(1, 2)
                },
                "local radius",
            ),
            (
                KeySpec {
                    end_ratio: 0.0,
                    ..small(1, 2)
                },
                "end ratio",
            ),
            (
                KeySpec {
                    spp: 0,
                    ..small(1, 2)
                },
                "spp",
            ),
        ] {
            let e = KeyOptimiser::new(&spec).unwrap_err().to_string();
            assert!(e.starts_with(name), "{e}");
        }
    }
}
