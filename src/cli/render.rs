//! `bluenoise render`: one scene, one kind of offsets, N samples per pixel, a PNG.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};

use crate::mask::Mask;
use crate::render::{Renderer, Scene, SceneId};
use crate::rng::derive_seed;
use crate::sampling::Offsets;

/// Arguments of `bluenoise render`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A built-in scene (soft-shadows, depth-of-field, motion-blur, ambient-occlusion,
    /// area-light-dof) or a scene JSON file.
    #[arg(long, default_value = "soft-shadows")]
    pub scene: String,
    /// Offsets: blue (a mask of the scene's d, generated and cached), white, none, or a mask
    /// file whose d is the scene's.
    #[arg(long, default_value = "blue")]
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
}

/// Which offsets the user asked for.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum MaskChoice {
    /// A blue mask of the scene's d, generated (and cached).
    Blue,
    /// White offsets.
    White,
    /// No offsets.
    None,
    /// A mask file.
    File(PathBuf),
}

impl MaskChoice {
    /// Parses `blue`, `white`, `none` or a path.
    pub(crate) fn parse(text: &str) -> Self {
        match text {
            "blue" => MaskChoice::Blue,
            "white" => MaskChoice::White,
            "none" => MaskChoice::None,
            path => MaskChoice::File(PathBuf::from(path)),
        }
    }

    /// The label used in reports: `blue`, `white`, `none` or the file's stem.
    pub(crate) fn label(&self) -> String {
        match self {
            MaskChoice::Blue => "blue".into(),
            MaskChoice::White => "white".into(),
            MaskChoice::None => "none".into(),
            MaskChoice::File(p) => p
                .file_stem()
                .map_or("file".into(), |s| s.to_string_lossy().into_owned()),
        }
    }

    /// The offsets for a scene of dimension `dim`.
    pub(crate) fn offsets(
        &self,
        dim: usize,
        mask_size: usize,
        seed: u64,
        cache: &Path,
    ) -> anyhow::Result<Offsets> {
        Ok(match self {
            MaskChoice::Blue => Offsets::Blue(blue_mask(dim, mask_size, seed, cache)?),
            MaskChoice::White => Offsets::White {
                seed: derive_seed(seed, 0x0FF5),
            },
            MaskChoice::None => Offsets::None,
            MaskChoice::File(path) => Offsets::Blue(crate::io::read_mask(path)?),
        })
    }
}

/// A blue mask of dimension `dim`, generated once and cached in `cache/masks`.
fn blue_mask(dim: usize, side: usize, seed: u64, cache: &Path) -> anyhow::Result<Mask> {
    let spec = crate::render::blue_mask_spec(dim, side, seed);
    let path = crate::render::blue_mask_path(&cache.join("masks"), &spec);
    if !path.exists() {
        eprintln!(
            "generating a {side}x{side} d = {dim} blue mask (cached as {})",
            path.display()
        );
    }
    Ok(crate::render::blue_mask(&spec, Some(&cache.join("masks")))?)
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
    let scene: Scene =
        serde_json::from_str(&json).with_context(|| format!("{}: not a scene", path.display()))?;
    scene
        .validate()
        .with_context(|| format!("{}", path.display()))?;
    Ok(scene)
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
    let choice = MaskChoice::parse(&args.mask);
    let offsets = choice.offsets(scene.dim(), args.mask_size, args.seed, &args.cache)?;
    let mut renderer = Renderer::new(&scene, args.width, args.height, offsets, args.seed)?
        .with_pattern_size(args.spp)?;
    let stats = renderer.add_passes(args.spp as u64);
    let seconds = stats.map_or(0.0, |s| s.total_seconds);
    renderer
        .image_srgb()
        .save(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "{}: {} ({}x{}, d = {}, {} mask, {} spp) in {:.3} s",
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
