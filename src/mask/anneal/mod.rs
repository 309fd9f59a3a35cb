//! The simulated annealer: swaps pixel values to lower the energy, one budget at a time.

use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::error::{Error, Result};
use crate::mask::balance::Balance;
use crate::mask::config::{AnnealConfig, Budget, Proposal, Schedule, StepStats};
use crate::mask::delta::LocalTables;
use crate::mask::energy::{estimate, planes_energy, planes_padding, EnergyEstimate};
use crate::mask::grid::Mask;
use crate::mask::kernel::ImageKernel;
use crate::mask::parallel::Tiling;
use crate::mask::params::{EnergyParams, SampleDistance};
use crate::mask::planes::Planes;
use crate::mask::terms::{dispatch, TermBuffers};
use crate::mask::value_moves::ValueIndex;
use crate::rng::{derive_seed, Rng};

mod steps;
pub(crate) use steps::accepts;
use steps::{delta, run_attempts, run_tiled, sample_uphill};

/// Changes whenever the swaps an annealer makes for a given seed and configuration change (a
/// new proposal scheme or parallel layout), so that stored results keyed by the configuration
/// (the bench's reference runs) are not reused across such changes. 2: value moves in parallel
/// strips; 3: a strip draws partners among its inner rows' values only (no rejected draws);
/// 4: neighbouring strips share one gap of frozen rows instead of a margin each.
pub const ANNEALER_REVISION: u32 = 4;

/// The temperature is held for blocks of this many attempts (so it depends only on the attempt
/// index, not on how the work is split into steps).
const TEMPERATURE_BLOCK: u64 = 1024;
/// The running energy is recomputed once it falls below this fraction of the highest value it
/// had since its last full evaluation: each update rounds by ~2⁻⁵³ of the energies summed so
/// far, so after the energy has fallen by orders of magnitude (tiny σ_s, where annealing can
/// drive E towards 0, or where E ≈ 1e-30 rises to 1e-20 through one accepted uphill swap and
/// falls back) the running sum would carry an error large relative to E, or even go negative. Acceptance does
/// not depend on the running value, so this changes no mask.
const COLLAPSE: f64 = 1e-3;
/// Stream of the calibration's random choices.
const CALIBRATION_STREAM: u64 = 0xCA1B;
/// Stream of the value moves between tiled phases.
const VALUE_STREAM: u64 = 0x7A1E;

/// The energy machinery for one set of parameters.
#[derive(Clone, Debug)]
struct Model {
    params: EnergyParams,
    kernel: ImageKernel,
    local: LocalTables,
    planes: Planes,
    inv_s2: f32,
    toroidal: bool,
    /// The parallel tiling, when more than one thread is asked for and the mask can be tiled.
    tiling: Option<Tiling>,
}

impl Model {
    fn new(
        mask: &Mask,
        params: &EnergyParams,
        tolerance: f64,
        proposal: Proposal,
        pool: Option<&Arc<rayon::ThreadPool>>,
    ) -> Result<Self> {
        params.validate()?;
        let radius = match proposal {
            Proposal::Local { radius } => radius,
            // Global partners that happen to be close still use the one-pass form.
            Proposal::Global => 3,
        };
        let kernel = ImageKernel::with_margin(
            mask.width(),
            mask.height(),
            params.sigma_image,
            tolerance,
            radius,
        )?;
        let local = LocalTables::new(&kernel, radius);
        let (left, right) = planes_padding(&kernel, radius);
        let planes = Planes::new(mask, left, right);
        let tiling = match (proposal, pool) {
            (Proposal::Local { radius }, Some(pool)) => {
                Tiling::new(&kernel, &local, radius, pool.clone())
            }
            _ => None,
        };
        Ok(Model {
            params: *params,
            kernel,
            local,
            planes,
            tiling,
            inv_s2: (1.0 / (params.sigma_sample * params.sigma_sample)) as f32,
            toroidal: params.sample_distance == SampleDistance::Toroidal,
        })
    }

    fn energy(&self, dim: usize) -> f64 {
        planes_energy(&self.planes, &self.kernel, &self.params, dim)
    }
}

