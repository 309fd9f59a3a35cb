//! The explorer's state and logic: owns the three workers, drains their messages every frame
//! (never blocking), keeps the textures and histories the panels draw, and implements the
//! actions (restart, parameter changes, import, export) that the panels and tests call.

use eframe::egui;
use std::sync::Arc;
use std::time::Instant;

use egui::{ColorImage, TextureHandle, TextureOptions};

use super::analysis_worker::{self, Analysis, AnalysisRequest, AnalysisWorker};
use super::anneal_worker::{
    self, AnnealCommand, AnnealEvent, AnnealSnapshot, AnnealWorker, RunState,
};
use super::render_worker::{
    self, ErrorSample, PreviewCommand, PreviewConfig, PreviewEvent, PreviewRound, PreviewWorker,
};
use super::settings::{MaskSource, OffsetMode, Settings};
use super::stats::FrameStats;
use crate::mask::{EnergyParams, GenerateSpec, Mask};

/// Most points kept per history line; older points are thinned by half when it is reached.
const MAX_HISTORY: usize = 4000;
/// Seconds between automatic preview mask refreshes while annealing runs.
const AUTO_REFRESH_SECONDS: f64 = 3.0;
/// Seconds between analysis requests of the annealed mask while the annealer runs (the
/// analysis yields to it); when it stops, the last mask is analysed at once.
const ANALYSIS_PERIOD: f64 = 1.0;
/// Shortest time between repaints that workers ask for (user input repaints at once).
const WORKER_REPAINT_PERIOD: std::time::Duration = std::time::Duration::from_millis(100);
/// The same while the annealer runs: the window's drawing (on a software renderer a core's
/// worth at 10 frames a second) yields to the annealer.
const ANNEALING_REPAINT_PERIOD: std::time::Duration = std::time::Duration::from_millis(400);

/// A (time, value) series, thinned to stay under [`MAX_HISTORY`] points.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// The points.
    pub points: Vec<[f64; 2]>,
}

impl Series {
    /// Appends a point if it is finite.
    pub fn push(&mut self, x: f64, y: f64) {
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        if self.points.len() >= MAX_HISTORY {
            let mut i = 0;
            self.points.retain(|_| {
                i += 1;
                i % 2 == 0
            });
        }
        self.points.push([x, y]);
    }
}

/// Textures and figures of one mask (annealed or imported).
#[derive(Default)]
pub struct MaskViews {
    /// The mask.
    pub mask: Option<Arc<Mask>>,
    /// Its image in the chosen channel.
    pub mask_texture: Option<TextureHandle>,
    /// The single layer at the chosen level.
    pub layer_texture: Option<TextureHandle>,
    /// The latest analysis.
    pub analysis: Option<Analysis>,
    /// Spectrum images, one per dimension.
    pub spectrum_textures: Vec<TextureHandle>,
    /// Layer strip images.
    pub strip_textures: Vec<TextureHandle>,
    /// An analysis request is on its way.
    pub analysis_in_flight: bool,
    /// The mask changed since the last request.
    pub analysis_stale: bool,
    /// The layer or mask image must be rebuilt.
    pub images_stale: bool,
    /// Channel, level (bits) and dimension the images were made with.
    pub image_key: Option<(super::settings::Channel, u32, usize)>,
}

/// An imported mask.
pub struct Imported {
    /// Where it came from.
    pub path: std::path::PathBuf,
    /// Its views.
    pub views: MaskViews,
}

/// The latest image of one preview accumulation.
pub struct PreviewSlot {
    /// Samples per pixel.
    pub spp: u32,
    /// Seconds of the last pass.
    pub pass_seconds: f64,
    /// Seconds of all passes.
    pub total_seconds: f64,
    /// The image.
    pub texture: TextureHandle,
}

/// An image kept at one spp (for the paper's figure).
pub struct KeptImage {
    /// Which accumulation.
    pub mode: OffsetMode,
    /// Its samples per pixel.
    pub spp: u32,
    /// The image.
    pub texture: TextureHandle,
}

