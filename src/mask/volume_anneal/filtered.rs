//! The annealer of the filter-adapted energy: E = Σ c·(A ⋆ c) over the volume, c = v − ½ (per
//! dimension, summed over d), A the autocorrelation of the combined filter (`filters`):
//!
//! - separate: A(δx, δy, δt) = w·a_x(δx)a_y(δy)·[δt = 0] + (1 − w)·a_t(δt)·[δx = δy = 0];
//! - product:  A(δx, δy, δt) = a_x(δx)a_y(δy)a_t(δt).
//!
//! E is the squared response ‖k ⋆ c‖² of the centred values to the filter. The run keeps the
//! filtered field G = A ⋆ c, so a swap of a and b within frame t, δ = c_b − c_a, changes E by
//! 2δ·(G_a − G_b) + |δ|²·(2A(0) − 2A(a − b)), O(d); an accepted swap adds δ·(A(· − a) − A(· − b))
//! to G over A's support. The attempts run one after another on one thread.

use crate::error::Result;
use crate::mask::anneal::config::AnnealConfig;
use crate::mask::anneal::metropolis::{accepts, temperature_at, TEMPERATURE_BLOCK};
use crate::mask::anneal::proposals::propose;
use crate::mask::anneal::value_moves::ValueIndex;
use crate::mask::sample_mask::Mask;
use crate::mask::volume::Volume;
use crate::rng::{derive_seed, Rng};

use super::annealer::calibrated_temperature;
use super::filters::{Combine, Filter};

/// Stream of the calibration's random choices.
const CALIBRATION_STREAM: u64 = 0xCA1D;
/// Stream of the attempts' random choices.
const ATTEMPT_STREAM: u64 = 0xF117;

/// One axis's kept autocorrelation: the full table and the offsets where it is not 0.
#[derive(Clone, Debug)]
struct Axis {
    table: Vec<f64>,
    support: Vec<usize>,
}

impl Axis {
    fn new(filter: &Filter, len: usize) -> Axis {
        let table = filter.autocorrelation(len);
        let support = (0..len).filter(|&d| table[d] != 0.0).collect();
        Axis { table, support }
    }
}

/// The filter-adapted energy's tables and the volume with its filtered field.
#[derive(Clone, Debug)]
pub(crate) struct FilterRun {
    pub volume: Volume,
    /// G = A ⋆ c, (T, H, W, d) as the volume.
    field: Vec<f64>,
    ax: Axis,
    ay: Axis,
    at: Axis,
    /// The spatial share w (1 for the product).
    spatial_weight: f64,
    product: bool,
    values: Option<Vec<ValueIndex>>,
    config: AnnealConfig,
    rng: Rng,
    pub energy: f64,
    pub start_temperature: f64,
    pub attempts: u64,
    pub accepted: u64,
    /// Attempts of the whole schedule.
    pub total: u64,
}

impl FilterRun {
    /// A run from the frames' start masks.
    pub fn new(
        masks: Vec<Mask>,
        spatial: Filter,
        temporal: Filter,
        combine: Combine,
        config: AnnealConfig,
        total: u64,
    ) -> Result<Self> {
        let values = (config.value_moves.fraction > 0.0).then(|| {
            masks
                .iter()
                .map(|m| {
                    ValueIndex::new(m, config.value_moves.neighbours_for(m.pixel_count()), false)
                })
                .collect()
        });
        let volume = Volume::from_slices(&masks)?;
        let (w, h, t) = (volume.width(), volume.height(), volume.frames());
        let (spatial_weight, product) = match combine {
            Combine::Separate { spatial_weight } => (spatial_weight, false),
            Combine::Product => (1.0, true),
        };
        let mut run = FilterRun {
            field: Vec::new(),
            ax: Axis::new(&spatial, w),
            ay: Axis::new(&spatial, h),
            at: Axis::new(&temporal, t),
            spatial_weight,
            product,
            values,
            rng: Rng::new(derive_seed(config.seed, ATTEMPT_STREAM)),
            config,
            volume,
            energy: 0.0,
            start_temperature: 0.0,
            attempts: 0,
            accepted: 0,
            total,
        };
        run.recompute();
        run.calibrate();
        Ok(run)
    }

