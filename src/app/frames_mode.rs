//! The explorer's side of the preview's Frames mode: what the settings, the preview's mask
//! and reference and the volume make of the two sequences, handed to the `frames` worker
//! every frame while the mode is shown (the worker starts again only when that changes; the
//! progressive passes rest meanwhile), and the actions the Frames panel asks for.

use super::anneal_worker::RunState;
use super::explorer::Explorer;
use super::frames_worker::{FramesConfig, Playback};
use super::messages::Topic;
use super::settings::{FrameChoice, PreviewMode};
use crate::render::MAX_FRAME_SPP;

/// The samples per pixel a per-pixel sampler's table is made for when the frames run on.
const RUN_ON_TABLE_SPP: usize = 256;

impl Explorer {
    /// What the two sequences render for the settings now, or why the settings are refused
    /// (naming the value).
    pub(super) fn frames_config(&self) -> Result<FramesConfig, String> {
        let p = &self.settings.preview;
        let f = &p.frames;
        let spp = f.checked_spp().map_err(|e| e.to_string())?;
        let accumulate = f.accumulate().map_err(|e| e.to_string())?;
        let table_spp = match f.stop {
            Some(stop) => (stop as usize)
                .saturating_mul(spp)
                .next_power_of_two()
                .min(RUN_ON_TABLE_SPP),
            None => RUN_ON_TABLE_SPP,
        }
        .max(spp.min(MAX_FRAME_SPP));
        let uses = |choices: &[FrameChoice]| [f.left, f.right].iter().any(|m| choices.contains(m));
        Ok(FramesConfig {
            scene: p.scene.clone(),
            resolution: p.resolution,
            seed: 1,
            spp,
            accumulate,
            table_spp,
            methods: [f.left, f.right],
            // Only what a side uses: a new mask or volume restarts the frames that read it.
            mask: uses(&[FrameChoice::Static, FrameChoice::Golden])
                .then(|| self.preview.mask.clone())
                .flatten(),
            volume: uses(&[FrameChoice::Volume])
                .then(|| self.frames_volume())
                .flatten(),
            keys: uses(&[FrameChoice::Sampler(
                crate::sampling::SamplerKind::Optimised,
            )])
            .then(|| self.keys.keys.clone())
            .flatten(),
            reference: self.preview.reference.clone(),
        })
    }

    /// The volume the Frames mode's volume method uses, if there is one.
    /// The selected mask's volume; while a volume is being annealed, the one the frames use
    /// already (if any), so that they do not start again at every snapshot.
    pub(super) fn frames_volume(&self) -> Option<std::sync::Arc<crate::mask::Volume>> {
        let source = self.settings.view.source;
        let running = !self.masks.shows_imported(source)
            && self
                .anneal
                .status
                .as_ref()
                .is_some_and(|s| s.state == RunState::Running);
        match self.sequences.volume().filter(|_| running) {
            Some(v) => Some(v),
            None => self.shown_views().volume.clone(),
        }
    }

    /// While the Frames mode is shown, hands the worker the sequences and playback the
    /// settings describe (refused settings are said once, and nothing changes); otherwise
    /// pauses it. Then drains it.
    pub(super) fn poll_frames(&mut self) {
        // The progressive passes rest while the Frames mode is shown (its frames take the CPU),
        // and go on as they were set when it is left.
        let shown = self.settings.preview.view == PreviewMode::Frames;
        if shown != self.sequences.preview_rests {
            self.sequences.preview_rests = shown;
            let render = self.settings.preview.render;
            self.preview
                .send(super::preview_worker::PreviewCommand::Pause(
                    shown || !render,
                ));
        }
        if shown {
            match self.frames_config() {
                Ok(config) => {
                    if self.sequences.refusal.take().is_some() {
                        self.messages.clear(Topic::Frames);
                    }
                    let f = &self.settings.preview.frames;
                    let playback = Playback {
                        playing: f.playing,
                        stop: f.stop,
                        fps: f.fps,
                    };
                    self.sequences.sync(config, playback);
                }
                Err(why) => {
                    if self.sequences.refusal.as_ref() != Some(&why) {
                        self.sequences.refusal = Some(why.clone());
                        self.say(Topic::Frames, why, true);
                    }
                    self.sequences.pause();
                }
            }
        } else {
            self.sequences.pause();
        }
        self.sequences.poll(&self.ctx);
    }

    /// Pauses the frames and renders one more of both sides.
    pub fn step_frames(&mut self) {
        self.settings.preview.frames.playing = false;
        self.poll_frames();
        self.sequences.step();
    }

    /// Starts both sequences again from frame 0.
    pub fn restart_frames(&mut self) {
        self.sequences.restart();
    }

    /// Frames accumulated in the left and the right image shown in the Frames mode (`None`:
    /// no image on that side).
    pub fn frames_shown(&self) -> [Option<u64>; 2] {
        self.sequences.shown_frames()
    }

    /// Why a side of the Frames mode renders nothing (left, right).
    pub fn frames_problems(&self) -> &[Option<String>; 2] {
        &self.sequences.problems
    }

    /// Figures against frame of each side of the Frames mode.
    pub fn frames_figures(&self) -> &[Vec<super::frames_worker::FrameFigures>; 2] {
        &self.sequences.figures
    }
}
