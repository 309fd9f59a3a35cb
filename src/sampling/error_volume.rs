//! Volumes annealed on the error of the accumulated frames: the error mask of Belcour & Heitz
//! 2021 carried over time.
//!
//! Every pixel's values over the T frames are a rank-1 lattice shifted by the pixel's mask
//! value m(p):
//!
//! ```text
//!     V(p, t) = m(p) ⊕ c_t,    c_t = frac(t · z / T)   (per dimension, ⊕ the toroidal sum)
//! ```
//!
//! with every z_j coprime with T, so each pixel's T values of every dimension are m(p)_j plus
//! the T multiples of 1/T (stratified, the even spread a filter over time averages at a
//! quasi-Monte Carlo rate) and every slice is m shifted by c_t (its histogram kept, stratified).
//! Frame t at k spp takes the frames renderer's samples V(p, t) ⊕ q_j
//! ([`crate::render::FrameMethod`]: q_j = frac(j · α), α the R_d generator), and a temporal
//! filter with wrapped weights w_l (the weight of frame t − l, [`Filter::wrapped`]: an EMA's
//! α(1 − α)^l in its steady state) makes the estimate
//!
//! ```text
//!     A_f(v, t) = Σ_l w_l (1/k) Σ_j f(v ⊕ c_{t−l} ⊕ q_j).
//! ```
//!
//! z minimises that rule's shift-averaged squared P₂ error (the Korobov kernel of smoothness 2
//! with product weights 0.3, component by component over the coprime residues; ties go to the
//! smallest z_j): every window
//! the filter weighs is spread, not just the whole loop. The mask's values are the paper's
//! stratified start, arranged by the error annealer (`error_anneal.rs`) on the errors
//! e_i(v) = A_{f_i}(v, t_i) − mean over the values of the test integrands f_i, integrand i read
//! at the frame t_i = ⌊i · T / I⌋ so that the I integrands cover the loop's phases. The energy
//! is the squared low-pass error of the filtered frames, as for the error masks.

use serde::{Deserialize, Serialize};

use super::error_anneal::{subtract_lane_means, ErrorAnnealer, LANES};
use super::integrands::TestIntegrands;
use super::key_spec::KeySpec;
use super::optimise::INTEGRAND_STREAM;
use super::wrap_add;
use super::KeyStats;
use crate::error::{Error, Result};
use crate::mask::{check_frames, unit_f32, Filter, Mask, Volume, VolumeStats};
use crate::rng::derive_seed;

/// Versions the volumes an [`ErrorVolumeSpec`] gives: sidecars hold it. Bump it when a change
/// makes a spec's volume differ.
pub const ERROR_VOLUME_VERSION: u32 = 1;

/// Most samples per pixel per frame an error-annealed volume is made for.
pub const MAX_ERROR_VOLUME_SPP: usize = 16;

/// Test integrands of a volume unless asked otherwise: 256 rather than the masks' 64, since the
/// low-pass error of the filtered frames falls with more of them (depth-of-field at 1 spp under
/// ema:0.1, 64³ d = 2: 0.917× golden's with 64, 0.900× with 256, 0.892× with 1024) and a 64³
/// volume still takes about a second.
pub const DEFAULT_VOLUME_INTEGRANDS: usize = 256;

const VALUES_STREAM: u64 = 0xE55A_70B1;

/// Everything that decides an error-annealed volume: the frames, the temporal filter the
/// frames are accumulated with, and the error annealer's settings (the tile, d, the samples
/// per pixel per frame as `spp`, the test integrands, σ_i and the schedule).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ErrorVolumeSpec {
    /// Frames T (1..=256).
    pub frames: usize,
    /// The filter the frames are accumulated with (an EMA, a box of the last n frames, ...).
    pub temporal: Filter,
    /// Tile, dimension, samples per frame, seed, integrands, σ_i and schedule.
    #[serde(flatten)]
    pub anneal: KeySpec,
}

impl Default for ErrorVolumeSpec {
    fn default() -> Self {
        ErrorVolumeSpec {
            frames: crate::mask::DEFAULT_FRAMES,
            temporal: Filter::Ema { alpha: 0.1 },
            anneal: KeySpec {
                width: 64,
                height: 64,
                spp: 1,
                integrands: DEFAULT_VOLUME_INTEGRANDS,
                ..KeySpec::default()
            },
        }
    }
}

