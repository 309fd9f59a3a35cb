//! The explorer's state and logic: a few state groups ([`AnnealState`], [`PreviewState`],
//! [`FramesState`], [`KeyRun`], the [`AnalysisState`], the file dialog), each owning its
//! worker and polled every frame (never blocking), the two masks the views show ([`Masks`]),
//! and the actions (restart, parameter changes, import, export) that the panels and tests
//! call.

use eframe::egui;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use egui::{ColorImage, TextureHandle, TextureOptions};

use super::analysis_worker::{self, AnalysisRequest, AnalysisWorker};
use super::anneal_state::AnnealState;
use super::anneal_worker::{self, AnnealCommand, AnnealSnapshot, RunState};
use super::frames_state::FramesState;
use super::frames_worker;
use super::key_state::KeyRun;
use super::messages::{Messages, Topic};
use super::preview_state::{PreviewNote, PreviewState};
use super::preview_worker::{self, ErrorSample, PreviewCommand, PreviewConfig};
use super::settings::{MaskSource, Settings};
use super::stats::FrameStats;
use super::views::{MaskViews, Masks, Series};
use super::volume_worker;
use super::worker::Worker;
use crate::mask::{EnergyParams, GenerateSpec, Mask};
use crate::sampling::SamplerKind;

/// Seconds between automatic preview mask refreshes while annealing runs.
const AUTO_REFRESH_SECONDS: f64 = 3.0;
/// Seconds between analysis requests of the annealed mask while the annealer runs (each takes
/// about 5 ms at 128², so the low-frequency curve of a sub-second run gets a few points and
/// the analysis takes under 3 % of a core); when it stops, the last mask is analysed at once.
const ANALYSIS_PERIOD: f64 = 0.2;
/// Shortest time between repaints that workers ask for (user input repaints at once).
const WORKER_REPAINT_PERIOD: Duration = Duration::from_millis(100);
/// The same while the annealer runs, so that the window's drawing yields to it.
const ANNEALING_REPAINT_PERIOD: Duration = Duration::from_millis(400);
/// The same on a software renderer (Mesa's llvmpipe: 30–55 ms of CPU a frame at 1400×900,
/// BENCHMARKS.md "Explorer"), where every frame is taken from the annealer.
const SOFTWARE_ANNEALING_REPAINT_PERIOD: Duration = Duration::from_millis(1000);
/// The delay of the repaint that shows a run has stopped. Not zero: egui answers a zero delay
/// with two frames.
const RUN_END_REPAINT_DELAY: Duration = Duration::from_millis(1);

/// The `analysis` worker, shared by the annealed and the imported mask's views, and when the
/// annealed mask was last sent to it.
struct AnalysisState {
    /// The worker (`None` if it could not start).
    worker: Option<AnalysisWorker>,
    /// When the annealed mask was last sent for analysis.
    last_request: Instant,
}

/// Worker failures already reported, one flag per worker: each failure is reported once.
#[derive(Default)]
struct FailuresSeen {
    annealer: bool,
    analysis: bool,
    preview: bool,
    frames: bool,
    volume_annealer: bool,
}

