//! The preview's Frames mode on the `frames` thread: two frame sequences of the preview's
//! scene ([`crate::render::FrameRenderer`]), one per side, rendered k samples per pixel per
//! frame and accumulated by the chosen temporal filter, advanced in lock-step so that both
//! sides always show the same frame: every step renders the next frame of each, and their
//! images reach the UI together in one [`FramesRound`] with the figures (RMSE and low-pass
//! RMSE against the preview's reference, flicker) of every frame since the previous round.

use eframe::egui;
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TryRecvError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use egui::ColorImage;

use super::settings::FrameChoice;
use super::worker::Worker;
use crate::mask::{Mask, Volume};
use crate::render::{
    flicker, measure, scenes, Accumulate, FrameMethod, FrameRenderer, LinearImage,
    DEFAULT_LOWPASS_SIGMA,
};
use crate::rng::derive_seed;
use crate::sampling::{SamplerInputs, SamplerNeeds, SobolKeys};

/// Most rounds sent per second (the frames shown may skip; the figures never do).
const ROUND_RATE_HZ: f64 = 30.0;

/// What the two sequences render.
#[derive(Clone, Debug)]
pub struct FramesConfig {
    /// Scene name.
    pub scene: String,
    /// Image side.
    pub resolution: usize,
    /// Seed of every random choice.
    pub seed: u64,
    /// Samples per pixel per frame (k).
    pub spp: usize,
    /// The temporal filter.
    pub accumulate: Accumulate,
    /// Samples per pixel a per-pixel sampler's table is made for (the whole sequence's).
    pub table_spp: usize,
    /// The two sides' methods.
    pub methods: [FrameChoice; 2],
    /// The mask of the static and golden methods (the preview's).
    pub mask: Option<Arc<Mask>>,
    /// The volume of the volume method.
    pub volume: Option<Arc<Volume>>,
    /// The optimised keys (the Samplers tab's) of the optimised-keys sampler.
    pub keys: Option<Arc<SobolKeys>>,
    /// The scene's reference image (`None`: flicker only).
    pub reference: Option<Arc<LinearImage>>,
}

impl FramesConfig {
    /// Whether `other` renders the same sequences (masks, volumes and references compared by
    /// identity: a new one is a new sequence).
    pub fn same_as(&self, other: &FramesConfig) -> bool {
        fn same<T>(a: &Option<Arc<T>>, b: &Option<Arc<T>>) -> bool {
            match (a, b) {
                (Some(a), Some(b)) => Arc::ptr_eq(a, b),
                (None, None) => true,
                _ => false,
            }
        }
        self.scene == other.scene
            && self.resolution == other.resolution
            && self.seed == other.seed
            && self.spp == other.spp
            && self.accumulate == other.accumulate
            && self.table_spp == other.table_spp
            && self.methods == other.methods
            && same(&self.mask, &other.mask)
            && same(&self.volume, &other.volume)
            && same(&self.keys, &other.keys)
            && same(&self.reference, &other.reference)
    }
}

/// How the frames advance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Playback {
    /// Rendering frames (off: paused).
    pub playing: bool,
    /// Stop after this many frames (`None`: run on).
    pub stop: Option<u64>,
    /// Most frames per second (`None`: as fast as they render).
    pub fps: Option<u32>,
}

/// Commands to the frames worker.
#[derive(Debug)]
pub enum FramesCommand {
    /// Start both sequences again from frame 0.
    Configure {
        /// Tag of every following round.
        generation: u64,
        /// What to render.
        config: Box<FramesConfig>,
    },
    /// Play, pause, where to stop, how fast. A stop below the current frame starts both
    /// sequences again to stop there.
    Playback(Playback),
    /// Render one frame of both, paused or not and past the stop too.
    Step,
    /// Yield to the annealer (true while it runs): frames on one thread at the lowest CPU
    /// priority, which takes only the cycles the annealer and the window leave.
    Yield(bool),
}

