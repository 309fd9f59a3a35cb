//! The annealer shared by the error-driven optimisers: items (key-table keys, mask values)
//! with error vectors e on test integrands are permuted over a tile's pixels to minimise
//!
//! ```text
//!     E = Σ_p Σ_q exp(−‖p − q‖² / σ_i²) ⟨e(p), e(q)⟩
//! ```
//!
//! on the torus (see [`super::KeyOptimiser`] for why this is the squared low-pass error). With
//! F(p) = Σ_q K(p − q) e(q) kept per pixel, swapping the items of a and b (δ = e(b) − e(a))
//! changes E by `2 δ·(F(a) − F(b)) + 2 ‖δ‖² (K(0) − K(a − b))`: O(T) per attempt, and an
//! accepted swap updates F in the two kernel windows.
//!
//! The schedule runs in phases of `PHASE_ATTEMPTS_PER_PIXEL` attempts per pixel. In each
//! phase the tile, rotated by a random number of rows, is cut into row bands; both pixels of a
//! swap lie in one band, at least the kernel's radius from its edges, so every ΔE a band reads
//! and every F it writes are its own, and the bands run in parallel (rayon) with seeds of their
//! own. The arrangement depends on the seed and the parameters, not on the thread count or on
//! how the schedule is cut into steps (a step runs whole phases). Tiles lower than two bands
//! run as one band that wraps around.

use rayon::prelude::*;

use super::key_spec::{KeySpec, TileKernel};
use crate::mask::Mask;
use crate::rng::{derive_seed, Rng};
use crate::simd::{run_widest, WideLoop};

/// Lanes of the error vectors (their length is padded to a multiple of it).
pub(crate) const LANES: usize = 8;
const ANNEAL_STREAM: u64 = 0xA22E_A100;
/// Swap attempts per pixel in one phase of the banded schedule.
pub(super) const PHASE_ATTEMPTS_PER_PIXEL: u64 = 4;
/// Tiles this many rows high or more are split into row bands annealed in parallel.
const BAND_ROWS: usize = 64;
/// A band keeps at least this many rows outside its margins.
const MIN_FREE_ROWS: usize = 8;

/// Progress of an error-driven optimisation (keys or mask values).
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
    /// E over its mean for a random arrangement of the same items (1 = white noise); about the
    /// squared low-pass error on the test integrands relative to white.
    pub energy_ratio: f64,
    /// Temperature of the last attempt.
    pub temperature: f64,
    /// Share of the schedule done, in [0, 1].
    pub progress: f64,
    /// Largest |running − recomputed| energy seen at a recompute, relative to the energy.
    pub drift: f64,
    /// Wall time spent in the steps and set-up, seconds.
    pub seconds: f64,
}

/// Simulated annealing of a permutation of items with error vectors, driven step by step
/// (see the module docs).
#[derive(Clone, Debug)]
pub(crate) struct ErrorAnnealer {
    pub(super) spec: KeySpec,
    /// How many prefixes the error vectors hold (one set of T lanes each, the last the full
    /// spp).
    pub(super) prefixes: usize,
    /// Lanes per error vector (T padded).
    pub(super) lanes: usize,
    /// Error vector of each item, item-major.
    pub(super) errors: Vec<f32>,
    /// F(p) per pixel, pixel-major, in the rotated frame (see `shift`).
    pub(super) field: Vec<f32>,
    /// The item of each pixel, in the rotated frame.
    pub(super) perm: Vec<u32>,
    /// Row r of `field` and `perm` is row (r + shift) mod height of the tile.
    pub(super) shift: usize,
    pub(super) kernel: TileKernel,
    /// The kernel window as (column offset mod width, signed row offset, weight).
    pub(super) window: Vec<(usize, isize, f32)>,
    /// Bands per phase (1: the whole tile, wrapping around).
    pub(super) bands: usize,
    /// Rows at each band edge where no swap happens (the kernel's row radius).
    pub(super) margin: usize,
    pub(super) rng: Rng,
    pub(super) energy: f64,
    pub(super) random_energy: f64,
    pub(super) start_temperature: f64,
    pub(super) attempts: u64,
    pub(super) accepted: u64,
    pub(super) drift: f64,
    pub(super) seconds: f64,
}

