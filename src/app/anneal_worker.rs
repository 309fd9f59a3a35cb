//! The background annealer: owns the mask being built on the `annealer` thread, steps it in
//! short chunks between commands, and sends snapshots at a bounded rate.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TryRecvError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::worker::Worker;
use crate::mask::{energy_fast, Budget, EnergyParams, GenerateSpec, Generation, Mask};

/// Most snapshots per second sent to the UI.
pub const SNAPSHOT_RATE_HZ: f64 = 20.0;
/// Target duration of one annealing chunk between command checks.
const CHUNK_SECONDS: f64 = 0.004;
/// Least number of chunks (and so of energy-curve points) a schedule is cut into.
const MIN_CHUNKS_PER_SCHEDULE: u64 = 128;
/// Events the channel holds until the UI takes them.
const EVENT_CAPACITY: usize = 4;

/// What the annealer thread and the UI share besides the channels.
#[derive(Debug, Default)]
pub struct RunFlags {
    /// True while a run steps (set before each snapshot is sent), so that the UI can ask for
    /// fewer repaints meanwhile.
    pub running: AtomicBool,
    /// Snapshots sent that the UI has not taken ([`RunFlags::taken`]). A stepping run sends
    /// one only while this leaves a slot free, so that its last snapshot always has room and
    /// shows at once, not after the UI has drained stale ones.
    pub queued: AtomicUsize,
}

impl RunFlags {
    /// The UI took a snapshot off the channel.
    pub fn taken(&self) {
        let _ = self
            .queued
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |n| n.checked_sub(1));
    }
}

/// Commands to the annealer.
#[derive(Debug)]
pub enum AnnealCommand {
    /// Build the start mask and begin a new run tagged `generation` (Start and Restart).
    Start {
        /// Tag of every snapshot of this run.
        generation: u64,
        /// What to build: the library's run description, as the CLI runs it.
        spec: GenerateSpec,
        /// Begin paused.
        paused: bool,
    },
    /// Continue from the current mask under new energy parameters.
    SetParams(EnergyParams),
    /// Stop stepping (the mask is kept).
    Pause,
    /// Continue stepping.
    Resume,
    /// Makes the worker panic with this message, so that the tests can exercise the UI's
    /// handling of a failed worker.
    #[cfg(test)]
    Fail(String),
}

/// What the annealer is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunState {
    /// Stepping.
    Running,
    /// Paused by the user.
    Paused,
    /// The convergence rule (the schedule's end) stopped it.
    Converged,
    /// A one-shot method (void-and-cluster, white) finished.
    Done,
}

impl RunState {
    /// Words for the status bar.
    pub fn label(self) -> &'static str {
        match self {
            RunState::Running => "running",
            RunState::Paused => "paused",
            RunState::Converged => "converged",
            RunState::Done => "done",
        }
    }
}

/// A view of the run, sent at most `SNAPSHOT_RATE_HZ` times a second.
#[derive(Clone, Debug)]
pub struct AnnealSnapshot {
    /// Run tag; the UI ignores other generations.
    pub generation: u64,
    /// Current state.
    pub state: RunState,
    /// The mask now (a volume's first slice).
    pub mask: Arc<Mask>,
    /// The volume now, for a run of Frames T > 1 (the `volume-annealer`'s); `None` for a mask.
    pub volume: Option<Arc<crate::mask::Volume>>,
    /// The energy parameters in use.
    pub params: EnergyParams,
    /// Swap attempts so far.
    pub swaps_tried: u64,
    /// Accepted swaps so far.
    pub swaps_accepted: u64,
    /// Energy now, as the annealer keeps it (its kernel truncated at the annealing
    /// tolerance).
    pub energy: f64,
    /// The energy as the sidecar's `energy` and the CLI report it (`energy_fast`, kernel
    /// truncated at 1e-12), computed whenever the run stops stepping; `None` while it steps.
    pub exact_energy: Option<f64>,
    /// Energy of the start mask as the annealer measures it, under the parameters in use now
    /// (re-based when σ changes, so that `energy / start_energy` compares one energy).
    pub start_energy: f64,
    /// Seconds spent annealing (paused time excluded).
    pub anneal_seconds: f64,
    /// Swap attempts per second over the last `rate_seconds` of annealing while the run steps;
    /// once it has stopped, over the whole run (swaps tried / annealing seconds).
    pub swaps_per_second: f64,
    /// The annealing seconds `swaps_per_second` was measured over.
    pub rate_seconds: f64,
    /// Accepted / tried since the previous snapshot.
    pub acceptance: f64,
    /// Relative difference of the running energy from the last full recompute.
    pub drift: f64,
    /// Temperature now.
    pub temperature: f64,
    /// The schedule's start temperature (0 before calibration, or for greedy swaps).
    pub start_temperature: f64,
    /// Acceptance probability of an average uphill swap at the start temperature (the
    /// schedule's calibration; `None` for greedy swaps).
    pub start_acceptance: Option<f64>,
    /// (annealing seconds, energy / start energy) after every chunk since the previous
    /// snapshot: the energy curve's points (at least 128 per run).
    pub history: Vec<[f64; 2]>,
    /// The last periodic recompute's drift, convergence and running energy, as the library's
    /// statistics (for the sidecar).
    pub stats: crate::mask::StepStats,
    /// Changes made while it ran (σ changes, running on past the schedule's end), in words:
    /// the mask is then not the run description's.
    pub edits: Vec<String>,
}

