//! The progressive preview on the `preview` thread: one accumulation per sampler of the
//! registry that the explorer shows ([`SamplerKind::in_explorer`]), built by
//! [`SamplerKind::build`] and advanced in lock-step so that switching between them is instant and they are
//! always compared at the same samples per pixel: they start again together (a new mask
//! restarts white and none too), every pass adds one sample per pixel to each, and their
//! images reach the UI together in one [`PreviewRound`]. The images at [`KEPT_SPP`] are kept
//! for the paper's figure.

use eframe::egui;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use egui::ColorImage;

use super::key_worker::LatticeMask;
use super::worker::Worker;
use crate::mask::Mask;
use crate::render::{
    measure, reference_renderer, scenes, LinearImage, ReferenceCache, Renderer, Scene,
    DEFAULT_LOWPASS_SIGMA,
};
use crate::sampling::{
    PatternKind, SamplerInputs, SamplerKind, SamplerNeeds, SobolKeys, HEITZ_SAMPLES,
};

/// Most image updates per second.
pub const FRAME_RATE_HZ: f64 = 15.0;
/// The same while yielding to the annealer.
const YIELDING_FRAME_RATE_HZ: f64 = 2.5;

/// While the annealer runs, the preview rests this many times as long as each pass took
/// (and renders on one thread at the lowest CPU priority), so that it takes at most a tenth of
/// one core, and only cycles the annealer and the window leave.
const YIELD_REST_FACTOR: f64 = 9.0;

/// The samples per pixel whose images are kept (the paper compares blue and white at 1 and 9).
pub const KEPT_SPP: [u32; 2] = [1, 9];

/// What to render.
#[derive(Clone, Debug, PartialEq)]
pub struct PreviewConfig {
    /// Scene name.
    pub scene: String,
    /// Image side.
    pub resolution: usize,
    /// Seed of the sample pattern and of white offsets.
    pub seed: u64,
    /// Folder of cached reference images; `None`: no reference, no error plot.
    pub reference_dir: Option<std::path::PathBuf>,
    /// Samples per pixel of the reference.
    pub reference_spp: usize,
}

/// Commands to the preview.
#[derive(Debug)]
pub enum PreviewCommand {
    /// Start all accumulations again for this scene and size.
    Configure {
        /// Tag of every following frame.
        generation: u64,
        /// What to render.
        config: PreviewConfig,
    },
    /// The mask for blue offsets and the lattice with the paper's mask (restarts every
    /// accumulation). `None`: no mask of the scene's d is available; those two are not
    /// rendered.
    SetMask {
        /// Tag of every following frame.
        generation: u64,
        /// The mask.
        mask: Option<Arc<Mask>>,
    },
    /// The optimised key table (restarts every accumulation, so that all stay at one spp).
    /// `None`: no keys of the scene's d; the optimised accumulation is not rendered.
    SetKeys {
        /// Tag of every following frame.
        generation: u64,
        /// The keys.
        keys: Option<Arc<SobolKeys>>,
    },
    /// The mask annealed on the lattice's error (restarts every accumulation). `None`, or a
    /// mask of another d or spp than the scene's and the target's: the Lattice accumulation is
    /// not rendered.
    SetLatticeMask {
        /// Tag of every following frame.
        generation: u64,
        /// The mask and the lattice's N it was annealed for.
        mask: Option<LatticeMask>,
    },
    /// The spp Heitz's table is taken for (restarts every accumulation).
    SetTarget(u32),
    /// Stop or continue adding passes.
    Pause(bool),
    /// Stop adding passes at this spp (`None`: run on). Below the current spp, every
    /// accumulation starts again to stop there.
    StopAt(Option<u32>),
    /// Add one pass to every accumulation, paused or not and past the stop too.
    Step,
    /// Yield to the annealer (true while it runs): one thread, and a rest after each pass.
    /// The explorer sets the worker's yield flag (see [`spawn`]) before it sends this, so a
    /// pass under way sees the change at its next accumulation.
    Yield(bool),
}

/// Error of one pass against the reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorSample {
    /// Samples per pixel after the pass.
    pub spp: u32,
    /// Render seconds so far in this accumulation.
    pub seconds: f64,
    /// Root-mean-square error.
    pub rmse: f64,
    /// RMSE of the error blurred by a wrapped Gaussian (perceived noise).
    pub lowpass_rmse: f64,
}