/// What the swaps of one band read: shared by every band of a phase.
struct BandShared<'a> {
    width: usize,
    height: usize,
    lanes: usize,
    errors: &'a [f32],
    kernel: &'a TileKernel,
    window: &'a [(usize, isize, f32)],
    local_fraction: f64,
    local_radius: usize,
    temperature: f64,
}

/// One band's rows of F and of the permutation, and where its swaps may fall.
struct Band<'a> {
    field: &'a mut [f32],
    perm: &'a mut [u32],
    rows: usize,
    /// Whether rows wrap around (the whole tile as one band).
    wraps: bool,
    /// Rows [lo, hi) hold the pixels that may swap.
    lo: usize,
    hi: usize,
}

impl<'a> BandShared<'a> {
    /// What every band of a phase at `temperature` reads.
    fn new(
        spec: &KeySpec,
        lanes: usize,
        errors: &'a [f32],
        kernel: &'a TileKernel,
        window: &'a [(usize, isize, f32)],
        temperature: f64,
    ) -> Self {
        BandShared {
            width: spec.width,
            height: spec.height,
            lanes,
            errors,
            kernel,
            window,
            local_fraction: spec.local_fraction,
            local_radius: spec.local_radius,
            temperature,
        }
    }

    /// A swap proposal in the band: a uniform pixel of its free rows and a partner near it or
    /// anywhere there; `None` when the near partner falls outside them.
    #[inline(always)]
    fn propose(&self, band: &Band, rng: &mut Rng) -> Option<(usize, usize)> {
        let w = self.width;
        let free = (band.hi - band.lo) * w;
        let a = band.lo * w + rng.index(free);
        if rng.next_f64() < self.local_fraction {
            let r = self.local_radius as i64;
            let side = 2 * r + 1;
            let mut o = rng.below((side * side - 1) as u64) as i64;
            if o >= side * r + r {
                o += 1; // skip the centre
            }
            let (dx, dy) = (o % side - r, o / side - r);
            let x = ((a % w) as i64 + dx).rem_euclid(w as i64) as usize;
            let mut y = (a / w) as i64 + dy;
            if band.wraps {
                y = y.rem_euclid(band.rows as i64);
            } else if y < band.lo as i64 || y >= band.hi as i64 {
                return None;
            }
            Some((a, y as usize * w + x))
        } else {
            Some((a, band.lo * w + rng.index(free)))
        }
    }

    /// ΔE of swapping the items of the band's pixels a and b.
    #[inline(always)]
    fn delta_energy(&self, band: &Band, a: usize, b: usize) -> f64 {
        let lanes = self.lanes;
        let (ka, kb) = (band.perm[a] as usize, band.perm[b] as usize);
        let ea = &self.errors[ka * lanes..(ka + 1) * lanes];
        let eb = &self.errors[kb * lanes..(kb + 1) * lanes];
        let fa = &band.field[a * lanes..(a + 1) * lanes];
        let fb = &band.field[b * lanes..(b + 1) * lanes];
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
        let (w, h) = (self.width, self.height);
        let ox = (b % w + w - a % w) % w;
        // Rows of a band are rows of the tile (mod height) in the same order.
        let oy = ((b / w) as i64 - (a / w) as i64).rem_euclid(h as i64) as usize;
        let k0 = self.kernel.weights[0] as f64;
        2.0 * s1 + 2.0 * s2 * (k0 - self.kernel.at(ox, oy) as f64)
    }

