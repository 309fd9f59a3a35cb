//! `bluenoise samples`: the exact per-pixel sample values a sampler gives the renderer, as a
//! float32 .npy of shape (H, W, N, dims) in [0, 1) with a JSON sidecar, for use in other
//! renderers.

use std::path::PathBuf;

use anyhow::{bail, Context};

use super::samplers::{error_mask_spec, optimised_keys, sampler_names, KeyArgs, SamplerChoice};
use crate::io::arrays::encode_f32_array;
use crate::sampling::{PixelSamples, SamplerInputs, SamplerNeeds};

/// Arguments of `bluenoise samples`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Any sampler of the registry: paper (the paper's pattern shifted by a blue mask), white
    /// or none (iid or no offsets of that pattern), optimised (per-pixel Sobol keys optimised
    /// for the spp), progressive (keys optimised for every power-of-two prefix up to the spp),
    /// sobol-white (keys in random order), heitz2019 (Heitz et al. 2019's table), zsobol
    /// (Ahmed & Wonka 2020, pbrt-v4's default), openqmc-sobol, openqmc-sobolbn,
    /// openqmc-latticebn or openqmc-pmjbn (OpenQMC's), lattice (a rank-1 lattice of --spp
    /// points shifted by a mask annealed on its error) or lattice-paper (the lattice shifted by
    /// the paper's mask).
    #[arg(long, default_value = "optimised")]
    pub sampler: String,
    /// Side of the tile in pixels (heitz2019: 128 only).
    #[arg(long, default_value_t = 128)]
    pub size: usize,
    /// Dimensions per sample (heitz2019: at most 8).
    #[arg(long, default_value_t = 2)]
    pub dims: usize,
    /// Samples per pixel N written (heitz2019: a power of two up to 256).
    #[arg(long)]
    pub spp: usize,
    /// optimised: the spp the keys are optimised for (default: --spp).
    #[arg(long)]
    pub optimise_for: Option<usize>,
    /// Seed of the mask, the keys or the white offsets, and of the pattern.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output .npy file; a sidecar .json is written beside it.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace existing files.
    #[arg(long)]
    pub overwrite: bool,
    /// No progress bar or summary.
    #[arg(long)]
    pub quiet: bool,
    /// Folder for generated masks.
    #[arg(long, default_value = ".bluenoise-cache")]
    pub cache: PathBuf,
    /// The key optimiser's settings.
    #[command(flatten)]
    pub keys: KeyArgs,
}

/// Largest number of values written (4 GiB of float32 would not be a useful table).
const MAX_VALUES: usize = 1 << 28;

/// Runs `bluenoise samples`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let choice = SamplerChoice::parse(&args.sampler);
    let Some(kind) = choice.kind() else {
        bail!(
            "--sampler {}: must be one of {}",
            args.sampler,
            sampler_names()
        );
    };
    if args.spp == 0 {
        bail!("--spp 0: at least 1 sample per pixel is needed");
    }
    let values = args
        .size
        .saturating_mul(args.size)
        .saturating_mul(args.spp)
        .saturating_mul(args.dims);
    if values > MAX_VALUES {
        bail!(
            "--size {} --spp {} --dims {}: {values} values is more than the {MAX_VALUES} this \
             command writes",
            args.size,
            args.spp,
            args.dims
        );
    }
    if args.out.extension().and_then(|e| e.to_str()) != Some("npy") {
        bail!("--out {}: must end in .npy", args.out.display());
    }
    let sidecar_path = args.out.with_extension("json");
    for path in [&args.out, &sidecar_path] {
        if path.exists() && !args.overwrite {
            bail!("{} exists; pass --overwrite to replace it", path.display());
        }
    }
    let start = std::time::Instant::now();
    let mut details = serde_json::Map::new();
    if let Some(tile) = kind.fixed_tile().filter(|&t| t != args.size) {
        bail!(
            "--size {}: {}'s table is {tile}x{tile}",
            args.size,
            kind.name()
        );
    }
    let sampler = match kind.needs() {
        SamplerNeeds::Keys { progressive } => {
            let spp = args.optimise_for.unwrap_or(args.spp);
            kind.check(args.dims, spp)?;
            let mut spec = args.keys.spec(args.size, args.dims, spp, args.seed);
            spec.progressive |= progressive;
            let keys = optimised_keys(&spec, None, args.quiet)?;
            details.insert("key_spec".into(), serde_json::to_value(&spec)?);
            kind.build(SamplerInputs {
                keys: Some(keys),
                ..SamplerInputs::new(args.dims, spp, args.size, args.seed)
            })?
        }
        _ => {
            if args.optimise_for.is_some() {
                bail!("--optimise-for applies to --sampler optimised or progressive only");
            }
            choice.sampler(
                args.dims,
                args.spp,
                args.size,
                args.seed,
                &args.cache,
                &args.keys,
            )?
        }
    };
    if let SamplerNeeds::ErrorMask { pattern } = kind.needs() {
        let spec = error_mask_spec(
            pattern, args.dims, args.spp, args.size, args.seed, &args.keys,
        );
        details.insert("error_mask".into(), serde_json::to_value(&spec)?);
    }
    let mut samples = PixelSamples::new(
        sampler, args.size, args.size, args.dims, args.spp, args.seed,
    )?;
    let table = samples.table(args.spp);
    if let Some(v) = table.iter().find(|v| !(0.0..1.0).contains(*v)) {
        bail!("internal error: a sample value {v} is outside [0, 1)");
    }
    let bytes = encode_f32_array(&[args.size, args.size, args.spp, args.dims], &table);
    crate::io::write_atomic(&args.out, &bytes, args.overwrite)
        .with_context(|| format!("writing {}", args.out.display()))?;
    let mut sidecar = serde_json::json!({
        "sampler": choice.label(),
        "shape": [args.size, args.size, args.spp, args.dims],
        "layout": "samples[y][x][k][d]: sample k of pixel (x, y), dimension d, in [0, 1); the \
                   tile wraps over larger images",
        "dims": args.dims,
        "spp": args.spp,
        "seed": args.seed,
        "seconds": start.elapsed().as_secs_f64(),
        "generator": format!("bluenoise {}", env!("CARGO_PKG_VERSION")),
    });
    if let serde_json::Value::Object(map) = &mut sidecar {
        map.extend(details);
    }
    let text = serde_json::to_string_pretty(&sidecar)?;
    crate::io::write_atomic(&sidecar_path, text.as_bytes(), args.overwrite)
        .with_context(|| format!("writing {}", sidecar_path.display()))?;
    if !args.quiet {
        eprintln!(
            "wrote {} ({} sampler, {}x{}, {} spp, {} dims, {:.2} s)",
            args.out.display(),
            choice.label(),
            args.size,
            args.size,
            args.spp,
            args.dims,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
