//! The preview's state in the UI: the `preview` worker, the latest image of each accumulation,
//! the images kept for the paper's figure and the error curves, with its own poll.

use eframe::egui;
use std::sync::Arc;
use std::time::Instant;

use egui::{TextureHandle, TextureOptions};

use super::preview_worker::{
    ErrorSample, PreviewCommand, PreviewConfig, PreviewEvent, PreviewRound, PreviewWorker,
};
use crate::mask::Mask;
use crate::sampling::SamplerKind;

/// The latest image of one preview accumulation.
pub struct PreviewSlot {
    /// Samples per pixel.
    pub spp: u32,
    /// Seconds of the last pass.
    pub pass_seconds: f64,
    /// Seconds of all passes.
    pub total_seconds: f64,
    /// The short name of the sampler that rendered it (`Sampler::label`).
    pub sampler: &'static str,
    /// The image.
    pub texture: TextureHandle,
}

/// An image kept at one spp (for the paper's figure).
pub struct KeptImage {
    /// Which accumulation.
    pub mode: SamplerKind,
    /// Its samples per pixel.
    pub spp: u32,
    /// The image.
    pub texture: TextureHandle,
}

/// What a poll of the preview has for the status bar.
pub enum PreviewNote {
    /// An error to show.
    Error(String),
    /// A notice to show.
    Notice(String),
}

/// The preview as the UI sees it.
#[derive(Default)]
pub struct PreviewState {
    /// The `preview` worker (`None` if it could not start).
    pub(super) worker: Option<PreviewWorker>,
    /// Tag of the accumulations shown; older frames are ignored.
    generation: u64,
    /// The latest image per offset mode.
    pub(super) slots: [Option<PreviewSlot>; SamplerKind::COUNT],
    /// Images kept at `preview_worker::KEPT_SPP` since the accumulations last started.
    kept: Vec<KeptImage>,
    /// Error against time per offset mode.
    pub errors: [Vec<ErrorSample>; SamplerKind::COUNT],
    /// The scene and size rendered.
    config: Option<PreviewConfig>,
    /// When the mask was last handed over.
    pub(super) mask_sent: Option<Instant>,
    /// The mask the blue accumulation uses (the one last handed to the preview).
    pub(super) mask: Option<Arc<Mask>>,
    /// The generation the scene and size were configured at.
    config_generation: u64,
    /// The reference image of the configured scene and size exists (rendered or cached).
    pub reference_ready: bool,
    /// That reference image (the Frames mode measures against it).
    pub(super) reference: Option<Arc<crate::render::LinearImage>>,
    /// The yield to the annealer asked of the worker, shared with it so that a pass under way
    /// sees it before its next accumulation (set before each `PreviewCommand::Yield`).
    pub(super) yield_flag: Arc<std::sync::atomic::AtomicBool>,
}

impl PreviewState {
    /// Sends a command to the worker (queued if its channel is full).
    pub fn send(&mut self, command: PreviewCommand) {
        if let Some(w) = &mut self.worker {
            w.send(command);
        }
    }

    /// (Re)starts the accumulations for `config` unless it is already rendered; returns
    /// whether it did (the mask must then be handed over again).
    pub fn configure(&mut self, config: PreviewConfig, stop: Option<u32>, paused: bool) -> bool {
        if self.config.as_ref() == Some(&config) {
            return false;
        }
        self.generation += 1;
        self.config_generation = self.generation;
        self.reference_ready = false;
        self.reference = None;
        self.config = Some(config.clone());
        self.slots = Default::default();
        self.clear_curves();
        let generation = self.generation;
        self.send(PreviewCommand::StopAt(stop));
        self.send(PreviewCommand::Configure { generation, config });
        self.send(PreviewCommand::Pause(paused));
        true
    }

    /// Hands `mask` to the blue accumulation and the lattice's with the paper's mask; every
    /// accumulation starts again, white and none too, so that they are compared at the same
    /// spp; the images shown stay until new ones come (those two go at once when there is no
    /// mask).
    pub fn set_mask(&mut self, mask: Option<Arc<Mask>>) {
        self.generation += 1;
        if mask.is_none() {
            self.slots[SamplerKind::Blue.index()] = None;
            self.slots[SamplerKind::LatticePaper.index()] = None;
        }
        self.clear_curves();
        self.mask_sent = Some(Instant::now());
        self.mask = mask.clone();
        let generation = self.generation;
        self.send(PreviewCommand::SetMask { generation, mask });
    }