/// The explorer application: the settings, one state group per part of the work (each with
/// its own poll, called every frame from [`Explorer::poll_workers`]) and the status bar's
/// messages.
pub struct Explorer {
    /// Persisted settings.
    pub settings: Settings,
    pub(super) ctx: egui::Context,
    /// The run being annealed: worker, description, snapshot, histories.
    pub(super) anneal: AnnealState,
    /// The annealed and the imported mask, with their views.
    pub(super) masks: Masks,
    /// The preview: its worker, images and error curves.
    pub(super) preview: PreviewState,
    /// The preview's Frames mode: its worker, images and figures against frame.
    pub(super) sequences: FramesState,
    /// What the preview and the Frames mode were last told: yield to the annealer.
    yielding: bool,
    /// The file dialog, if one is open.
    pub(super) dialog: super::dialog::FileDialog,
    /// The spectra and layers of both masks.
    analysis: AnalysisState,
    /// The status bar's messages, each belonging to an action.
    pub(super) messages: Messages,
    /// The optimised keys (Samplers tab, and the preview's Optimised accumulation).
    pub keys: KeyRun,
    /// Worker failures already reported.
    failures_seen: FailuresSeen,
    pub(super) frames: FrameStats,
    /// The window is drawn by a software renderer (repaints are then rarer while annealing).
    software_renderer: Arc<AtomicBool>,
    /// The window's clear paints the panels' background ([`Explorer::adapt_to_renderer`]).
    clear_paints_panels: bool,
    wake_rx: std::sync::mpsc::Receiver<()>,
    wake_tx: std::sync::mpsc::SyncSender<()>,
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
        let mut app = Self::with_settings(&cc.egui_ctx, settings);
        app.adapt_to_renderer(cc);
        app
    }

    /// Adapts to the window eframe opened: the panels are drawn without a fill, their colour
    /// coming from the window's clear (`App::clear_color`), which costs a software renderer
    /// almost nothing where a window-sized fill is half of each frame (Mesa's llvmpipe,
    /// BENCHMARKS.md "Explorer"); and the window repaints less often while annealing if it is
    /// drawn by a software renderer (wgpu's adapter is a CPU), where every frame costs the
    /// annealer CPU time. Test harnesses that clear to transparent do not call it.
    pub fn adapt_to_renderer(&mut self, cc: &eframe::CreationContext<'_>) {
        self.clear_paints_panels = true;
        let software = cc
            .wgpu_render_state
            .as_ref()
            .is_some_and(|r| r.adapter.get_info().device_type == eframe::wgpu::DeviceType::Cpu);
        self.software_renderer.store(software, Ordering::Relaxed);
    }

    /// The explorer with the given settings; starts the workers and the first run.
    pub fn with_settings(ctx: &egui::Context, settings: Settings) -> Self {
        // Workers wake the UI (repaint) and anyone waiting in `wait_for_workers`.
        let (wake_tx, wake_rx) = std::sync::mpsc::sync_channel(1);
        let mut app = Explorer {
            settings,
            ctx: ctx.clone(),
            anneal: AnnealState::default(),
            masks: Masks::default(),
            preview: PreviewState::default(),
            sequences: FramesState::default(),
            yielding: false,
            dialog: super::dialog::FileDialog::default(),
            analysis: AnalysisState {
                worker: None,
                last_request: Instant::now(),
            },
            messages: Messages::default(),
            keys: KeyRun::default(),
            failures_seen: FailuresSeen::default(),
            frames: FrameStats::default(),
            software_renderer: Arc::default(),
            clear_paints_panels: false,
            wake_rx,
            wake_tx,
        };
        if preview_worker::scene_dims(&app.settings.preview.scene).is_none() {
            app.settings.preview.scene = preview_worker::scene_list()
                .first()
                .map(|s| s.0.clone())
                .unwrap_or_default();
        }
        match anneal_worker::spawn(app.waker(), app.end_waker(), app.anneal.flags.clone()) {
            Ok(w) => app.anneal.worker = Some(w),
            Err(e) => app.report(format!("{e:#}")),
        }
        match volume_worker::spawn(app.waker(), app.end_waker(), app.anneal.flags.clone()) {
            Ok(w) => app.anneal.volume_worker = Some(w),
            Err(e) => app.report(format!("{e:#}")),
        }
        match analysis_worker::spawn(app.waker()) {
            Ok(w) => app.analysis.worker = Some(w),
            Err(e) => app.report(format!("{e:#}")),
        }
        match preview_worker::spawn(app.waker(), app.preview.yield_flag.clone()) {
            Ok(w) => app.preview.worker = Some(w),
            Err(e) => app.report(format!("{e:#}")),
        }
        match frames_worker::spawn(app.waker()) {
            Ok(w) => app.sequences.worker = Some(w),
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

    /// Shows an error that belongs to no action (each once, newest last, until dismissed).
    pub fn report(&mut self, message: String) {
        self.say(Topic::Other, message, true);
    }

    /// Shows what `topic` says now, replacing what it said before (see [`Messages::say`]).
    pub(super) fn say(&mut self, topic: Topic, text: String, is_error: bool) {
        self.messages.say(topic, text, is_error);
        self.ctx.request_repaint();
    }

    /// Errors shown in the UI, oldest first.
    pub fn errors(&self) -> Vec<String> {
        self.messages.errors()
    }

    /// True when the annealed mask's spectra and layers are those of the latest snapshot
    /// (nothing is on its way), so the views show a settled state.
    pub fn analysis_is_current(&self) -> bool {
        let v = &self.masks.annealed;
        match (&self.anneal.status, &v.analysis) {
            (Some(s), Some(a)) => {
                !v.analysis_in_flight && !v.analysis_stale && Arc::ptr_eq(&s.mask, &a.mask)
            }
            _ => false,
        }
    }

    /// Notices that still hold (the status bar shows the newest), oldest first.
    pub fn notices(&self) -> Vec<String> {
        self.messages.notices()
    }

    /// The imported mask, if one was imported.
    pub fn imported_mask(&self) -> Option<Arc<Mask>> {
        self.masks
            .imported
            .as_ref()
            .and_then(|i| i.views.mask.clone())
    }

    /// The mask the blue preview accumulates with (`None`: blue is not rendered).
    pub fn preview_mask(&self) -> Option<Arc<Mask>> {
        self.preview.mask.clone()
    }

    /// Error against time of each offset mode's accumulation (indexed by
    /// [`SamplerKind::index`]).
    pub fn preview_errors(&self) -> &[Vec<ErrorSample>; SamplerKind::COUNT] {
        &self.preview.errors
    }

    /// The views the panels show: the chosen mask's ([`Masks::shown`]).
    pub(super) fn shown_views(&self) -> &MaskViews {
        self.masks.shown(self.settings.view.source)
    }

    /// For a volume shown by the views: the frame t shown and the frame count T.
    pub fn shown_frame(&self) -> Option<(usize, usize)> {
        let views = self.shown_views();
        views.volume.as_ref().map(|v| (views.frame, v.frames()))
    }

    /// The temporal spectra of the volume the views show (one per dimension), once analysed.
    pub fn shown_temporal_spectra(&self) -> Option<&[crate::spectrum::TemporalSpectrum]> {
        let views = self.shown_views();
        let a = views.analysis.as_ref()?;
        let same = match (&views.volume, &a.volume) {
            (Some(v), Some(w)) => Arc::ptr_eq(v, w),
            _ => false,
        };
        (same && !a.temporal.is_empty()).then(|| a.temporal.as_slice())
    }

    /// The size in texels of the x–t slice drawn for the volume the views show, and its row.
    pub fn shown_xt_slice(&self) -> Option<([usize; 2], usize)> {
        let views = self.shown_views();
        views
            .xt_texture
            .as_ref()
            .map(|(t, row, _)| (t.size(), *row))
    }

    /// True when every view of `source`'s mask shows that mask: its image is drawn, and its
    /// spectra and layers are its own.
    pub fn views_show(&self, source: MaskSource) -> bool {
        let Some(views) = self.masks.of(source) else {
            return false;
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

    /// Energy / start energy of the current run against annealing seconds.
    pub fn energy_history(&self) -> &Series {
        &self.anneal.energy_history
    }

    /// Low-frequency power (mean over dimensions) of the current run against annealing
    /// seconds.
    pub fn lf_history(&self) -> &Series {
        &self.anneal.lf_history
    }

    /// The latest snapshot of the current run.
    pub fn status(&self) -> Option<&AnnealSnapshot> {
        self.anneal.status.as_ref()
    }

    /// The sample dimension d of the next run: the scene's unless set explicitly.
    pub fn run_dim(&self) -> usize {
        if self.settings.run.dim_from_scene {
            preview_worker::scene_dims(&self.settings.preview.scene)
                .unwrap_or(self.settings.run.dim)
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
        self.anneal.spec.as_ref()
    }

    /// Starts a new run from the starting mask with the current settings (Start / Restart).
    pub fn restart(&mut self) {
        let spec = self.run_spec();
        // Frames T > 1: a volume, or a refusal that names the bad value (the run goes on).
        let volume = match self.settings.run.volume_spec(self.run_dim()) {
            Ok(v) => v,
            Err(why) => {
                self.say(Topic::Run, why, true);
                return;
            }
        };
        self.messages.clear(Topic::Run);
        // The preview yields from the start (not only once the first snapshot says the
        // annealer runs); the poll ends the yield when the run stops or fails to start.
        if spec.method == crate::mask::Method::Anneal {
            self.yield_to_annealer(true);
        }
        match volume {
            Some(v) => self.anneal.start_volume(spec, v),
            None => self.anneal.start(spec),
        }
    }

    /// The volume description of the current run, when it is a volume of the paper's or the
    /// filter energy.
    pub fn current_volume_spec(&self) -> Option<&crate::mask::VolumeSpec> {
        self.anneal.volume_spec.as_ref().and_then(|v| v.anneal())
    }

    /// The description of the current run, when it is a volume annealed on the accumulated
    /// frames' error.
    pub fn current_error_volume_spec(&self) -> Option<&crate::sampling::ErrorVolumeSpec> {
        self.anneal.volume_spec.as_ref().and_then(|v| v.error())
    }

    /// Restarts if a setting that defines the run (size, d, seed, method...) changed;
    /// hands new σ's to the running annealer, which continues from its current mask.
    pub fn apply_settings(&mut self) {
        // A volume's run starts again on any change (its σ's are not handed over); refused
        // settings are said by `restart`, and the run goes on.
        match self.settings.run.volume_spec(self.run_dim()) {
            Err(_) => return self.restart(),
            Ok(v) if v != self.anneal.volume_spec => return self.restart(),
            Ok(Some(_)) => return,
            Ok(None) => {}
        }
        let wanted = self.run_spec();
        let Some(current) = &self.anneal.spec else {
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
            self.anneal.send(AnnealCommand::SetParams(wanted.params));
            self.anneal.spec = Some(wanted);
        }
    }

    /// Tells the preview and the Frames mode to yield to the annealer (true while it runs):
    /// one thread at the lowest priority.
    fn yield_to_annealer(&mut self, yielding: bool) {
        self.yielding = yielding;
        // The flag first: a pass under way reads it before its next accumulation.
        self.preview
            .yield_flag
            .store(yielding, std::sync::atomic::Ordering::Relaxed);
        self.preview.send(PreviewCommand::Yield(yielding));
        self.sequences.set_yield(yielding);
    }

    /// Pauses the annealer.
    pub fn pause(&mut self) {
        self.anneal.send(AnnealCommand::Pause);
    }

    /// Resumes the annealer.
    pub fn resume(&mut self) {
        self.anneal.send(AnnealCommand::Resume);
    }

    /// Makes the annealer thread panic, so that the tests see how a failed worker is reported.
    #[cfg(test)]
    pub(crate) fn inject_annealer_panic(&mut self, message: &str) {
        self.anneal.send(AnnealCommand::Fail(message.to_owned()));
    }

    /// (Re)starts the preview for the chosen scene and resolution. What the preview and the
    /// last import said belongs to the scene shown before, and goes.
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
        let stop = self.settings.preview.max_spp;
        let paused = !self.settings.preview.render || self.sequences.preview_rests;
        self.preview
            .send(PreviewCommand::SetTarget(self.settings.preview.target_spp));
        if self.preview.configure(config, stop, paused) {
            self.messages.clear(Topic::Preview);
            self.messages.clear_notices(Topic::Import);
            self.refresh_preview_mask();
        }
    }

    /// The mask the views and the blue preview use now.
    pub fn selected_mask(&self) -> Option<Arc<Mask>> {
        self.masks
            .of(self.settings.view.source)
            .and_then(|v| v.mask.clone())
    }

    /// Hands the selected mask to the preview. Every accumulation starts again, white and
    /// none too, so that they are compared at the same spp; the images shown stay until the
    /// new ones come.
    pub fn refresh_preview_mask(&mut self) {
        let dims = preview_worker::scene_dims(&self.settings.preview.scene);
        let mask = self.selected_mask().filter(|m| Some(m.dim()) == dims);
        self.preview.set_mask(mask);
    }

    /// Something a worker calls when it sends: wakes `wait_for_workers` and asks for a repaint,
    /// at most every [`ANNEALING_REPAINT_PERIOD`] while the annealer runs (every
    /// [`SOFTWARE_ANNEALING_REPAINT_PERIOD`] on a software renderer), so that the window's
    /// drawing yields to it, and every [`WORKER_REPAINT_PERIOD`] otherwise.
    fn waker(&self) -> impl Fn() + Send + Sync + 'static {
        let ctx = self.ctx.clone();
        let wake_tx = self.wake_tx.clone();
        let flags = self.anneal.flags.clone();
        let software = self.software_renderer.clone();
        move || {
            let period = match (
                flags.running.load(Ordering::Relaxed),
                software.load(Ordering::Relaxed),
            ) {
                (true, true) => SOFTWARE_ANNEALING_REPAINT_PERIOD,
                (true, false) => ANNEALING_REPAINT_PERIOD,
                (false, _) => WORKER_REPAINT_PERIOD,
            };
            ctx.request_repaint_after(period);
            let _ = wake_tx.try_send(());
        }
    }

    /// What the annealer calls when a run has stopped (converged, paused, done): a repaint at
    /// once, so that the end shows without waiting out a period.
    fn end_waker(&self) -> impl Fn() + Send + Sync + 'static {
        let ctx = self.ctx.clone();
        let wake_tx = self.wake_tx.clone();
        move || {
            ctx.request_repaint_after(RUN_END_REPAINT_DELAY);
            let _ = wake_tx.try_send(());
        }
    }

    /// The key table the Samplers tab optimises: the preview scene's d, the target spp, the
    /// table size and schedule of the settings, seed 1 and the library's defaults otherwise.
    pub fn key_spec(&self) -> crate::sampling::KeySpec {
        let p = &self.settings.preview;
        crate::sampling::KeySpec {
            dim: preview_worker::scene_dims(&p.scene).unwrap_or(2),
            spp: p.target_spp as usize,
            width: p.key_size,
            height: p.key_size,
            attempts_per_pixel: p.key_attempts,
            progressive: p.key_progressive,
            ..crate::sampling::KeySpec::default()
        }
    }

    /// Starts optimising keys for [`Explorer::key_spec`] on the `keys` thread; when they are
    /// finished the preview's Optimised accumulation renders with them, and the same thread
    /// anneals the lattice's mask for the same spec, that the Lattice accumulation renders with.
    pub fn optimise_keys(&mut self) {
        let spec = self.key_spec();
        let wake = self.waker();
        self.keys.start(spec, wake);
    }

    /// Sets the spp the optimised keys and Heitz's table are made for. Keys and the lattice's
    /// mask for another spp are dropped (a run in progress too); new ones are made only by [`Self::optimise_keys`], the
    /// one action that starts the optimiser.
    pub fn set_target_spp(&mut self, spp: u32) {
        if spp == self.settings.preview.target_spp {
            return;
        }
        self.settings.preview.target_spp = spp;
        self.keys.clear();
        self.send_keys(None);
        self.preview.set_lattice_mask(None);
        self.preview.set_target(spp);
    }

    /// Hands a key table to the preview (every accumulation starts again, to stay at one spp).
    fn send_keys(&mut self, keys: Option<Arc<crate::sampling::SobolKeys>>) {
        self.preview.set_keys(keys);
    }

    /// Starts or stops adding preview passes (the accumulations are kept).
    pub fn set_preview_rendering(&mut self, render: bool) {
        self.settings.preview.render = render;
        self.preview.send(PreviewCommand::Pause(!render));
    }

    /// Stops adding passes at `stop` spp (`None`: run on); below the current spp the
    /// accumulations start again to stop there.
    pub fn set_preview_stop(&mut self, stop: Option<u32>) {
        self.settings.preview.max_spp = stop;
        self.preview.send(PreviewCommand::StopAt(stop));
    }

    /// Pauses the passes and adds one to every accumulation.
    pub fn step_preview(&mut self) {
        self.set_preview_rendering(false);
        self.preview.send(PreviewCommand::Step);
    }

    /// The image of `mode` kept at `spp` (one of `preview_worker::KEPT_SPP`), if reached.
    pub fn preview_kept(&self, mode: SamplerKind, spp: u32) -> Option<&TextureHandle> {
        self.preview.kept(mode, spp)
    }

    /// Samples per pixel of a mode's latest image, if it has one.
    pub fn preview_spp(&self, mode: SamplerKind) -> Option<u32> {
        self.preview.spp(mode)
    }

    /// The short name of the sampler that rendered a mode's latest image (`Sampler::label`),
    /// if it has one.
    pub fn preview_sampler(&self, mode: SamplerKind) -> Option<&'static str> {
        self.preview.slots[mode.index()].as_ref().map(|s| s.sampler)
    }

    /// The preview mode shown (the toggle), with its spp if an image exists.
    pub fn preview_shown(&self) -> (SamplerKind, Option<u32>) {
        let mode = self.settings.preview.mode;
        (mode, self.preview.spp(mode))
    }

    /// Whether the panels are drawn without a fill, over the window's clear.
    pub fn clear_paints_panels(&self) -> bool {
        self.clear_paints_panels
    }

    /// Drains every worker (never blocks) and updates textures; called once per frame.
    pub fn poll_workers(&mut self) {
        self.poll_annealer();
        self.poll_analysis();
        self.poll_preview();
        self.poll_frames();
        self.poll_dialog();
        let finished = self.keys.poll(&self.ctx);
        if let Some(keys) = finished.keys {
            self.send_keys(Some(keys));
        }
        if let Some(mask) = finished.lattice_mask {
            self.preview.set_lattice_mask(Some(mask));
        }
        let seen = &mut self.failures_seen;
        let failures = [
            (failure_of(&mut self.anneal.worker), &mut seen.annealer),
            (failure_of(&mut self.analysis.worker), &mut seen.analysis),
            (failure_of(&mut self.preview.worker), &mut seen.preview),
            (failure_of(&mut self.sequences.worker), &mut seen.frames),
            (
                failure_of(&mut self.anneal.volume_worker),
                &mut seen.volume_annealer,
            ),
        ];
        let mut new_failures = Vec::new();
        for (failure, seen) in failures {
            if let Some(message) = failure {
                if !*seen {
                    *seen = true;
                    new_failures.push(message);
                }
            }
        }
        for message in new_failures {
            self.report(message);
        }
    }

    fn poll_annealer(&mut self) {
        let poll = self.anneal.poll();
        if !poll.errors.is_empty() && self.anneal.status.is_none() {
            // The run did not start: nothing to yield to.
            self.yield_to_annealer(false);
        }
        for e in poll.errors {
            self.report(e);
        }
        if !poll.updated {
            return;
        }
        if let Some(s) = &self.anneal.status {
            self.masks
                .annealed
                .set_mask(s.mask.clone(), s.volume.clone());
        }
        let (was_running, stopped) = (poll.was_running, !poll.running);
        if self.yielding == stopped {
            // The preview yields to the annealer while it runs (and the window's drawing:
            // the annealer sets `anneal.running`). Against what was last said, not the last
            // snapshot: a short run may start and end between two frames.
            self.yield_to_annealer(!stopped);
        }
        let source_is_annealed = self.settings.view.source == MaskSource::Annealed;
        if self.settings.preview.auto_refresh && source_is_annealed {
            let due = self
                .preview
                .mask_sent
                .is_none_or(|t| t.elapsed().as_secs_f64() > AUTO_REFRESH_SECONDS);
            if (stopped && (was_running || self.preview.slots[0].is_none())) || (!stopped && due) {
                self.refresh_preview_mask();
            }
        }
    }

    fn request_analysis(&mut self, source: MaskSource) {
        let layer_dim = self.settings.view.spectrum_dim;
        let generation = self.anneal.generation;
        let Some(views) = self.masks.of_mut(source) else {
            return;
        };
        if views.analysis_in_flight || !views.analysis_stale {
            return;
        }
        let (Some(mask), Some(w)) = (views.mask.clone(), &mut self.analysis.worker) else {
            return;
        };
        let mask_seconds = match (source, &self.anneal.status) {
            (MaskSource::Annealed, Some(s)) if Arc::ptr_eq(&s.mask, &mask) => s.anneal_seconds,
            _ => 0.0,
        };
        views.analysis_in_flight = true;
        views.analysis_stale = false;
        let volume = views.volume.clone();
        w.send(AnalysisRequest {
            source,
            generation,
            mask,
            mask_seconds,
            layer_dim,
            volume,
        });
    }

    fn poll_analysis(&mut self) {
        let running = self
            .anneal
            .status
            .as_ref()
            .is_some_and(|s| s.state == RunState::Running);
        // The first snapshot of a run is analysed at once, so the low-frequency curve starts
        // where the run does.
        let first = self.anneal.lf_history.points.is_empty();
        let due = self.analysis.last_request.elapsed().as_secs_f64() >= ANALYSIS_PERIOD;
        if !running || first || due {
            self.request_analysis(MaskSource::Annealed);
            self.analysis.last_request = Instant::now();
        }
        self.request_analysis(MaskSource::Imported);
        let Some(w) = &mut self.analysis.worker else {
            return;
        };
        w.flush();
        let mut results = Vec::new();
        while let Some(a) = w.try_recv() {
            results.push(a);
        }
        for a in results {
            if a.source == MaskSource::Annealed && a.generation == self.anneal.generation {
                let lf = a.dims.iter().map(|d| d.low_frequency_power).sum::<f64>()
                    / a.dims.len().max(1) as f64;
                if let Some(s) = &self.anneal.status {
                    if Arc::ptr_eq(&s.mask, &a.mask) || s.state == RunState::Running {
                        // At the time the run had this mask: one time axis with the energy.
                        self.anneal.lf_history.push(a.mask_seconds, lf);
                    }
                }
            }
            let ctx = self.ctx.clone();
            let Some(views) = self.masks.of_mut(a.source) else {
                continue;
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
        for note in self.preview.poll(&self.ctx) {
            match note {
                PreviewNote::Error(message) => self.say(Topic::Preview, message, true),
                PreviewNote::Notice(notice) => self.say(Topic::Preview, notice, false),
            }
        }
    }
}

/// Why `worker` failed (its thread panicked), if it did.
fn failure_of<C: Send + 'static, E: Send + 'static>(
    worker: &mut Option<Worker<C, E>>,
) -> Option<String> {
    worker.as_mut().and_then(|w| w.failure().map(str::to_owned))
}

/// Updates a list of textures in place (creating or dropping to match the images).
fn set_textures(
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
