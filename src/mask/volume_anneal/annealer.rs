//! [`VolumeAnnealer`]: a volume annealed step by step, and [`generate_volume`], one call from a
//! [`VolumeSpec`] to a finished [`Volume`].

use std::sync::Arc;
use std::time::Instant;

use crate::error::{Error, Result};
use crate::mask::anneal::config::AnnealConfig;
use crate::mask::anneal::proposals::propose;
use crate::mask::anneal::Schedule;
use crate::mask::energy::params::EnergyParams;
use crate::mask::generate::Generation;
use crate::mask::rd::{rd_alpha, rd_point, wrap_add};
use crate::mask::sample_mask::Mask;
use crate::mask::volume::Volume;
use crate::rng::{derive_seed, Rng};

use super::filtered::FilterRun;
use super::paper::PaperRun;
use super::spec::{VolumeEnergy, VolumeSpec, VolumeStart};

/// Stream of the frames' start masks (frame t draws from (seed, stream, t)).
const INIT_STREAM: u64 = 0x1418;

/// What a step of a volume's anneal reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VolumeStats {
    /// Swap attempts made so far (all frames).
    pub attempts: u64,
    /// Swaps accepted so far.
    pub accepted: u64,
    /// The running energy.
    pub energy: f64,
    /// The temperature now.
    pub temperature: f64,
    /// Share of the schedule done, 0..=1.
    pub progress: f64,
    /// Whether the schedule has ended.
    pub converged: bool,
    /// Relative drift of the running energy found by the last full recompute.
    pub drift: f64,
}

/// A volume's anneal, driven step by step: the same spec gives the same volume however the
/// work is cut into steps.
#[derive(Clone, Debug)]
pub struct VolumeAnnealer {
    spec: VolumeSpec,
    body: Body,
    drift: f64,
}

#[derive(Clone, Debug)]
enum Body {
    /// One frame of the paper's energy: the 2-D annealer itself.
    Flat(Box<Generation>),
    Paper(Box<PaperRun>),
    Filter(Box<FilterRun>),
}

impl VolumeAnnealer {
    /// Validates the spec, draws every frame's start and builds the run.
    pub fn new(spec: &VolumeSpec) -> Result<Self> {
        spec.validate()?;
        let body = match spec.energy {
            VolumeEnergy::Paper { params, .. } if spec.frames == 1 => {
                Body::Flat(Box::new(spec.mask_spec(params).begin()?))
            }
            VolumeEnergy::Paper { params, sigma_time } => {
                let pool = if spec.threads > 1 {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(spec.threads)
                        .thread_name(|i| format!("bluenoise-volume-{i}"))
                        .build()
                        .map_err(|e| {
                            Error::invalid("threads", spec.threads, format!("no thread pool: {e}"))
                        })?;
                    Some(Arc::new(pool))
                } else {
                    None
                };
                Body::Paper(Box::new(PaperRun::new(
                    starts(spec)?,
                    spec.anneal_config(params),
                    sigma_time,
                    spec.attempts_per_frame(),
                    pool,
                )?))
            }
            VolumeEnergy::Filter {
                spatial,
                temporal,
                combine,
            } => Body::Filter(Box::new(FilterRun::new(
                starts(spec)?,
                spatial,
                temporal,
                combine,
                spec.anneal_config(Default::default()),
                spec.attempts_per_frame() * spec.frames as u64,
            )?)),
        };
        Ok(VolumeAnnealer {
            spec: *spec,
            body,
            drift: 0.0,
        })
    }

    /// The spec it was built from.
    pub fn spec(&self) -> &VolumeSpec {
        &self.spec
    }

    /// The volume now.
    pub fn volume(&self) -> Volume {
        match &self.body {
            Body::Flat(g) => Volume::from_slices(std::slice::from_ref(g.mask()))
                // Invariant: one valid mask is a valid one-frame volume.
                .expect("one mask is a volume"),
            Body::Paper(p) => {
                let masks: Vec<Mask> = p.frames.iter().map(|f| f.mask.clone()).collect();
                // Invariant: the frames share the spec's shape.
                Volume::from_slices(&masks).expect("frames of one shape are a volume")
            }
            Body::Filter(f) => f.volume.clone(),
        }
    }

