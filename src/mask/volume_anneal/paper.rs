//! The annealer of the paper's energy carried to volumes (T ≥ 2): every frame keeps the 2-D
//! annealer's model (kernel, padded planes, value index, steering field) and proposals, and a
//! swap's ΔE is the 2-D one plus the temporal term's (`temporal`), O(window + taps).
//!
//! The work runs in *visits*: a frame makes a run of attempts at its own point of the
//! schedule, up to 4 per pixel (at most 2¹⁶, and at least 16 sweeps per schedule), so that the
//! frame's data, cold when the visit starts, serves many attempts. A sweep visits every frame
//! once, phase by phase (a phase is the unit of a step); the frames of a phase share no
//! temporal pair (`TemporalKernel::phases`), so a swap in one reads no frame another writes and
//! they run in parallel. Every visit has its own random stream derived from (seed, sweep,
//! frame) and the results are summed in frame order, so the volume depends on the seed only,
//! not on the thread count (1 included).

use std::sync::Arc;

use crate::error::{Error, Result};
use crate::mask::anneal::config::AnnealConfig;
use crate::mask::anneal::metropolis::{accepts, temperature_at, TEMPERATURE_BLOCK};
use crate::mask::anneal::model::{delta, Model};
use crate::mask::anneal::proposals::{propose, propose_value_move};
use crate::mask::anneal::steering::{Balance, REFRESH_PER_PIXEL};
use crate::mask::anneal::value_moves::ValueIndex;
use crate::mask::anneal::Schedule;
use crate::mask::energy::dispatch::dispatch;
use crate::mask::energy::params::SampleDistance;
use crate::mask::energy::terms::TermBuffers;
use crate::mask::sample_mask::Mask;
use crate::rng::{derive_seed, Rng};
use crate::simd::prefetch;

use super::annealer::calibrated_temperature;
use super::temporal::{frame_energy, swap_delta, TemporalKernel, TemporalLanes};

/// Stream of the visits' random choices.
const VISIT_STREAM: u64 = 0x7155;
/// A visit's attempts per pixel of its frame: enough that the frame's data, fetched at the
/// visit's start, serves many attempts while it is in the core's caches.
const VISIT_PER_PIXEL: u64 = 4;
/// Most attempts of one visit (4 per pixel of a 128 × 128 frame): larger frames outgrow the
/// caches anyway, and shorter visits keep a phase, the unit of a step, short.
const VISIT_MAX: u64 = 1 << 16;
/// Fewest sweeps of a schedule, so that every frame is annealed against its partners'
/// annealed values many times.
const MIN_SWEEPS: u64 = 16;
/// Stream of the calibration's random choices.
const CALIBRATION_STREAM: u64 = 0xCA1C;

/// One frame: its mask and the 2-D annealer's machinery for it.
#[derive(Clone, Debug)]
pub(crate) struct Frame {
    pub mask: Mask,
    model: Model,
    values: Option<ValueIndex>,
    balance: Option<Balance>,
    /// The frame's attempt at or after which its steering field is next recomputed.
    next_balance: u64,
    /// Attempts this frame has made.
    pub attempts: u64,
    scratch: Vec<f32>,
    terms: TermBuffers,
    lanes: TemporalLanes,
}

/// What a visit is asked to do.
#[derive(Clone, Copy, Debug)]
struct Visit {
    count: u64,
    total: u64,
    t0: f64,
    schedule: Schedule,
    config_fraction: f64,
    candidates: usize,
    proposal: crate::mask::anneal::Proposal,
    inv_s2: f32,
}

/// What a visit did: attempts, acceptances and the accepted ΔE of each term.
#[derive(Clone, Copy, Debug, Default)]
struct VisitResult {
    tried: u64,
    accepted: u64,
    spatial: f64,
    temporal: f64,
}

/// The anneal of a volume of T ≥ 2 frames under the paper's energy.
#[derive(Clone, Debug)]
pub(crate) struct PaperRun {
    pub frames: Vec<Frame>,
    pub kernel: TemporalKernel,
    phases: Vec<Vec<usize>>,
    config: AnnealConfig,
    inv_s2: f32,
    toroidal: bool,
    /// Running in-frame energy (Σ over frames) and temporal energy.
    pub spatial: f64,
    pub temporal: f64,
    pub start_temperature: f64,
    pub sweeps: u64,
    /// The phase of the current sweep that runs next.
    phase: usize,
    pub accepted: u64,
    /// Attempts every frame makes over the schedule.
    pub per_frame: u64,
    /// Attempts of one visit.
    chunk: u64,
    pool: Option<Arc<rayon::ThreadPool>>,
}