/// The image of one accumulation in a round.
#[derive(Clone, Debug)]
pub struct ModeImage {
    /// Which accumulation.
    pub mode: SamplerKind,
    /// Seconds of its last pass.
    pub pass_seconds: f64,
    /// Seconds of all its passes.
    pub total_seconds: f64,
    /// The short name of the sampler that rendered it (`Sampler::label`: the registry's name
    /// of most, `blue`, `white`, `none` or `sobol` of the others).
    pub sampler: &'static str,
    /// The tonemapped image.
    pub image: ColorImage,
    /// Errors of its passes since the previous round (empty without a reference).
    pub errors: Vec<ErrorSample>,
}

/// The images of every accumulation at the same samples per pixel.
#[derive(Clone, Debug)]
pub struct PreviewRound {
    /// Tag.
    pub generation: u64,
    /// Samples per pixel of every image.
    pub spp: u32,
    /// The first round since the accumulations started again (earlier errors and kept images
    /// belong to other accumulations).
    pub restarted: bool,
    /// One image per accumulation (blue is missing without a mask of the scene's d).
    pub images: Vec<ModeImage>,
    /// Images at one of [`KEPT_SPP`] reached since the previous round: (mode, spp, image).
    pub kept: Vec<(SamplerKind, u32, ColorImage)>,
}

/// Messages from the preview.
#[derive(Debug)]
pub enum PreviewEvent {
    /// New images.
    Frame(PreviewRound),
    /// The reference image is ready (errors follow in the frames).
    Reference {
        /// Tag.
        generation: u64,
        /// Loaded from the cache rather than rendered.
        cached: bool,
        /// The image (the Frames mode measures against it too).
        image: Arc<LinearImage>,
    },
    /// A problem, in one line.
    Error {
        /// Tag.
        generation: u64,
        /// What went wrong.
        message: String,
    },
}

/// Handle of the preview thread.
pub type PreviewWorker = Worker<PreviewCommand, PreviewEvent>;

/// The scene names offered, with their d.
pub fn scene_list() -> Vec<(String, usize)> {
    scenes().iter().map(|s| (s.name.clone(), s.dim())).collect()
}

/// The d a scene consumes, if it exists.
pub fn scene_dims(name: &str) -> Option<usize> {
    scenes().iter().find(|s| s.name == name).map(Scene::dim)
}

/// Whether errors are measured after the pass that reached `spp`: every pass up to 8, then
/// 8 points per doubling (the error plot has a log time axis).
fn measured_at(spp: u64) -> bool {
    spp <= 8 || spp.is_multiple_of((spp.next_power_of_two() / 16).max(1))
}

/// Starts the `preview` thread. `yield_flag` is the yield the explorer asks for, set before
/// each [`PreviewCommand::Yield`]: a pass reads it before each accumulation, so that a yield
/// asked for mid-pass (a pass of every sampler takes about 0.1 s on both cores at 256²) moves
/// the rest of that pass to one thread at once instead of when the pass ends.
pub fn spawn(
    wake: impl Fn() + Send + Sync + 'static,
    yield_flag: Arc<AtomicBool>,
) -> anyhow::Result<PreviewWorker> {
    let wake = Arc::new(wake);
    let wake_exit = wake.clone();
    Worker::spawn(
        "preview",
        8,
        6,
        move |rx, tx| Preview::new(tx, wake, yield_flag).run(rx),
        move || wake_exit(),
    )
}

struct Accumulation {
    renderer: Renderer,
    total_seconds: f64,
    last_pass: f64,
    errors: Vec<ErrorSample>,
    spp: u32,
}

/// The answer of the `reference` thread: the image and whether it came from the cache.
type ReferenceResult = Result<(LinearImage, bool), String>;

/// The `reference` thread: renders (or loads) one reference, paused while told to yield
/// (`true`: the annealer runs; the yield flag, read before every pass, pauses it before the
/// command comes); dropping it cancels the render within one pass and joins the thread.
type ReferenceWorker = Worker<bool, ReferenceResult>;

