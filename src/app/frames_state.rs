//! The Frames mode's state in the UI: the `frames` worker, the latest image of each side, why
//! a side renders nothing and the figures against frame, with its own poll.

use eframe::egui;

use egui::{TextureHandle, TextureOptions};

use super::frames_worker::{
    FrameFigures, FramesCommand, FramesConfig, FramesEvent, FramesRound, FramesWorker, Playback,
};

/// The latest image of one side.
pub struct FrameSlot {
    /// Frames accumulated in it.
    pub frame: u64,
    /// Seconds of its last frame.
    pub frame_seconds: f64,
    /// The image.
    pub texture: TextureHandle,
}

/// The Frames mode as the UI sees it.
#[derive(Default)]
pub struct FramesState {
    /// The `frames` worker (`None` if it could not start).
    pub(super) worker: Option<FramesWorker>,
    /// Tag of the sequences shown; older rounds are ignored.
    generation: u64,
    /// What the worker renders now.
    config: Option<FramesConfig>,
    /// How it advances now.
    playback: Option<Playback>,
    /// The latest image per side.
    pub slots: [Option<FrameSlot>; 2],
    /// Why a side renders nothing.
    pub problems: [Option<String>; 2],
    /// Figures against frame, per side.
    pub figures: [Vec<FrameFigures>; 2],
    /// The last refusal of the Frames settings shown (said once, not every frame).
    pub(super) refusal: Option<String>,
    /// The progressive preview's passes were paused because the Frames mode is shown.
    pub(super) preview_rests: bool,
}

impl FramesState {
    fn send(&mut self, command: FramesCommand) {
        if let Some(w) = &mut self.worker {
            w.send(command);
        }
    }

    /// Hands the worker `config` (both sequences start again) unless it renders it already,
    /// and `playback` unless it has it.
    pub fn sync(&mut self, config: FramesConfig, playback: Playback) {
        if !self.config.as_ref().is_some_and(|c| c.same_as(&config)) {
            self.generation += 1;
            self.config = Some(config.clone());
            self.slots = Default::default();
            self.problems = Default::default();
            self.figures = Default::default();
            let generation = self.generation;
            self.send(FramesCommand::Configure {
                generation,
                config: Box::new(config),
            });
        }
        if self.playback != Some(playback) {
            self.playback = Some(playback);
            self.send(FramesCommand::Playback(playback));
        }
    }

    /// Pauses the frames (the mode is not shown).
    pub fn pause(&mut self) {
        if let Some(p) = self.playback.filter(|p| p.playing) {
            let paused = Playback {
                playing: false,
                ..p
            };
            self.playback = Some(paused);
            self.send(FramesCommand::Playback(paused));
        }
    }

    /// Yield to the annealer (true while it runs): one thread at the lowest priority.
    pub fn set_yield(&mut self, yielding: bool) {
        self.send(FramesCommand::Yield(yielding));
    }

    /// Renders one more frame of both sides.
    pub fn step(&mut self) {
        self.send(FramesCommand::Step);
    }

    /// Starts both sequences again from frame 0.
    pub fn restart(&mut self) {
        // Forgetting the configuration makes the next sync send it again.
        self.config = None;
    }

    /// The volume the sequences use now.
    pub fn volume(&self) -> Option<std::sync::Arc<crate::mask::Volume>> {
        self.config.as_ref().and_then(|c| c.volume.clone())
    }

    /// Frames accumulated in each side's image shown (`None`: no image).
    pub fn shown_frames(&self) -> [Option<u64>; 2] {
        [0, 1].map(|i| self.slots[i].as_ref().map(|s| s.frame))
    }

    /// Drains the worker (never blocks), updating the images.
    pub fn poll(&mut self, ctx: &egui::Context) {
        let Some(w) = &mut self.worker else { return };
        w.flush();
        let mut events = Vec::new();
        while let Some(e) = w.try_recv() {
            events.push(e);
        }
        for event in events {
            match event {
                FramesEvent::Built {
                    generation,
                    problems,
                } if generation == self.generation => self.problems = problems,
                FramesEvent::Round(round) if round.generation == self.generation => {
                    self.take_round(ctx, round);
                }
                FramesEvent::Built { .. } | FramesEvent::Round(_) => {}
            }
        }
    }

    /// Shows one round: both sides at the same frame.
    fn take_round(&mut self, ctx: &egui::Context, round: FramesRound) {
        if round.restarted {
            self.figures = Default::default();
        }
        for (i, side) in round.sides.into_iter().enumerate() {
            let Some(side) = side else {
                self.slots[i] = None;
                continue;
            };
            self.figures[i].extend(side.figures);
            match &mut self.slots[i] {
                Some(slot) => {
                    slot.texture.set(side.image, TextureOptions::NEAREST);
                    slot.frame = round.frame;
                    slot.frame_seconds = side.frame_seconds;
                }
                None => {
                    let texture = ctx.load_texture(
                        format!("frames-{i}"),
                        side.image,
                        TextureOptions::NEAREST,
                    );
                    self.slots[i] = Some(FrameSlot {
                        frame: round.frame,
                        frame_seconds: side.frame_seconds,
                        texture,
                    });
                }
            }
        }
    }
}