    /// Hands the optimised key table to the preview (`None`: the Optimised accumulation is
    /// not rendered); every accumulation starts again, so that all stay at one spp.
    pub fn set_keys(&mut self, keys: Option<Arc<crate::sampling::SobolKeys>>) {
        self.generation += 1;
        if keys.is_none() {
            self.slots[SamplerKind::Optimised.index()] = None;
        }
        self.clear_curves();
        let generation = self.generation;
        self.send(PreviewCommand::SetKeys { generation, keys });
    }

    /// Hands the lattice's error-annealed mask to the preview (`None`: the Lattice
    /// accumulation is not rendered); every accumulation starts again, so that all stay at one
    /// spp.
    pub fn set_lattice_mask(&mut self, mask: Option<super::key_worker::LatticeMask>) {
        self.generation += 1;
        if mask.is_none() {
            self.slots[SamplerKind::Lattice.index()] = None;
        }
        self.clear_curves();
        let generation = self.generation;
        self.send(PreviewCommand::SetLatticeMask { generation, mask });
    }

    /// The spp Heitz's table is taken for; every accumulation starts again.
    pub fn set_target(&mut self, spp: u32) {
        self.generation += 1;
        self.clear_curves();
        self.send(PreviewCommand::SetTarget(spp));
    }

    fn clear_curves(&mut self) {
        self.kept.clear();
        self.errors = Default::default();
    }

    /// The image of `mode` kept at `spp`, if reached.
    pub fn kept(&self, mode: SamplerKind, spp: u32) -> Option<&TextureHandle> {
        self.kept
            .iter()
            .find(|k| k.mode == mode && k.spp == spp)
            .map(|k| &k.texture)
    }

    /// Samples per pixel of a mode's latest image, if it has one.
    pub fn spp(&self, mode: SamplerKind) -> Option<u32> {
        self.slots[mode.index()].as_ref().map(|s| s.spp)
    }

    /// Drains the worker (never blocks), updating the images; returns what to show.
    pub fn poll(&mut self, ctx: &egui::Context) -> Vec<PreviewNote> {
        let Some(w) = &mut self.worker else {
            return Vec::new();
        };
        w.flush();
        let mut events = Vec::new();
        while let Some(e) = w.try_recv() {
            events.push(e);
        }
        let mut notes = Vec::new();
        for event in events {
            match event {
                PreviewEvent::Frame(round) if round.generation == self.generation => {
                    self.take_round(ctx, round);
                }
                PreviewEvent::Frame(_) => {}
                PreviewEvent::Reference {
                    generation,
                    cached,
                    image,
                } if generation >= self.config_generation => {
                    // Later generations of one configuration (a new mask) share its reference.
                    self.reference_ready = true;
                    self.reference = Some(image);
                    let how = if cached {
                        "loaded from the cache"
                    } else {
                        "rendered and cached"
                    };
                    notes.push(PreviewNote::Notice(format!("reference image {how}")));
                }
                PreviewEvent::Reference { .. } => {}
                PreviewEvent::Error {
                    generation,
                    message,
                } if generation == self.generation => notes.push(PreviewNote::Error(message)),
                PreviewEvent::Error { .. } => {}
            }
        }
        notes
    }

    /// Shows the images of one round: every accumulation at the same spp.
    fn take_round(&mut self, ctx: &egui::Context, round: PreviewRound) {
        if round.restarted {
            self.clear_curves();
        }
        for (mode, spp, image) in round.kept {
            self.kept.retain(|k| (k.mode, k.spp) != (mode, spp));
            let texture = ctx.load_texture(
                format!("kept-{}-{spp}", mode.index()),
                image,
                TextureOptions::NEAREST,
            );
            self.kept.push(KeptImage { mode, spp, texture });
        }
        let mut shown = [false; SamplerKind::COUNT];
        for m in round.images {
            let i = m.mode.index();
            shown[i] = true;
            self.errors[i].extend(m.errors.iter().copied());
            match &mut self.slots[i] {
                Some(slot) => {
                    slot.texture.set(m.image, TextureOptions::NEAREST);
                    slot.spp = round.spp;
                    slot.pass_seconds = m.pass_seconds;
                    slot.total_seconds = m.total_seconds;
                    slot.sampler = m.sampler;
                }
                None => {
                    let texture =
                        ctx.load_texture(format!("preview-{i}"), m.image, TextureOptions::NEAREST);
                    self.slots[i] = Some(PreviewSlot {
                        spp: round.spp,
                        pass_seconds: m.pass_seconds,
                        total_seconds: m.total_seconds,
                        sampler: m.sampler,
                        texture,
                    });
                }
            }
        }
        // An accumulation missing from the round (blue without a mask) shows nothing.
        for (slot, shown) in self.slots.iter_mut().zip(shown) {
            if !shown {
                *slot = None;
            }
        }
    }
}