    /// Swaps the items of the band's pixels a and b and updates F over the union of their kernel
    /// windows: F(r) += (K(r − a) − K(r − b)) δ, one pass per pixel of the union.
    #[inline(always)]
    fn apply(&self, band: &mut Band, a: usize, b: usize, delta: &mut [f32]) {
        let lanes = self.lanes;
        let (ka, kb) = (band.perm[a] as usize, band.perm[b] as usize);
        for (t, d) in delta.iter_mut().enumerate() {
            *d = self.errors[kb * lanes + t] - self.errors[ka * lanes + t];
        }
        let (w, h) = (self.width, self.height as isize);
        let (ax, ay) = (a % w, (a / w) as isize);
        let (bx, by) = (b % w, (b / w) as isize);
        // b − a, wrapped.
        let ox = (bx + w - ax) % w;
        let oy = by - ay;
        let rows = band.rows as isize;
        let add = |x: usize, y: isize, weight: f32, field: &mut [f32]| {
            let row = if band.wraps { y.rem_euclid(rows) } else { y };
            let r = row as usize * w + x % w;
            let f = &mut field[r * lanes..(r + 1) * lanes];
            for (fv, &d) in f.iter_mut().zip(delta.iter()) {
                *fv += weight * d;
            }
        };
        for &(dx, dy, k) in self.window {
            // r = a + (dx, dy); r − b = (dx − ox, dy − oy).
            let kb = self
                .kernel
                .at((dx + w - ox) % w, (dy - oy).rem_euclid(h) as usize);
            add(ax + dx, ay + dy, k - kb, band.field);
        }
        for &(dx, dy, k) in self.window {
            // r = b + (dx, dy), done above when it is in a's window too.
            if self
                .kernel
                .at((dx + ox) % w, (dy + oy).rem_euclid(h) as usize)
                != 0.0
            {
                continue;
            }
            add(bx + dx, by + dy, -k, band.field);
        }
        band.perm.swap(a, b);
    }

    /// Runs `attempts` Metropolis attempts in the band, built for the widest instruction set;
    /// returns (accepted, ΔE sum).
    fn run(&self, band: &mut Band, rng: Rng, attempts: u64) -> (u64, f64) {
        run_widest(BandJob {
            shared: self,
            band,
            rng,
            attempts,
        })
    }

    #[inline(always)]
    fn run_here(&self, band: &mut Band, mut rng: Rng, attempts: u64) -> (u64, f64) {
        let mut delta = vec![0.0f32; self.lanes];
        let (mut accepted, mut change) = (0u64, 0.0f64);
        for _ in 0..attempts {
            let Some((a, b)) = self.propose(band, &mut rng) else {
                continue;
            };
            if a == b {
                continue;
            }
            let d = self.delta_energy(band, a, b);
            if crate::metropolis::accepts(&mut rng, d, self.temperature) {
                self.apply(band, a, b, &mut delta);
                change += d;
                accepted += 1;
            }
        }
        (accepted, change)
    }
}

/// One band's share of a phase, as a loop for [`run_widest`].
struct BandJob<'s, 'a, 'b> {
    shared: &'s BandShared<'a>,
    band: &'s mut Band<'b>,
    rng: Rng,
    attempts: u64,
}

impl WideLoop for BandJob<'_, '_, '_> {
    type Output = (u64, f64);
    #[inline(always)]
    fn run(self) -> (u64, f64) {
        self.shared.run_here(self.band, self.rng, self.attempts)
    }
}

/// F for a run of pixels: Σ_q K(p − q) e(q) in f32, as a loop for [`run_widest`].
struct WindowSums<'a> {
    width: usize,
    height: usize,
    lanes: usize,
    first: usize,
    perm: &'a [u32],
    errors: &'a [f32],
    window: &'a [(usize, usize, f32)],
    out: &'a mut [f32],
}

impl WideLoop for WindowSums<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let (w, h, lanes) = (self.width, self.height, self.lanes);
        for (i, acc) in self.out.chunks_mut(lanes).enumerate() {
            let p = self.first + i;
            let (x, y) = (p % w, p / w);
            acc.fill(0.0);
            for &(dx, dy, k) in self.window {
                let q = ((y + dy) % h) * w + (x + dx) % w;
                let key = self.perm[q] as usize;
                let eq = &self.errors[key * lanes..(key + 1) * lanes];
                for (a, &e) in acc.iter_mut().zip(eq) {
                    *a += k * e;
                }
            }
        }
    }
}

