//! The simulated annealer: swaps pixel values to lower the energy, one budget at a time.

use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::error::{Error, Result};
use crate::mask::anneal::config::{AnnealConfig, Budget, Schedule, StepStats};
use crate::mask::anneal::metropolis::schedule_length;
use crate::mask::anneal::model::{delta, Model};
use crate::mask::anneal::sequential::{run_attempts, sample_uphill};
use crate::mask::anneal::state::State;
use crate::mask::anneal::steering::Balance;
use crate::mask::anneal::tiled::run_tiled;
use crate::mask::anneal::value_moves::ValueIndex;
use crate::mask::energy::dispatch::dispatch;
use crate::mask::energy::kernel::ImageKernel;
use crate::mask::energy::params::{EnergyParams, SampleDistance};
use crate::mask::energy::terms::TermBuffers;
use crate::mask::energy::total::{estimate, EnergyEstimate};
use crate::mask::sample_mask::Mask;
use crate::rng::{derive_seed, Rng};

/// Versions the swaps an annealer makes for a given seed and configuration, and is part of the
/// key of stored results (the bench's reference runs); bump it whenever a change alters them.
pub const ANNEALER_REVISION: u32 = 6;

/// Stream of the calibration's random choices.
const CALIBRATION_STREAM: u64 = 0xCA1B;

/// Simulated annealing of a mask (Georgiev & Fajardo 2016), driven step by step.
///
/// Each attempt picks a pixel a uniformly and a partner b (anywhere, or within a radius, or,
/// for a share of the attempts, the holder of a value near a's: [`crate::mask::ValueMoves`]),
/// computes ΔE of swapping their values in O(window) and accepts it by the Metropolis rule at
/// the schedule's temperature. The running energy is checked against a full recompute every
/// 64 attempts per pixel; the relative drift is reported and the running value reset.
///
/// With `threads > 1` (and local proposals on a mask large enough for two tiles per axis) the
/// local attempts run in parallel tiles (see `mask::anneal::tiling`) and, after each tiled phase, the value
/// moves of its share in parallel horizontal strips (one after another on masks too small for
/// strips): a different, equally valid sequence of swaps, the same for every thread count ≥ 2;
/// steps then end on whole phases (about N/4 local attempts and their share of value moves),
/// and budgets in swaps are met cumulatively.
#[derive(Clone, Debug)]
pub struct Annealer {
    /// Everything the runs of attempts read and change.
    state: State,
    /// The workers of the tiled runs (`None` on one thread).
    pool: Option<Arc<rayon::ThreadPool>>,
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
        let values = value_index(&mask, &config, &model);
        let balance = (values.is_some() && config.value_moves.steered())
            .then(|| Balance::new(mask.width(), mask.height(), mask.dim()));
        let state = State {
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
        let mut annealer = Annealer { state, pool };
        annealer.state.next_recompute = annealer.recompute_interval();
        annealer.calibrate();
        Ok(annealer)
    }

    /// The current mask.
    pub fn mask(&self) -> &Mask {
        &self.state.mask
    }

    /// Consumes the annealer, returning its mask.
    pub fn into_mask(self) -> Mask {
        self.state.mask
    }

    /// The configuration in use (with the current energy parameters).
    pub fn config(&self) -> &AnnealConfig {
        &self.state.config
    }

    /// The running energy (truncated at the configured tolerance).
    pub fn energy(&self) -> f64 {
        self.state.energy
    }

    /// The energy another mask of the same shape has as this annealer measures it (its
    /// parameters, kernel and tolerance), e.g. the start mask's after σ changed mid-run, so
    /// that a ratio to the running energy compares like with like.
    pub fn energy_of(&self, mask: &Mask) -> Result<f64> {
        let own = &self.state.mask;
        if (mask.width(), mask.height(), mask.dim()) != (own.width(), own.height(), own.dim()) {
            return Err(Error::invalid(
                "mask",
                format!("{}x{} with d = {}", mask.width(), mask.height(), mask.dim()),
                format!(
                    "the annealer's mask is {}x{} with d = {}",
                    own.width(),
                    own.height(),
                    own.dim()
                ),
            ));
        }
        let c = &self.state.config;
        let model = Model::new(mask, &c.params, c.tolerance, c.proposal, self.pool.as_ref())?;
        Ok(model.energy(mask.dim()))
    }

    /// The running energy with the bounds of its difference from the exact energy.
    pub fn estimate(&self) -> EnergyEstimate {
        estimate(
            self.state.energy,
            &self.state.model.kernel,
            self.state.mask.pixel_count(),
        )
    }

    /// The calibrated start temperature T₀.
    pub fn start_temperature(&self) -> f64 {
        self.state.start_temperature
    }

    /// Swap attempts made so far.
    pub fn attempts(&self) -> u64 {
        self.state.attempts
    }

    /// Swaps accepted so far.
    pub fn accepted(&self) -> u64 {
        self.state.accepted
    }

    /// Length of the schedule, in swap attempts.
    pub fn schedule_attempts(&self) -> u64 {
        self.state.schedule_attempts
    }

    /// Changes the schedule's length to `attempts` swap attempts (e.g. to fit a time budget).
    pub fn set_schedule_attempts(&mut self, attempts: u64) {
        self.state.schedule_attempts = attempts.max(1);
    }