    /// Attempts over the whole schedule.
    pub fn schedule_attempts(&self) -> u64 {
        self.spec.attempts_per_frame() * self.spec.frames as u64
    }

    /// Whether the schedule has ended.
    pub fn is_finished(&self) -> bool {
        match &self.body {
            Body::Flat(g) => g.is_finished(),
            Body::Paper(p) => p.finished(),
            Body::Filter(f) => f.attempts >= f.total,
        }
    }

    /// The running energy.
    pub fn energy(&self) -> f64 {
        match &self.body {
            Body::Flat(g) => g.annealer().map_or(0.0, |a| a.energy()),
            Body::Paper(p) => p.spatial + p.temporal,
            Body::Filter(f) => f.energy,
        }
    }

    /// The statistics now.
    pub fn stats(&self) -> VolumeStats {
        let (attempts, accepted, temperature) = match &self.body {
            Body::Flat(g) => g.annealer().map_or((0, 0, 0.0), |a| {
                (a.attempts(), a.accepted(), a.temperature())
            }),
            Body::Paper(p) => (p.attempts(), p.accepted, p.temperature()),
            Body::Filter(f) => (f.attempts, f.accepted, f.temperature()),
        };
        let total = self.schedule_attempts();
        VolumeStats {
            attempts,
            accepted,
            energy: self.energy(),
            temperature,
            progress: (attempts as f64 / total as f64).min(1.0),
            converged: self.is_finished(),
            drift: self.drift,
        }
    }

    /// Runs at least `attempts` swap attempts (whole phases of the frames for the paper's
    /// energy), never past the schedule's end; recomputes the energy when it ends.
    pub fn step(&mut self, attempts: u64) -> VolumeStats {
        let was_finished = self.is_finished();
        match &mut self.body {
            Body::Flat(g) => {
                g.step(attempts.max(1));
            }
            Body::Paper(p) => {
                let mut done = 0;
                while done < attempts.max(1) && !p.finished() {
                    done += p.run_phase().0;
                }
            }
            Body::Filter(f) => {
                f.run(attempts.max(1));
            }
        }
        if !was_finished && self.is_finished() {
            self.recompute();
        }
        self.stats()
    }

    /// Recomputes the energy from scratch; returns the running value's relative drift.
    pub fn recompute(&mut self) -> f64 {
        self.drift = match &mut self.body {
            Body::Flat(g) => g.annealer_mut().map_or(0.0, |a| a.recompute()),
            Body::Paper(p) => p.recompute(),
            Body::Filter(f) => f.recompute(),
        };
        self.drift
    }

    /// ΔE of swapping pixels a and b of frame t now (the swap is not made).
    pub fn swap_delta(&mut self, t: usize, a: usize, b: usize) -> f64 {
        if t >= self.spec.frames {
            return 0.0;
        }
        match &mut self.body {
            Body::Flat(g) => g
                .annealer_mut()
                .map_or(0.0, |annealer| annealer.swap_delta(a, b)),
            Body::Paper(p) => p.swap_delta(t, a, b),
            Body::Filter(f) => f.swap_delta(t, a, b),
        }
    }

    /// Consumes the annealer, returning the volume.
    pub fn into_volume(self) -> Volume {
        self.volume()
    }

    #[cfg(test)]
    pub(crate) fn paper_mut(&mut self) -> Option<&mut PaperRun> {
        match &mut self.body {
            Body::Paper(p) => Some(p.as_mut()),
            _ => None,
        }
    }

    #[cfg(test)]
    pub(crate) fn filter_mut(&mut self) -> Option<&mut FilterRun> {
        match &mut self.body {
            Body::Filter(f) => Some(f.as_mut()),
            _ => None,
        }
    }
}

