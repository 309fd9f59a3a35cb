//! Frame sequences on the command line: the flags `render` and `report` share (`--frames`,
//! `--accumulate`, `--volume`), the per-frame methods by name, `render --frames` and the
//! frame bench (`bench --only frames`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};

use super::samplers::{KeyArgs, SamplerChoice};
use crate::mask::{Mask, Volume};
use crate::render::{
    check_sequence_frames, Accumulate, FrameMethod, FrameRenderer, Scene, SceneId,
};
use crate::rng::derive_seed;
use crate::sampling::{SamplerFamily, SamplerKind};

/// The flags of a frame sequence (render and report).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct FrameArgs {
    /// Render a sequence of N frames of --spp samples per pixel each (default 1 with
    /// --frames), accumulated by --accumulate, as a real-time renderer does; without it, one
    /// still image as always.
    #[arg(long)]
    pub frames: Option<usize>,
    /// Temporal filter of the frames: ema:ALPHA (α in (0, 1], the weight of the new frame),
    /// mean or none (the raw frame) [default: ema:0.1].
    #[arg(long, requires = "frames")]
    pub accumulate: Option<String>,
    /// A spatiotemporal volume (.npy of shape (T, H, W, d), d the scene's) for the `volume`
    /// method: slice t mod T at frame t.
    #[arg(long, requires = "frames")]
    pub volume: Option<PathBuf>,
}

/// A sequence's flags, checked.
pub(crate) struct FramePlan {
    /// Frames N.
    pub frames: usize,
    /// The temporal filter.
    pub accumulate: Accumulate,
    /// The volume of `--volume`, its d checked against the scene's.
    pub volume: Option<Volume>,
}

impl FrameArgs {
    /// The checked plan for a scene of dimension `dim`: N ≥ 1, the filter parsed, the volume
    /// read and of the scene's d.
    pub(crate) fn plan(&self, frames: usize, dim: usize) -> anyhow::Result<FramePlan> {
        check_sequence_frames(frames)?;
        let accumulate = match &self.accumulate {
            Some(text) => text.parse::<Accumulate>()?,
            None => Accumulate::Ema { alpha: 0.1 },
        };
        let volume = match &self.volume {
            Some(path) => {
                let v = crate::io::read_volume_npy(path)?;
                FrameMethod::Volume(v.clone())
                    .check_dim(dim)
                    .with_context(|| format!("--volume {}", path.display()))?;
                Some(v)
            }
            None => None,
        };
        Ok(FramePlan {
            frames,
            accumulate,
            volume,
        })
    }
}

/// A per-frame method as named on the command line.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum MethodChoice {
    /// iid offsets per pixel and frame.
    White,
    /// The 2-D mask unchanged every frame.
    Static,
    /// The 2-D mask shifted by the golden ratio / R2 / R_d each frame.
    Golden,
    /// The `--volume`, slice t mod T at frame t.
    Volume,
    /// A per-pixel sampler's sequence (any of the registry's), or `paper`'s passes.
    Sampler(SamplerChoice),
}

/// The names `--method` and `--methods` accept: the four offset methods, then `paper` (the
/// still renderer's shifted pattern, pass t at frame t) and every per-pixel sampler of the
/// registry.
pub(crate) fn method_names() -> String {
    let mut names = vec![
        "white",
        "static",
        "golden (or r1, r2, rd)",
        "volume",
        "paper",
    ];
    names.extend(
        SamplerKind::ALL
            .into_iter()
            .filter(|k| k.family() == SamplerFamily::PerPixel)
            .map(SamplerKind::name),
    );
    names.join(", ")
}

