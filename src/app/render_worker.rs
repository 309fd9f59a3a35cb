//! The progressive preview on the `preview` thread: one accumulation per offset mode (blue,
//! white, none), advanced in lock-step so that switching between them is instant and they are
//! always compared at the same samples per pixel.

use eframe::egui;
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use egui::ColorImage;

use super::settings::OffsetMode;
use super::worker::Worker;
use crate::mask::Mask;
use crate::render::{
    measure, scenes, LinearImage, ReferenceCache, Renderer, Scene, DEFAULT_LOWPASS_SIGMA,
};
use crate::rng::derive_seed;
use crate::sampling::Offsets;

/// Most image updates per second and mode.
pub const FRAME_RATE_HZ: f64 = 15.0;

/// What to render.
#[derive(Clone, Debug, PartialEq)]
pub struct PreviewConfig {
    /// Scene name.
    pub scene: String,
    /// Image side.
    pub resolution: usize,
    /// Stop at this spp.
    pub max_spp: u32,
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
    /// The mask for blue offsets (restarts only the blue accumulation). `None`: no mask of the
    /// scene's d is available; blue is not rendered.
    SetMask {
        /// Tag of every following frame.
        generation: u64,
        /// The mask.
        mask: Option<Arc<Mask>>,
    },
    /// Stop or continue adding passes.
    Pause(bool),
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

/// One updated image.
#[derive(Clone, Debug)]
pub struct PreviewFrame {
    /// Tag.
    pub generation: u64,
    /// Which accumulation.
    pub mode: OffsetMode,
    /// Samples per pixel.
    pub spp: u32,
    /// Seconds of the last pass.
    pub pass_seconds: f64,
    /// Seconds of all passes.
    pub total_seconds: f64,
    /// The tonemapped image.
    pub image: ColorImage,
    /// Errors of the passes since the previous frame of this mode (empty without a reference).
    pub errors: Vec<ErrorSample>,
}

/// Messages from the preview.
#[derive(Debug)]
pub enum PreviewEvent {
    /// A new image.
    Frame(PreviewFrame),
    /// The reference image is ready (errors follow in the frames).
    Reference {
        /// Tag.
        generation: u64,
        /// Loaded from the cache rather than rendered.
        cached: bool,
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

/// Starts the `preview` thread.
pub fn spawn(wake: impl Fn() + Send + Sync + 'static) -> anyhow::Result<PreviewWorker> {
    let wake = Arc::new(wake);
    let wake_exit = wake.clone();
    Worker::spawn(
        "preview",
        8,
        6,
        move |rx, tx| Preview::new(tx, wake).run(rx),
        move || wake_exit(),
    )
}

struct Accumulation {
    renderer: Renderer,
    total_seconds: f64,
    last_pass: f64,
    last_sent: Option<Instant>,
    errors: Vec<ErrorSample>,
    spp: u32,
    sent_spp: u32,
}

/// The answer of the `reference` thread: the image and whether it came from the cache.
type ReferenceResult = Result<(LinearImage, bool), String>;

struct Preview {
    tx: SyncSender<PreviewEvent>,
    wake: Arc<dyn Fn() + Send + Sync>,
    generation: u64,
    config: Option<PreviewConfig>,
    scene: Option<Scene>,
    mask: Option<Arc<Mask>>,
    modes: [Option<Accumulation>; 3],
    paused: bool,
    reference: Option<LinearImage>,
    reference_rx: Option<Receiver<ReferenceResult>>,
}

impl Preview {
    fn new(tx: SyncSender<PreviewEvent>, wake: Arc<dyn Fn() + Send + Sync>) -> Self {
        Preview {
            tx,
            wake,
            generation: 0,
            config: None,
            scene: None,
            mask: None,
            modes: [None, None, None],
            paused: false,
            reference: None,
            reference_rx: None,
        }
    }

    fn busy(&self) -> bool {
        let max = self.config.as_ref().map_or(0, |c| c.max_spp);
        !self.paused && self.modes.iter().flatten().any(|a| a.spp < max)
    }

    fn unsent(&self) -> bool {
        self.modes.iter().flatten().any(|a| a.sent_spp != a.spp)
    }

    fn run(mut self, rx: Receiver<PreviewCommand>) {
        loop {
            let command = if self.busy() || self.unsent() {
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
            if self.busy() {
                self.pass();
            } else if self.unsent() {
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
                for mode in OffsetMode::ALL {
                    self.rebuild(mode);
                }
            }
            PreviewCommand::SetMask { generation, mask } => {
                self.generation = generation;
                self.mask = mask;
                self.rebuild(OffsetMode::Blue);
            }
            PreviewCommand::Pause(paused) => self.paused = paused,
        }
    }

    /// Renders (or loads) the reference on the `reference` thread; the preview goes on meanwhile.
    fn spawn_reference(
        &self,
        scene: Scene,
        (side, spp): (usize, usize),
        seed: u64,
        dir: std::path::PathBuf,
    ) -> Option<Receiver<ReferenceResult>> {
        let (tx, rx) = std::sync::mpsc::sync_channel(1);
        let wake = self.wake.clone();
        let spawned = std::thread::Builder::new()
            .name("reference".into())
            .spawn(move || {
                let cache = ReferenceCache::new(dir);
                let result = cache
                    .get_or_render(&scene, side, side, spp, seed)
                    .map_err(|e| format!("no reference image: {e}"));
                let _ = tx.send(result);
                wake();
            });
        match spawned {
            Ok(_) => Some(rx),
            Err(e) => {
                self.error(format!("could not start the reference thread: {e}"));
                None
            }
        }
    }

    fn poll_reference(&mut self) {
        let Some(rx) = &self.reference_rx else { return };
        let result = match rx.try_recv() {
            Ok(result) => result,
            Err(TryRecvError::Empty) => return,
            Err(TryRecvError::Disconnected) => {
                Err("the reference thread ended without an image".into())
            }
        };
        self.reference_rx = None;
        match result {
            Ok((image, cached)) => {
                self.reference = Some(image);
                // Start every accumulation again so that each error curve is complete.
                for mode in OffsetMode::ALL {
                    self.rebuild(mode);
                }
                let _ = self.tx.send(PreviewEvent::Reference {
                    generation: self.generation,
                    cached,
                });
                (self.wake)();
            }
            Err(message) => self.error(message),
        }
    }

    fn rebuild(&mut self, mode: OffsetMode) {
        self.modes[mode.index()] = None;
        let (Some(scene), Some(config)) = (&self.scene, &self.config) else {
            return;
        };
        let offsets = match mode {
            OffsetMode::Blue => match &self.mask {
                Some(mask) if mask.dim() == scene.dim() => Offsets::Blue((**mask).clone()),
                _ => return,
            },
            OffsetMode::White => Offsets::White {
                seed: derive_seed(config.seed, 1),
            },
            OffsetMode::None => Offsets::None,
        };
        match Renderer::new(
            scene,
            config.resolution,
            config.resolution,
            offsets,
            config.seed,
        ) {
            Ok(renderer) => {
                self.modes[mode.index()] = Some(Accumulation {
                    renderer,
                    total_seconds: 0.0,
                    last_pass: 0.0,
                    last_sent: None,
                    errors: Vec::new(),
                    spp: 0,
                    sent_spp: 0,
                });
            }
            Err(e) => self.error(e.to_string()),
        }
    }

    /// One pass of every accumulation that is behind the others (lock-step).
    fn pass(&mut self) {
        let max = self.config.as_ref().map_or(0, |c| c.max_spp);
        let lowest = self
            .modes
            .iter()
            .flatten()
            .map(|a| a.spp)
            .min()
            .unwrap_or(max);
        for acc in self.modes.iter_mut().flatten() {
            if acc.spp == lowest && acc.spp < max {
                let stats = acc.renderer.add_pass();
                acc.spp = stats.passes.min(u32::MAX as u64) as u32;
                acc.last_pass = stats.seconds;
                acc.total_seconds = stats.total_seconds;
                if let Some(reference) = self
                    .reference
                    .as_ref()
                    .filter(|_| measured_at(stats.passes))
                {
                    if let Ok(m) = measure(&acc.renderer.image(), reference, DEFAULT_LOWPASS_SIGMA)
                    {
                        acc.errors.push(ErrorSample {
                            spp: acc.spp,
                            seconds: acc.total_seconds,
                            rmse: m.rmse,
                            lowpass_rmse: m.lowpass_rmse,
                        });
                    }
                }
            }
        }
    }

    fn send_due(&mut self) {
        let period = Duration::from_secs_f64(1.0 / FRAME_RATE_HZ);
        for mode in OffsetMode::ALL {
            let Some(acc) = &mut self.modes[mode.index()] else {
                continue;
            };
            if acc.sent_spp == acc.spp || acc.last_sent.is_some_and(|t| t.elapsed() < period) {
                continue;
            }
            let rgb = acc.renderer.image_srgb();
            let size = [rgb.width() as usize, rgb.height() as usize];
            let frame = PreviewFrame {
                generation: self.generation,
                mode,
                spp: acc.spp,
                pass_seconds: acc.last_pass,
                total_seconds: acc.total_seconds,
                image: ColorImage::from_rgb(size, rgb.as_raw()),
                errors: acc.errors.clone(),
            };
            if self.tx.try_send(PreviewEvent::Frame(frame)).is_ok() {
                acc.errors.clear();
                acc.sent_spp = acc.spp;
                acc.last_sent = Some(Instant::now());
                (self.wake)();
            }
        }
    }
}