/// Simulated annealing of a mask (Georgiev & Fajardo 2016), driven step by step.
///
/// Each attempt picks a pixel a uniformly and a partner b (anywhere, or within a radius, or,
/// for a share of the attempts, the holder of a value near a's: [`crate::mask::ValueMoves`]),
/// computes ΔE of swapping their values in O(window) and accepts it by the Metropolis rule at
/// the schedule's temperature. The running energy is checked against a full recompute every
/// 64 attempts per pixel; the relative drift is reported and the running value reset.
///
/// With `threads > 1` (and local proposals on a mask large enough for two tiles per axis) the
/// local attempts run in parallel tiles (see `parallel`) and, after each tiled phase, the value
/// moves of its share in parallel horizontal strips (one after another on masks too small for
/// strips): a different, equally valid sequence of swaps, the same for every thread count ≥ 2;
/// steps then end on whole phases (about N/4 local attempts and their share of value moves),
/// and budgets in swaps are met cumulatively.
#[derive(Clone, Debug)]
pub struct Annealer {
    mask: Mask,
    config: AnnealConfig,
    model: Model,
    rng: Rng,
    energy: f64,
    start_temperature: f64,
    attempts: u64,
    accepted: u64,
    /// Attempts asked for by all budgets in swaps so far (tiled steps stop at the first phase
    /// boundary past it, so how budgets are split does not change the result).
    requested: u64,
    /// Tiled phases run so far.
    phase: u64,
    end_recomputed: bool,
    pool: Option<Arc<rayon::ThreadPool>>,
    schedule_attempts: u64,
    next_recompute: u64,
    drift: f64,
    /// The highest running energy since the last full evaluation (see [`COLLAPSE`]).
    peak_since_full: f64,
    degenerate: bool,
    scratch: Vec<f32>,
    terms: TermBuffers,
    /// The value-space index of value moves (`None` when they are off).
    values: Option<ValueIndex>,
    /// The low-pass field of steered value moves (`None` when they are off or unsteered).
    balance: Option<Balance>,
    /// The attempt at or after which the field is next recomputed.
    next_balance: u64,
}

impl Annealer {
    /// An annealer starting from `mask`. Fails on invalid parameters, on a kernel too large for
    /// the mask, and with [`Error::Degenerate`] when the energy is 0 (every term underflows, or
    /// the mask has a single pixel).
    pub fn new(mask: Mask, config: AnnealConfig) -> Result<Self> {
        config.validate()?;
        let pool = if config.threads > 1 {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(config.threads)
                .thread_name(|i| format!("bluenoise-anneal-{i}"))
                .build()
                .map_err(|e| {
                    Error::invalid("threads", config.threads, format!("no thread pool: {e}"))
                })?;
            Some(Arc::new(pool))
        } else {
            None
        };
        let model = Model::new(
            &mask,
            &config.params,
            config.tolerance,
            config.proposal,
            pool.as_ref(),
        )?;
        let energy = model.energy(mask.dim());
        check_energy(energy, &model.kernel, &config.params, &mask)?;
        let schedule_attempts = schedule_length(&config.schedule, mask.pixel_count());
        let values = value_index(&mask, &config);
        let balance = (values.is_some() && config.value_moves.steered())
            .then(|| Balance::new(mask.width(), mask.height(), mask.dim()));
        let mut annealer = Annealer {
            rng: Rng::new(config.seed),
            mask,
            config,
            model,
            energy,
            start_temperature: 0.0,
            attempts: 0,
            accepted: 0,
            requested: 0,
            phase: 0,
            end_recomputed: false,
            pool,
            schedule_attempts,
            next_recompute: 0,
            drift: 0.0,
            peak_since_full: energy,
            degenerate: false,
            scratch: Vec::new(),
            terms: TermBuffers::default(),
            values,
            balance,
            next_balance: 0,
        };
        annealer.next_recompute = annealer.recompute_interval();
        annealer.calibrate();
        Ok(annealer)
    }

    /// The current mask.
    pub fn mask(&self) -> &Mask {
        &self.mask
    }

    /// Consumes the annealer, returning its mask.
    pub fn into_mask(self) -> Mask {
        self.mask
    }

    /// The configuration in use (with the current energy parameters).
    pub fn config(&self) -> &AnnealConfig {
        &self.config
    }

    /// The running energy (truncated at the configured tolerance).
    pub fn energy(&self) -> f64 {
        self.energy
    }

    /// The running energy with the bounds of its difference from the exact energy.
    pub fn estimate(&self) -> EnergyEstimate {
        estimate(self.energy, &self.model.kernel, self.mask.pixel_count())
    }