/// The explorer application.
pub struct Explorer {
    /// Persisted settings.
    pub settings: Settings,
    pub(super) ctx: egui::Context,
    pub(super) anneal: Option<AnnealWorker>,
    pub(super) analysis: Option<AnalysisWorker>,
    pub(super) preview: Option<PreviewWorker>,
    pub(super) generation: u64,
    pub(super) preview_generation: u64,
    /// The run config of the current generation.
    pub(super) run_config: Option<GenerateSpec>,
    pub(super) status: Option<AnnealSnapshot>,
    /// Energy / start energy against annealing seconds.
    pub energy_history: Series,
    /// Low-frequency power (mean over dimensions) against annealing seconds.
    pub lf_history: Series,
    pub(super) annealed: MaskViews,
    pub(super) imported: Option<Imported>,
    pub(super) preview_slots: [Option<PreviewSlot>; 3],
    /// Images kept at [`render_worker::KEPT_SPP`] since the accumulations last started.
    pub(super) preview_kept: Vec<KeptImage>,
    /// Error against time per offset mode.
    pub preview_errors: [Vec<ErrorSample>; 3],
    pub(super) preview_config: Option<PreviewConfig>,
    pub(super) preview_mask_sent: Option<Instant>,
    /// The mask the blue accumulation uses (the one last handed to the preview).
    pub(super) preview_mask: Option<Arc<Mask>>,
    pub(super) errors: Vec<String>,
    pub(super) notices: Vec<String>,
    pub(super) failures_seen: [bool; 3],
    pub(super) last_analysis: Instant,
    pub(super) frames: FrameStats,
    pub(super) dialog: Option<super::dialog::DialogWorker>,
    wake_rx: std::sync::mpsc::Receiver<()>,
    /// The annealer is running (set by its thread; the workers then ask for fewer repaints).
    annealing: Arc<std::sync::atomic::AtomicBool>,
}

