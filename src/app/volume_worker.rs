//! The background volume annealer: owns a [`VolumeAnnealer`] (or, for the error energy, an
//! [`ErrorVolumeOptimiser`]) on the `volume-annealer` thread,
//! steps it in short chunks between commands, and sends the same snapshots as the 2-D
//! annealer ([`AnnealSnapshot`], with the volume and its first slice as the mask) at a
//! bounded rate, so that the top bar, the convergence plots and the views follow a volume's
//! run as they follow a mask's.

use std::sync::atomic::Ordering;
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TryRecvError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::anneal_worker::{AnnealEvent, AnnealSnapshot, RunFlags, RunState, SNAPSHOT_RATE_HZ};
use super::volume_settings::VolumeRunSpec;
use super::worker::Worker;
use crate::mask::{
    EnergyParams, Schedule, StepStats, Volume, VolumeAnnealer, VolumeEnergy, VolumeStats,
};
use crate::sampling::{volume_stats, ErrorVolumeOptimiser};

/// Target duration of one chunk between command checks.
const CHUNK_SECONDS: f64 = 0.004;
/// Least number of chunks (and so of energy-curve points) a schedule is cut into.
const MIN_CHUNKS_PER_SCHEDULE: u64 = 128;
/// Events the channel holds until the UI takes them (as the 2-D annealer's).
const EVENT_CAPACITY: usize = 4;

/// Commands to the volume annealer.
#[derive(Debug)]
pub enum VolumeCommand {
    /// Build every frame's start and begin a new run tagged `generation`.
    Start {
        /// Tag of every snapshot of this run.
        generation: u64,
        /// What to build.
        spec: VolumeRunSpec,
    },
    /// Stop stepping (the volume is kept).
    Pause,
    /// Continue stepping (until the schedule ends).
    Resume,
    /// Drop the run (a 2-D run replaced it).
    Stop,
}

/// Handle of the volume annealer's thread.
pub type VolumeWorker = Worker<VolumeCommand, AnnealEvent>;

/// Starts the `volume-annealer` thread; `wake` and `wake_end` and `flags` as the 2-D
/// annealer's ([`super::anneal_worker::spawn`]).
pub fn spawn(
    wake: impl Fn() + Send + Sync + 'static,
    wake_end: impl Fn() + Send + Sync + 'static,
    flags: Arc<RunFlags>,
) -> anyhow::Result<VolumeWorker> {
    let wake = Arc::new(wake);
    let wake_end = Arc::new(wake_end);
    let wake_exit = wake.clone();
    Worker::spawn(
        "volume-annealer",
        16,
        EVENT_CAPACITY,
        move |rx, tx| {
            VolumeAnnealing {
                tx,
                wake,
                wake_end,
                flags,
                run: None,
                unsent: false,
                last_sent: Instant::now(),
            }
            .run(rx)
        },
        move || wake_exit(),
    )
}

/// The two kinds of volume run, stepped alike.
enum Annealing {
    /// The paper's or the filter energy.
    Volume(Box<VolumeAnnealer>),
    /// The error energy, with its last stats (the optimiser reports them as it steps).
    Error {
        optimiser: Box<ErrorVolumeOptimiser>,
        last: VolumeStats,
    },
}

impl Annealing {
    fn new(spec: &VolumeRunSpec) -> crate::error::Result<Annealing> {
        Ok(match spec {
            VolumeRunSpec::Anneal(s) => Annealing::Volume(Box::new(VolumeAnnealer::new(s)?)),
            VolumeRunSpec::Error(s) => {
                let mut optimiser = Box::new(ErrorVolumeOptimiser::new(s)?);
                let stats = optimiser.step(0);
                let last = volume_stats(&stats, optimiser.finished());
                Annealing::Error { optimiser, last }
            }
        })
    }

    fn energy(&self) -> f64 {
        match self {
            Annealing::Volume(a) => a.energy(),
            Annealing::Error { optimiser, .. } => optimiser.energy(),
        }
    }

    fn schedule_attempts(&self) -> u64 {
        match self {
            Annealing::Volume(a) => a.schedule_attempts(),
            Annealing::Error { optimiser, .. } => optimiser.spec().anneal.total_attempts(),
        }
    }