/// Every frame's start mask, each from its own seed.
pub(super) fn starts(spec: &VolumeSpec) -> Result<Vec<Mask>> {
    if spec.start == VolumeStart::Golden {
        return golden_start(spec);
    }
    let base = derive_seed(spec.seed, INIT_STREAM);
    (0..spec.frames)
        .map(|t| {
            Mask::from_init(
                spec.init,
                spec.width,
                spec.height,
                spec.dim,
                derive_seed(base, t as u64),
            )
        })
        .collect()
}

/// The golden start: the 2-D mask of the spec's settings, frame t shifted by frac(t · α).
fn golden_start(spec: &VolumeSpec) -> Result<Vec<Mask>> {
    let base = crate::mask::generate(&spec.mask_spec(EnergyParams::default()))?;
    let alpha = rd_alpha(spec.dim);
    let mut shift = vec![0.0f32; spec.dim];
    (0..spec.frames)
        .map(|t| {
            rd_point(t as u64, &alpha, &mut shift);
            let values: Vec<f32> = base
                .values()
                .chunks_exact(spec.dim)
                .flat_map(|v| v.iter().zip(&shift).map(|(&a, &b)| wrap_add(a, b)))
                .collect();
            Mask::new(spec.width, spec.height, spec.dim, values)
        })
        .collect()
}

/// T₀ from the mean positive ΔE (or, where none is uphill, the mean |ΔE|) of proposals sampled
/// over the frames with the stream `stream`, as the 2-D annealer sets it; `delta(t, a, b)` is the
/// ΔE of swapping pixels a and b of frame t, not made. 0 for a greedy schedule.
pub(super) fn calibrated_temperature(
    config: &AnnealConfig,
    stream: u64,
    (width, height, frames): (usize, usize, usize),
    mut delta: impl FnMut(usize, usize, usize) -> f64,
) -> f64 {
    let mut rng = Rng::new(derive_seed(config.seed, stream));
    let samples = (width * height * frames).clamp(256, 4096);
    let (mut up, mut changed) = ((0.0, 0u64), (0.0, 0u64));
    for _ in 0..samples {
        let t = rng.index(frames);
        if let Some((a, b)) = propose(&mut rng, config.proposal, width, height) {
            let d = delta(t, a, b);
            if d > 0.0 {
                up.0 += d;
                up.1 += 1;
            }
            if d != 0.0 {
                changed.0 += d.abs();
                changed.1 += 1;
            }
        }
    }
    let (sum, count) = if up.1 > 0 { up } else { changed };
    match config.schedule {
        Schedule::Geometric {
            start_acceptance, ..
        } => crate::metropolis::start_temperature(sum, count, start_acceptance),
        _ => 0.0,
    }
}

/// A finished volume and how it was made.
#[derive(Clone, Debug)]
pub struct GeneratedVolume {
    /// The volume.
    pub volume: Volume,
    /// The last statistics (energy recomputed at the end).
    pub stats: VolumeStats,
    /// Wall time, seconds.
    pub seconds: f64,
}

/// Makes the volume `spec` describes: its schedule run to the end.
pub fn generate_volume(spec: &VolumeSpec) -> Result<Volume> {
    generate_volume_with_progress(spec, |_| {}).map(|g| g.volume)
}

/// As [`generate_volume`], calling `progress` after every chunk (a few per second).
pub fn generate_volume_with_progress(
    spec: &VolumeSpec,
    mut progress: impl FnMut(&VolumeStats),
) -> Result<GeneratedVolume> {
    let start = Instant::now();
    let mut annealer = VolumeAnnealer::new(spec)?;
    let chunk = (4 * spec.width * spec.height) as u64;
    let mut stats = annealer.stats();
    while !annealer.is_finished() {
        stats = annealer.step(chunk);
        progress(&stats);
    }
    if stats.attempts == 0 || !stats.converged {
        annealer.recompute();
        stats = annealer.stats();
    }
    Ok(GeneratedVolume {
        volume: annealer.into_volume(),
        stats,
        seconds: start.elapsed().as_secs_f64(),
    })
}