struct Preview {
    tx: SyncSender<PreviewEvent>,
    wake: Arc<dyn Fn() + Send + Sync>,
    generation: u64,
    config: Option<PreviewConfig>,
    scene: Option<Scene>,
    mask: Option<Arc<Mask>>,
    keys: Option<Arc<SobolKeys>>,
    lattice_mask: Option<LatticeMask>,
    target_spp: u32,
    modes: [Option<Accumulation>; SamplerKind::COUNT],
    /// Samples per pixel of every accumulation (they move in lock-step).
    spp: u32,
    /// The spp of the last round sent; `None`: none sent since they started again.
    sent_spp: Option<u32>,
    last_sent: Option<Instant>,
    kept: Vec<(SamplerKind, u32, ColorImage)>,
    stop_at: Option<u32>,
    paused: bool,
    reference: Option<Arc<LinearImage>>,
    reference_rx: Option<ReferenceWorker>,
    /// Yielding to the annealer: passes on this one-thread pool, then a rest.
    single: Option<rayon::ThreadPool>,
    /// Yielding to the annealer: the explorer sets it ahead of the [`PreviewCommand::Yield`]
    /// that follows, and it alone says whether the preview yields ([`Self::yielding`]).
    yield_flag: Arc<AtomicBool>,
    rest_until: Option<Instant>,
}

impl Preview {
    fn new(
        tx: SyncSender<PreviewEvent>,
        wake: Arc<dyn Fn() + Send + Sync>,
        yield_flag: Arc<AtomicBool>,
    ) -> Self {
        Preview {
            tx,
            wake,
            generation: 0,
            config: None,
            scene: None,
            mask: None,
            keys: None,
            lattice_mask: None,
            target_spp: 4,
            modes: Default::default(),
            spp: 0,
            sent_spp: None,
            last_sent: None,
            kept: Vec::new(),
            stop_at: None,
            paused: false,
            reference: None,
            reference_rx: None,
            single: None,
            yield_flag,
            rest_until: None,
        }
    }

    /// Whether the preview yields to the annealer (one thread, rests, fewer images).
    fn yielding(&self) -> bool {
        self.yield_flag.load(Ordering::Relaxed)
    }

    /// How long the preview still rests after its last pass (yielding to the annealer).
    fn rest_left(&self) -> Option<Duration> {
        let until = self.rest_until.filter(|_| self.yielding())?;
        until.checked_duration_since(Instant::now())
    }

    fn busy(&self) -> bool {
        !self.paused
            && self.modes.iter().any(Option::is_some)
            && self.stop_at.is_none_or(|stop| self.spp < stop)
    }

    fn unsent(&self) -> bool {
        self.modes.iter().any(Option::is_some) && self.sent_spp != Some(self.spp)
            || !self.kept.is_empty()
    }