impl ErrorAnnealer {
    /// The annealer of the items whose error vectors are `errors` (item-major, `lanes` values
    /// each), starting from the arrangement `perm` (pixel p holds item `perm[p]`), with the
    /// image kernel and schedule of `spec` (validated by the caller). `start` is when the
    /// caller's set-up began (its time counts in the stats).
    pub(crate) fn new(
        spec: &KeySpec,
        errors: Vec<f32>,
        lanes: usize,
        prefixes: usize,
        perm: Vec<u32>,
        start: std::time::Instant,
    ) -> Self {
        let (w, h) = (spec.width, spec.height);
        let pixels = w * h;
        let kernel = TileKernel::new(w, h, spec.sigma_image);
        let window: Vec<(usize, isize, f32)> = kernel
            .window
            .iter()
            .map(|&(ox, oy, k)| {
                let dy = if oy > h / 2 {
                    oy as isize - h as isize
                } else {
                    oy as isize
                };
                (ox, dy, k)
            })
            .collect();
        let margin = window
            .iter()
            .map(|&(_, dy, _)| dy.unsigned_abs())
            .max()
            .unwrap_or(0);
        let mut bands = (h / BAND_ROWS).max(1);
        if h / bands < 2 * margin + MIN_FREE_ROWS || 2 * margin >= h / 2 {
            bands = 1;
        }
        let norm2: f64 = errors.iter().map(|&e| e as f64 * e as f64).sum();
        let random_energy = if pixels > 1 {
            norm2 * (kernel.weights[0] as f64 - kernel.off_diagonal_sum() / (pixels - 1) as f64)
        } else {
            norm2 * kernel.weights[0] as f64
        };
        let mut opt = ErrorAnnealer {
            spec: spec.clone(),
            prefixes,
            lanes,
            errors,
            field: vec![0.0; pixels * lanes],
            perm,
            shift: 0,
            kernel,
            window,
            bands,
            margin,
            rng: Rng::new(derive_seed(spec.seed, ANNEAL_STREAM)),
            energy: 0.0,
            random_energy,
            start_temperature: 0.0,
            attempts: 0,
            accepted: 0,
            drift: 0.0,
            seconds: 0.0,
        };
        opt.energy = opt.recompute();
        opt.calibrate();
        opt.seconds = start.elapsed().as_secs_f64();
        opt
    }

    /// The specification.
    pub(crate) fn spec(&self) -> &KeySpec {
        &self.spec
    }

    /// Whether the whole schedule has run.
    pub(crate) fn finished(&self) -> bool {
        self.attempts >= self.spec.total_attempts()
    }

    /// The current energy.
    pub(crate) fn energy(&self) -> f64 {
        self.energy
    }

    /// Row bands a phase is cut into (1: the tile is too low to split).
    pub(crate) fn bands(&self) -> usize {
        self.bands
    }

    /// The energy recomputed from scratch (the kernel-window sums F in f32, Σ_p ⟨e(p), F(p)⟩
    /// in f64), without changing the optimiser.
    pub(crate) fn full_energy(&self) -> f64 {
        let mut field = vec![0.0f32; self.field.len()];
        self.window_sums(&mut field);
        self.energy_of(&field)
    }

    #[inline]
    fn error_at(&self, pixel: usize) -> &[f32] {
        let k = self.perm[pixel] as usize;
        &self.errors[k * self.lanes..(k + 1) * self.lanes]
    }

    /// Σ_q K(p − q) e(q) for every pixel p into `out` (pixel-major), in row blocks in parallel.
    pub(super) fn window_sums(&self, out: &mut [f32]) {
        let (w, lanes) = (self.spec.width, self.lanes);
        let block = w * 8;
        out.par_chunks_mut(block * lanes)
            .enumerate()
            .for_each(|(i, out)| {
                run_widest(WindowSums {
                    width: w,
                    height: self.spec.height,
                    lanes,
                    first: i * block,
                    perm: &self.perm,
                    errors: &self.errors,
                    window: &self.kernel.window,
                    out,
                })
            });
    }

    /// Σ_p ⟨e(p), field(p)⟩ in f64.
    fn energy_of(&self, field: &[f32]) -> f64 {
        field
            .par_chunks(self.lanes)
            .enumerate()
            .map(|(p, f)| {
                self.error_at(p)
                    .iter()
                    .zip(f)
                    .map(|(&a, &b)| a as f64 * b as f64)
                    .sum::<f64>()
            })
            .sum()
    }

    /// Rebuilds F from the permutation and returns the exact energy.
    pub(super) fn recompute(&mut self) -> f64 {
        let mut field = std::mem::take(&mut self.field);
        self.window_sums(&mut field);
        self.field = field;
        self.energy_of(&self.field)
    }

