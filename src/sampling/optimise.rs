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
//! inner product measured better, see BENCHMARKS.md.) Terms independent of the permutation
//! (p = q, and the mean of the errors) drop out of every difference.
//!
//! With F(p) = Σ_q K(p − q) e(q) kept per pixel, swapping the keys of a and b (δ = e(b) − e(a))
//! changes E by `2 δ·(F(a) − F(b)) + 2 ‖δ‖² (K(0) − K(a − b))`: O(T) per attempt, and an
//! accepted swap updates F in the two kernel windows. Swaps only permute keys, so every
//! pixel's estimator stays unbiased (see [`SobolKeys`]).

use rayon::prelude::*;

use super::integrands::TestIntegrands;
use super::key_spec::{KeySpec, TileKernel};
use super::keys::SobolKeys;
use crate::error::Result;
use crate::rng::{derive_seed, Rng};

/// Lanes of the error vectors (their length is padded to a multiple of it).
const LANES: usize = 8;
const INTEGRAND_STREAM: u64 = 0x1D7E_6A4D;
const ANNEAL_STREAM: u64 = 0xA22E_A100;

/// Progress of a key optimisation.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct KeyStats {
    /// Swap attempts so far.
    pub attempts: u64,
    /// Accepted swaps so far.
    pub accepted: u64,
    /// Accepted share of the attempts of the last step.
    pub acceptance: f64,
    /// The energy E (f64, exact up to the last recompute's drift).
    pub energy: f64,
    /// E over its mean for a random arrangement of the same keys (1 = white noise); about the
    /// squared low-pass error on the test integrands relative to white.
    pub energy_ratio: f64,
    /// Temperature of the last attempt.
    pub temperature: f64,
    /// Share of the schedule done, in [0, 1].
    pub progress: f64,
    /// Largest |running − recomputed| energy seen at a recompute, relative to the energy.
    pub drift: f64,
    /// Wall time spent in [`KeyOptimiser::step`] and set-up, seconds.
    pub seconds: f64,
}