/// The figures of one frame of one side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameFigures {
    /// Frames rendered so far (t + 1 after frame t).
    pub frame: u64,
    /// RMSE of the accumulated image against the reference (none without one).
    pub rmse: Option<f64>,
    /// RMSE of the error blurred by a wrapped Gaussian (none without a reference).
    pub lowpass_rmse: Option<f64>,
    /// RMS change of the accumulated image since the previous frame (none at the first).
    pub flicker: Option<f64>,
}

/// One side's image in a round.
#[derive(Clone, Debug)]
pub struct SideImage {
    /// The tonemapped accumulated image.
    pub image: ColorImage,
    /// Seconds of its last frame.
    pub frame_seconds: f64,
    /// Figures of its frames since the previous round.
    pub figures: Vec<FrameFigures>,
}

/// Both sides at the same frame.
#[derive(Clone, Debug)]
pub struct FramesRound {
    /// Tag.
    pub generation: u64,
    /// Frames rendered by each side.
    pub frame: u64,
    /// The first round since the sequences started again.
    pub restarted: bool,
    /// Each side's image (`None`: the side cannot render, see [`FramesEvent::Built`]).
    pub sides: [Option<SideImage>; 2],
}

/// Messages from the frames worker.
#[derive(Debug)]
pub enum FramesEvent {
    /// The sequences were (re)built: why a side cannot render, if it cannot.
    Built {
        /// Tag.
        generation: u64,
        /// Per side, the reason it renders nothing.
        problems: [Option<String>; 2],
    },
    /// New images.
    Round(FramesRound),
}

/// Handle of the frames thread.
pub type FramesWorker = Worker<FramesCommand, FramesEvent>;

/// Starts the `frames` thread.
pub fn spawn(wake: impl Fn() + Send + Sync + 'static) -> anyhow::Result<FramesWorker> {
    let wake = Arc::new(wake);
    let wake_exit = wake.clone();
    Worker::spawn(
        "frames",
        8,
        4,
        move |rx, tx| Frames::new(tx, wake).run(rx),
        move || wake_exit(),
    )
}

/// One side's sequence and what its meter keeps.
struct Side {
    renderer: FrameRenderer,
    previous: Option<LinearImage>,
    last_seconds: f64,
    figures: Vec<FrameFigures>,
}

struct Frames {
    tx: SyncSender<FramesEvent>,
    wake: Arc<dyn Fn() + Send + Sync>,
    generation: u64,
    config: Option<FramesConfig>,
    sides: [Option<Side>; 2],
    frame: u64,
    sent_frame: Option<u64>,
    last_sent: Option<Instant>,
    last_frame: Option<Instant>,
    playback: Playback,
    /// Yielding to the annealer: frames on this one-thread pool.
    single: Option<rayon::ThreadPool>,
    yielding: bool,
}

impl Frames {
    fn new(tx: SyncSender<FramesEvent>, wake: Arc<dyn Fn() + Send + Sync>) -> Self {
        Frames {
            tx,
            wake,
            generation: 0,
            config: None,
            sides: [None, None],
            frame: 0,
            sent_frame: None,
            last_sent: None,
            last_frame: None,
            playback: Playback {
                playing: false,
                stop: None,
                fps: None,
            },
            single: None,
            yielding: false,
        }
    }

    fn busy(&self) -> bool {
        self.playback.playing
            && self.sides.iter().any(Option::is_some)
            && self.playback.stop.is_none_or(|stop| self.frame < stop)
    }

    fn unsent(&self) -> bool {
        self.sides.iter().any(Option::is_some) && self.sent_frame != Some(self.frame)
    }

    /// How long until the next frame is due at the chosen frame rate.
    fn wait_left(&self) -> Option<Duration> {
        let fps = self.playback.fps?;
        let period = Duration::from_secs_f64(1.0 / f64::from(fps.max(1)));
        let last = self.last_frame?;
        (last + period).checked_duration_since(Instant::now())
    }