    /// The whole tile as one wrapping band (the calibration and the tests use it).
    fn whole(&mut self) -> (BandShared<'_>, Band<'_>) {
        let h = self.spec.height;
        (
            BandShared::new(
                &self.spec,
                self.lanes,
                &self.errors,
                &self.kernel,
                &self.window,
                0.0,
            ),
            Band {
                field: &mut self.field,
                perm: &mut self.perm,
                rows: h,
                wraps: true,
                lo: 0,
                hi: h,
            },
        )
    }

    /// T₀ from the mean uphill ΔE of sampled proposals, so that it is accepted with the
    /// start acceptance.
    fn calibrate(&mut self) {
        let mut rng = Rng::new(derive_seed(self.spec.seed, ANNEAL_STREAM ^ 1));
        let (mut sum, mut count) = (0.0f64, 0u64);
        {
            let (shared, band) = self.whole();
            for _ in 0..2048 {
                let Some((a, b)) = shared.propose(&band, &mut rng) else {
                    continue;
                };
                if a == b {
                    continue;
                }
                let d = shared.delta_energy(&band, a, b);
                if d > 0.0 {
                    sum += d;
                    count += 1;
                }
            }
        }
        self.start_temperature =
            crate::metropolis::start_temperature(sum, count, self.spec.start_acceptance);
    }

    /// ΔE of swapping the items of pixels a and b (indices of the rotated frame).
    #[cfg(test)]
    pub(super) fn delta_energy(&mut self, a: usize, b: usize) -> f64 {
        let (shared, band) = self.whole();
        shared.delta_energy(&band, a, b)
    }

    /// Swaps the items of a and b (indices of the rotated frame) and updates F.
    #[cfg(test)]
    pub(super) fn apply(&mut self, a: usize, b: usize) {
        let mut delta = vec![0.0f32; self.lanes];
        let (shared, mut band) = self.whole();
        shared.apply(&mut band, a, b, &mut delta);
    }

    /// Asserts, for each pair in turn, that the ΔE of swapping its items equals the change of
    /// the recomputed energy (to 1e-4 of the energy) once the swap is applied.
    #[cfg(test)]
    pub(super) fn assert_delta_matches_recompute(&mut self, pairs: &[(usize, usize)]) {
        for &(a, b) in pairs {
            let before = self.full_energy();
            let delta = self.delta_energy(a, b);
            self.apply(a, b);
            let after = self.full_energy();
            let scale = before.abs().max(1e-3);
            assert!(
                ((after - before) - delta).abs() < 1e-4 * scale,
                "swap {a},{b}: ΔE {delta} vs {}",
                after - before
            );
        }
    }

    fn temperature_at(&self, attempt: u64) -> f64 {
        crate::metropolis::geometric_temperature(
            attempt,
            self.spec.total_attempts(),
            self.start_temperature,
            self.spec.end_ratio,
        )
    }

    /// One phase of up to `attempts` attempts: rotate, cut into bands, anneal them in parallel.
    /// Returns the temperature it ran at.
    fn phase(&mut self, attempts: u64) -> f64 {
        let (w, h) = (self.spec.width, self.spec.height);
        let temperature = self.temperature_at(self.attempts);
        let phase_seed = self.rng.next_u64();
        let bands = self.bands;
        if bands > 1 {
            let turn = self.rng.index(h);
            self.field.rotate_left(turn * w * self.lanes);
            self.perm.rotate_left(turn * w);
            self.shift = (self.shift + turn) % h;
        }
        let rows = h / bands;
        let per_band = attempts / bands as u64;
        let shared = BandShared::new(
            &self.spec,
            self.lanes,
            &self.errors,
            &self.kernel,
            &self.window,
            temperature,
        );
        let margin = if bands > 1 { self.margin } else { 0 };
        let wraps = bands == 1;
        // The last band takes the rows left over when `bands` does not divide the height.
        let mut parts = Vec::with_capacity(bands);
        let (mut field, mut perm) = (&mut self.field[..], &mut self.perm[..]);
        for i in 0..bands {
            let n = if i + 1 == bands { h - rows * i } else { rows };
            let (f, rest_f) = field.split_at_mut(n * w * self.lanes);
            let (p, rest_p) = perm.split_at_mut(n * w);
            (field, perm) = (rest_f, rest_p);
            parts.push(Band {
                field: f,
                perm: p,
                rows: n,
                wraps,
                lo: margin,
                hi: n - margin,
            });
        }
        let results: Vec<(u64, f64)> = parts
            .par_iter_mut()
            .enumerate()
            .map(|(i, band)| {
                let rng = Rng::new(derive_seed(phase_seed, i as u64));
                shared.run(band, rng, per_band)
            })
            .collect();
        for (accepted, change) in results {
            self.accepted += accepted;
            self.energy += change;
        }
        self.attempts += per_band * bands as u64;
        temperature
    }

