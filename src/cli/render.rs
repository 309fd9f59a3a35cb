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
    /// heitz2019, white, none, or a mask file whose d is the scene's.
    #[arg(long, visible_alias = "sampler", default_value = "blue")]
    pub mask: String,
    /// Samples per pixel (one stratified pattern of this many points).
    #[arg(long, default_value_t = 4)]
    pub spp: usize,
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
    if args.spp == 0 {
        bail!("--spp 0: at least 1 sample per pixel is needed");
    }
    if args.out.exists() && !args.force {
        bail!(
            "{} exists; pass --force to overwrite it",
            args.out.display()
        );
    }
    let scene = load_scene(&args.scene)?;
    let choice = SamplerChoice::parse(&args.mask);
    let sampler = choice.sampler(
        scene.dim(),
        args.spp,
        args.mask_size,
        args.seed,
        &args.cache,
        &args.keys,
    )?;
    let mut renderer = Renderer::with_sampler(&scene, args.width, args.height, sampler, args.seed)?
        .with_pattern_size(args.spp)?;
    let stats = renderer.add_passes(args.spp as u64);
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
        args.spp,
        seconds
    );
    Ok(())
}