impl PaperRun {
    /// A run from the frames' start masks.
    pub fn new(
        masks: Vec<Mask>,
        config: AnnealConfig,
        sigma_time: f64,
        per_frame: u64,
        pool: Option<Arc<rayon::ThreadPool>>,
    ) -> Result<Self> {
        let params = config.params;
        let kernel = TemporalKernel::new(masks.len(), sigma_time, config.tolerance)?;
        let mut frames = Vec::with_capacity(masks.len());
        for mask in masks {
            let model = Model::new(&mask, &params, config.tolerance, config.proposal, None)?;
            let values = (config.value_moves.fraction > 0.0).then(|| {
                ValueIndex::new(
                    &mask,
                    config.value_moves.neighbours_for(mask.pixel_count()),
                    params.sample_distance == SampleDistance::Toroidal,
                )
            });
            let balance = (values.is_some() && config.value_moves.steered())
                .then(|| Balance::new(mask.width(), mask.height(), mask.dim()));
            frames.push(Frame {
                mask,
                model,
                values,
                balance,
                next_balance: 0,
                attempts: 0,
                scratch: Vec::new(),
                terms: TermBuffers::default(),
                lanes: TemporalLanes::default(),
            });
        }
        let pixels = frames[0].mask.pixel_count() as u64;
        let mut run = PaperRun {
            phases: kernel.phases(),
            kernel,
            frames,
            config,
            inv_s2: (1.0 / (params.sigma_sample * params.sigma_sample)) as f32,
            toroidal: params.sample_distance == SampleDistance::Toroidal,
            spatial: 0.0,
            temporal: 0.0,
            start_temperature: 0.0,
            sweeps: 0,
            phase: 0,
            accepted: 0,
            per_frame,
            chunk: visit_length(pixels, per_frame),
            pool,
        };
        run.recompute();
        let total = run.spatial + run.temporal;
        if !(total > 0.0 && total.is_finite()) {
            return Err(Error::Degenerate(format!(
                "the energy of this volume is {total} with sigma_i = {}, sigma_s = {}: every \
                 term underflows, so there is nothing to optimise",
                params.sigma_image, params.sigma_sample
            )));
        }
        run.calibrate();
        Ok(run)
    }

    /// Attempts made so far (all frames).
    pub fn attempts(&self) -> u64 {
        self.frames.iter().map(|f| f.attempts).sum()
    }

    /// Whether every frame has made its schedule's attempts.
    pub fn finished(&self) -> bool {
        self.frames.iter().all(|f| f.attempts >= self.per_frame)
    }

    /// The temperature of frame 0 now (every frame is at the same point between sweeps).
    pub fn temperature(&self) -> f64 {
        temperature_at(
            self.frames[0].attempts,
            self.per_frame,
            self.start_temperature,
            &self.config.schedule,
        )
    }

    /// Recomputes both terms from scratch; returns the relative drift of the running sum.
    pub fn recompute(&mut self) -> f64 {
        let dim = self.frames[0].mask.dim();
        let spatial: f64 = self.frames.iter().map(|f| f.model.energy(dim)).sum();
        let temporal = self.temporal_energy();
        let running = self.spatial + self.temporal;
        let fresh = spatial + temporal;
        self.spatial = spatial;
        self.temporal = temporal;
        let scale = fresh.max(running.abs());
        if scale > 0.0 {
            (running - fresh) / scale
        } else {
            0.0
        }
    }

    /// The temporal term from scratch.
    pub fn temporal_energy(&self) -> f64 {
        let (dim, tor) = (self.frames[0].mask.dim(), self.toroidal);
        dispatch!(dim, tor, temporal_energy_d(self))
    }

    /// ΔE (in-frame plus temporal) of swapping pixels a and b of frame t, not made.
    pub fn swap_delta(&mut self, t: usize, a: usize, b: usize) -> f64 {
        let (dim, tor) = (self.frames[0].mask.dim(), self.toroidal);
        dispatch!(dim, tor, swap_delta_d(self, t, a, b))
    }