/// Messages from the annealer.
#[derive(Debug)]
pub enum AnnealEvent {
    /// Progress.
    Snapshot(Box<AnnealSnapshot>),
    /// A run could not start or continue; the message names the problem.
    Error {
        /// Run tag.
        generation: u64,
        /// One line.
        message: String,
    },
}

/// Handle of the annealer thread.
pub type AnnealWorker = Worker<AnnealCommand, AnnealEvent>;

/// Starts the `annealer` thread; `wake` is called whenever something is sent to the UI, and
/// `wake_end` instead when the snapshot says the run has stopped stepping (it converged, was
/// paused, or a one-shot method finished), so that the UI shows the end at once. `flags` are
/// shared with the UI (see [`RunFlags`]).
pub fn spawn(
    wake: impl Fn() + Send + Sync + 'static,
    wake_end: impl Fn() + Send + Sync + 'static,
    flags: Arc<RunFlags>,
) -> anyhow::Result<AnnealWorker> {
    let wake = Arc::new(wake);
    let wake_end = Arc::new(wake_end);
    let wake_exit = wake.clone();
    Worker::spawn(
        "annealer",
        16,
        EVENT_CAPACITY,
        move |rx, tx| Annealing::new(tx, wake, wake_end, flags).run(rx),
        move || wake_exit(),
    )
}

/// A run in progress.
struct Run {
    generation: u64,
    /// The library's stepwise run of the description.
    work: Generation,
    mask: Arc<Mask>,
    /// The mask the run started from (its energy is re-based when σ changes).
    start_mask: Arc<Mask>,
    state: RunState,
    params: EnergyParams,
    swaps_tried: u64,
    swaps_accepted: u64,
    energy: f64,
    start_energy: f64,
    anneal_seconds: f64,
    drift: f64,
    temperature: f64,
    start_temperature: f64,
    stats: crate::mask::StepStats,
    edits: Vec<String>,
    /// Energy-curve points not yet sent.
    history: Vec<[f64; 2]>,
    chunk: u64,
    /// Stop when the schedule ends (false after a Resume past the end: then greedy swaps go on
    /// until paused).
    stop_at_end: bool,
    // Counters at the last snapshot, for rates.
    sent_tried: u64,
    sent_accepted: u64,
    sent_seconds: f64,
}

struct Annealing {
    tx: SyncSender<AnnealEvent>,
    wake: Arc<dyn Fn() + Send + Sync>,
    wake_end: Arc<dyn Fn() + Send + Sync>,
    flags: Arc<RunFlags>,
    run: Option<Run>,
    unsent: bool,
    last_sent: Instant,
}

impl Annealing {
    fn new(
        tx: SyncSender<AnnealEvent>,
        wake: Arc<dyn Fn() + Send + Sync>,
        wake_end: Arc<dyn Fn() + Send + Sync>,
        flags: Arc<RunFlags>,
    ) -> Self {
        Annealing {
            tx,
            wake,
            wake_end,
            flags,
            run: None,
            unsent: false,
            last_sent: Instant::now(),
        }
    }

    fn running(&self) -> bool {
        self.run
            .as_ref()
            .is_some_and(|r| r.state == RunState::Running)
    }