impl Explorer {
    /// The explorer as eframe creates it: settings from eframe storage, brought up to date
    /// ([`Settings::migrated`]; defaults if none).
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        let settings = cc
            .storage
            .and_then(|s| eframe::get_value::<Settings>(s, eframe::APP_KEY))
            .map(Settings::migrated)
            .unwrap_or_default();
        Self::with_settings(&cc.egui_ctx, settings)
    }

    /// The explorer with the given settings; starts the workers and the first run.
    pub fn with_settings(ctx: &egui::Context, settings: Settings) -> Self {
        // Workers wake the UI (repaint) and anyone waiting in `wait_for_workers`.
        let (wake_tx, wake_rx) = std::sync::mpsc::sync_channel(1);
        let mut app = Explorer {
            settings,
            ctx: ctx.clone(),
            anneal: None,
            analysis: None,
            preview: None,
            generation: 0,
            preview_generation: 0,
            run_config: None,
            status: None,
            energy_history: Series::default(),
            lf_history: Series::default(),
            annealed: MaskViews::default(),
            imported: None,
            preview_slots: [None, None, None],
            preview_kept: Vec::new(),
            preview_errors: [Vec::new(), Vec::new(), Vec::new()],
            preview_config: None,
            preview_mask_sent: None,
            preview_mask: None,
            errors: Vec::new(),
            notices: Vec::new(),
            failures_seen: [false; 3],
            last_analysis: Instant::now(),
            frames: FrameStats::default(),
            dialog: None,
            wake_rx,
            annealing: Arc::default(),
        };
        if render_worker::scene_dims(&app.settings.preview.scene).is_none() {
            app.settings.preview.scene = render_worker::scene_list()
                .first()
                .map(|s| s.0.clone())
                .unwrap_or_default();
        }
        let annealing_flag = app.annealing.clone();
        let wake = |ctx: &egui::Context| {
            let ctx = ctx.clone();
            let wake_tx = wake_tx.clone();
            let annealing = annealing_flag.clone();
            move || {
                let period = if annealing.load(std::sync::atomic::Ordering::Relaxed) {
                    ANNEALING_REPAINT_PERIOD
                } else {
                    WORKER_REPAINT_PERIOD
                };
                ctx.request_repaint_after(period);
                let _ = wake_tx.try_send(());
            }
        };
        match anneal_worker::spawn(wake(ctx), app.annealing.clone()) {
            Ok(w) => app.anneal = Some(w),
            Err(e) => app.report(format!("{e:#}")),
        }
        match analysis_worker::spawn(wake(ctx)) {
            Ok(w) => app.analysis = Some(w),
            Err(e) => app.report(format!("{e:#}")),
        }
        match render_worker::spawn(wake(ctx)) {
            Ok(w) => app.preview = Some(w),
            Err(e) => app.report(format!("{e:#}")),
        }
        app.restart();
        app.configure_preview();
        app
    }

    /// Blocks up to `timeout` until a worker has sent something; true if one did. For tests
    /// and headless drivers: the UI itself never waits.
    pub fn wait_for_workers(&self, timeout: std::time::Duration) -> bool {
        self.wake_rx.recv_timeout(timeout).is_ok()
    }

    /// Shows an error in the UI (each once, newest last).
    pub fn report(&mut self, message: String) {
        if !self.errors.contains(&message) {
            self.errors.push(message);
        }
        self.ctx.request_repaint();
    }

    /// Errors shown in the UI.
    pub fn errors(&self) -> &[String] {
        &self.errors
    }

    /// True when the annealed mask's spectra and layers are those of the latest snapshot
    /// (nothing is on its way), so the views show a settled state.
    pub fn analysis_is_current(&self) -> bool {
        let v = &self.annealed;
        match (&self.status, &v.analysis) {
            (Some(s), Some(a)) => {
                !v.analysis_in_flight && !v.analysis_stale && Arc::ptr_eq(&s.mask, &a.mask)
            }
            _ => false,
        }
    }

    /// Notices shown in the status bar (the last one is shown), oldest first.
    pub fn notices(&self) -> &[String] {
        &self.notices
    }

    /// The imported mask, if one was imported.
    pub fn imported_mask(&self) -> Option<Arc<Mask>> {
        self.imported.as_ref().and_then(|i| i.views.mask.clone())
    }

    /// The mask the blue preview accumulates with (`None`: blue is not rendered).
    pub fn preview_mask(&self) -> Option<Arc<Mask>> {
        self.preview_mask.clone()
    }

    /// True when every view of `source`'s mask shows that mask: its image is drawn, and its
    /// spectra and layers are its own.
    pub fn views_show(&self, source: MaskSource) -> bool {
        let views = match source {
            MaskSource::Annealed => &self.annealed,
            MaskSource::Imported => match &self.imported {
                Some(i) => &i.views,
                None => return false,
            },
        };
        match (&views.mask, &views.analysis) {
            (Some(m), Some(a)) => {
                Arc::ptr_eq(m, &a.mask)
                    && !views.analysis_in_flight
                    && !views.analysis_stale
                    && !views.images_stale
                    && views.mask_texture.is_some()
            }
            _ => false,
        }
    }

    /// The latest snapshot of the current run.
    pub fn status(&self) -> Option<&AnnealSnapshot> {
        self.status.as_ref()
    }

    /// The sample dimension d of the next run: the scene's unless set explicitly.
    pub fn run_dim(&self) -> usize {
        if self.settings.run.dim_from_scene {
            render_worker::scene_dims(&self.settings.preview.scene).unwrap_or(self.settings.run.dim)
        } else {
            self.settings.run.dim
        }
    }

    /// The energy parameters the settings describe.
    pub fn energy_params(&self) -> EnergyParams {
        self.settings.run.energy_params()
    }

    /// The library's run description the settings make: what `bluenoise generate` runs for
    /// the same choices, and what the next Start or Restart runs.
    pub fn run_spec(&self) -> GenerateSpec {
        self.settings.run.spec(self.run_dim())
    }

    /// The description of the current run (with the σ's in use now), if one was started.
    pub fn current_spec(&self) -> Option<&GenerateSpec> {
        self.run_config.as_ref()
    }

    /// Starts a new run from the starting mask with the current settings (Start / Restart).
    pub fn restart(&mut self) {
        self.generation += 1;
        let spec = self.run_spec();
        self.run_config = Some(spec);
        self.status = None;
        self.energy_history = Series::default();
        self.lf_history = Series::default();
        if let Some(w) = &mut self.anneal {
            w.send(AnnealCommand::Start {
                generation: self.generation,
                spec,
                paused: false,
            });
        }
    }

    /// Restarts if a setting that defines the run (size, d, seed, method...) changed;
    /// hands new σ's to the running annealer, which continues from its current mask.
    pub fn apply_settings(&mut self) {
        let wanted = self.run_spec();
        let Some(current) = &self.run_config else {
            self.restart();
            return;
        };
        let same_run = GenerateSpec {
            params: current.params,
            ..wanted
        } == *current;
        if !same_run {
            self.restart();
        } else if wanted.params != current.params {
            if let Some(w) = &mut self.anneal {
                w.send(AnnealCommand::SetParams(wanted.params));
            }
            self.run_config = Some(wanted);
        }
    }

    /// Pauses the annealer.
    pub fn pause(&mut self) {
        if let Some(w) = &mut self.anneal {
            w.send(AnnealCommand::Pause);
        }
    }

    /// Resumes the annealer.
    pub fn resume(&mut self) {
        if let Some(w) = &mut self.anneal {
            w.send(AnnealCommand::Resume);
        }
    }

    /// Makes the annealer thread panic, so that the tests see how a failed worker is reported.
    #[cfg(test)]
    pub(crate) fn inject_annealer_panic(&mut self, message: &str) {
        if let Some(w) = &mut self.anneal {
            w.send(AnnealCommand::Fail(message.to_owned()));
        }
    }

    /// (Re)starts the preview for the chosen scene and resolution.
    pub fn configure_preview(&mut self) {
        let p = &self.settings.preview;
        let config = PreviewConfig {
            scene: p.scene.clone(),
            resolution: p.resolution,
            seed: 1,
            reference_spp: p.reference_spp.max(1),
            reference_dir: match (&p.reference_dir, p.reference) {
                (_, false) => None,
                (Some(dir), true) => Some(dir.into()),
                (None, true) => eframe::storage_dir("bluenoise").map(|d| d.join("references")),
            },
        };
        if self.preview_config.as_ref() == Some(&config) {
            return;
        }
        self.preview_generation += 1;
        self.preview_config = Some(config.clone());
        self.preview_slots = [None, None, None];
        self.preview_kept.clear();
        self.preview_errors = [Vec::new(), Vec::new(), Vec::new()];
        let paused = !self.settings.preview.render;
        let stop = self.settings.preview.max_spp;
        if let Some(w) = &mut self.preview {
            w.send(PreviewCommand::StopAt(stop));
            w.send(PreviewCommand::Configure {
                generation: self.preview_generation,
                config,
            });
            w.send(PreviewCommand::Pause(paused));
        }
        self.refresh_preview_mask();
    }

    /// The mask the views and the blue preview use now.
    pub fn selected_mask(&self) -> Option<Arc<Mask>> {
        match self.settings.view.source {
            MaskSource::Annealed => self.annealed.mask.clone(),
            MaskSource::Imported => self.imported.as_ref().and_then(|i| i.views.mask.clone()),
        }
    }

    /// Hands the selected mask to the preview. Every accumulation starts again, white and
    /// none too, so that they are compared at the same spp; the images shown stay until the
    /// new ones come.
    pub fn refresh_preview_mask(&mut self) {
        let dims = render_worker::scene_dims(&self.settings.preview.scene);
        let mask = self.selected_mask().filter(|m| Some(m.dim()) == dims);
        self.preview_generation += 1;
        if mask.is_none() {
            self.preview_slots[OffsetMode::Blue.index()] = None;
        }
        self.preview_kept.clear();
        self.preview_errors = [Vec::new(), Vec::new(), Vec::new()];
        self.preview_mask_sent = Some(Instant::now());
        self.preview_mask = mask.clone();
        if let Some(w) = &mut self.preview {
            w.send(PreviewCommand::SetMask {
                generation: self.preview_generation,
                mask,
            });
        }
    }

    /// Starts or stops adding preview passes (the accumulations are kept).
    pub fn set_preview_rendering(&mut self, render: bool) {
        self.settings.preview.render = render;
        if let Some(w) = &mut self.preview {
            w.send(PreviewCommand::Pause(!render));
        }
    }

    /// Stops adding passes at `stop` spp (`None`: run on); below the current spp the
    /// accumulations start again to stop there.
    pub fn set_preview_stop(&mut self, stop: Option<u32>) {
        self.settings.preview.max_spp = stop;
        if let Some(w) = &mut self.preview {
            w.send(PreviewCommand::StopAt(stop));
        }
    }

    /// Pauses the passes and adds one to every accumulation.
    pub fn step_preview(&mut self) {
        self.set_preview_rendering(false);
        if let Some(w) = &mut self.preview {
            w.send(PreviewCommand::Step);
        }
    }

    /// The image of `mode` kept at `spp` (one of [`render_worker::KEPT_SPP`]), if reached.
    pub fn preview_kept(&self, mode: OffsetMode, spp: u32) -> Option<&TextureHandle> {
        self.preview_kept
            .iter()
            .find(|k| k.mode == mode && k.spp == spp)
            .map(|k| &k.texture)
    }

    /// Samples per pixel of a mode's latest image, if it has one.
    pub fn preview_spp(&self, mode: OffsetMode) -> Option<u32> {
        self.preview_slots[mode.index()].as_ref().map(|s| s.spp)
    }

    /// The preview mode shown (the toggle), with its spp if an image exists.
    pub fn preview_shown(&self) -> (OffsetMode, Option<u32>) {
        let mode = self.settings.preview.mode;
        (
            mode,
            self.preview_slots[mode.index()].as_ref().map(|s| s.spp),
        )
    }

    /// Drains every worker (never blocks) and updates textures; called once per frame.
    pub fn poll_workers(&mut self) {
        self.poll_annealer();
        self.poll_analysis();
        self.poll_preview();
        self.poll_dialog();
        let failures = [
            self.anneal
                .as_mut()
                .and_then(|w| w.failure().map(str::to_owned)),
            self.analysis
                .as_mut()
                .and_then(|w| w.failure().map(str::to_owned)),
            self.preview
                .as_mut()
                .and_then(|w| w.failure().map(str::to_owned)),
        ];
        for (i, failure) in failures.into_iter().enumerate() {
            if let Some(message) = failure {
                if !self.failures_seen[i] {
                    self.failures_seen[i] = true;
                    self.report(message);
                }
            }
        }
    }

    fn poll_annealer(&mut self) {
        let Some(w) = &mut self.anneal else { return };
        w.flush();
        let mut latest = None;
        let mut errors = Vec::new();
        while let Some(event) = w.try_recv() {
            match event {
                AnnealEvent::Snapshot(s) if s.generation == self.generation => {
                    let ratio = if s.start_energy > 0.0 {
                        s.energy / s.start_energy
                    } else {
                        f64::NAN
                    };
                    self.energy_history.push(s.anneal_seconds, ratio);
                    latest = Some(s);
                }
                AnnealEvent::Snapshot(_) => {} // a run that was replaced
                AnnealEvent::Error {
                    generation,
                    message,
                } if generation == self.generation => errors.push(message),
                AnnealEvent::Error { .. } => {}
            }
        }
        for e in errors {
            self.report(e);
        }
        let Some(s) = latest else { return };
        let was_running = self
            .status
            .as_ref()
            .is_some_and(|p| p.state == RunState::Running);
        let stopped = s.state != RunState::Running;
        if was_running == stopped {
            // The preview yields to the annealer while it runs (and the window's drawing:
            // the annealer sets `annealing`).
            if let Some(p) = &mut self.preview {
                p.send(PreviewCommand::Yield(!stopped));
            }
        }
        self.annealed.mask = Some(s.mask.clone());
        self.annealed.analysis_stale = true;
        self.annealed.images_stale = true;
        self.status = Some(s);
        let source_is_annealed = self.settings.view.source == MaskSource::Annealed;
        if self.settings.preview.auto_refresh && source_is_annealed {
            let due = self
                .preview_mask_sent
                .is_none_or(|t| t.elapsed().as_secs_f64() > AUTO_REFRESH_SECONDS);
            if (stopped && (was_running || self.preview_slots[0].is_none())) || (!stopped && due) {
                self.refresh_preview_mask();
            }
        }
    }

    fn request_analysis(&mut self, source: MaskSource) {
        let layer_dim = self.settings.view.spectrum_dim;
        let generation = self.generation;
        let views = match source {
            MaskSource::Annealed => &mut self.annealed,
            MaskSource::Imported => match &mut self.imported {
                Some(i) => &mut i.views,
                None => return,
            },
        };
        if views.analysis_in_flight || !views.analysis_stale {
            return;
        }
        let (Some(mask), Some(w)) = (views.mask.clone(), &mut self.analysis) else {
            return;
        };
        views.analysis_in_flight = true;
        views.analysis_stale = false;
        w.send(AnalysisRequest {
            source,
            generation,
            mask,
            layer_dim,
        });
    }

    fn poll_analysis(&mut self) {
        let running = self
            .status
            .as_ref()
            .is_some_and(|s| s.state == RunState::Running);
        if !running || self.last_analysis.elapsed().as_secs_f64() >= ANALYSIS_PERIOD {
            self.request_analysis(MaskSource::Annealed);
            self.last_analysis = Instant::now();
        }
        self.request_analysis(MaskSource::Imported);
        let Some(w) = &mut self.analysis else { return };
        w.flush();
        let mut results = Vec::new();
        while let Some(a) = w.try_recv() {
            results.push(a);
        }
        for a in results {
            if a.source == MaskSource::Annealed && a.generation == self.generation {
                let lf = a.dims.iter().map(|d| d.low_frequency_power).sum::<f64>()
                    / a.dims.len().max(1) as f64;
                if let Some(s) = &self.status {
                    if Arc::ptr_eq(&s.mask, &a.mask) || s.state == RunState::Running {
                        self.lf_history.push(s.anneal_seconds, lf);
                    }
                }
            }
            let ctx = self.ctx.clone();
            let views = match a.source {
                MaskSource::Annealed => &mut self.annealed,
                MaskSource::Imported => match &mut self.imported {
                    Some(i) => &mut i.views,
                    None => continue,
                },
            };
            views.analysis_in_flight = false;
            set_textures(
                &ctx,
                &mut views.spectrum_textures,
                "spectrum",
                a.dims.iter().map(|d| d.spectrum.clone()),
            );
            set_textures(
                &ctx,
                &mut views.strip_textures,
                "layer",
                a.layers.iter().map(|l| l.1.clone()),
            );
            views.analysis = Some(a);
        }
    }

    fn poll_preview(&mut self) {
        let Some(w) = &mut self.preview else { return };
        w.flush();
        let mut events = Vec::new();
        while let Some(e) = w.try_recv() {
            events.push(e);
        }
        for event in events {
            match event {
                PreviewEvent::Frame(round) if round.generation == self.preview_generation => {
                    self.take_round(round);
                }
                PreviewEvent::Frame(_) => {}
                PreviewEvent::Reference { generation, cached }
                    if generation == self.preview_generation =>
                {
                    let how = if cached {
                        "loaded from the cache"
                    } else {
                        "rendered and cached"
                    };
                    self.notices.push(format!("reference image {how}"));
                }
                PreviewEvent::Reference { .. } => {}
                PreviewEvent::Error {
                    generation,
                    message,
                } if generation == self.preview_generation => self.report(message),
                PreviewEvent::Error { .. } => {}
            }
        }
    }
}