    /// Recomputes G and E from scratch; returns the relative drift of the running energy.
    pub fn recompute(&mut self) -> f64 {
        self.field = self.filtered_field();
        let c = centred(&self.volume);
        let fresh: f64 = c.iter().zip(&self.field).map(|(a, b)| a * b).sum();
        let scale = fresh.abs().max(self.energy.abs());
        let drift = if scale > 0.0 {
            (self.energy - fresh) / scale
        } else {
            0.0
        };
        self.energy = fresh;
        drift
    }

    /// A ⋆ c from scratch, separably (x, y, then t).
    fn filtered_field(&self) -> Vec<f64> {
        let v = &self.volume;
        let (w, h, t, d) = (v.width(), v.height(), v.frames(), v.dim());
        let c = centred(v);
        let idx = |x: usize, y: usize, f: usize, k: usize| ((f * h + y) * w + x) * d + k;
        // The in-frame part: a_x then a_y.
        let mut rows = vec![0.0f64; c.len()];
        for f in 0..t {
            for y in 0..h {
                for x in 0..w {
                    for k in 0..d {
                        rows[idx(x, y, f, k)] = self
                            .ax
                            .support
                            .iter()
                            .map(|&dx| self.ax.table[dx] * c[idx((x + dx) % w, y, f, k)])
                            .sum();
                    }
                }
            }
        }
        let mut spatial = vec![0.0f64; c.len()];
        for f in 0..t {
            for y in 0..h {
                for x in 0..w {
                    for k in 0..d {
                        spatial[idx(x, y, f, k)] = self
                            .ay
                            .support
                            .iter()
                            .map(|&dy| self.ay.table[dy] * rows[idx(x, (y + dy) % h, f, k)])
                            .sum();
                    }
                }
            }
        }
        let temporal_of = |src: &[f64]| -> Vec<f64> {
            let mut out = vec![0.0f64; src.len()];
            for f in 0..t {
                for y in 0..h {
                    for x in 0..w {
                        for k in 0..d {
                            out[idx(x, y, f, k)] = self
                                .at
                                .support
                                .iter()
                                .map(|&dt| self.at.table[dt] * src[idx(x, y, (f + dt) % t, k)])
                                .sum();
                        }
                    }
                }
            }
            out
        };
        if self.product {
            temporal_of(&spatial)
        } else {
            let wt = temporal_of(&c);
            let ws = self.spatial_weight;
            spatial
                .iter()
                .zip(&wt)
                .map(|(s, q)| ws * s + (1.0 - ws) * q)
                .collect()
        }
    }

    /// A at an in-frame offset (δx, δy) and frame offset δt, each wrapped to 0..len.
    fn weight(&self, dx: usize, dy: usize, dt: usize) -> f64 {
        let s = self.ax.table[dx] * self.ay.table[dy];
        if self.product {
            s * self.at.table[dt]
        } else {
            let mut a = 0.0;
            if dt == 0 {
                a += self.spatial_weight * s;
            }
            if dx == 0 && dy == 0 {
                a += (1.0 - self.spatial_weight) * self.at.table[dt];
            }
            a
        }
    }

    /// ΔE of swapping pixels a and b of frame t (not made).
    pub fn swap_delta(&self, t: usize, a: usize, b: usize) -> f64 {
        let v = &self.volume;
        let (w, h, d) = (v.width(), v.height(), v.dim());
        let n = w * h;
        if a == b || a >= n || b >= n {
            return 0.0;
        }
        let base = t * n;
        let (ia, ib) = ((base + a) * d, (base + b) * d);
        let vals = v.values();
        let dx = (b % w + w - a % w) % w;
        let dy = (b / w + h - a / w) % h;
        let centre = 2.0 * self.weight(0, 0, 0) - 2.0 * self.weight(dx, dy, 0);
        let mut linear = 0.0;
        let mut square = 0.0;
        for k in 0..d {
            let delta = vals[ib + k] as f64 - vals[ia + k] as f64;
            linear += delta * (self.field[ia + k] - self.field[ib + k]);
            square += delta * delta;
        }
        2.0 * linear + square * centre
    }