    fn run(mut self, rx: Receiver<FramesCommand>) {
        loop {
            let command = if self.busy() || self.unsent() {
                let wait = if self.busy() {
                    self.wait_left()
                } else {
                    // Finished: wait for the rate limit to let the last images out.
                    Some(Duration::from_millis(10))
                };
                match wait {
                    Some(wait) => match rx.recv_timeout(wait) {
                        Ok(c) => Some(c),
                        Err(RecvTimeoutError::Timeout) => None,
                        Err(RecvTimeoutError::Disconnected) => return,
                    },
                    None => match rx.try_recv() {
                        Ok(c) => Some(c),
                        Err(TryRecvError::Empty) => None,
                        Err(TryRecvError::Disconnected) => return,
                    },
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
            if self.busy() && self.wait_left().is_none() {
                self.render_frame();
            }
            self.send_due();
        }
    }

    fn handle(&mut self, command: FramesCommand) {
        match command {
            FramesCommand::Configure { generation, config } => {
                self.generation = generation;
                self.config = Some(*config);
                self.rebuild();
            }
            FramesCommand::Playback(playback) => {
                let restart = playback.stop.is_some_and(|stop| stop < self.frame);
                self.playback = playback;
                if restart {
                    self.rebuild();
                }
            }
            FramesCommand::Step => self.render_frame(),
            FramesCommand::Yield(yielding) => {
                self.yielding = yielding;
                if yielding && self.single.is_none() {
                    self.single = super::worker::yielding_pool("frames-render");
                }
            }
        }
    }

    /// Builds both sequences again at frame 0 and says why a side cannot render.
    fn rebuild(&mut self) {
        self.frame = 0;
        self.sent_frame = None;
        self.last_frame = None;
        self.sides = [None, None];
        let Some(config) = &self.config else { return };
        let mut problems: [Option<String>; 2] = [None, None];
        match scenes().into_iter().find(|s| s.name == config.scene) {
            None => problems = [0, 1].map(|_| Some(format!("scene = {} is unknown", config.scene))),
            Some(scene) => {
                for (i, choice) in config.methods.into_iter().enumerate() {
                    match build_side(&scene, config, choice, i) {
                        Ok(renderer) => {
                            self.sides[i] = Some(Side {
                                renderer,
                                previous: None,
                                last_seconds: 0.0,
                                figures: Vec::new(),
                            });
                        }
                        Err(why) => problems[i] = Some(why),
                    }
                }
            }
        }
        let _ = self.tx.send(FramesEvent::Built {
            generation: self.generation,
            problems,
        });
        (self.wake)();
    }

    /// The next frame of both sides (lock-step), measured; while yielding, on the one-thread
    /// pool.
    fn render_frame(&mut self) {
        match self.single.take().filter(|_| self.yielding) {
            Some(pool) => {
                pool.install(|| self.render_both());
                self.single = Some(pool);
            }
            None => self.render_both(),
        }
    }

    fn render_both(&mut self) {
        let reference = self.config.as_ref().and_then(|c| c.reference.clone());
        let mut rendered = false;
        for side in self.sides.iter_mut().flatten() {
            let stats = side.renderer.render_frame();
            side.last_seconds = stats.seconds;
            let image = side.renderer.image();
            let errors = reference
                .as_deref()
                .and_then(|r| measure(&image, r, DEFAULT_LOWPASS_SIGMA).ok());
            let change = side.previous.as_ref().and_then(|p| flicker(p, &image).ok());
            side.figures.push(FrameFigures {
                frame: stats.frame + 1,
                rmse: errors.map(|e| e.rmse),
                lowpass_rmse: errors.map(|e| e.lowpass_rmse),
                flicker: change,
            });
            side.previous = Some(image);
            rendered = true;
        }
        if rendered {
            self.frame += 1;
            self.last_frame = Some(Instant::now());
        }
    }

    /// Sends both images, at most [`ROUND_RATE_HZ`] times a second.
    fn send_due(&mut self) {
        let period = Duration::from_secs_f64(1.0 / ROUND_RATE_HZ);
        if !self.unsent() || self.last_sent.is_some_and(|t| t.elapsed() < period) {
            return;
        }
        let sides = [0, 1].map(|i| {
            self.sides[i].as_ref().map(|s| SideImage {
                image: srgb_image(&s.renderer),
                frame_seconds: s.last_seconds,
                figures: s.figures.clone(),
            })
        });
        let round = FramesRound {
            generation: self.generation,
            frame: self.frame,
            restarted: self.sent_frame.is_none(),
            sides,
        };
        if self.tx.try_send(FramesEvent::Round(round)).is_ok() {
            for side in self.sides.iter_mut().flatten() {
                side.figures.clear();
            }
            self.sent_frame = Some(self.frame);
            self.last_sent = Some(Instant::now());
            (self.wake)();
        }
    }
}

/// The sequence of `choice` for side `side`, or why it cannot render.
fn build_side(
    scene: &crate::render::Scene,
    config: &FramesConfig,
    choice: FrameChoice,
    side: usize,
) -> Result<FrameRenderer, String> {
    let dim = scene.dim();
    let mask = || match &config.mask {
        Some(m) if m.dim() == dim => Ok((**m).clone()),
        Some(m) => Err(format!(
            "needs a mask with d = {dim}; the preview's has d = {}",
            m.dim()
        )),
        None => Err(format!("needs a mask with d = {dim}: waiting for one")),
    };
    let method = match choice {
        FrameChoice::White => FrameMethod::White {
            // Each side its own stream, so that white against white compares two draws.
            seed: derive_seed(config.seed, 0x0FF5 + side as u64),
        },
        FrameChoice::Static => FrameMethod::Static(mask()?),
        FrameChoice::Golden => FrameMethod::Golden(mask()?),
        FrameChoice::Volume => match &config.volume {
            Some(v) if v.dim() == dim => FrameMethod::Volume((**v).clone()),
            Some(v) => {
                return Err(format!(
                    "needs a volume with d = {dim}; this one has d = {}",
                    v.dim()
                ))
            }
            None => {
                return Err(
                    "needs a volume: anneal one with Frames > 1 or import one (.npy or PNG \
                     slices)"
                        .to_owned(),
                )
            }
        },
        FrameChoice::Sampler(kind) => {
            let mut inputs =
                SamplerInputs::new(dim, config.table_spp, config.resolution, config.seed);
            if let SamplerNeeds::Keys { .. } = kind.needs() {
                inputs.keys = match &config.keys {
                    Some(k) if k.dim() == dim => Some((**k).clone()),
                    Some(k) => {
                        return Err(format!(
                            "needs keys with d = {dim}; the optimised ones have d = {}: \
                             optimise again on the Samplers tab",
                            k.dim()
                        ))
                    }
                    None => {
                        return Err(
                            "needs optimised keys: \"Optimise keys\" on the Samplers tab".into(),
                        )
                    }
                };
            }
            FrameMethod::Sampler(kind.build(inputs).map_err(|e| e.to_string())?)
        }
    };
    FrameRenderer::new(
        scene,
        config.resolution,
        config.resolution,
        config.spp,
        method,
        config.accumulate,
        config.seed,
    )
    .map_err(|e| e.to_string())
}

/// A sequence's accumulated image, tonemapped for the screen.
fn srgb_image(renderer: &FrameRenderer) -> ColorImage {
    let rgb = renderer.image_srgb();
    let size = [rgb.width() as usize, rgb.height() as usize];
    ColorImage::from_rgb(size, rgb.as_raw())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{reference_renderer, SceneId};
    use crate::sampling::SamplerKind;

    const SIDE: usize = 16;

    fn config(methods: [FrameChoice; 2], reference: bool) -> FramesConfig {
        let scene = SceneId::SoftShadows.scene();
        let reference = reference.then(|| {
            let mut r = reference_renderer(&scene, SIDE, SIDE, 64, 1).unwrap();
            r.add_passes(64);
            Arc::new(r.image())
        });
        FramesConfig {
            scene: scene.name.clone(),
            resolution: SIDE,
            seed: 1,
            spp: 1,
            accumulate: Accumulate::Mean,
            table_spp: 16,
            methods,
            mask: None,
            volume: None,
            keys: None,
            reference,
        }
    }

    fn start(config: FramesConfig, stop: u64) -> FramesWorker {
        let mut w = spawn(|| {}).unwrap();
        w.send(FramesCommand::Configure {
            generation: 1,
            config: Box::new(config),
        });
        w.send(FramesCommand::Playback(Playback {
            playing: true,
            stop: Some(stop),
            fps: None,
        }));
        w
    }

    /// The worker's events until a round reaches `frame` (bounded).
    fn events_until(w: &mut FramesWorker, frame: u64) -> Vec<FramesEvent> {
        let mut events = Vec::new();
        for _ in 0..2000 {
            match w.recv_timeout(Duration::from_millis(10)) {
                Some(FramesEvent::Round(r)) if r.frame == frame => {
                    events.push(FramesEvent::Round(r));
                    return events;
                }
                Some(e) => events.push(e),
                None => {}
            }
        }
        panic!("no round at frame {frame}");
    }

    #[test]
    fn both_sides_move_in_lock_step_and_every_frame_is_measured() {
        let choices = [
            FrameChoice::White,
            FrameChoice::Sampler(SamplerKind::ZSobol),
        ];
        let mut w = start(config(choices, true), 6);
        let events = events_until(&mut w, 6);
        let mut figures: [Vec<FrameFigures>; 2] = Default::default();
        for e in events {
            match e {
                FramesEvent::Built { problems, .. } => assert_eq!(problems, [None, None]),
                FramesEvent::Round(r) => {
                    for (i, side) in r.sides.into_iter().enumerate() {
                        let side = side.expect("both sides render");
                        assert_eq!(side.image.size, [SIDE, SIDE]);
                        // Each side's last figures are those of the round's frame.
                        if let Some(last) = side.figures.last() {
                            assert_eq!(last.frame, r.frame);
                        }
                        figures[i].extend(side.figures);
                    }
                }
            }
        }
        for side in &figures {
            let frames: Vec<u64> = side.iter().map(|f| f.frame).collect();
            assert_eq!(frames, (1..=6).collect::<Vec<_>>());
            assert!(side.iter().all(|f| f.rmse.is_some_and(f64::is_finite)));
            assert!(side.iter().all(|f| f.lowpass_rmse.is_some()));
            assert!(side[0].flicker.is_none());
            assert!(side[1..].iter().all(|f| f.flicker.is_some()));
        }
        // A stop below the frame reached starts both again, to stop there.
        w.send(FramesCommand::Playback(Playback {
            playing: true,
            stop: Some(2),
            fps: None,
        }));
        let events = events_until(&mut w, 2);
        assert!(events
            .iter()
            .any(|e| matches!(e, FramesEvent::Round(r) if r.restarted)));
    }

    #[test]
    fn a_side_without_its_mask_or_volume_says_why_and_the_other_renders() {
        let mut w = start(config([FrameChoice::Static, FrameChoice::White], false), 1);
        let events = events_until(&mut w, 1);
        let problems = events.iter().find_map(|e| match e {
            FramesEvent::Built { problems, .. } => Some(problems.clone()),
            _ => None,
        });
        let problems = problems.expect("built");
        assert!(problems[0]
            .as_deref()
            .unwrap()
            .contains("needs a mask with d = 2"));
        assert!(problems[1].is_none());
        let Some(FramesEvent::Round(r)) = events.last() else {
            unreachable!()
        };
        assert!(r.sides[0].is_none() && r.sides[1].is_some());
        assert!(
            r.sides[1].as_ref().unwrap().figures[0].rmse.is_none(),
            "no reference"
        );

        let c = config(
            [
                FrameChoice::Sampler(SamplerKind::Optimised),
                FrameChoice::White,
            ],
            false,
        );
        let mut w = start(c, 1);
        let events = events_until(&mut w, 1);
        assert!(events.iter().any(|e| matches!(e,
            FramesEvent::Built { problems, .. }
                if problems[0].as_deref().is_some_and(|p| p.contains("needs optimised keys")))));

        let mut c = config([FrameChoice::Volume, FrameChoice::White], false);
        c.volume = Some(Arc::new(
            Volume::from_slices(&vec![Mask::white(4, 4, 1, 1).unwrap(); 2]).unwrap(),
        ));
        let mut w = start(c, 1);
        let events = events_until(&mut w, 1);
        assert!(events.iter().any(|e| matches!(e,
            FramesEvent::Built { problems, .. }
                if problems[0].as_deref().is_some_and(|p| p.contains("volume with d = 2")))));
    }
}
