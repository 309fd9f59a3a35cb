//! The explorer's optimised keys: the key optimiser's worker, its latest progress, the
//! histories and the error-spectrum image the Samplers tab draws, and the finished table that
//! the preview's "Optimised" accumulation renders with; then the rank-1 lattice's mask annealed
//! on its error for the same spec, that the preview's "Lattice" accumulation renders with.

use eframe::egui;
use std::sync::Arc;

use egui::{TextureHandle, TextureOptions};

use super::images::spectrum_image;
use super::key_worker::{
    self, KeyCommand, KeyEvent, KeyProgress, KeyWorker, LatticeMask, LatticeMaskProgress,
};
use super::views::Series;
use crate::sampling::{KeySpec, SobolKeys};

/// What a poll brought that has just been finished.
#[derive(Default)]
pub struct KeyPoll {
    /// A finished key table.
    pub keys: Option<Arc<SobolKeys>>,
    /// A finished lattice's mask.
    pub lattice_mask: Option<LatticeMask>,
}

/// State of the optimised keys.
#[derive(Default)]
pub struct KeyRun {
    worker: Option<KeyWorker>,
    generation: u64,
    /// The spec of the run in progress or last finished.
    pub spec: Option<KeySpec>,
    /// The latest progress.
    pub progress: Option<KeyProgress>,
    /// E / E_random against optimisation seconds.
    pub energy_history: Series,
    /// Low-frequency power of the error spectrum against optimisation seconds.
    pub lf_history: Series,
    /// The mean error spectrum, as an image.
    pub spectrum_texture: Option<TextureHandle>,
    /// The finished table the preview renders with.
    pub keys: Option<Arc<SobolKeys>>,
    /// Whether that table was optimised for every prefix (progressive).
    pub keys_progressive: bool,
    /// The latest progress of the lattice's mask (the run's second phase).
    pub lattice_progress: Option<LatticeMaskProgress>,
    /// The finished lattice's mask the preview renders with.
    pub lattice_mask: Option<LatticeMask>,
    /// The last error (a bad parameter, a failed thread).
    pub error: Option<String>,
    failure_seen: bool,
}

impl KeyRun {
    /// Whether a run is in progress (its key table or then its lattice's mask).
    pub fn running(&self) -> bool {
        self.keys_running() || self.lattice_running()
    }

    /// Whether the run's key table is being optimised.
    pub fn keys_running(&self) -> bool {
        self.spec.is_some()
            && self.progress.as_ref().is_none_or(|p| p.keys.is_none())
            && self.error.is_none()
    }

    /// Whether the run's key table is finished and its lattice's mask is being annealed.
    pub fn lattice_running(&self) -> bool {
        self.spec.is_some()
            && self.progress.as_ref().is_some_and(|p| p.keys.is_some())
            && self
                .lattice_progress
                .as_ref()
                .is_none_or(|p| p.mask.is_none())
            && self.error.is_none()
    }

    /// The spp the table in use was optimised for; `wanted` (the target spp) when there is
    /// none.
    pub fn target_spp(&self, wanted: u32) -> usize {
        self.keys
            .as_ref()
            .map(|k| k.block_size())
            .unwrap_or(wanted as usize)
    }

    /// Starts optimising keys for `spec` (the thread starts on first use); the table in use
    /// stays until the new one is finished.
    pub fn start(&mut self, spec: KeySpec, wake: impl Fn() + Send + Sync + 'static) {
        if self.worker.is_none() {
            match key_worker::spawn(wake) {
                Ok(w) => self.worker = Some(w),
                Err(e) => {
                    self.error = Some(format!("{e:#}"));
                    return;
                }
            }
        }
        self.generation += 1;
        self.spec = Some(spec.clone());
        self.progress = None;
        self.lattice_progress = None;
        self.error = None;
        self.energy_history = Series::default();
        self.lf_history = Series::default();
        if let Some(w) = &mut self.worker {
            w.send(KeyCommand::Start {
                generation: self.generation,
                spec,
            });
        }
    }

    /// Drops the run in progress, the finished table and the lattice's mask.
    pub fn clear(&mut self) {
        self.generation += 1;
        if let Some(w) = &mut self.worker {
            w.send(KeyCommand::Stop);
        }
        self.spec = None;
        self.progress = None;
        self.keys = None;
        self.lattice_progress = None;
        self.lattice_mask = None;
        self.energy_history = Series::default();
        self.lf_history = Series::default();
    }

    /// Drains the worker (never blocks); returns a table and a lattice's mask that have just
    /// been finished.
    pub fn poll(&mut self, ctx: &egui::Context) -> KeyPoll {
        let mut finished = KeyPoll::default();
        let Some(w) = self.worker.as_mut() else {
            return finished;
        };
        w.flush();
        while let Some(event) = w.try_recv() {
            match event {
                KeyEvent::Progress(p) if p.generation == self.generation => {
                    let seconds = p.stats.seconds;
                    self.energy_history.push(seconds, p.stats.energy_ratio);
                    if let Some(s) = &p.spectrum {
                        self.lf_history.push(seconds, s.low_frequency);
                        let image = spectrum_image(&s.power, s.width, s.height);
                        match &mut self.spectrum_texture {
                            Some(t) => t.set(image, TextureOptions::NEAREST),
                            None => {
                                self.spectrum_texture = Some(ctx.load_texture(
                                    "key-error-spectrum",
                                    image,
                                    TextureOptions::NEAREST,
                                ))
                            }
                        }
                    }
                    // Keep the last spectrum when a message comes without one.
                    let spectrum = p
                        .spectrum
                        .clone()
                        .or_else(|| self.progress.as_mut().and_then(|old| old.spectrum.take()));
                    if let Some(keys) = &p.keys {
                        self.keys = Some(keys.clone());
                        self.keys_progressive = p.spec.progressive;
                        finished.keys = Some(keys.clone());
                    }
                    self.progress = Some(KeyProgress { spectrum, ..*p });
                }
                KeyEvent::Progress(_) => {}
                KeyEvent::LatticeMask(p) if p.generation == self.generation => {
                    if let Some(mask) = &p.mask {
                        self.lattice_mask = Some(mask.clone());
                        finished.lattice_mask = Some(mask.clone());
                    }
                    self.lattice_progress = Some(*p);
                }
                KeyEvent::LatticeMask(_) => {}
                KeyEvent::Error {
                    generation,
                    message,
                } if generation == self.generation => self.error = Some(message),
                KeyEvent::Error { .. } => {}
            }
        }
        if let Some(message) = w.failure() {
            if !self.failure_seen {
                self.failure_seen = true;
                self.error = Some(message.to_owned());
            }
        }
        finished
    }
}