    fn stats(&self) -> VolumeStats {
        match self {
            Annealing::Volume(a) => a.stats(),
            Annealing::Error { last, .. } => *last,
        }
    }

    fn step(&mut self, budget: u64) -> VolumeStats {
        match self {
            Annealing::Volume(a) => a.step(budget),
            Annealing::Error { optimiser, last } => {
                let stats = optimiser.step(budget);
                *last = volume_stats(&stats, optimiser.finished());
                *last
            }
        }
    }

    fn volume(&self) -> Volume {
        match self {
            Annealing::Volume(a) => a.volume(),
            Annealing::Error { optimiser, .. } => optimiser.volume(),
        }
    }

    /// The uphill acceptance the schedule starts at, when it has one.
    fn start_acceptance(&self) -> Option<f64> {
        match self {
            Annealing::Volume(a) => match a.spec().schedule {
                Schedule::Geometric {
                    start_acceptance, ..
                } => Some(start_acceptance),
                Schedule::Greedy { .. } => None,
            },
            Annealing::Error { optimiser, .. } => Some(optimiser.spec().anneal.start_acceptance),
        }
    }
}

/// A volume's run in progress.
struct VolumeRun {
    generation: u64,
    annealer: Annealing,
    state: RunState,
    params: EnergyParams,
    start_energy: f64,
    start_temperature: f64,
    anneal_seconds: f64,
    stats: StepStats,
    history: Vec<[f64; 2]>,
    chunk: u64,
    sent_tried: u64,
    sent_accepted: u64,
    sent_seconds: f64,
}

struct VolumeAnnealing {
    tx: SyncSender<AnnealEvent>,
    wake: Arc<dyn Fn() + Send + Sync>,
    wake_end: Arc<dyn Fn() + Send + Sync>,
    flags: Arc<RunFlags>,
    run: Option<VolumeRun>,
    unsent: bool,
    last_sent: Instant,
}

impl VolumeAnnealing {
    fn running(&self) -> bool {
        self.run
            .as_ref()
            .is_some_and(|r| r.state == RunState::Running)
    }

    fn run(mut self, rx: Receiver<VolumeCommand>) {
        loop {
            let command = if self.running() {
                match rx.try_recv() {
                    Ok(c) => Some(c),
                    Err(TryRecvError::Empty) => None,
                    Err(TryRecvError::Disconnected) => return,
                }
            } else if self.unsent {
                match rx.recv_timeout(Duration::from_millis(20)) {
                    Ok(c) => Some(c),
                    Err(RecvTimeoutError::Timeout) => None,
                    Err(RecvTimeoutError::Disconnected) => return,
                }
            } else {
                match rx.recv() {
                    Ok(c) => Some(c),
                    Err(_) => return,
                }
            };
            if let Some(c) = command {
                self.handle(c);
                continue;
            }
            if self.running() {
                self.step();
            }
            self.maybe_send();
        }
    }

    fn handle(&mut self, command: VolumeCommand) {
        match command {
            VolumeCommand::Start { generation, spec } => match Annealing::new(&spec) {
                Ok(annealer) => {
                    let params = match spec.anneal().map(|s| s.energy) {
                        Some(VolumeEnergy::Paper { params, .. }) => params,
                        _ => EnergyParams::default(),
                    };
                    let start_energy = annealer.energy();
                    let most = (annealer.schedule_attempts() / MIN_CHUNKS_PER_SCHEDULE).max(1);
                    self.run = Some(VolumeRun {
                        generation,
                        annealer,
                        state: RunState::Running,
                        params,
                        start_energy,
                        start_temperature: 0.0,
                        anneal_seconds: 0.0,
                        stats: StepStats::default(),
                        history: Vec::new(),
                        chunk: most.min(256),
                        sent_tried: 0,
                        sent_accepted: 0,
                        sent_seconds: 0.0,
                    });
                    self.unsent = true;
                    self.last_sent = Instant::now() - Duration::from_secs(1);
                }
                Err(e) => {
                    self.run = None;
                    let _ = self.tx.send(AnnealEvent::Error {
                        generation,
                        message: e.to_string(),
                    });
                    (self.wake)();
                }
            },
            VolumeCommand::Pause => {
                if let Some(run) = self.run.as_mut().filter(|r| r.state == RunState::Running) {
                    run.state = RunState::Paused;
                    self.unsent = true;
                }
            }
            VolumeCommand::Resume => {
                if let Some(run) = self.run.as_mut().filter(|r| r.state == RunState::Paused) {
                    run.state = RunState::Running;
                    self.unsent = true;
                }
            }
            VolumeCommand::Stop => {
                self.run = None;
                self.unsent = false;
                self.flags.running.store(false, Ordering::Relaxed);
            }
        }
    }