impl MethodChoice {
    /// Parses a method name, naming a bad one.
    pub(crate) fn parse(text: &str) -> anyhow::Result<Self> {
        Ok(match text {
            "white" => MethodChoice::White,
            "static" => MethodChoice::Static,
            "golden" | "r1" | "r2" | "rd" => MethodChoice::Golden,
            "volume" => MethodChoice::Volume,
            _ if SamplerKind::parse(text).is_some_and(|k| {
                k == SamplerKind::Blue || k.family() == SamplerFamily::PerPixel
            }) =>
            {
                MethodChoice::Sampler(SamplerChoice::parse(text))
            }
            other => bail!(
                "method = {other} is invalid: must be one of {}",
                method_names()
            ),
        })
    }

    /// The label in tables and files.
    pub(crate) fn label(&self) -> String {
        match self {
            MethodChoice::White => "white".into(),
            MethodChoice::Static => "static".into(),
            MethodChoice::Golden => "golden".into(),
            MethodChoice::Volume => "volume".into(),
            MethodChoice::Sampler(c) => c.label(),
        }
    }
}

/// What the methods are made from: the scene's d, the mask and key settings, the cache.
pub(crate) struct MethodContext<'a> {
    /// The scene's sample dimension.
    pub dim: usize,
    /// Samples per pixel over the whole sequence (frames × spp): a per-pixel sampler's table
    /// is made for it (the power of two at or above it, at most 256).
    pub total_spp: usize,
    /// Side of a generated mask or key table.
    pub tile: usize,
    /// Folder of generated masks and key tables.
    pub cache: &'a Path,
    /// The key optimiser's settings.
    pub keys: &'a KeyArgs,
    /// A mask file for `static` and `golden` (else one is generated per seed).
    pub mask: Option<&'a Mask>,
    /// The `--volume`.
    pub volume: Option<&'a Volume>,
}

impl MethodContext<'_> {
    /// The table size of a per-pixel sampler (see [`Self::total_spp`]).
    pub(crate) fn table_spp(&self) -> usize {
        self.total_spp.next_power_of_two().min(256)
    }

    /// The method `choice` names, with every random choice from `seed`. A method that needs
    /// a volume without one is refused by name.
    pub(crate) fn method(&self, choice: &MethodChoice, seed: u64) -> anyhow::Result<FrameMethod> {
        let mask = || -> anyhow::Result<Mask> {
            match self.mask {
                Some(m) => Ok(m.clone()),
                None => super::samplers::blue_mask(self.dim, self.tile, seed, self.cache),
            }
        };
        Ok(match choice {
            MethodChoice::White => FrameMethod::White {
                seed: derive_seed(seed, 0x0FF5),
            },
            MethodChoice::Static => FrameMethod::Static(mask()?),
            MethodChoice::Golden => FrameMethod::Golden(mask()?),
            MethodChoice::Volume => match self.volume {
                Some(v) => FrameMethod::Volume(v.clone()),
                None => bail!("method = volume needs a volume: pass --volume FILE.npy"),
            },
            MethodChoice::Sampler(c) => FrameMethod::Sampler(
                c.sampler(
                    self.dim,
                    self.table_spp(),
                    self.tile,
                    seed,
                    self.cache,
                    self.keys,
                )
                .with_context(|| format!("method {}", c.label()))?,
            ),
        })
    }
}

/// The 2-D mask `--mask` gives a frame sequence: none for the default (`blue` or `paper`: one
/// is generated), the file's mask for a path; any other sampler name is refused.
pub(crate) fn mask_flag(text: &str) -> anyhow::Result<Option<Mask>> {
    match SamplerChoice::parse(text) {
        SamplerChoice::Kind(SamplerKind::Blue, _) => Ok(None),
        SamplerChoice::File(path) if path.exists() => Ok(Some(crate::io::read_mask(&path)?)),
        _ => bail!(
            "--mask {text} with --frames: --mask takes a mask file for the static and golden \
             methods; name the method with --method or --methods ({})",
            method_names()
        ),
    }
}

