//! `bluenoise render`: one scene, one kind of offsets, N samples per pixel, a PNG.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};

use super::samplers::{KeyArgs, SamplerChoice};
use crate::render::{Renderer, Scene, SceneId};

/// Arguments of `bluenoise render`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A built-in scene (soft-shadows, depth-of-field, motion-blur, ambient-occlusion,
    /// area-light-dof) or a scene JSON file.
    #[arg(long, default_value = "soft-shadows")]
    pub scene: String,
    /// Sampler: blue or paper (the paper's pattern shifted by a mask of the scene's d,
    /// generated and cached), optimised (per-pixel Sobol keys optimised for --spp, cached),
    /// any other of the registry (white, none, progressive, sobol-white, heitz2019, zsobol,
    /// openqmc-sobol, openqmc-sobolbn, openqmc-latticebn, openqmc-pmjbn, lattice, lattice-paper),
    /// or a mask file whose
    /// d is the scene's.
    #[arg(long, visible_alias = "sampler", default_value = "blue")]
    pub mask: String,
    /// Samples per pixel (one stratified pattern of this many points); with --frames, per
    /// frame [default: 4; with --frames: 1].
    #[arg(long)]
    pub spp: Option<usize>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 512)]
    pub width: usize,
    /// Image height in pixels.
    #[arg(long, default_value_t = 512)]
    pub height: usize,
    /// Side of the generated blue mask, in pixels (it tiles the image).
    #[arg(long, default_value_t = 128)]
    pub mask_size: usize,
    /// Seed of the pattern, the white offsets and the generated mask.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Folder for generated masks and reference images.
    #[arg(long, default_value = ".bluenoise-cache")]
    pub cache: PathBuf,
    /// Output PNG (sRGB).
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite an existing output file.
    #[arg(long)]
    pub force: bool,
    /// The key optimiser's settings.
    #[command(flatten)]
    pub keys: KeyArgs,
    /// A frame sequence instead of a still image.
    #[command(flatten)]
    pub sequence: super::frames::FrameArgs,
    /// With --frames: the per-frame method (white, static, golden, volume, optimised,
    /// progressive, heitz2019, sobol-white, paper) [default: golden]. --mask then gives the
    /// static and golden methods' mask file (a blue one is generated otherwise).
    #[arg(long, requires = "frames")]
    pub method: Option<String>,
    /// With --frames: also write every accumulated frame as OUT-NNNN.png beside --out.
    #[arg(long, requires = "frames")]
    pub every_frame: bool,
}

/// A built-in scene by name, or a scene JSON file.
pub(crate) fn load_scene(text: &str) -> anyhow::Result<Scene> {
    if let Ok(id) = text.parse::<SceneId>() {
        return Ok(id.scene());
    }
    let path = Path::new(text);
    if !path.exists() {
        // Neither a name nor a file: the name error lists the valid names.
        return Err(text.parse::<SceneId>().unwrap_err().into());
    }
    let json =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(Scene::from_json(&json, &path.display().to_string())?)
}

/// Runs `bluenoise render`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let spp = args
        .spp
        .unwrap_or(if args.sequence.frames.is_some() { 1 } else { 4 });
    if spp == 0 {
        bail!("--spp 0: at least 1 sample per pixel is needed");
    }
    if args.out.exists() && !args.force {
        bail!(
            "{} exists; pass --force to overwrite it",
            args.out.display()
        );
    }
    let scene = load_scene(&args.scene)?;
    if let Some(frames) = args.sequence.frames {
        return render_frames(&args, &scene, frames, spp);
    }
    let choice = SamplerChoice::parse(&args.mask);
    let sampler = choice.sampler(
        scene.dim(),
        spp,
        args.mask_size,
        args.seed,
        &args.cache,
        &args.keys,
    )?;
    let mut renderer = Renderer::with_sampler(&scene, args.width, args.height, sampler, args.seed)?
        .with_pattern_size(spp)?;
    let stats = renderer.add_passes(spp as u64);
    let seconds = stats.map_or(0.0, |s| s.total_seconds);
    renderer
        .image_srgb()
        .save(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "{}: {} ({}x{}, d = {}, {} sampler, {} spp) in {:.3} s",
        args.out.display(),
        scene.name,
        args.width,
        args.height,
        scene.dim(),
        choice.label(),
        spp,
        seconds
    );
    Ok(())
}

/// `render --frames N`: the sequence's flags checked, then rendered by `frames::render`.
fn render_frames(args: &Args, scene: &Scene, frames: usize, spp: usize) -> anyhow::Result<()> {
    use super::frames::{mask_flag, MethodChoice, MethodContext, RenderFrames};
    let mut plan = args.sequence.plan(frames, scene.dim())?;
    let volume = plan.volume.take();
    let method = MethodChoice::parse(args.method.as_deref().unwrap_or("golden"))?;
    let mask = mask_flag(&args.mask)?;
    let ctx = MethodContext {
        dim: scene.dim(),
        total_spp: frames.saturating_mul(spp),
        tile: args.mask_size,
        cache: &args.cache,
        keys: &args.keys,
        mask: mask.as_ref(),
        volume: volume.as_ref(),
    };
    let job = RenderFrames {
        scene,
        width: args.width,
        height: args.height,
        spp,
        seed: args.seed,
        plan,
        method,
        out: &args.out,
        every_frame: args.every_frame,
    };
    super::frames::render(job, &ctx)
}