impl ErrorVolumeSpec {
    /// Checks every parameter, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        check_frames(self.frames)?;
        self.temporal.validate(true)?;
        self.anneal.validate()?;
        let spp = self.anneal.spp;
        if spp == 0 || spp > MAX_ERROR_VOLUME_SPP {
            return Err(Error::invalid(
                "spp",
                spp,
                format!(
                    "an error-annealed volume is made for 1 to {MAX_ERROR_VOLUME_SPP} samples per pixel per frame"
                ),
            ));
        }
        if self.anneal.progressive {
            return Err(Error::invalid(
                "progressive",
                true,
                "a volume's frames are annealed at their own spp; progressive is for 2-D masks",
            ));
        }
        Ok(())
    }

    /// The filter's weights: entry l weighs frame t − l in frame t's estimate (sum 1).
    pub fn weights(&self) -> Vec<f64> {
        self.temporal.wrapped(self.frames)
    }
}

/// The per-frame points q_j = frac(j · α) (R_d) the frames renderer adds, `spp × dim`.
fn frame_points(spp: usize, dim: usize) -> Vec<f32> {
    let alpha = crate::mask::rd_alpha(dim);
    let mut out = vec![0.0f32; spp * dim];
    for (j, q) in out.chunks_mut(dim).enumerate() {
        for (o, a) in q.iter_mut().zip(&alpha) {
            *o = unit_f32((j as f64 * a).fract());
        }
    }
    out
}

/// The product weight γ of every dimension in the time lattice's criterion: below 1, the 1-D
/// and 2-D projections weigh more than the high-order ones, as for the renderer's integrands
/// (edges in a pair of dimensions, or products of two). With γ = 1, d = 4 took z = (27, 15, 31,
/// 1), whose last dimension steps by 1/64 a frame; γ = 0.3 took (27, 15, 23, 17), which made
/// area-light-dof's filtered frames 0.889× golden's low-pass error at 0.918× its RMSE, against
/// 0.952× and 1.001× (64³, 1 spp, ema:0.1; d = 1 and 2 take the same z either way).
const PROJECTION_WEIGHT: f64 = 0.3;

/// Korobov kernel of smoothness 2: 2π² B₂({x}).
#[inline]
fn korobov(x: f64) -> f64 {
    let x = x - x.floor();
    2.0 * std::f64::consts::PI * std::f64::consts::PI * (x * x - x + 1.0 / 6.0)
}

