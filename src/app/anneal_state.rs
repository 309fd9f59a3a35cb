//! The annealed mask's state in the UI: the `annealer` worker, the run's description and
//! latest snapshot and the convergence histories, with its own poll (the mask's views are
//! [`super::views::Masks::annealed`]).

use std::sync::Arc;

use super::anneal_worker::{
    AnnealCommand, AnnealEvent, AnnealSnapshot, AnnealWorker, RunFlags, RunState,
};
use super::views::Series;
use super::volume_settings::VolumeRunSpec;
use super::volume_worker::{VolumeCommand, VolumeWorker};
use crate::mask::GenerateSpec;

/// The run being annealed, as the UI sees it.
#[derive(Default)]
pub struct AnnealState {
    /// The `annealer` worker (`None` if it could not start).
    pub(super) worker: Option<AnnealWorker>,
    /// The `volume-annealer` worker, which runs volumes (Frames T > 1).
    pub(super) volume_worker: Option<VolumeWorker>,
    /// The current run's volume description, when it is a volume's.
    pub(super) volume_spec: Option<VolumeRunSpec>,
    /// Tag of the current run; snapshots of replaced runs are ignored.
    pub(super) generation: u64,
    /// The current run's description (with the σ's in use now).
    pub(super) spec: Option<GenerateSpec>,
    /// Its latest snapshot.
    pub(super) status: Option<AnnealSnapshot>,
    /// Energy / start energy against annealing seconds.
    pub energy_history: Series,
    /// Low-frequency power (mean over dimensions) against annealing seconds.
    pub lf_history: Series,
    /// Shared with the annealer's thread: whether a run steps (the workers then ask for fewer
    /// repaints) and how many snapshots wait in the channel.
    pub(super) flags: Arc<RunFlags>,
}

/// What a poll found.
#[derive(Default)]
pub struct AnnealPoll {
    /// Errors of the current run, to show.
    pub errors: Vec<String>,
    /// A new snapshot arrived.
    pub updated: bool,
    /// The run was stepping before this poll.
    pub was_running: bool,
    /// The run is stepping now.
    pub running: bool,
}

impl AnnealState {
    /// Sends a command to the worker that runs the current run (queued if its channel is
    /// full): a volume's run takes Pause and Resume; σ changes restart it (see
    /// `Explorer::apply_settings`).
    pub fn send(&mut self, command: AnnealCommand) {
        if self.volume_spec.is_some() {
            let command = match command {
                AnnealCommand::Pause => VolumeCommand::Pause,
                AnnealCommand::Resume => VolumeCommand::Resume,
                _ => return,
            };
            if let Some(w) = &mut self.volume_worker {
                w.send(command);
            }
        } else if let Some(w) = &mut self.worker {
            w.send(command);
        }
    }

    /// A new tag and fresh histories for the run of `spec`.
    fn begin(&mut self, spec: GenerateSpec, volume: Option<VolumeRunSpec>) -> u64 {
        self.generation += 1;
        self.spec = Some(spec);
        self.volume_spec = volume;
        self.status = None;
        self.energy_history = Series::default();
        self.lf_history = Series::default();
        self.generation
    }

    /// Begins a new run of `spec` (Start / Restart): a new tag, fresh histories; a volume's
    /// run is dropped.
    pub fn start(&mut self, spec: GenerateSpec) {
        if let Some(w) = &mut self.volume_worker {
            w.send(VolumeCommand::Stop);
        }
        let generation = self.begin(spec, None);
        self.send(AnnealCommand::Start {
            generation,
            spec,
            paused: false,
        });
    }

    /// Begins a new run of the volume `volume` on the `volume-annealer` (`spec`: the 2-D
    /// description of the same settings, which the top bar and the export read); the 2-D
    /// annealer pauses.
    pub fn start_volume(&mut self, spec: GenerateSpec, volume: VolumeRunSpec) {
        if let Some(w) = &mut self.worker {
            w.send(AnnealCommand::Pause);
        }
        let generation = self.begin(spec, Some(volume.clone()));
        if let Some(w) = &mut self.volume_worker {
            w.send(VolumeCommand::Start {
                generation,
                spec: volume,
            });
        }
    }

    /// Drains the worker (never blocks): the latest snapshot becomes the status (and, in the
    /// explorer, the annealed mask), the energy history grows.
    pub fn poll(&mut self) -> AnnealPoll {
        let mut events = Vec::new();
        if let Some(w) = &mut self.worker {
            w.flush();
            while let Some(event) = w.try_recv() {
                events.push(event);
            }
        }
        if let Some(w) = &mut self.volume_worker {
            w.flush();
            while let Some(event) = w.try_recv() {
                events.push(event);
            }
        }
        let mut latest = None;
        let mut poll = AnnealPoll::default();
        for event in events {
            if let AnnealEvent::Snapshot(_) = event {
                self.flags.taken();
            }
            match event {
                AnnealEvent::Snapshot(s) if s.generation == self.generation => {
                    let before = latest.as_ref().or(self.status.as_ref()).map(|p| p.params);
                    if before.is_some_and(|p| p != s.params) {
                        // From here E / E(start) is re-based on the start mask's energy
                        // under the new σ's.
                        self.energy_history.marks.push((
                            s.anneal_seconds,
                            format!(
                                "σ_i = {}, σ_s = {}",
                                s.params.sigma_image, s.params.sigma_sample
                            ),
                        ));
                    }
                    for &[x, y] in &s.history {
                        self.energy_history.push(x, y);
                    }
                    latest = Some(*s);
                }
                AnnealEvent::Snapshot(_) => {} // a run that was replaced
                AnnealEvent::Error {
                    generation,
                    message,
                } if generation == self.generation => poll.errors.push(message),
                AnnealEvent::Error { .. } => {}
            }
        }
        let Some(s) = latest else { return poll };
        poll.updated = true;
        poll.was_running = self
            .status
            .as_ref()
            .is_some_and(|p| p.state == RunState::Running);
        poll.running = s.state == RunState::Running;
        self.status = Some(s);
        poll
    }
}