    /// Runs the schedule in whole phases until at least `budget` more attempts are done or it
    /// ends, and returns the progress. The energy is recomputed from scratch every 64 attempts
    /// per pixel and at the schedule's end.
    pub(crate) fn step(&mut self, budget: u64) -> KeyStats {
        let start = std::time::Instant::now();
        let total = self.spec.total_attempts();
        let end = self.attempts.saturating_add(budget).min(total);
        let pixels = (self.spec.width * self.spec.height) as u64;
        let phase_len = (PHASE_ATTEMPTS_PER_PIXEL * pixels).max(self.bands as u64);
        let interval = 64 * pixels;
        let accepted_before = self.accepted;
        let attempts_before = self.attempts;
        let mut temperature = self.temperature_at(self.attempts);
        while self.attempts < end {
            let before = self.attempts;
            // Whole phases only, the last one cut to the schedule's end.
            temperature = self.phase(phase_len.min(total - self.attempts));
            if self.attempts == before {
                // Fewer attempts left than bands: the schedule is done.
                self.attempts = total;
            }
            if self.attempts / interval != before / interval || self.attempts >= total {
                let exact = self.recompute();
                if exact.abs() > 0.0 {
                    self.drift = self.drift.max((self.energy - exact).abs() / exact.abs());
                }
                self.energy = exact;
            }
        }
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
    pub(crate) fn energy_ratio(&self) -> f64 {
        if self.random_energy > 0.0 {
            self.energy / self.random_energy
        } else {
            0.0
        }
    }

    /// Runs the whole remaining schedule.
    pub(crate) fn run(&mut self) -> KeyStats {
        self.step(u64::MAX)
    }

    /// Number of test integrands T.
    pub(crate) fn integrands(&self) -> usize {
        self.spec.integrands
    }

    /// Each pixel's error on test integrand `t` (< T) at the full spp (the longest prefix of
    /// a progressive table) with the items as they stand, row-major over the tile: the image
    /// whose spectrum the optimiser makes blue.
    pub(crate) fn error_image(&self, t: usize) -> Vec<f32> {
        let count = self.spec.integrands;
        let t = (self.prefixes - 1) * count + t.min(count.saturating_sub(1));
        self.tile_perm()
            .iter()
            .map(|&k| self.errors[k as usize * self.lanes + t])
            .collect()
    }

    /// The item of each pixel in tile order: the frame's rotation undone (tile row y is row
    /// (y − shift) mod height of `perm`).
    pub(super) fn tile_perm(&self) -> Vec<u32> {
        let (w, h) = (self.spec.width, self.spec.height);
        let mut perm = self.perm.clone();
        perm.rotate_right((self.shift % h) * w);
        perm
    }

    /// The mask whose items are the pixels of `values` (item v is pixel v's value), as the
    /// annealer has arranged them: pixel p holds the value of the item placed there.
    pub(super) fn arranged(&self, values: &Mask) -> Mask {
        let mut out = Vec::with_capacity(values.values().len());
        for v in self.tile_perm() {
            out.extend_from_slice(values.pixel(v as usize));
        }
        Mask::new(values.width(), values.height(), values.dim(), out)
            .expect("a permutation of a mask is a mask")
    }
}

/// Centres the first `used` lanes of every error vector (`lanes` values each) on their mean
/// over the items (summed and divided in f64); returns the means.
pub(super) fn subtract_lane_means(errors: &mut [f32], lanes: usize, used: usize) -> Vec<f64> {
    let items = errors.len() / lanes;
    let mut mean = vec![0.0f64; used];
    for e in errors.chunks(lanes) {
        for (m, &v) in mean.iter_mut().zip(e) {
            *m += v as f64;
        }
    }
    mean.iter_mut().for_each(|m| *m /= items as f64);
    for e in errors.chunks_mut(lanes) {
        for (v, m) in e.iter_mut().zip(&mean) {
            *v -= *m as f32;
        }
    }
    mean
}