    /// Whether the attempts run in parallel tiles.
    pub fn is_tiled(&self) -> bool {
        self.state.model.tiling.is_some() && self.state.config.value_moves.fraction < 1.0
    }

    /// Why the annealer cannot make progress, when [`StepStats::degenerate`] is set: no
    /// sampled swap changes the energy, so steps return at once. `None` otherwise.
    pub fn degenerate_reason(&self) -> Option<String> {
        self.state.degenerate.then(|| {
            format!(
                "no sampled swap of this {}x{} mask changes its energy ({:e}) with sigma_i = {}, \
                 sigma_s = {}: every arrangement scores the same (too few distinct pixel \
                 distances, equal values, or sample terms that underflow), so there is nothing \
                 to optimise",
                self.state.mask.width(),
                self.state.mask.height(),
                self.state.energy,
                self.state.config.params.sigma_image,
                self.state.config.params.sigma_sample
            )
        })
    }

    /// Whether the schedule is complete.
    pub fn converged(&self) -> bool {
        self.state.degenerate || self.state.attempts >= self.state.schedule_attempts
    }

    /// Continues from the current mask under new energy parameters: the kernel is rebuilt, the
    /// energy recomputed and the start temperature recalibrated; the schedule's progress stays.
    pub fn set_params(&mut self, params: EnergyParams) -> Result<()> {
        let model = Model::new(
            &self.state.mask,
            &params,
            self.state.config.tolerance,
            self.state.config.proposal,
            self.pool.as_ref(),
        )?;
        let energy = model.energy(self.state.mask.dim());
        check_energy(energy, &model.kernel, &params, &self.state.mask)?;
        self.state.model = model;
        self.state.energy = energy;
        self.state.peak_since_full = energy;
        self.state.config.params = params;
        self.state.values = value_index(&self.state.mask, &self.state.config, &self.state.model);
        self.state.drift = 0.0;
        self.calibrate();
        Ok(())
    }

    /// The temperature at the current attempt.
    pub fn temperature(&self) -> f64 {
        self.state.temperature()
    }

    /// Recomputes the energy from scratch, resets the running value and returns the relative
    /// drift (running − recomputed) / recomputed.
    pub fn recompute(&mut self) -> f64 {
        self.state.recompute()
    }

    /// ΔE of swapping the values of pixels `a` and `b` now (the swap is not made).
    pub fn swap_delta(&mut self, a: usize, b: usize) -> f64 {
        let n = self.state.mask.pixel_count();
        if a == b || a >= n || b >= n {
            return 0.0;
        }
        let dim = self.state.mask.dim();
        let tor = self.state.model.toroidal;
        let (model, scratch, terms) = (
            &self.state.model,
            &mut self.state.scratch,
            &mut self.state.terms,
        );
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
        let (tried, accepted) = if self.state.degenerate || count == 0 {
            (0, 0)
        } else {
            let dim = self.state.mask.dim();
            let tor = self.state.model.toroidal;
            if self.is_tiled() {
                dispatch!(dim, tor, run_tiled(&mut self.state, count, deadline))
            } else {
                dispatch!(dim, tor, run_attempts(&mut self.state, count, deadline))
            }
        };
        StepStats {
            swaps_tried: tried,
            swaps_accepted: accepted,
            total_swaps: self.state.attempts,
            energy: self.state.energy,
            elapsed_seconds: start.elapsed().as_secs_f64(),
            temperature: self.temperature(),
            drift: self.state.drift,
            converged: self.converged(),
            degenerate: self.state.degenerate,
            progress: (self.state.attempts as f64 / self.state.schedule_attempts as f64).min(1.0),
        }
    }

    /// Swap attempts between two periodic full recomputes (each resets the running energy).
    pub fn recompute_interval(&self) -> u64 {
        self.state.recompute_interval()
    }

    /// Sets T₀ from the mean positive ΔE of sampled proposals (not applied).
    fn calibrate(&mut self) {
        let seed = derive_seed(
            self.state.config.seed ^ self.state.attempts,
            CALIBRATION_STREAM,
        );
        let dim = self.state.mask.dim();
        let tor = self.state.model.toroidal;
        let (up, changed) = dispatch!(dim, tor, sample_uphill(&mut self.state, seed));
        // Degenerate only when no sampled swap changes the energy. A start where every sampled
        // swap goes downhill (a local maximum, seen on tiny tori) is not: T₀ then comes from
        // the mean |ΔE| of the swaps that change it.
        self.state.degenerate = changed.1 == 0;
        let (sum, count) = if up.1 > 0 { up } else { changed };
        self.state.start_temperature = match self.state.config.schedule {
            Schedule::Geometric {
                start_acceptance, ..
            } => crate::metropolis::start_temperature(sum, count, start_acceptance),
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

/// The value index when value moves are on and the mask has pixels to pair; without its
/// holders' record when every value move runs in strips (a tiled run with strips).
fn value_index(mask: &Mask, config: &AnnealConfig, model: &Model) -> Option<ValueIndex> {
    (config.value_moves.fraction > 0.0 && mask.pixel_count() > 1).then(|| {
        let index = ValueIndex::new(
            mask,
            config.value_moves.neighbours_for(mask.pixel_count()),
            config.params.sample_distance == SampleDistance::Toroidal,
        );
        let tiled = config.value_moves.fraction < 1.0;
        match model.tiling.as_ref() {
            Some(tiling) if tiled && tiling.has_strips() => index.untracked(),
            _ => index,
        }
    })
}