/// Simulated annealing of a key permutation, driven step by step (see the module docs).
#[derive(Clone, Debug)]
pub struct KeyOptimiser {
    spec: KeySpec,
    keys: SobolKeys,
    /// Lanes per error vector (T padded).
    lanes: usize,
    /// Error vector of each key, key-major.
    errors: Vec<f32>,
    /// F(p) per pixel, pixel-major.
    field: Vec<f32>,
    perm: Vec<u32>,
    kernel: TileKernel,
    rng: Rng,
    energy: f64,
    random_energy: f64,
    start_temperature: f64,
    attempts: u64,
    accepted: u64,
    drift: f64,
    seconds: f64,
    delta: Vec<f32>,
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
        let lanes = spec.integrands.div_ceil(LANES) * LANES;
        let errors = key_errors(&keys, &integrands, spec.spp, lanes);
        let pixels = spec.width * spec.height;
        let kernel = TileKernel::new(spec.width, spec.height, spec.sigma_image);
        let norm2: f64 = errors.iter().map(|&e| e as f64 * e as f64).sum();
        let random_energy = if pixels > 1 {
            norm2 * (kernel.weights[0] as f64 - kernel.off_diagonal_sum() / (pixels - 1) as f64)
        } else {
            norm2 * kernel.weights[0] as f64
        };
        let perm = keys.keys().to_vec();
        let mut opt = KeyOptimiser {
            spec: spec.clone(),
            keys,
            lanes,
            errors,
            field: vec![0.0; pixels * lanes],
            perm,
            kernel,
            rng: Rng::new(derive_seed(spec.seed, ANNEAL_STREAM)),
            energy: 0.0,
            random_energy,
            start_temperature: 0.0,
            attempts: 0,
            accepted: 0,
            drift: 0.0,
            seconds: 0.0,
            delta: vec![0.0; lanes],
        };
        opt.energy = opt.recompute();
        opt.calibrate();
        opt.seconds = start.elapsed().as_secs_f64();
        Ok(opt)
    }

    /// The specification.
    pub fn spec(&self) -> &KeySpec {
        &self.spec
    }

    /// Whether the whole schedule has run.
    pub fn finished(&self) -> bool {
        self.attempts >= self.spec.total_attempts()
    }

    /// The current energy.
    pub fn energy(&self) -> f64 {
        self.energy
    }

    /// The energy recomputed from scratch (f64 sums over the kernel window), without changing
    /// the optimiser.
    pub fn full_energy(&self) -> f64 {
        let (w, h) = (self.spec.width, self.spec.height);
        let lanes = self.lanes;
        (0..w * h)
            .into_par_iter()
            .map(|p| {
                let (x, y) = (p % w, p / w);
                let ep = self.error_at(p);
                let mut acc = 0.0f64;
                for &(dx, dy, k) in &self.kernel.window {
                    let q = ((y + dy) % h) * w + (x + dx) % w;
                    let eq = self.error_at(q);
                    let dot: f64 = (0..lanes).map(|t| ep[t] as f64 * eq[t] as f64).sum();
                    acc += k as f64 * dot;
                }
                acc
            })
            .sum()
    }

    #[inline]
    fn error_at(&self, pixel: usize) -> &[f32] {
        let k = self.perm[pixel] as usize;
        &self.errors[k * self.lanes..(k + 1) * self.lanes]
    }

    /// Rebuilds F from the permutation and returns the exact energy.
    fn recompute(&mut self) -> f64 {
        let (w, h, lanes) = (self.spec.width, self.spec.height, self.lanes);
        let (perm, errors, kernel) = (&self.perm, &self.errors, &self.kernel);
        self.field
            .par_chunks_mut(lanes)
            .enumerate()
            .for_each(|(p, f)| {
                let (x, y) = (p % w, p / w);
                let mut acc = vec![0.0f64; lanes];
                for &(dx, dy, k) in &kernel.window {
                    let q = ((y + dy) % h) * w + (x + dx) % w;
                    let key = perm[q] as usize;
                    let eq = &errors[key * lanes..(key + 1) * lanes];
                    for (a, &e) in acc.iter_mut().zip(eq) {
                        *a += k as f64 * e as f64;
                    }
                }
                for (fv, a) in f.iter_mut().zip(acc) {
                    *fv = a as f32;
                }
            });
        self.full_energy()
    }

    /// T₀ from the mean uphill ΔE of sampled proposals, so that it is accepted with the
    /// start acceptance.
    fn calibrate(&mut self) {
        let mut rng = Rng::new(derive_seed(self.spec.seed, ANNEAL_STREAM ^ 1));
        let (mut sum, mut count) = (0.0f64, 0u64);
        for _ in 0..2048 {
            let (a, b) = self.propose(&mut rng);
            if a == b {
                continue;
            }
            let d = self.delta_energy(a, b);
            if d > 0.0 {
                sum += d;
                count += 1;
            }
        }
        self.start_temperature = if count > 0 {
            (sum / count as f64) / (1.0 / self.spec.start_acceptance).ln()
        } else {
            0.0
        };
    }

    /// A swap proposal: a uniform pixel and a partner near it or anywhere.
    #[inline]
    fn propose(&self, rng: &mut Rng) -> (usize, usize) {
        let (w, h) = (self.spec.width, self.spec.height);
        let a = rng.index(w * h);
        if rng.next_f64() < self.spec.local_fraction {
            let r = self.spec.local_radius as i64;
            let side = 2 * r + 1;
            let mut o = rng.below((side * side - 1) as u64) as i64;
            if o >= side * r + r {
                o += 1; // skip the centre
            }
            let (dx, dy) = (o % side - r, o / side - r);
            let x = (((a % w) as i64 + dx).rem_euclid(w as i64)) as usize;
            let y = (((a / w) as i64 + dy).rem_euclid(h as i64)) as usize;
            (a, y * w + x)
        } else {
            (a, rng.index(w * h))
        }
    }

    /// ΔE of swapping the keys of pixels a and b.
    #[inline]
    fn delta_energy(&self, a: usize, b: usize) -> f64 {
        let lanes = self.lanes;
        let (ea, eb) = (self.error_at(a), self.error_at(b));
        let fa = &self.field[a * lanes..(a + 1) * lanes];
        let fb = &self.field[b * lanes..(b + 1) * lanes];
        let mut s1 = [0.0f32; LANES];
        let mut s2 = [0.0f32; LANES];
        for c in 0..lanes / LANES {
            for l in 0..LANES {
                let i = c * LANES + l;
                let d = eb[i] - ea[i];
                s1[l] += d * (fa[i] - fb[i]);
                s2[l] += d * d;
            }
        }
        let s1: f64 = s1.iter().map(|&v| v as f64).sum();
        let s2: f64 = s2.iter().map(|&v| v as f64).sum();
        let w = self.spec.width;
        let h = self.spec.height;
        let ox = (b % w + w - a % w) % w;
        let oy = (b / w + h - a / w) % h;
        let k0 = self.kernel.weights[0] as f64;
        2.0 * s1 + 2.0 * s2 * (k0 - self.kernel.at(ox, oy) as f64)
    }

    /// Swaps the keys of a and b and updates F.
    fn apply(&mut self, a: usize, b: usize) {
        let lanes = self.lanes;
        let (ka, kb) = (self.perm[a] as usize, self.perm[b] as usize);
        for t in 0..lanes {
            self.delta[t] = self.errors[kb * lanes + t] - self.errors[ka * lanes + t];
        }
        let (w, h) = (self.spec.width, self.spec.height);
        for (centre, sign) in [(a, 1.0f32), (b, -1.0f32)] {
            let (x, y) = (centre % w, centre / w);
            for &(dx, dy, k) in &self.kernel.window {
                let r = ((y + dy) % h) * w + (x + dx) % w;
                let kw = sign * k;
                let f = &mut self.field[r * lanes..(r + 1) * lanes];
                for (fv, &d) in f.iter_mut().zip(&self.delta) {
                    *fv += kw * d;
                }
            }
        }
        self.perm.swap(a, b);
    }

    fn temperature_at(&self, attempt: u64) -> f64 {
        let total = self.spec.total_attempts();
        if attempt >= total || self.start_temperature <= 0.0 {
            return 0.0;
        }
        // Held per block of attempts so the power is not taken per attempt.
        let block = attempt - attempt % 4096;
        self.start_temperature * self.spec.end_ratio.powf(block as f64 / total as f64)
    }

    /// Runs up to `budget` swap attempts of the schedule (none past its end) and returns the
    /// progress. The energy is recomputed from scratch every 32 attempts per pixel and at the
    /// schedule's end.
    pub fn step(&mut self, budget: u64) -> KeyStats {
        let start = std::time::Instant::now();
        let total = self.spec.total_attempts();
        let end = self.attempts.saturating_add(budget).min(total);
        let pixels = (self.spec.width * self.spec.height) as u64;
        let interval = (32 * pixels).max(1 << 16);
        let mut rng = self.rng.clone();
        let accepted_before = self.accepted;
        let attempts_before = self.attempts;
        let mut temperature = self.temperature_at(self.attempts);
        while self.attempts < end {
            if self.attempts.is_multiple_of(4096) {
                temperature = self.temperature_at(self.attempts);
            }
            let (a, b) = self.propose(&mut rng);
            self.attempts += 1;
            if a == b {
                continue;
            }
            let d = self.delta_energy(a, b);
            let accept =
                d < 0.0 || (temperature > 0.0 && rng.next_f64() < (-d / temperature).exp());
            if accept {
                self.apply(a, b);
                self.energy += d;
                self.accepted += 1;
            }
            if self.attempts.is_multiple_of(interval) || self.attempts == total {
                let exact = self.recompute();
                if exact.abs() > 0.0 {
                    self.drift = self.drift.max((self.energy - exact).abs() / exact.abs());
                }
                self.energy = exact;
            }
        }
        self.rng = rng;
        self.seconds += start.elapsed().as_secs_f64();
        let done = self.attempts - attempts_before;
        KeyStats {
            attempts: self.attempts,
            accepted: self.accepted,
            acceptance: if done > 0 {
                (self.accepted - accepted_before) as f64 / done as f64
            } else {
                0.0
            },
            energy: self.energy,
            energy_ratio: self.energy_ratio(),
            temperature,
            progress: self.attempts as f64 / total as f64,
            drift: self.drift,
            seconds: self.seconds,
        }
    }

    /// E / E_random (1 for white noise; 0 if the errors are all zero).
    pub fn energy_ratio(&self) -> f64 {
        if self.random_energy > 0.0 {
            self.energy / self.random_energy
        } else {
            0.0
        }
    }

    /// Runs the whole remaining schedule.
    pub fn run(&mut self) -> KeyStats {
        self.step(u64::MAX)
    }

    /// The key table as it stands.
    pub fn keys(&self) -> SobolKeys {
        // The permutation is kept a permutation by swaps only.
        self.keys
            .clone()
            .with_keys(self.perm.clone())
            .expect("swaps keep a permutation")
    }
}