impl Explorer {
    /// Shows the images of one round: every accumulation at the same spp.
    fn take_round(&mut self, round: PreviewRound) {
        if round.restarted {
            self.preview_errors = [Vec::new(), Vec::new(), Vec::new()];
            self.preview_kept.clear();
        }
        for (mode, spp, image) in round.kept {
            self.preview_kept.retain(|k| (k.mode, k.spp) != (mode, spp));
            let texture = self.ctx.load_texture(
                format!("kept-{}-{spp}", mode.index()),
                image,
                TextureOptions::NEAREST,
            );
            self.preview_kept.push(KeptImage { mode, spp, texture });
        }
        let mut shown = [false; 3];
        for m in round.images {
            let i = m.mode.index();
            shown[i] = true;
            self.preview_errors[i].extend(m.errors.iter().copied());
            match &mut self.preview_slots[i] {
                Some(slot) => {
                    slot.texture.set(m.image, TextureOptions::NEAREST);
                    slot.spp = round.spp;
                    slot.pass_seconds = m.pass_seconds;
                    slot.total_seconds = m.total_seconds;
                }
                None => {
                    let texture = self.ctx.load_texture(
                        format!("preview-{i}"),
                        m.image,
                        TextureOptions::NEAREST,
                    );
                    self.preview_slots[i] = Some(PreviewSlot {
                        spp: round.spp,
                        pass_seconds: m.pass_seconds,
                        total_seconds: m.total_seconds,
                        texture,
                    });
                }
            }
        }
        // An accumulation missing from the round (blue without a mask) shows nothing.
        for (slot, shown) in self.preview_slots.iter_mut().zip(shown) {
            if !shown {
                *slot = None;
            }
        }
    }
}

/// Updates a list of textures in place (creating or dropping to match the images).
pub(super) fn set_textures(
    ctx: &egui::Context,
    slots: &mut Vec<TextureHandle>,
    name: &str,
    images: impl Iterator<Item = ColorImage>,
) {
    let mut n = 0;
    for (i, image) in images.enumerate() {
        if let Some(t) = slots.get_mut(i) {
            t.set(image, TextureOptions::NEAREST_REPEAT);
        } else {
            slots.push(ctx.load_texture(
                format!("{name}-{i}"),
                image,
                TextureOptions::NEAREST_REPEAT,
            ));
        }
        n = i + 1;
    }
    slots.truncate(n);
}