    fn run(mut self, rx: Receiver<PreviewCommand>) {
        loop {
            let command = if let Some(rest) = self.rest_left().filter(|_| self.busy()) {
                // Yielding: the rest is a wait for the next command.
                match rx.recv_timeout(rest) {
                    Ok(c) => Some(c),
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => None,
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return,
                }
            } else if self.busy() || self.unsent() {
                match rx.try_recv() {
                    Ok(c) => Some(c),
                    Err(TryRecvError::Empty) => None,
                    Err(TryRecvError::Disconnected) => return,
                }
            } else if self.reference_rx.is_some() {
                // Idle but a reference is on its way: wake up now and then to take it.
                match rx.recv_timeout(Duration::from_millis(50)) {
                    Ok(c) => Some(c),
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => None,
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return,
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
            self.poll_reference();
            if self.busy() && self.rest_left().is_none() {
                self.pass();
            } else if self.unsent() && !self.busy() {
                // Finished: wait for the rate limit to let the last images out.
                std::thread::sleep(Duration::from_millis(10));
            }
            self.send_due();
        }
    }

    fn error(&self, message: String) {
        let _ = self.tx.send(PreviewEvent::Error {
            generation: self.generation,
            message,
        });
        (self.wake)();
    }

    fn handle(&mut self, command: PreviewCommand) {
        match command {
            PreviewCommand::Configure { generation, config } => {
                self.generation = generation;
                self.scene = scenes().into_iter().find(|s| s.name == config.scene);
                if self.scene.is_none() {
                    self.error(format!("scene = {} is unknown", config.scene));
                }
                self.reference = None;
                self.reference_rx = None;
                if let (Some(scene), Some(dir)) = (&self.scene, &config.reference_dir) {
                    self.reference_rx = self.spawn_reference(
                        scene.clone(),
                        (config.resolution, config.reference_spp),
                        config.seed,
                        dir.clone(),
                    );
                }
                self.config = Some(config);
                self.rebuild_all();
            }
            PreviewCommand::SetMask { generation, mask } => {
                self.generation = generation;
                self.mask = mask;
                // White and none start again too, so that all are compared at the same spp.
                self.rebuild_all();
            }
            PreviewCommand::SetKeys { generation, keys } => {
                self.generation = generation;
                self.keys = keys;
                self.rebuild_all();
            }
            PreviewCommand::SetLatticeMask { generation, mask } => {
                self.generation = generation;
                self.lattice_mask = mask;
                self.rebuild_all();
            }
            PreviewCommand::SetTarget(spp) => {
                if spp != self.target_spp {
                    self.target_spp = spp;
                    self.rebuild_all();
                }
            }
            PreviewCommand::Pause(paused) => self.paused = paused,
            PreviewCommand::StopAt(stop) => {
                self.stop_at = stop;
                if stop.is_some_and(|stop| stop < self.spp) {
                    self.rebuild_all();
                }
            }
            PreviewCommand::Step => self.pass(),
            PreviewCommand::Yield(yielding) => {
                // The flag already says so; the command wakes the worker and the reference.
                if let Some(reference) = &mut self.reference_rx {
                    reference.send(yielding);
                }
                if yielding {
                    self.build_single_pool();
                }
            }
        }
    }

    /// The one-thread pool the passes use while yielding (built the first time; without it
    /// they run on the global pool, both cores).
    fn build_single_pool(&mut self) {
        if self.single.is_none() {
            self.single = super::worker::yielding_pool("preview-pass");
        }
    }

    /// Renders (or loads) the reference on the `reference` thread; the preview goes on meanwhile.
    fn spawn_reference(
        &self,
        scene: Scene,
        (side, spp): (usize, usize),
        seed: u64,
        dir: std::path::PathBuf,
    ) -> Option<ReferenceWorker> {
        let wake = self.wake.clone();
        let yield_flag = self.yield_flag.clone();
        let spawned = Worker::spawn(
            "reference",
            1,
            1,
            move |commands: Receiver<bool>, result| {
                let answer = reference(&scene, (side, spp), seed, dir, &commands, &yield_flag);
                if let Some(answer) = answer {
                    let _ = result.send(answer);
                }
            },
            move || wake(),
        );
        match spawned {
            Ok(mut worker) => {
                worker.send(self.yielding());
                Some(worker)
            }
            Err(e) => {
                self.error(format!("{e:#}"));
                None
            }
        }
    }

    fn poll_reference(&mut self) {
        let Some(worker) = &mut self.reference_rx else {
            return;
        };
        // Yields queued behind a full channel (it holds one).
        worker.flush();
        let result = match worker.try_recv() {
            Some(result) => result,
            None => match worker.failure() {
                Some(why) => Err(format!("no reference image: {why}")),
                None => return,
            },
        };
        self.reference_rx = None;
        match result {
            Ok((image, cached)) => {
                let image = Arc::new(image);
                self.reference = Some(image.clone());
                // Start every accumulation again so that each error curve is complete.
                self.rebuild_all();
                let _ = self.tx.send(PreviewEvent::Reference {
                    generation: self.generation,
                    cached,
                    image,
                });
                (self.wake)();
            }
            Err(message) => self.error(message),
        }
    }

    /// Starts every accumulation again from 0 spp.
    fn rebuild_all(&mut self) {
        self.spp = 0;
        self.sent_spp = None;
        self.kept.clear();
        for mode in SamplerKind::ALL.into_iter().filter(|k| k.in_explorer()) {
            self.rebuild(mode);
        }
    }

    fn rebuild(&mut self, mode: SamplerKind) {
        self.modes[mode.index()] = None;
        let (Some(scene), Some(config)) = (&self.scene, &self.config) else {
            return;
        };
        // What the registry builds the sampler from: the annealed mask, the optimised keys and
        // the lattice's mask (the Samplers tab's), the target spp of the per-spp samplers.
        let dim = scene.dim();
        let mut inputs = SamplerInputs::new(
            dim,
            self.target_spp as usize,
            config.resolution,
            config.seed,
        );
        match mode.needs() {
            SamplerNeeds::Nothing => {}
            SamplerNeeds::Mask => match &self.mask {
                Some(mask) if mask.dim() == dim => inputs.mask = Some((**mask).clone()),
                _ => return,
            },
            SamplerNeeds::Keys { .. } => match &self.keys {
                Some(keys) if keys.dim() == dim => inputs.keys = Some((**keys).clone()),
                _ => return,
            },
            // The Samplers tab's lattice's mask, when it was annealed for this d and N.
            SamplerNeeds::ErrorMask {
                pattern: PatternKind::Lattice,
            } => match &self.lattice_mask {
                Some(m) if m.mask.dim() == dim && m.spp == inputs.spp => {
                    inputs.mask = Some((*m.mask).clone())
                }
                _ => return,
            },
            SamplerNeeds::ErrorMask { .. } => return,
        }
        // Not rendered where the sampler cannot serve the scene (captions say why).
        let Ok(sampler) = mode.build(inputs) else {
            return;
        };
        match Renderer::with_sampler(
            scene,
            config.resolution,
            config.resolution,
            sampler,
            config.seed,
        ) {
            Ok(renderer) => {
                self.modes[mode.index()] = Some(Accumulation {
                    renderer,
                    total_seconds: 0.0,
                    last_pass: 0.0,
                    errors: Vec::new(),
                    spp: 0,
                });
            }
            Err(e) => self.error(e.to_string()),
        }
    }

    /// One pass of every accumulation (lock-step: they all reach the same spp); while yielding
    /// to the annealer, on one thread and followed by a rest. The yield is read before each
    /// accumulation (from the explorer's flag, which runs ahead of its command), so that a run
    /// started mid-pass has both cores from the next accumulation on.
    fn pass(&mut self) {
        let start = Instant::now();
        let mut yielded = false;
        for mode in SamplerKind::ALL {
            if self.modes[mode.index()].is_none() {
                continue;
            }
            // Read once per accumulation: a yield asked for mid-pass holds from here on.
            let yielding = self.yielding();
            if yielding {
                self.build_single_pool();
            }
            match self.single.take().filter(|_| yielding) {
                Some(pool) => {
                    pool.install(|| self.pass_mode(mode));
                    self.single = Some(pool);
                    yielded = true;
                }
                None => self.pass_mode(mode),
            }
        }
        if yielded {
            self.rest_until = Some(Instant::now() + start.elapsed().mul_f64(YIELD_REST_FACTOR));
        }
    }

    /// One pass of `mode`'s accumulation, if it has one.
    fn pass_mode(&mut self, mode: SamplerKind) {
        let Some(acc) = &mut self.modes[mode.index()] else {
            return;
        };
        if mode == SamplerKind::Heitz2019 && acc.spp as usize >= HEITZ_SAMPLES {
            // Its table holds 256 samples a pixel; the CLI refuses more, and so does this.
            return;
        }
        let stats = acc.renderer.add_pass();
        acc.spp = stats.passes.min(u32::MAX as u64) as u32;
        acc.last_pass = stats.seconds;
        acc.total_seconds = stats.total_seconds;
        if let Some(reference) = self
            .reference
            .as_ref()
            .filter(|_| measured_at(stats.passes))
        {
            if let Ok(m) = measure(&acc.renderer.image(), reference, DEFAULT_LOWPASS_SIGMA) {
                acc.errors.push(ErrorSample {
                    spp: acc.spp,
                    seconds: acc.total_seconds,
                    rmse: m.rmse,
                    lowpass_rmse: m.lowpass_rmse,
                });
            }
        }
        if KEPT_SPP.contains(&acc.spp) {
            self.kept.push((mode, acc.spp, srgb_image(&acc.renderer)));
        }
        self.spp = acc.spp;
    }

    /// Sends the images of every accumulation, at most [`FRAME_RATE_HZ`] times a second.
    fn send_due(&mut self) {
        let rate = if self.yielding() {
            YIELDING_FRAME_RATE_HZ
        } else {
            FRAME_RATE_HZ
        };
        let period = Duration::from_secs_f64(1.0 / rate);
        if !self.unsent() || self.last_sent.is_some_and(|t| t.elapsed() < period) {
            return;
        }
        // Tonemapping runs on rayon: while yielding, on the one-thread pool.
        match self.single.take().filter(|_| self.yielding()) {
            Some(pool) => {
                pool.install(|| self.send_round());
                self.single = Some(pool);
            }
            None => self.send_round(),
        }
    }

    fn send_round(&mut self) {
        let images = SamplerKind::ALL
            .into_iter()
            .zip(&self.modes)
            .filter_map(|(mode, slot)| {
                slot.as_ref().map(|acc| ModeImage {
                    mode,
                    pass_seconds: acc.last_pass,
                    total_seconds: acc.total_seconds,
                    sampler: acc.renderer.sampler().label(),
                    image: srgb_image(&acc.renderer),
                    errors: acc.errors.clone(),
                })
            })
            .collect();
        let round = PreviewRound {
            generation: self.generation,
            spp: self.spp,
            restarted: self.sent_spp.is_none(),
            images,
            kept: self.kept.clone(),
        };
        if self.tx.try_send(PreviewEvent::Frame(round)).is_ok() {
            for acc in self.modes.iter_mut().flatten() {
                acc.errors.clear();
            }
            self.kept.clear();
            self.sent_spp = Some(self.spp);
            self.last_sent = Some(Instant::now());
            (self.wake)();
        }
    }
}

/// The reference from the cache, or rendered (and stored) pass by pass, paused while the
/// last of `commands` is `true` (yield to the annealer) or `yield_flag` says a yield is on its
/// way (a pass takes tens of ms on both cores, so the run has them at once); `None` when
/// `commands` disconnects (the preview dropped the worker) before it is done.
fn reference(
    scene: &Scene,
    (side, spp): (usize, usize),
    seed: u64,
    dir: std::path::PathBuf,
    commands: &Receiver<bool>,
    yield_flag: &AtomicBool,
) -> Option<ReferenceResult> {
    let cache = ReferenceCache::new(dir);
    if let Ok(Some(image)) = cache.load(scene, side, side, spp, seed) {
        return Some(Ok((image, true)));
    }
    let mut renderer = match reference_renderer(scene, side, side, spp, seed) {
        Ok(r) => r,
        Err(e) => return Some(Err(format!("no reference image: {e}"))),
    };
    let mut done = 0;
    let mut paused = false;
    while done < spp as u64 {
        loop {
            // The flag runs ahead of its command: wait for that command (and the one that
            // ends the yield) rather than start a pass.
            let next = if paused || yield_flag.load(Ordering::Relaxed) {
                commands.recv().map_err(|_| TryRecvError::Disconnected)
            } else {
                commands.try_recv()
            };
            match next {
                Ok(yielding) => paused = yielding,
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => return None,
            }
        }
        renderer.add_pass();
        done += 1;
    }
    let image = renderer.image();
    Some(match cache.store(scene, spp, seed, &image) {
        Ok(()) => Ok((image, false)),
        Err(e) => Err(format!("no reference image: {e}")),
    })
}

/// The accumulation's current image, tonemapped for the screen.
fn srgb_image(renderer: &Renderer) -> ColorImage {
    let rgb = renderer.image_srgb();
    let size = [rgb.width() as usize, rgb.height() as usize];
    ColorImage::from_rgb(size, rgb.as_raw())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::SceneId;

    /// A preview of the default scene at 16², its registry's accumulations built (those that
    /// need no mask or keys), the yield flag shared with the test.
    fn preview() -> (Preview, Receiver<PreviewEvent>, Arc<AtomicBool>) {
        let (tx, rx) = std::sync::mpsc::sync_channel(16);
        let flag = Arc::new(AtomicBool::new(false));
        let mut p = Preview::new(tx, Arc::new(|| {}), flag.clone());
        p.handle(PreviewCommand::Configure {
            generation: 1,
            config: PreviewConfig {
                scene: SceneId::SoftShadows.scene().name.clone(),
                resolution: 16,
                seed: 1,
                reference_dir: None,
                reference_spp: 16,
            },
        });
        assert!(
            p.modes.iter().any(Option::is_some),
            "no accumulation was built"
        );
        (p, rx, flag)
    }

    #[test]
    fn a_yield_flagged_before_its_command_moves_the_pass_to_one_thread_and_a_rest() {
        let (mut p, _rx, flag) = preview();
        // Not yielding: both cores, no rest.
        p.pass();
        assert_eq!(p.spp, 1);
        assert!(p.single.is_none() && p.rest_until.is_none());
        // The explorer sets the flag, its Yield command not yet taken: the pass yields.
        flag.store(true, Ordering::Relaxed);
        p.pass();
        assert_eq!(p.spp, 2, "every accumulation still advances in lock-step");
        assert!(
            p.single.is_some(),
            "the pass ran without the one-thread pool"
        );
        assert!(p.rest_until.is_some(), "no rest after a yielding pass");
        // The yield ends (flag first): the next pass is on both cores again, with no new rest.
        flag.store(false, Ordering::Relaxed);
        let rest = p.rest_until;
        p.pass();
        assert_eq!(p.spp, 3);
        assert_eq!(p.rest_until, rest);
    }
}