/// The error vector of every key: its N-sample estimate of each integrand minus the mean of
/// all keys' estimates, padded with zeros to `lanes` values.
fn key_errors(keys: &SobolKeys, integrands: &TestIntegrands, spp: usize, lanes: usize) -> Vec<f32> {
    let pixels = keys.width() * keys.height();
    let dim = keys.dim();
    let count = integrands.len();
    let mut errors = vec![0.0f32; pixels * lanes];
    errors
        .par_chunks_mut(lanes)
        .enumerate()
        .for_each(|(key, e)| {
            let mut x = [0.0f32; crate::mask::MAX_DIM];
            for k in 0..spp as u64 {
                keys.sample_of_key(key as u32, k, &mut x[..dim]);
                integrands.accumulate(&x[..dim], &mut e[..count]);
            }
            let inv = 1.0 / spp as f32;
            e[..count].iter_mut().for_each(|v| *v *= inv);
        });
    let mut mean = vec![0.0f64; lanes];
    for e in errors.chunks(lanes) {
        for (m, &v) in mean.iter_mut().zip(e) {
            *m += v as f64;
        }
    }
    for e in errors.chunks_mut(lanes) {
        for (v, m) in e.iter_mut().zip(&mean).take(count) {
            *v -= (*m / pixels as f64) as f32;
        }
    }
    errors
}

#[cfg(test)]
mod tests {
    use super::*;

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
                let d = opt.delta_energy(a, b);
                opt.apply(a, b);
                let after = opt.full_energy();
                let scale = before.abs().max(1e-3);
                assert!(
                    ((after - before) - d).abs() < 1e-4 * scale,
                    "swap {a},{b}: ΔE {d} vs {}",
                    after - before
                );
                let f_before = opt.field.clone();
                opt.recompute();
                let worst = f_before
                    .iter()
                    .zip(&opt.field)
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