    fn step(&mut self) {
        let Some(run) = &mut self.run else { return };
        let start = Instant::now();
        let before = run.annealer.stats();
        let stats = run.annealer.step(run.chunk);
        let seconds = start.elapsed().as_secs_f64();
        run.anneal_seconds += seconds;
        if run.start_temperature == 0.0 {
            run.start_temperature = stats.temperature;
        }
        let tried = stats.attempts - before.attempts;
        run.stats = StepStats {
            swaps_tried: tried,
            swaps_accepted: stats.accepted - before.accepted,
            total_swaps: stats.attempts,
            energy: stats.energy,
            elapsed_seconds: seconds,
            temperature: stats.temperature,
            drift: stats.drift,
            converged: stats.converged,
            degenerate: false,
            progress: stats.progress,
        };
        if tried > 0 && run.start_energy > 0.0 {
            run.history
                .push([run.anneal_seconds, stats.energy / run.start_energy]);
        }
        if seconds > 0.0 && tried > 0 {
            let rate = tried as f64 / seconds;
            let most = (run.annealer.schedule_attempts() / MIN_CHUNKS_PER_SCHEDULE).max(16);
            run.chunk = ((rate * CHUNK_SECONDS) as u64).clamp(16, most.max(16));
        }
        if stats.converged {
            run.state = RunState::Converged;
        }
        self.unsent = true;
    }