/// The settings of `render --frames`.
pub(crate) struct RenderFrames<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Image size.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Samples per pixel per frame.
    pub spp: usize,
    /// Seed.
    pub seed: u64,
    /// The checked sequence flags.
    pub plan: FramePlan,
    /// The method.
    pub method: MethodChoice,
    /// Output PNG of the last accumulated frame.
    pub out: &'a Path,
    /// Also write every accumulated frame as `STEM-NNNN.png` beside `out`.
    pub every_frame: bool,
}

/// `render --frames N`: renders the sequence and writes the last accumulated frame (and, with
/// `every_frame`, each one).
pub(crate) fn render(job: RenderFrames, ctx: &MethodContext) -> anyhow::Result<()> {
    let method = ctx.method(&job.method, job.seed)?;
    let mut r = FrameRenderer::new(
        job.scene,
        job.width,
        job.height,
        job.spp,
        method,
        job.plan.accumulate,
        job.seed,
    )?;
    let stem = job
        .out
        .file_stem()
        .map_or("frame".into(), |s| s.to_string_lossy().into_owned());
    let mut seconds = 0.0;
    for t in 0..job.plan.frames {
        seconds += r.render_frame().seconds;
        if job.every_frame {
            let path = job.out.with_file_name(format!("{stem}-{t:04}.png"));
            r.image_srgb()
                .save(&path)
                .with_context(|| format!("writing {}", path.display()))?;
        }
    }
    r.image_srgb()
        .save(job.out)
        .with_context(|| format!("writing {}", job.out.display()))?;
    println!(
        "{}: {} ({}x{}, d = {}), {} frames of {} spp, method {}, {}, in {:.3} s ({:.2} ms a frame)",
        job.out.display(),
        job.scene.name,
        job.width,
        job.height,
        job.scene.dim(),
        job.plan.frames,
        job.spp,
        job.method.label(),
        job.plan.accumulate,
        seconds,
        1e3 * seconds / job.plan.frames as f64
    );
    Ok(())
}

/// `bench --only frames`: the time to render and accumulate one frame of the default scene at
/// 256² and 1 spp (EMA 0.1) with each kind of method, median over `repeats` runs of 32 frames.
pub(crate) fn bench(repeats: usize) -> anyhow::Result<()> {
    let scene = SceneId::SoftShadows.scene();
    let threads = rayon::current_num_threads();
    println!(
        "\n## Frames (render and EMA accumulation of one frame, soft-shadows 256×256, 1 spp, \
         {threads} threads; median of {repeats} runs of 32 frames)\n"
    );
    println!("| method | ms per frame | frames/s | target ≤ 5 ms |\n|---|---|---|---|");
    let dim = scene.dim();
    let mask = Mask::stratified(128, 128, dim, 1)?;
    let slices: Vec<Mask> = (0..8)
        .map(|t| Mask::white(128, 128, dim, 100 + t))
        .collect::<crate::Result<_>>()?;
    let methods = [
        FrameMethod::White { seed: 1 },
        FrameMethod::Golden(mask.clone()),
        FrameMethod::Volume(Volume::from_slices(&slices)?),
        FrameMethod::Sampler(crate::sampling::Sampler::Heitz2019(
            crate::sampling::Heitz2019::new(64)?,
        )),
    ];
    for method in methods {
        let label = method.label();
        let mut r = FrameRenderer::new(&scene, 256, 256, 1, method, Accumulate::ema(0.1)?, 1)?;
        r.render_frame();
        let times: Vec<f64> = (0..repeats)
            .map(|_| {
                let start = Instant::now();
                for _ in 0..32 {
                    r.render_frame();
                    std::hint::black_box(r.image());
                }
                start.elapsed().as_secs_f64() / 32.0
            })
            .collect();
        let t = super::bench::median(times);
        println!(
            "| {label} | {:.2} | {:.0} | {} |",
            1e3 * t,
            1.0 / t,
            if t <= 5e-3 { "met" } else { "not met" }
        );
    }
    Ok(())
}