    /// The calibrated start temperature T₀.
    pub fn start_temperature(&self) -> f64 {
        self.start_temperature
    }

    /// Swap attempts made so far.
    pub fn attempts(&self) -> u64 {
        self.attempts
    }

    /// Swaps accepted so far.
    pub fn accepted(&self) -> u64 {
        self.accepted
    }

    /// Length of the schedule, in swap attempts.
    pub fn schedule_attempts(&self) -> u64 {
        self.schedule_attempts
    }

    /// Changes the schedule's length to `attempts` swap attempts (e.g. to fit a time budget).
    pub fn set_schedule_attempts(&mut self, attempts: u64) {
        self.schedule_attempts = attempts.max(1);
    }

    /// Whether the attempts run in parallel tiles.
    pub fn is_tiled(&self) -> bool {
        self.model.tiling.is_some() && self.config.value_moves.fraction < 1.0
    }

    /// Why the annealer cannot make progress, when [`StepStats::degenerate`] is set: no
    /// sampled swap changes the energy, so steps return at once. `None` otherwise.
    pub fn degenerate_reason(&self) -> Option<String> {
        self.degenerate.then(|| {
            format!(
                "no sampled swap of this {}x{} mask changes its energy ({:e}) with sigma_i = {}, \
                 sigma_s = {}: every arrangement scores the same (too few distinct pixel \
                 distances, equal values, or sample terms that underflow), so there is nothing \
                 to optimise",
                self.mask.width(),
                self.mask.height(),
                self.energy,
                self.config.params.sigma_image,
                self.config.params.sigma_sample
            )
        })
    }

    /// Whether the schedule is complete.
    pub fn converged(&self) -> bool {
        self.degenerate || self.attempts >= self.schedule_attempts
    }

    /// Continues from the current mask under new energy parameters: the kernel is rebuilt, the
    /// energy recomputed and the start temperature recalibrated; the schedule's progress stays.
    pub fn set_params(&mut self, params: EnergyParams) -> Result<()> {
        let model = Model::new(
            &self.mask,
            &params,
            self.config.tolerance,
            self.config.proposal,
            self.pool.as_ref(),
        )?;
        let energy = model.energy(self.mask.dim());
        check_energy(energy, &model.kernel, &params, &self.mask)?;
        self.model = model;
        self.energy = energy;
        self.peak_since_full = energy;
        self.config.params = params;
        self.values = value_index(&self.mask, &self.config);
        self.drift = 0.0;
        self.calibrate();
        Ok(())
    }

    /// The temperature at the current attempt.
    pub fn temperature(&self) -> f64 {
        temperature_at(
            self.attempts,
            self.schedule_attempts,
            self.start_temperature,
            &self.config.schedule,
        )
    }

    /// Recomputes the energy from scratch, resets the running value and returns the relative
    /// drift (running − recomputed) / recomputed.
    pub fn recompute(&mut self) -> f64 {
        let fresh = self.model.energy(self.mask.dim());
        // Relative to the larger of the two, so that an energy annealed down to 0 (every term
        // underflowing) gives a finite drift, never 0/0 or x/0.
        let scale = fresh.max(self.energy.abs());
        self.drift = if scale > 0.0 {
            (self.energy - fresh) / scale
        } else {
            0.0
        };
        self.energy = fresh;
        self.peak_since_full = fresh;
        self.drift
    }

    /// ΔE of swapping the values of pixels `a` and `b` now (the swap is not made).
    pub fn swap_delta(&mut self, a: usize, b: usize) -> f64 {
        let n = self.mask.pixel_count();
        if a == b || a >= n || b >= n {
            return 0.0;
        }
        let dim = self.mask.dim();
        let tor = self.model.toroidal;
        let (model, scratch, terms) = (&self.model, &mut self.scratch, &mut self.terms);
        dispatch!(dim, tor, delta(model, scratch, terms, a, b))
    }