    /// Makes the swap a ↔ b of frame t, updating G over A's support (not the running energy).
    pub fn swap(&mut self, t: usize, a: usize, b: usize) {
        let (w, h, frames, d) = (
            self.volume.width(),
            self.volume.height(),
            self.volume.frames(),
            self.volume.dim(),
        );
        let n = w * h;
        let vals = self.volume.values();
        let mut delta = [0.0f64; crate::mask::MAX_DIM];
        for (k, dk) in delta.iter_mut().enumerate().take(d) {
            *dk = vals[(t * n + b) * d + k] as f64 - vals[(t * n + a) * d + k] as f64;
        }
        for (p, sign) in [(a, 1.0), (b, -1.0)] {
            let (px, py) = (p % w, p / w);
            let mut add = |x: usize, y: usize, f: usize, weight: f64| {
                let i = ((f * h + y) * w + x) * d;
                for (g, dk) in self.field[i..i + d].iter_mut().zip(&delta) {
                    *g += sign * weight * dk;
                }
            };
            if self.product {
                for &dt in &self.at.support {
                    let f = (t + dt) % frames;
                    let wt = self.at.table[dt];
                    for &dy in &self.ay.support {
                        let wy = wt * self.ay.table[dy];
                        let y = (py + dy) % h;
                        for &dx in &self.ax.support {
                            add((px + dx) % w, y, f, wy * self.ax.table[dx]);
                        }
                    }
                }
            } else {
                let ws = self.spatial_weight;
                if ws > 0.0 {
                    for &dy in &self.ay.support {
                        let wy = ws * self.ay.table[dy];
                        let y = (py + dy) % h;
                        for &dx in &self.ax.support {
                            add((px + dx) % w, y, t, wy * self.ax.table[dx]);
                        }
                    }
                }
                if ws < 1.0 {
                    for &dt in &self.at.support {
                        add(px, py, (t + dt) % frames, (1.0 - ws) * self.at.table[dt]);
                    }
                }
            }
        }
        self.volume.swap_in_slice(t, a, b);
        if let Some(values) = self.values.as_mut() {
            values[t].swap(a, b);
        }
    }

    /// The temperature now.
    pub fn temperature(&self) -> f64 {
        temperature_at(
            self.attempts,
            self.total,
            self.start_temperature,
            &self.config.schedule,
        )
    }

    /// Runs up to `count` attempts, never past the schedule's end; returns (tried, accepted).
    pub fn run(&mut self, count: u64) -> (u64, u64) {
        let (w, h, d) = (self.volume.width(), self.volume.height(), self.volume.dim());
        let frames = self.volume.frames();
        let n = w * h;
        let count = count.min(self.total.saturating_sub(self.attempts));
        let mut temperature = self.temperature();
        let (mut tried, mut accepted) = (0, 0);
        for _ in 0..count {
            if self.attempts.is_multiple_of(TEMPERATURE_BLOCK) {
                temperature = self.temperature();
            }
            self.attempts += 1;
            tried += 1;
            let t = self.rng.index(frames);
            let pair = match &self.values {
                Some(values) if self.rng.next_f64() < self.config.value_moves.fraction => {
                    let a = self.rng.index(n);
                    let s = &self.volume.slice_values(t)[a * d..(a + 1) * d];
                    values[t]
                        .propose(&mut self.rng, s)
                        .and_then(|b| (b != a).then_some((a, b)))
                }
                _ => propose(&mut self.rng, self.config.proposal, w, h),
            };
            let Some((a, b)) = pair else {
                continue;
            };
            let delta = self.swap_delta(t, a, b);
            if accepts(&mut self.rng, delta, temperature) {
                self.swap(t, a, b);
                self.energy += delta;
                accepted += 1;
            }
        }
        self.accepted += accepted;
        (tried, accepted)
    }

    /// Sets T₀ from the mean positive ΔE of sampled proposals, as the 2-D annealer does.
    fn calibrate(&mut self) {
        let v = &self.volume;
        let (config, dims) = (self.config, (v.width(), v.height(), v.frames()));
        self.start_temperature =
            calibrated_temperature(&config, CALIBRATION_STREAM, dims, |t, a, b| {
                self.swap_delta(t, a, b)
            });
    }
}

/// The volume's values minus ½, in f64.
fn centred(volume: &Volume) -> Vec<f64> {
    volume.values().iter().map(|&v| v as f64 - 0.5).collect()
}