fn gcd(mut a: usize, mut b: usize) -> usize {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// The generating vector z of the volume's time lattice over `frames` frames in `dim`
/// dimensions, for the filter `weights` (entry l weighs frame t − l) and `spp` samples per
/// frame: component by component, each z_j coprime with the frames (any z_j for one frame)
/// minimising the squared P₂ error of the weighted, randomly shifted rule
///
/// ```text
///     e² = Σ_{a,b} W_a W_b Π_j (1 + γ 2π² B₂({x_aj − x_bj})) − 1,
/// ```
///
/// the points x_{l,i} = frac(−l z / T) ⊕ q_i weighing W = w_l / k. The points' differences
/// depend on (l − l') mod T and the pair (i, i') only, so a candidate costs O(T k² ) and not
/// O(T² k²).
pub fn time_lattice(frames: usize, dim: usize, spp: usize, weights: &[f64]) -> Vec<usize> {
    let t = frames.max(1);
    let k = spp.max(1);
    let q = frame_points(k, dim);
    // c_δ = Σ_l w_l w_{l+δ}: the weight of every pair of frames δ apart.
    let c: Vec<f64> = (0..t)
        .map(|d| (0..t).map(|l| weights[l] * weights[(l + d) % t]).sum())
        .collect();
    // prod[δ][i][i']: the product over the chosen components.
    let mut prod = vec![1.0f64; t * k * k];
    let candidates: Vec<usize> = if t == 1 {
        vec![0]
    } else {
        (1..t).filter(|&z| gcd(z, t) == 1).collect()
    };
    let mut z = Vec::with_capacity(dim);
    for j in 0..dim {
        let factor = |zj: usize, d: usize, i: usize, i2: usize| {
            // frame lag d = l' − l: x_a − x_b = d z / T + q_i − q_i'.
            let x = (d * zj % t) as f64 / t as f64 + q[i * dim + j] as f64 - q[i2 * dim + j] as f64;
            1.0 + PROJECTION_WEIGHT * korobov(x)
        };
        let mut best = (f64::INFINITY, candidates[0]);
        for &zj in &candidates {
            let mut e = 0.0;
            for d in 0..t {
                for i in 0..k {
                    for i2 in 0..k {
                        e += c[d] * prod[(d * k + i) * k + i2] * factor(zj, d, i, i2);
                    }
                }
            }
            if e < best.0 {
                best = (e, zj);
            }
        }
        let zj = best.1;
        for d in 0..t {
            for i in 0..k {
                for i2 in 0..k {
                    prod[(d * k + i) * k + i2] *= factor(zj, d, i, i2);
                }
            }
        }
        z.push(zj);
    }
    z
}

/// Every frame's shift c_t = frac(t · z / T) per dimension, frame-major (T × d).
pub(crate) fn frame_shifts(frames: usize, z: &[usize]) -> Vec<f32> {
    (0..frames)
        .flat_map(|t| {
            z.iter()
                .map(move |&zj| unit_f32((t * zj % frames) as f64 / frames as f64))
        })
        .collect()
}

/// The volume whose frame t is `base` shifted by c_t = frac(t · z / T) (z: one component per
/// dimension of `base`).
pub(crate) fn lattice_volume(base: &Mask, frames: usize, z: &[usize]) -> Volume {
    let d = base.dim();
    let shifts = frame_shifts(frames, z);
    let mut out = Vec::with_capacity(base.values().len() * frames);
    for c in shifts.chunks(d) {
        for p in base.values().chunks(d) {
            out.extend(p.iter().zip(c).map(|(&v, &cj)| wrap_add(v, cj)));
        }
    }
    Volume::new(base.width(), base.height(), frames, d, out)
        .expect("shifted mask values are in [0, 1)")
}

/// An error optimiser's stats as a volume's ([`crate::mask::VolumeStats`], what volume sidecars
/// and the explorer's volume runs report); `finished`: whether the schedule has ended.
pub fn volume_stats(stats: &KeyStats, finished: bool) -> VolumeStats {
    VolumeStats {
        attempts: stats.attempts,
        accepted: stats.accepted,
        energy: stats.energy,
        temperature: stats.temperature,
        progress: stats.progress,
        converged: finished,
        drift: stats.drift,
    }
}

/// Simulated annealing of a volume's base mask on the error of the filtered frames, step by
/// step (see the module docs). The result depends on the seed and the parameters only.
#[derive(Clone, Debug)]
pub struct ErrorVolumeOptimiser {
    core: ErrorAnnealer,
    spec: ErrorVolumeSpec,
    values: Mask,
    z: Vec<usize>,
}

impl ErrorVolumeOptimiser {
    /// Validates `spec`, chooses the time lattice, makes the values' error vectors.
    pub fn new(spec: &ErrorVolumeSpec) -> Result<Self> {
        spec.validate()?;
        let start = std::time::Instant::now();
        let a = &spec.anneal;
        let (t, d, k) = (spec.frames, a.dim, a.spp);
        let weights = spec.weights();
        let z = time_lattice(t, d, k, &weights);
        let values = Mask::stratified(a.width, a.height, d, derive_seed(a.seed, VALUES_STREAM))?;
        let integrands = TestIntegrands::with_edge_width(
            d,
            a.integrands,
            derive_seed(a.seed, INTEGRAND_STREAM),
            a.edge_width,
        );
        let count = integrands.len();
        let lanes = count.div_ceil(LANES) * LANES;
        let phase: Vec<usize> = (0..count).map(|i| i * t / count).collect();
        let q = frame_points(k, d);
        let shifts = frame_shifts(t, &z);
        let errors = volume_errors(&values, &integrands, &shifts, &q, &weights, &phase, lanes);
        let perm = (0..values.pixel_count() as u32).collect();
        let core = ErrorAnnealer::new(a, errors, lanes, 1, perm, start);
        Ok(ErrorVolumeOptimiser {
            core,
            spec: spec.clone(),
            values,
            z,
        })
    }

    /// The specification.
    pub fn spec(&self) -> &ErrorVolumeSpec {
        &self.spec
    }

    /// The time lattice's generating vector z (frame t shifts by frac(t · z / T)).
    pub fn generator(&self) -> &[usize] {
        &self.z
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

    /// E / E_random (1 for a random arrangement).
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

    /// The base mask m as it stands (frame 0 of the volume).
    pub fn mask(&self) -> Mask {
        self.core.arranged(&self.values)
    }

    /// The volume as it stands: slice t is the base mask shifted by c_t.
    pub fn volume(&self) -> Volume {
        lattice_volume(&self.mask(), self.spec.frames, &self.z)
    }
}

/// Each value's error vector: integrand i's filtered estimate at its phase, minus the mean over
/// the values, padded to `lanes`.
fn volume_errors(
    values: &Mask,
    integrands: &TestIntegrands,
    shifts: &[f32],
    q: &[f32],
    weights: &[f64],
    phase: &[usize],
    lanes: usize,
) -> Vec<f32> {
    use rayon::prelude::*;
    let d = values.dim();
    let t = weights.len();
    let k = q.len() / d;
    let count = integrands.len();
    let n = values.pixel_count();
    let mut errors = vec![0.0f32; n * lanes];
    errors.par_chunks_mut(lanes).enumerate().for_each(|(v, e)| {
        let value = values.pixel(v);
        let mut x = [0.0f32; crate::mask::MAX_DIM];
        let mut f = vec![0.0f32; count];
        let mut acc = vec![0.0f64; count];
        for s in 0..t {
            f.iter_mut().for_each(|y| *y = 0.0);
            let c = &shifts[s * d..(s + 1) * d];
            for j in 0..k {
                for ((o, (&m, &cj)), &qj) in x[..d]
                    .iter_mut()
                    .zip(value.iter().zip(c))
                    .zip(&q[j * d..(j + 1) * d])
                {
                    *o = wrap_add(wrap_add(m, cj), qj);
                }
                integrands.accumulate(&x[..d], &mut f);
            }
            for ((a, &fi), &ti) in acc.iter_mut().zip(&f).zip(phase) {
                // frame s is l = t_i − s frames before integrand i's frame.
                *a += weights[(ti + t - s) % t] * fi as f64 / k as f64;
            }
        }
        for (o, &a) in e.iter_mut().zip(&acc) {
            *o = a as f32;
        }
    });
    subtract_lane_means(&mut errors, lanes, count);
    errors
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small(frames: usize, dim: usize, spp: usize) -> ErrorVolumeSpec {
        ErrorVolumeSpec {
            frames,
            temporal: Filter::Ema { alpha: 0.1 },
            anneal: KeySpec {
                width: 16,
                height: 12,
                dim,
                spp,
                seed: 5,
                integrands: 16,
                attempts_per_pixel: 32.0,
                ..KeySpec::default()
            },
        }
    }

    /// Every pixel's T values of every dimension are its base value plus each multiple of 1/T
    /// once, and every slice holds the base mask's values shifted by the same c_t.
    #[test]
    fn every_pixel_walks_a_stratified_lattice_and_slices_are_shifted_masks() {
        for (t, d) in [(16usize, 1usize), (64, 2), (12, 3)] {
            let mut opt = ErrorVolumeOptimiser::new(&small(t, d, 1)).unwrap();
            opt.step(2000);
            let (m, v) = (opt.mask(), opt.volume());
            for (j, &zj) in opt.generator().iter().enumerate() {
                assert_eq!(gcd(zj, t), 1, "z = {:?}", opt.generator());
                for p in 0..m.pixel_count() {
                    let mut steps: Vec<usize> = (0..t)
                        .map(|s| {
                            let x = v.slice_values(s)[p * d + j] as f64;
                            let base = m.pixel(p)[j] as f64;
                            ((x - base).rem_euclid(1.0) * t as f64).round() as usize % t
                        })
                        .collect();
                    steps.sort_unstable();
                    assert_eq!(steps, (0..t).collect::<Vec<_>>(), "pixel {p}, dim {j}");
                }
            }
            assert_eq!(v.slice(0), m);
        }
    }

    /// The search's z is the best coprime component at every step: no other residue in its
    /// place lowers the criterion (recomputed here over all pairs of points, O(T² k²)).
    #[test]
    fn each_component_of_the_time_lattice_minimises_the_weighted_error() {
        let (t, d, k) = (32usize, 2usize, 2usize);
        let w = Filter::Ema { alpha: 0.2 }.wrapped(t);
        let z = time_lattice(t, d, k, &w);
        let q = frame_points(k, d);
        let error = |z: &[usize]| -> f64 {
            let mut e = 0.0;
            for l in 0..t {
                for i in 0..k {
                    for l2 in 0..t {
                        for i2 in 0..k {
                            let p: f64 = z
                                .iter()
                                .enumerate()
                                .map(|(j, &zj)| {
                                    let xa = (t - l) * zj % t;
                                    let xb = (t - l2) * zj % t;
                                    let x = (xa as f64 - xb as f64) / t as f64
                                        + q[i * d + j] as f64
                                        - q[i2 * d + j] as f64;
                                    1.0 + PROJECTION_WEIGHT * korobov(x)
                                })
                                .product();
                            e += w[l] * w[l2] * p / (k * k) as f64;
                        }
                    }
                }
            }
            e - 1.0
        };
        for j in 0..d {
            let best = error(&z[..=j]);
            for cand in (1..t).filter(|&c| gcd(c, t) == 1) {
                let mut other = z[..=j].to_vec();
                other[j] = cand;
                assert!(
                    error(&other) >= best - 1e-9 * best.abs(),
                    "component {j}: {cand} beats {}",
                    z[j]
                );
            }
        }
        // An EMA's window wants consecutive frames far apart: z_1 = 1 (frames in order) is
        // not chosen.
        assert_ne!(z[0], 1);
    }

    /// ΔE over swaps of base-mask values equals the change of the recomputed energy.
    #[test]
    fn delta_energy_matches_a_recompute() {
        for spec in [small(16, 1, 1), small(8, 2, 3), small(10, 4, 1)] {
            let mut opt = ErrorVolumeOptimiser::new(&spec).unwrap();
            opt.core
                .assert_delta_matches_recompute(&[(0, 1), (5, 17), (3, 150), (191, 0)]);
        }
    }

    /// The error vectors are the filtered estimates: for one value, integrand 0 (phase 0)
    /// evaluated by hand over the frames equals its error plus the mean.
    #[test]
    fn the_error_vector_is_the_filtered_estimate() {
        let spec = small(8, 2, 2);
        let a = &spec.anneal;
        let values = Mask::stratified(a.width, a.height, 2, 9).unwrap();
        let integrands = TestIntegrands::with_edge_width(2, 3, 4, a.edge_width);
        let w = spec.weights();
        let z = time_lattice(8, 2, 2, &w);
        let q = frame_points(2, 2);
        let shifts = frame_shifts(8, &z);
        let phase = vec![0, 2, 5];
        let e = volume_errors(&values, &integrands, &shifts, &q, &w, &phase, 8);
        let estimate = |v: usize, i: usize| -> f64 {
            let mut total = 0.0;
            for (l, &wl) in w.iter().enumerate() {
                let s = (phase[i] + 8 - l) % 8;
                for j in 0..2 {
                    let x: Vec<f32> = (0..2)
                        .map(|dd| {
                            wrap_add(
                                wrap_add(values.pixel(v)[dd], shifts[s * 2 + dd]),
                                q[j * 2 + dd],
                            )
                        })
                        .collect();
                    let mut f = vec![0.0f32; 3];
                    integrands.accumulate(&x, &mut f);
                    total += wl * f[i] as f64 / 2.0;
                }
            }
            total
        };
        let n = values.pixel_count();
        for i in 0..3 {
            let mean = (0..n).map(|v| estimate(v, i)).sum::<f64>() / n as f64;
            for v in [0usize, 7, 100] {
                let want = estimate(v, i) - mean;
                assert!(
                    (e[v * 8 + i] as f64 - want).abs() < 1e-5,
                    "value {v}, integrand {i}: {} vs {want}",
                    e[v * 8 + i]
                );
            }
        }
    }

    /// Annealing lowers the energy well below a random arrangement's, keeps the base values
    /// and follows the seed whatever the steps.
    #[test]
    fn annealing_lowers_the_energy_and_follows_the_seed() {
        let spec = small(16, 2, 1);
        let mut opt = ErrorVolumeOptimiser::new(&spec).unwrap();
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
        let mut again = ErrorVolumeOptimiser::new(&spec).unwrap();
        again.step(700);
        again.step(u64::MAX);
        assert_eq!(again.volume(), opt.volume());
        let mut other = spec.clone();
        other.anneal.seed += 1;
        let mut o = ErrorVolumeOptimiser::new(&other).unwrap();
        o.run();
        assert_ne!(o.volume(), opt.volume());
    }

    #[test]
    fn bad_specs_are_named() {
        let message =
            |spec: ErrorVolumeSpec| ErrorVolumeOptimiser::new(&spec).unwrap_err().to_string();
        assert!(message(small(0, 2, 1)).starts_with("frames"));
        assert!(message(small(16, 2, 17)).starts_with("spp"));
        let mut s = small(16, 2, 1);
        s.temporal = Filter::Ema { alpha: 1.5 };
        assert!(message(s).starts_with("alpha"));
        let mut s = small(16, 2, 1);
        s.anneal.progressive = true;
        assert!(message(s).starts_with("progressive"));
    }
}