    /// Runs swap attempts for `budget`. Returns at once when the energy is degenerate.
    pub fn step(&mut self, budget: Budget) -> StepStats {
        let start = Instant::now();
        let (count, deadline) = match budget {
            Budget::Swaps(n) => (n, None),
            Budget::Seconds(s) => {
                let s = if s.is_finite() && s > 0.0 {
                    s.min(1e9)
                } else {
                    0.0
                };
                (u64::MAX, Some(start + Duration::from_secs_f64(s)))
            }
        };
        let (tried, accepted) = if self.degenerate || count == 0 {
            (0, 0)
        } else {
            let dim = self.mask.dim();
            let tor = self.model.toroidal;
            if self.is_tiled() {
                dispatch!(dim, tor, run_tiled(self, count, deadline))
            } else {
                dispatch!(dim, tor, run_attempts(self, count, deadline))
            }
        };
        StepStats {
            swaps_tried: tried,
            swaps_accepted: accepted,
            total_swaps: self.attempts,
            energy: self.energy,
            elapsed_seconds: start.elapsed().as_secs_f64(),
            temperature: self.temperature(),
            drift: self.drift,
            converged: self.converged(),
            degenerate: self.degenerate,
            progress: (self.attempts as f64 / self.schedule_attempts as f64).min(1.0),
        }
    }

    /// Swap attempts between two periodic full recomputes (each resets the running energy).
    pub fn recompute_interval(&self) -> u64 {
        (64 * self.mask.pixel_count() as u64).max(1 << 16)
    }

    /// Sets T₀ from the mean positive ΔE of sampled proposals (not applied).
    fn calibrate(&mut self) {
        let seed = derive_seed(self.config.seed ^ self.attempts, CALIBRATION_STREAM);
        let dim = self.mask.dim();
        let tor = self.model.toroidal;
        let (up, changed) = dispatch!(dim, tor, sample_uphill(self, seed));
        // Degenerate only when no sampled swap changes the energy. A start where every sampled
        // swap goes downhill (a local maximum, seen on tiny tori) is not: T₀ then comes from
        // the mean |ΔE| of the swaps that change it.
        self.degenerate = changed.1 == 0;
        let (sum, count) = if up.1 > 0 { up } else { changed };
        self.start_temperature = match self.config.schedule {
            Schedule::Geometric {
                start_acceptance, ..
            } if count > 0 => (sum / count as f64) / (1.0 / start_acceptance).ln(),
            _ => 0.0,
        };
    }
}

fn check_energy(
    energy: f64,
    kernel: &ImageKernel,
    params: &EnergyParams,
    mask: &Mask,
) -> Result<()> {
    if energy > 0.0 && energy.is_finite() {
        return Ok(());
    }
    let why = if mask.pixel_count() < 2 {
        "a single pixel has no pairs".to_string()
    } else if kernel.kept_count() == 0 {
        format!(
            "every image-kernel weight underflows: the nearest neighbour's exp(-1/sigma_i^2) = \
             {:e} is below the smallest f32",
            (-1.0 / (params.sigma_image * params.sigma_image)).exp()
        )
    } else {
        "every sample-space term exp(-|s-t|^(d/2)/sigma_s^2) between pixels within the kernel \
         window underflows in f32 (sigma_s is too small for the spacing of the values)"
            .to_string()
    };
    Err(Error::Degenerate(format!(
        "the energy of this {}x{} mask is {energy} with sigma_i = {}, sigma_s = {}: {why}, so \
         there is nothing to optimise",
        mask.width(),
        mask.height(),
        params.sigma_image,
        params.sigma_sample
    )))
}

/// The value index when value moves are on and the mask has pixels to pair.
fn value_index(mask: &Mask, config: &AnnealConfig) -> Option<ValueIndex> {
    (config.value_moves.fraction > 0.0 && mask.pixel_count() > 1).then(|| {
        ValueIndex::new(
            mask,
            config.value_moves.neighbours,
            config.params.sample_distance == SampleDistance::Toroidal,
        )
    })
}

fn schedule_length(schedule: &Schedule, pixels: usize) -> u64 {
    ((schedule.swaps_per_pixel() * pixels as f64).round() as u64).max(1)
}

/// T at attempt `t`: geometric from T₀ to end_ratio·T₀ over the schedule, held per block.
fn temperature_at(t: u64, total: u64, t0: f64, schedule: &Schedule) -> f64 {
    match *schedule {
        Schedule::Geometric { end_ratio, .. } if t < total && t0 > 0.0 => {
            let block = t - t % TEMPERATURE_BLOCK;
            t0 * end_ratio.powf(block as f64 / total as f64)
        }
        _ => 0.0,
    }
}
