//! The key optimiser on the `keys` thread: owns a [`KeyOptimiser`], steps it a phase at a time
//! between commands, and sends its progress (energy, the spectrum of the pixels' errors, and
//! the key table when the schedule ends) at a bounded rate. Once the key table is sent, the
//! same run anneals the rank-1 lattice's mask on its error for the same spec
//! ([`ErrorMaskOptimiser`], the Lattice sampler's) and sends its progress and the mask.

use std::sync::mpsc::{Receiver, SyncSender, TryRecvError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::worker::Worker;
use crate::mask::Mask;
use crate::sampling::{
    ErrorMaskOptimiser, ErrorMaskSpec, KeyOptimiser, KeySpec, KeyStats, PatternKind, SobolKeys,
};
use crate::spectrum::{low_frequency_power, power_spectrum, radial_profile, RadialProfile};

/// Most progress messages per second.
const PROGRESS_RATE_HZ: f64 = 10.0;
/// Most error spectra per second (each is several FFTs of the tile).
const SPECTRUM_RATE_HZ: f64 = 2.0;
/// Test integrands whose error spectra are averaged.
const SPECTRUM_INTEGRANDS: usize = 16;

/// Commands to the key optimiser.
#[derive(Debug)]
pub enum KeyCommand {
    /// Optimise a key table for `spec` (replaces any run in progress).
    Start {
        /// Tag of every message of this run.
        generation: u64,
        /// What to optimise.
        spec: KeySpec,
    },
    /// Drop the run in progress.
    Stop,
}

/// The mean power spectrum of the pixels' errors on the first test integrands.
#[derive(Clone, Debug)]
pub struct ErrorSpectrum {
    /// Tile width.
    pub width: usize,
    /// Tile height.
    pub height: usize,
    /// DC-centred power, white noise = 1 on average.
    pub power: Vec<f64>,
    /// Its radial average.
    pub profile: RadialProfile,
    /// Its mean power below 1/8 cycle per pixel (white noise = 1).
    pub low_frequency: f64,
    /// How many test integrands' error spectra it averages (the first of the table's).
    pub integrands: usize,
    /// How many test integrands the table was optimised on.
    pub of: usize,
}

impl ErrorSpectrum {
    /// The caption: what the spectrum averages, read from the run it was made of.
    pub fn caption(&self) -> String {
        if self.integrands == self.of {
            format!(
                "Power spectrum of the pixels' errors (mean over the table's {} test integrands)",
                self.of
            )
        } else {
            format!(
                "Power spectrum of the pixels' errors (mean over the first {} of the table's {} \
                 test integrands)",
                self.integrands, self.of
            )
        }
    }
}

/// Where a run stands.
#[derive(Clone, Debug)]
pub struct KeyProgress {
    /// Run tag; the UI ignores other generations.
    pub generation: u64,
    /// The run's parameters.
    pub spec: KeySpec,
    /// The optimiser's figures.
    pub stats: KeyStats,
    /// The spectrum, when one was computed since the last message.
    pub spectrum: Option<ErrorSpectrum>,
    /// The key table, once the schedule has ended.
    pub keys: Option<Arc<SobolKeys>>,
}

/// A mask annealed on the error of the rank-1 lattice of `spp` points (what
/// [`crate::sampling::SamplerKind::Lattice`] is built from).
#[derive(Clone, Debug)]
pub struct LatticeMask {
    /// The mask (its d is the scene's the keys were optimised for).
    pub mask: Arc<Mask>,
    /// N: the lattice's points, the spp it was annealed for.
    pub spp: usize,
}

/// Where the second phase of a run stands: the lattice's mask, annealed on its error.
#[derive(Clone, Debug)]
pub struct LatticeMaskProgress {
    /// Run tag (the key table's).
    pub generation: u64,
    /// The mask's parameters (the key table's, for the lattice of its spp).
    pub spec: ErrorMaskSpec,
    /// The annealer's figures.
    pub stats: KeyStats,
    /// The mask, once its schedule has ended.
    pub mask: Option<LatticeMask>,
}

/// Messages from the key optimiser.
#[derive(Debug)]
pub enum KeyEvent {
    /// Progress of the run.
    Progress(Box<KeyProgress>),
    /// Progress of the lattice's mask (after the key table is finished).
    LatticeMask(Box<LatticeMaskProgress>),
    /// The run could not start (a bad parameter, in one line).
    Error {
        /// Tag.
        generation: u64,
        /// What went wrong.
        message: String,
    },
}

/// Handle of the key optimiser thread.
pub type KeyWorker = Worker<KeyCommand, KeyEvent>;

/// Starts the `keys` thread; `wake` is called after every message.
pub fn spawn(wake: impl Fn() + Send + Sync + 'static) -> anyhow::Result<KeyWorker> {
    let wake = Arc::new(wake);
    let wake_exit = wake.clone();
    Worker::spawn(
        "keys",
        8,
        4,
        move |rx, tx| run(rx, tx, wake),
        move || wake_exit(),
    )
}

/// The mean error spectrum of `opt`'s first test integrands.
pub fn error_spectrum(opt: &KeyOptimiser) -> ErrorSpectrum {
    let (w, h) = (opt.spec().width, opt.spec().height);
    let count = opt.integrands().min(SPECTRUM_INTEGRANDS);
    let mut mean = power_spectrum(&opt.error_image(0), w, h);
    for t in 1..count {
        let s = power_spectrum(&opt.error_image(t), w, h);
        for (m, p) in mean.power.iter_mut().zip(&s.power) {
            *m += p;
        }
    }
    mean.power.iter_mut().for_each(|p| *p /= count as f64);
    ErrorSpectrum {
        width: w,
        height: h,
        profile: radial_profile(&mean),
        low_frequency: low_frequency_power(&mean),
        power: mean.power,
        integrands: count,
        of: opt.integrands(),
    }
}

/// What the thread is optimising: the key table, then the lattice's mask for the same spec.
enum Phase {
    Keys(KeyOptimiser),
    LatticeMask(ErrorMaskOptimiser),
}

/// The spec of the lattice's mask that follows the key table of `spec`: the same tile, d,
/// seed, integrands, σ_i and schedule, for the lattice of `spec.spp` points.
pub fn lattice_mask_spec(spec: &KeySpec) -> ErrorMaskSpec {
    ErrorMaskSpec::new(PatternKind::Lattice, spec.spp, spec.clone())
}

fn run(rx: Receiver<KeyCommand>, tx: SyncSender<KeyEvent>, wake: Arc<dyn Fn() + Send + Sync>) {
    let mut current: Option<(u64, Phase)> = None;
    let mut last_progress = Instant::now() - Duration::from_secs(1);
    let mut last_spectrum = last_progress;
    let error = |generation: u64, message: String| {
        let _ = tx.send(KeyEvent::Error {
            generation,
            message,
        });
        wake();
    };
    loop {
        let command = if current.is_some() {
            match rx.try_recv() {
                Ok(c) => Some(c),
                Err(TryRecvError::Empty) => None,
                Err(TryRecvError::Disconnected) => return,
            }
        } else {
            match rx.recv() {
                Ok(c) => Some(c),
                Err(_) => return,
            }
        };
        match command {
            Some(KeyCommand::Start { generation, spec }) => match KeyOptimiser::new(&spec) {
                Ok(opt) => {
                    current = Some((generation, Phase::Keys(opt)));
                    last_progress = Instant::now() - Duration::from_secs(1);
                    last_spectrum = last_progress;
                }
                Err(e) => {
                    current = None;
                    error(generation, e.to_string());
                }
            },
            Some(KeyCommand::Stop) => current = None,
            None => {}
        }
        let Some((generation, phase)) = &mut current else {
            continue;
        };
        let generation = *generation;
        let opt = match phase {
            Phase::Keys(opt) => opt,
            Phase::LatticeMask(opt) => {
                // One phase of the mask's annealer, as for the keys.
                let stats = opt.step(1);
                let finished = opt.finished();
                let now = Instant::now();
                if !due(finished, last_progress, now) {
                    continue;
                }
                last_progress = now;
                let progress = LatticeMaskProgress {
                    generation,
                    spec: opt.spec().clone(),
                    stats,
                    mask: finished.then(|| LatticeMask {
                        mask: Arc::new(opt.mask()),
                        spp: opt.spec().anneal.spp,
                    }),
                };
                deliver(&tx, KeyEvent::LatticeMask(Box::new(progress)), finished);
                if finished {
                    current = None;
                }
                wake();
                continue;
            }
        };
        // One phase (a few attempts per pixel: tens of milliseconds at 128×128).
        let stats = opt.step(1);
        let finished = opt.finished();
        let now = Instant::now();
        if !due(finished, last_progress, now) {
            continue;
        }
        let spectrum = if finished
            || now.duration_since(last_spectrum).as_secs_f64() >= 1.0 / SPECTRUM_RATE_HZ
        {
            last_spectrum = now;
            Some(error_spectrum(opt))
        } else {
            None
        };
        let progress = KeyProgress {
            generation,
            spec: opt.spec().clone(),
            stats,
            spectrum,
            keys: finished.then(|| Arc::new(opt.keys())),
        };
        last_progress = now;
        deliver(&tx, KeyEvent::Progress(Box::new(progress)), finished);
        wake();
        if finished {
            // Then the lattice's mask for the same spec.
            let spec = lattice_mask_spec(opt.spec());
            current = match ErrorMaskOptimiser::new(&spec) {
                Ok(mask_opt) => Some((generation, Phase::LatticeMask(mask_opt))),
                Err(e) => {
                    error(generation, format!("the lattice's mask: {e}"));
                    None
                }
            };
            last_progress = Instant::now() - Duration::from_secs(1);
        }
    }
}

/// Whether a progress message is due at `now`: always at a phase's end, else at most
/// `PROGRESS_RATE_HZ` times a second.
fn due(finished: bool, last_progress: Instant, now: Instant) -> bool {
    finished || now.duration_since(last_progress).as_secs_f64() >= 1.0 / PROGRESS_RATE_HZ
}

/// Sends `event`: a phase's last message blocking, since it must arrive (it fails only when the
/// UI is gone); the others only when the UI has room, since the next one follows soon.
fn deliver(tx: &SyncSender<KeyEvent>, event: KeyEvent, last: bool) {
    if last {
        let _ = tx.send(event);
    } else {
        let _ = tx.try_send(event);
    }
}