    /// Makes the swap a ↔ b in frame t (for tests: the running energy is not updated).
    #[cfg(test)]
    pub fn swap(&mut self, t: usize, a: usize, b: usize) {
        let f = &mut self.frames[t];
        f.model.planes.swap(a, b);
        f.mask.swap_pixels(a, b);
        if let Some(v) = f.values.as_mut() {
            v.swap(a, b);
        }
    }

    /// The next phase of the current sweep: every frame of the phase visited once (a sweep
    /// runs the phases in turn). Returns the attempts and acceptances.
    pub fn run_phase(&mut self) -> (u64, u64) {
        let (dim, tor) = (self.frames[0].mask.dim(), self.toroidal);
        let visit = Visit {
            count: 0,
            total: self.per_frame,
            t0: self.start_temperature,
            schedule: self.config.schedule,
            config_fraction: self.config.value_moves.fraction,
            candidates: self.config.value_moves.candidates,
            proposal: self.config.proposal,
            inv_s2: self.inv_s2,
        };
        let (mut tried, mut accepted) = (0, 0);
        let group = self.phases[self.phase].clone();
        let frames_n = self.frames.len();
        let mut writers: Vec<(usize, &mut Frame)> = Vec::with_capacity(group.len());
        let mut readers: Vec<Option<&Frame>> = vec![None; frames_n];
        for (t, f) in self.frames.iter_mut().enumerate() {
            if group.binary_search(&t).is_ok() {
                writers.push((t, f));
            } else {
                readers[t] = Some(f);
            }
        }
        let (kernel, seed, sweep) = (&self.kernel, self.config.seed, self.sweeps);
        let job = |(t, frame): &mut (usize, &mut Frame)| -> VisitResult {
            let count = visit_count(frame.attempts, self.per_frame, self.chunk);
            if count == 0 {
                return VisitResult::default();
            }
            // Invariant: a frame's taps never reach a frame of its own phase, so every
            // frame it reads is a reader here.
            let others: Vec<&[f32]> = kernel
                .taps
                .iter()
                .map(|&(o, _)| {
                    readers[(*t + o) % frames_n]
                        .expect("phases never pair coupled frames")
                        .mask
                        .values()
                })
                .collect();
            let mut rng = Rng::new(derive_seed(
                derive_seed(seed, VISIT_STREAM ^ sweep),
                *t as u64,
            ));
            let v = Visit { count, ..visit };
            dispatch!(dim, tor, run_visit(frame, &others, kernel, &v, &mut rng))
        };
        let results: Vec<VisitResult> = match &self.pool {
            Some(pool) => {
                use rayon::prelude::*;
                pool.install(|| writers.par_iter_mut().map(job).collect())
            }
            None => writers.iter_mut().map(job).collect(),
        };
        for r in results {
            tried += r.tried;
            accepted += r.accepted;
            self.spatial += r.spatial;
            self.temporal += r.temporal;
        }
        self.phase += 1;
        if self.phase == self.phases.len() {
            self.phase = 0;
            self.sweeps += 1;
        }
        self.accepted += accepted;
        (tried, accepted)
    }

    /// Sets T₀ from the mean positive ΔE of sampled proposals (not applied), as the 2-D
    /// annealer does.
    fn calibrate(&mut self) {
        let first = &self.frames[0].mask;
        let dims = (first.width(), first.height(), self.frames.len());
        let config = self.config;
        self.start_temperature =
            calibrated_temperature(&config, CALIBRATION_STREAM, dims, |t, a, b| {
                self.swap_delta(t, a, b)
            });
    }
}

/// Attempts of a full visit to a frame of `pixels` pixels whose schedule has `per_frame`
/// attempts.
fn visit_length(pixels: u64, per_frame: u64) -> u64 {
    (VISIT_PER_PIXEL * pixels)
        .min(VISIT_MAX)
        .min(per_frame.div_ceil(MIN_SWEEPS))
        .max(64)
}

/// Attempts of a frame's next visit: a chunk, less at the schedule's end.
fn visit_count(done: u64, total: u64, chunk: u64) -> u64 {
    chunk.min(total.saturating_sub(done))
}

fn temporal_energy_d<const D: usize, const TOR: bool>(run: &PaperRun) -> f64 {
    let pixels = run.frames[0].mask.pixel_count();
    (0..run.frames.len())
        .map(|t| {
            frame_energy::<D, TOR>(&run.kernel, t, pixels, run.inv_s2, |s| {
                run.frames[s].mask.values()
            })
        })
        .sum()
}