    fn maybe_send(&mut self) {
        if !self.unsent {
            return;
        }
        let Some(run) = &mut self.run else {
            self.unsent = false;
            return;
        };
        let stepping = run.state == RunState::Running;
        let due = self.last_sent.elapsed().as_secs_f64() >= 1.0 / SNAPSHOT_RATE_HZ;
        let room = self.flags.queued.load(Ordering::Relaxed) + 1 < EVENT_CAPACITY;
        if stepping && !(due && room) {
            return;
        }
        let volume = Arc::new(run.annealer.volume());
        let stats = run.annealer.stats();
        let dt = run.anneal_seconds - run.sent_seconds;
        let tried = stats.attempts - run.sent_tried;
        let accepted = stats.accepted - run.sent_accepted;
        let (rate_tried, rate_seconds) = if stepping {
            (tried, dt)
        } else {
            (stats.attempts, run.anneal_seconds)
        };
        let start_acceptance = run.annealer.start_acceptance();
        let snapshot = AnnealSnapshot {
            generation: run.generation,
            state: run.state,
            mask: Arc::new(volume.slice(0)),
            volume: Some(volume),
            params: run.params,
            swaps_tried: stats.attempts,
            swaps_accepted: stats.accepted,
            energy: stats.energy,
            // The annealer recomputes its energy from scratch when the schedule ends.
            exact_energy: (!stepping).then_some(stats.energy),
            start_energy: run.start_energy,
            anneal_seconds: run.anneal_seconds,
            swaps_per_second: if rate_seconds > 0.0 {
                rate_tried as f64 / rate_seconds
            } else {
                0.0
            },
            rate_seconds,
            acceptance: if tried > 0 {
                accepted as f64 / tried as f64
            } else {
                0.0
            },
            drift: stats.drift,
            temperature: stats.temperature,
            start_temperature: run.start_temperature,
            start_acceptance,
            history: run.history.clone(),
            stats: run.stats,
            edits: Vec::new(),
        };
        self.flags.running.store(stepping, Ordering::Relaxed);
        let sent = self
            .tx
            .try_send(AnnealEvent::Snapshot(Box::new(snapshot)))
            .is_ok();
        if !sent && !stepping {
            (self.wake_end)();
        }
        self.last_sent = Instant::now();
        if sent {
            self.flags.queued.fetch_add(1, Ordering::Relaxed);
            run.sent_tried = stats.attempts;
            run.sent_accepted = stats.accepted;
            run.sent_seconds = run.anneal_seconds;
            run.history.clear();
            self.unsent = false;
            if stepping {
                (self.wake)();
            } else {
                (self.wake_end)();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::{generate_volume, VolumeSpec};

    #[test]
    fn a_volume_run_ends_with_the_librarys_volume() {
        let spec = VolumeSpec {
            width: 8,
            height: 8,
            frames: 3,
            dim: 1,
            schedule: Schedule::default().with_swaps_per_pixel(8.0),
            ..VolumeSpec::default()
        };
        let flags = Arc::new(RunFlags::default());
        let mut w = spawn(|| {}, || {}, flags.clone()).unwrap();
        w.send(VolumeCommand::Start {
            generation: 7,
            spec: VolumeRunSpec::Anneal(spec),
        });
        let s = run_to_end(&mut w, &flags);
        let volume = s.volume.clone().unwrap();
        assert_eq!(*volume, generate_volume(&spec).unwrap());
        assert_eq!(*s.mask, volume.slice(0));
        assert!(s.swaps_tried >= spec.attempts_per_frame() * 3);
        assert!(s.energy < s.start_energy);
        assert!(s.exact_energy.is_some());
    }

    /// Snapshots of generation 7 until the run ends; the last one.
    fn run_to_end(w: &mut VolumeWorker, flags: &RunFlags) -> Box<AnnealSnapshot> {
        let mut last = None;
        for _ in 0..2000 {
            match w.recv_timeout(Duration::from_millis(10)) {
                Some(AnnealEvent::Snapshot(s)) => {
                    flags.taken();
                    assert_eq!(s.generation, 7);
                    let done = s.state == RunState::Converged;
                    last = Some(s);
                    if done {
                        break;
                    }
                }
                Some(AnnealEvent::Error { message, .. }) => panic!("{message}"),
                None => {}
            }
        }
        let s = last.expect("snapshots");
        assert_eq!(s.state, RunState::Converged);
        s
    }

    /// The error energy's run ends with the library's volume of the same spec, its energy
    /// below the start's.
    #[test]
    fn an_error_volume_run_ends_with_the_librarys_volume() {
        let spec = crate::sampling::ErrorVolumeSpec {
            frames: 6,
            anneal: crate::sampling::KeySpec {
                width: 12,
                height: 10,
                dim: 2,
                integrands: 16,
                attempts_per_pixel: 32.0,
                ..crate::sampling::ErrorVolumeSpec::default().anneal
            },
            ..crate::sampling::ErrorVolumeSpec::default()
        };
        let flags = Arc::new(RunFlags::default());
        let mut w = spawn(|| {}, || {}, flags.clone()).unwrap();
        w.send(VolumeCommand::Start {
            generation: 7,
            spec: VolumeRunSpec::Error(spec.clone()),
        });
        let s = run_to_end(&mut w, &flags);
        let mut library = ErrorVolumeOptimiser::new(&spec).unwrap();
        library.run();
        let volume = s.volume.clone().unwrap();
        assert_eq!(*volume, library.volume());
        assert_eq!(*s.mask, volume.slice(0));
        assert!(s.swaps_tried >= spec.anneal.total_attempts());
        assert!(
            s.energy < s.start_energy,
            "{} vs {}",
            s.energy,
            s.start_energy
        );
    }

    #[test]
    fn a_bad_volume_is_refused_by_name() {
        let spec = VolumeSpec {
            frames: 0,
            ..VolumeSpec::default()
        };
        let mut w = spawn(|| {}, || {}, Arc::default()).unwrap();
        w.send(VolumeCommand::Start {
            generation: 1,
            spec: VolumeRunSpec::Anneal(spec),
        });
        match w.recv_timeout(Duration::from_secs(10)) {
            Some(AnnealEvent::Error { message, .. }) => {
                assert!(message.contains("frames"), "{message}")
            }
            other => panic!("{other:?}"),
        }
    }
}