    /// The loop: commands first, then one chunk of work, then maybe a snapshot. Returns when
    /// the UI drops its handle (the command channel disconnects).
    fn run(mut self, rx: Receiver<AnnealCommand>) {
        loop {
            // Block for a command when idle; poll when there is work or an unsent snapshot.
            let first = if self.running() {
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
            if let Some(command) = first {
                self.handle(command);
                loop {
                    match rx.try_recv() {
                        Ok(c) => self.handle(c),
                        Err(TryRecvError::Empty) => break,
                        Err(TryRecvError::Disconnected) => return,
                    }
                }
            }
            if self.running() {
                self.step();
            }
            self.maybe_send();
        }
    }

    fn error(&self, generation: u64, message: String) {
        // Errors are rare and must not be dropped: a blocking send (the UI drains every frame;
        // it fails only when the UI is gone).
        let _ = self.tx.send(AnnealEvent::Error {
            generation,
            message,
        });
        (self.wake)();
    }

    fn handle(&mut self, command: AnnealCommand) {
        match command {
            AnnealCommand::Start {
                generation,
                spec,
                paused,
            } => match start_run(generation, spec, paused) {
                Ok(run) => {
                    self.run = Some(run);
                    self.unsent = true;
                    self.last_sent = Instant::now() - Duration::from_secs(1);
                }
                Err(message) => {
                    self.run = None;
                    self.error(generation, message);
                }
            },
            AnnealCommand::SetParams(params) => {
                let Some(run) = &mut self.run else { return };
                let length = run.work.spec().schedule.swaps_per_pixel();
                let start_mask = run.start_mask.clone();
                let result = match run.work.annealer_mut() {
                    Some(a) => a.set_params(params).and_then(|()| {
                        if a.converged() {
                            // Anneal again under the new energy: extend the schedule from here.
                            let n = a.mask().pixel_count() as f64;
                            a.set_schedule_attempts(a.attempts() + (length * n) as u64);
                        }
                        Ok((a.energy(), a.energy_of(&start_mask)?))
                    }),
                    None => energy_fast(&run.mask, &params).map(|e| (e.value, e.value)),
                };
                match result {
                    Ok((energy, start_energy)) => {
                        run.start_energy = start_energy;
                        if run.work.annealer().is_some() {
                            run.edits.push(format!(
                                "sigma_i = {}, sigma_s = {} from attempt {}",
                                params.sigma_image, params.sigma_sample, run.swaps_tried
                            ));
                        }
                        run.params = params;
                        run.energy = energy;
                        if run.work.annealer().is_some() && run.state == RunState::Converged {
                            run.state = RunState::Running;
                            run.stop_at_end = true;
                        }
                        self.unsent = true;
                    }
                    Err(e) => {
                        let generation = run.generation;
                        self.error(generation, e.to_string());
                    }
                }
            }
            AnnealCommand::Pause => {
                if let Some(run) = self.run.as_mut().filter(|r| r.state == RunState::Running) {
                    run.state = RunState::Paused;
                    self.unsent = true;
                }
            }
            AnnealCommand::Resume => {
                if let Some(run) = self.run.as_mut().filter(|r| r.work.annealer().is_some()) {
                    if run.state == RunState::Converged {
                        run.stop_at_end = false;
                        run.edits.push(format!(
                            "greedy swaps past the schedule's end from attempt {}",
                            run.swaps_tried
                        ));
                    }
                    run.state = RunState::Running;
                    self.unsent = true;
                }
            }
            #[cfg(test)]
            AnnealCommand::Fail(message) => panic!("{message}"),
        }
    }

    fn step(&mut self) {
        let Some(run) = &mut self.run else { return };
        let chunk = run.chunk;
        let stats = if run.stop_at_end {
            // Ends exactly at the schedule's end, as the library's generate does.
            run.work.step(chunk)
        } else {
            let Some(annealer) = run.work.annealer_mut() else {
                return;
            };
            annealer.step(Budget::Swaps(chunk))
        };
        run.swaps_tried += stats.swaps_tried;
        run.swaps_accepted += stats.swaps_accepted;
        run.energy = stats.energy;
        run.anneal_seconds += stats.elapsed_seconds;
        run.drift = stats.drift;
        run.temperature = stats.temperature;
        if run.start_temperature == 0.0 {
            run.start_temperature = stats.temperature;
        }
        run.stats = stats;
        if stats.swaps_tried > 0 && run.start_energy > 0.0 {
            run.history
                .push([run.anneal_seconds, run.energy / run.start_energy]);
        }
        if stats.elapsed_seconds > 0.0 {
            let rate = stats.swaps_tried as f64 / stats.elapsed_seconds;
            let most = run
                .work
                .annealer()
                .map_or(1 << 22, |a| a.schedule_attempts() / MIN_CHUNKS_PER_SCHEDULE);
            run.chunk = ((rate * CHUNK_SECONDS) as u64).min(most).clamp(16, 1 << 22);
        }
        self.unsent = true;
        if stats.degenerate {
            run.state = RunState::Done;
            let generation = run.generation;
            self.error(
                generation,
                "these parameters make the energy degenerate: no swap changes it (try a larger σ_s or σ_i)".into(),
            );
        } else if stats.converged && run.stop_at_end {
            run.state = RunState::Converged;
        }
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
        if let Some(a) = run.work.annealer() {
            run.mask = Arc::new(a.mask().clone());
        }
        let dt = run.anneal_seconds - run.sent_seconds;
        let tried = run.swaps_tried - run.sent_tried;
        let accepted = run.swaps_accepted - run.sent_accepted;
        // While stepping: the rate since the last snapshot; stopped: over the whole run.
        let (rate_tried, rate_seconds) = if stepping {
            (tried, dt)
        } else {
            (run.swaps_tried, run.anneal_seconds)
        };
        // What the sidecar and the CLI report, once the mask stands still (a few ms at 128²).
        let exact_energy = (!stepping)
            .then(|| energy_fast(&run.mask, &run.params).ok().map(|e| e.value))
            .flatten()
            .filter(|e| e.is_finite());
        let start_acceptance = match run.work.spec().schedule {
            crate::mask::Schedule::Geometric {
                start_acceptance, ..
            } => Some(start_acceptance),
            crate::mask::Schedule::Greedy { .. } => None,
        };
        let snapshot = AnnealSnapshot {
            generation: run.generation,
            state: run.state,
            mask: run.mask.clone(),
            volume: None,
            params: run.params,
            swaps_tried: run.swaps_tried,
            swaps_accepted: run.swaps_accepted,
            energy: run.energy,
            exact_energy,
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
            drift: run.drift,
            temperature: run.temperature,
            start_temperature: run.start_temperature,
            start_acceptance,
            history: run.history.clone(),
            stats: run.stats,
            edits: run.edits.clone(),
        };
        self.flags.running.store(stepping, Ordering::Relaxed);
        // Dropped when the channel is full (the UI has not drained it): `unsent` stays set and
        // the next attempt carries newer data. A stopped run's snapshot finds room (stepping
        // ones leave a slot), unless several come between two frames: then the UI is woken
        // to drain and the loop tries again.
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
            run.sent_tried = run.swaps_tried;
            run.sent_accepted = run.swaps_accepted;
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

/// Begins the run `spec` describes (the finished mask of a one-shot method).
fn start_run(generation: u64, spec: GenerateSpec, paused: bool) -> Result<Run, String> {
    let work = spec.begin().map_err(|e| e.to_string())?;
    let (energy, state) = match work.annealer() {
        Some(a) if paused => (a.energy(), RunState::Paused),
        Some(a) => (a.energy(), RunState::Running),
        None => (
            energy_fast(work.mask(), &spec.params)
                .map_err(|e| e.to_string())?
                .value,
            RunState::Done,
        ),
    };
    // The first chunk runs before the rate is known: no longer than the schedule's share.
    let chunk = work.annealer().map_or(256, |a| {
        (a.schedule_attempts() / MIN_CHUNKS_PER_SCHEDULE).clamp(16, 256)
    });
    Ok(Run {
        generation,
        params: spec.params,
        mask: Arc::new(work.mask().clone()),
        start_mask: Arc::new(work.mask().clone()),
        work,
        state,
        swaps_tried: 0,
        swaps_accepted: 0,
        energy,
        start_energy: energy,
        anneal_seconds: 0.0,
        drift: 0.0,
        temperature: 0.0,
        start_temperature: 0.0,
        stats: crate::mask::StepStats::default(),
        edits: Vec::new(),
        history: Vec::new(),
        chunk,
        stop_at_end: true,
        sent_tried: 0,
        sent_accepted: 0,
        sent_seconds: 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> GenerateSpec {
        GenerateSpec {
            width: 16,
            height: 16,
            dim: 2,
            seed: 3,
            proposal: crate::mask::Proposal::Local { radius: 3 },
            schedule: crate::mask::Schedule::Greedy {
                swaps_per_pixel: 8.0,
            },
            threads: 1,
            ..GenerateSpec::default()
        }
    }

    /// Waits (bounded) for a snapshot of `generation` satisfying `done`.
    fn wait_for(
        w: &mut AnnealWorker,
        generation: u64,
        done: impl Fn(&AnnealSnapshot) -> bool,
    ) -> AnnealSnapshot {
        for _ in 0..2000 {
            match w.recv_timeout(Duration::from_millis(10)) {
                Some(AnnealEvent::Snapshot(s)) if s.generation == generation && done(&s) => {
                    return *s
                }
                Some(AnnealEvent::Error { message, .. }) => panic!("worker error: {message}"),
                _ => {}
            }
        }
        panic!("no matching snapshot");
    }

    #[test]
    fn runs_to_convergence_and_takes_new_params() {
        let mut w = spawn(|| {}, || {}, Arc::default()).unwrap();
        w.send(AnnealCommand::Start {
            generation: 1,
            spec: config(),
            paused: false,
        });
        let s = wait_for(&mut w, 1, |s| s.state == RunState::Converged);
        assert_eq!(
            s.swaps_tried,
            8 * 16 * 16,
            "the schedule's length, whatever the chunks"
        );
        assert!(
            s.energy < s.start_energy,
            "annealing did not lower the energy"
        );
        let params = EnergyParams {
            sigma_image: 3.0,
            ..EnergyParams::default()
        };
        w.send(AnnealCommand::SetParams(params));
        // It goes on from the converged mask under the new energy. The worker may finish the
        // extension before its next snapshot is due, so wait for the state that is always
        // sent (converged under the new parameters) rather than for an intermediate one.
        let s2 = wait_for(&mut w, 1, |n| {
            n.params == params && n.state == RunState::Converged && n.swaps_tried > 8 * 16 * 16
        });
        assert_eq!(s2.params.sigma_image, 3.0);
        assert!(
            s2.swaps_tried > s.swaps_tried,
            "no annealing under the new energy"
        );
    }

    #[test]
    fn a_run_makes_the_mask_the_librarys_generate_makes_and_records_edits() {
        for threads in [1, 2] {
            let spec = GenerateSpec {
                width: 32,
                height: 32,
                threads,
                schedule: crate::mask::Schedule::default().with_swaps_per_pixel(8.0),
                ..GenerateSpec::default()
            };
            let mut w = spawn(|| {}, || {}, Arc::default()).unwrap();
            w.send(AnnealCommand::Start {
                generation: 1,
                spec,
                paused: false,
            });
            let s = wait_for(&mut w, 1, |s| s.state == RunState::Converged);
            let cli = crate::mask::generate(&spec).unwrap();
            assert_eq!(s.mask.values(), cli.values(), "{threads} threads");
            assert!(s.edits.is_empty() && s.stats.converged);
            w.send(AnnealCommand::SetParams(EnergyParams {
                sigma_image: 3.0,
                ..EnergyParams::default()
            }));
            let s = wait_for(&mut w, 1, |s| !s.edits.is_empty());
            assert!(s.edits[0].contains("sigma_i = 3"), "{:?}", s.edits);
        }
    }

    /// The figures a run shows are the library's: the energy the sidecar and the CLI report,
    /// the whole run's rate, a start energy re-based under new σ's, and an energy curve of at
    /// least `MIN_CHUNKS_PER_SCHEDULE` points.
    #[test]
    fn a_runs_figures_agree_with_the_librarys() {
        let spec = GenerateSpec {
            width: 32,
            height: 32,
            schedule: crate::mask::Schedule::default().with_swaps_per_pixel(8.0),
            ..GenerateSpec::default()
        };
        let mut w = spawn(|| {}, || {}, Arc::default()).unwrap();
        w.send(AnnealCommand::Start {
            generation: 1,
            spec,
            paused: false,
        });
        let mut points = 0;
        let mut last = None;
        for _ in 0..4000 {
            if let Some(AnnealEvent::Snapshot(s)) = w.recv_timeout(Duration::from_millis(10)) {
                points += s.history.len();
                assert!(s.history.iter().all(|p| p[0] > 0.0 && p[1] > 0.0));
                if s.state == RunState::Running {
                    assert!(s.exact_energy.is_none());
                }
                if s.state == RunState::Converged {
                    last = Some(s);
                    break;
                }
            }
        }
        let s = last.expect("the run converged");
        assert!(
            points >= MIN_CHUNKS_PER_SCHEDULE as usize,
            "{points} points"
        );
        let exact = energy_fast(&s.mask, &s.params).unwrap().value;
        assert_eq!(s.exact_energy, Some(exact));
        let mean = s.swaps_tried as f64 / s.anneal_seconds;
        assert!((s.swaps_per_second - mean).abs() <= 1e-12 * mean);
        assert!(s.start_temperature > 0.0 && s.start_acceptance == Some(0.02));

        let params = EnergyParams {
            sigma_image: 3.0,
            ..EnergyParams::default()
        };
        w.send(AnnealCommand::SetParams(params));
        let s2 = wait_for(&mut w, 1, |n| {
            n.params == params && n.state == RunState::Converged
        });
        // The start mask's energy under the new σ's, as a fresh run of them measures it.
        let fresh = GenerateSpec { params, ..spec }.begin().unwrap();
        let start = fresh.annealer().unwrap().energy();
        assert!(
            (s2.start_energy - start).abs() <= 1e-12 * start,
            "{} vs {start}",
            s2.start_energy
        );
        assert!(
            s2.start_energy > s.start_energy,
            "σ_i 3 sees more neighbours"
        );
    }

    #[test]
    fn restart_with_same_seed_gives_the_same_mask_and_stale_runs_are_tagged() {
        let mut w = spawn(|| {}, || {}, Arc::default()).unwrap();
        w.send(AnnealCommand::Start {
            generation: 1,
            spec: config(),
            paused: false,
        });
        let first = wait_for(&mut w, 1, |s| s.state == RunState::Converged);
        w.send(AnnealCommand::Start {
            generation: 2,
            spec: config(),
            paused: false,
        });
        let second = wait_for(&mut w, 2, |s| s.state == RunState::Converged);
        assert_eq!(first.mask.values(), second.mask.values());
    }

    #[test]
    fn a_runs_last_snapshot_finds_room_while_the_ui_takes_none() {
        let flags = Arc::new(RunFlags::default());
        let mut w = spawn(|| {}, || {}, flags.clone()).unwrap();
        // Long enough for more stepping snapshots than the channel holds.
        let spec = GenerateSpec {
            width: 64,
            height: 64,
            threads: 1,
            schedule: crate::mask::Schedule::default().with_swaps_per_pixel(256.0),
            ..GenerateSpec::default()
        };
        w.send(AnnealCommand::Start {
            generation: 1,
            spec,
            paused: false,
        });
        let wait = |running: bool| {
            for _ in 0..6000 {
                if flags.running.load(Ordering::Relaxed) == running {
                    return;
                }
                std::thread::sleep(Duration::from_millis(10));
            }
            panic!("the run never had running = {running}");
        };
        wait(true);
        wait(false);
        // The flag drops just before the last snapshot is sent.
        std::thread::sleep(Duration::from_millis(100));
        let mut states = Vec::new();
        while let Some(event) = w.try_recv() {
            if let AnnealEvent::Snapshot(s) = event {
                states.push(s.state);
            }
        }
        assert_eq!(
            states.len(),
            EVENT_CAPACITY,
            "the run did not fill the channel: {states:?}"
        );
        assert_eq!(states.last(), Some(&RunState::Converged), "{states:?}");
    }

    #[test]
    fn invalid_parameters_are_reported() {
        let mut w = spawn(|| {}, || {}, Arc::default()).unwrap();
        let mut bad = config();
        bad.params.sigma_image = -1.0;
        w.send(AnnealCommand::Start {
            generation: 5,
            spec: bad,
            paused: false,
        });
        for _ in 0..1000 {
            if let Some(AnnealEvent::Error {
                generation,
                message,
            }) = w.recv_timeout(Duration::from_millis(10))
            {
                assert_eq!(generation, 5);
                assert!(message.contains("sigma_i"), "{message}");
                return;
            }
        }
        panic!("no error reported");
    }
}