fn swap_delta_d<const D: usize, const TOR: bool>(
    run: &mut PaperRun,
    t: usize,
    a: usize,
    b: usize,
) -> f64 {
    let n = run.frames[0].mask.pixel_count();
    if a == b || a >= n || b >= n {
        return 0.0;
    }
    let frames_n = run.frames.len();
    let mut lanes = std::mem::take(&mut run.frames[t].lanes);
    let temporal = {
        let (frames, kernel) = (&run.frames, &run.kernel);
        let (sa, sb) = (
            point::<D>(&frames[t].mask, a),
            point::<D>(&frames[t].mask, b),
        );
        swap_delta::<D, TOR>(
            kernel,
            &mut lanes,
            (&sa, &sb),
            (a, b),
            run.inv_s2,
            |i, p| frames[(t + kernel.taps[i].0) % frames_n].mask.pixel(p),
        )
    };
    let f = &mut run.frames[t];
    f.lanes = lanes;
    delta::<D, TOR>(&f.model, &mut f.scratch, &mut f.terms, a, b) + temporal
}

/// Pixel p's value as an array.
#[inline(always)]
fn point<const D: usize>(mask: &Mask, p: usize) -> [f32; D] {
    let v = mask.pixel(p);
    std::array::from_fn(|k| v[k])
}

crate::simd::with_simd! {
    /// One visit's attempts on `frame`, its temporal partners' values in `others` (one slice of
    /// values per tap).
    fn run_visit = run_visit_body(
        frame: &mut Frame,
        others: &[&[f32]],
        kernel: &TemporalKernel,
        visit: &Visit,
        rng: &mut Rng,
    ) -> VisitResult
}

#[inline(always)]
fn run_visit_body<const D: usize, const TOR: bool>(
    frame: &mut Frame,
    others: &[&[f32]],
    kernel: &TemporalKernel,
    visit: &Visit,
    rng: &mut Rng,
) -> VisitResult {
    let (w, h) = (frame.mask.width(), frame.mask.height());
    let n = w * h;
    let mut out = VisitResult::default();
    let temperature_of =
        |attempt: u64| temperature_at(attempt, visit.total, visit.t0, &visit.schedule);
    let mut temperature = temperature_of(frame.attempts);
    for _ in 0..visit.count {
        let t = frame.attempts;
        if t.is_multiple_of(TEMPERATURE_BLOCK) {
            temperature = temperature_of(t);
        }
        if let Some(balance) = frame.balance.as_mut() {
            if t >= frame.next_balance {
                balance.refresh(&frame.model.planes);
                frame.next_balance = t + REFRESH_PER_PIXEL * n as u64;
            }
        }
        frame.attempts += 1;
        out.tried += 1;
        let pair = match &frame.values {
            Some(values) if rng.next_f64() < visit.config_fraction => {
                let steering = frame.balance.as_ref().map(|b| (visit.candidates, b));
                propose_value_move::<D>(rng, &frame.model.planes, values, steering, w, n)
            }
            _ => propose(rng, visit.proposal, w, h),
        };
        let Some((a, b)) = pair else {
            continue;
        };
        // The partners over time sit in other frames, at random pixels: their loads are
        // started here and done by the time the in-frame ΔE is.
        for other in others {
            prefetch(&other[a * D]);
            prefetch(&other[b * D]);
        }
        let spatial = delta::<D, TOR>(&frame.model, &mut frame.scratch, &mut frame.terms, a, b);
        let (sa, sb) = (point::<D>(&frame.mask, a), point::<D>(&frame.mask, b));
        let temporal = swap_delta::<D, TOR>(
            kernel,
            &mut frame.lanes,
            (&sa, &sb),
            (a, b),
            visit.inv_s2,
            |i, p| &others[i][p * D..(p + 1) * D],
        );
        if accepts(rng, spatial + temporal, temperature) {
            frame.model.planes.swap(a, b);
            frame.mask.swap_pixels(a, b);
            if let Some(v) = frame.values.as_mut() {
                v.swap(a, b);
            }
            out.accepted += 1;
            out.spatial += spatial;
            out.temporal += temporal;
        }
    }
    out
}
