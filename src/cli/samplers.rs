//! The samplers the subcommands name: any of the registry's ([`SamplerKind`]: `paper`, alias
//! `blue`, `white`, `none`, `optimised`, `progressive`, `sobol-white`, `heitz2019`, `zsobol`,
//! `openqmc-sobol`, `openqmc-sobolbn`, `openqmc-latticebn`, `openqmc-pmjbn`, `lattice`,
//! `lattice-paper`), `oracle`
//! (`report` only) or a mask file; generated masks and key tables are cached.

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::generate::progress_bar;
use crate::io::arrays::{encode_u32_array, read_u32_array};
use crate::mask::Mask;
use crate::sampling::{
    ErrorMaskOptimiser, ErrorMaskSpec, KeyOptimiser, KeySpec, Offsets, Sampler, SamplerInputs,
    SamplerKind, SamplerNeeds, SobolKeys,
};

/// The key optimiser's settings on the command line (unset: [`KeySpec::default`]).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct KeyArgs {
    /// Optimised sampler: number of test integrands.
    #[arg(long)]
    pub key_integrands: Option<usize>,
    /// Optimised sampler: width of the test integrands' edges (0: hard).
    #[arg(long)]
    pub key_edge_width: Option<f64>,
    /// Optimised sampler: schedule length in swap attempts per pixel.
    #[arg(long)]
    pub key_attempts: Option<f64>,
    /// Optimised sampler: σ_i of the image kernel, pixels.
    #[arg(long)]
    pub key_sigma_i: Option<f64>,
    /// Optimised sampler: largest offset of a local swap partner.
    #[arg(long)]
    pub key_radius: Option<usize>,
    /// Optimised sampler: share of swaps with a local partner.
    #[arg(long)]
    pub key_local_fraction: Option<f64>,
    /// Optimised sampler: uphill acceptance at the schedule's start.
    #[arg(long)]
    pub key_start_acceptance: Option<f64>,
    /// Optimised sampler: end temperature over the start's.
    #[arg(long)]
    pub key_end_ratio: Option<f64>,
    /// Optimised sampler: optimise every power-of-two prefix up to the spp at once (one table
    /// blue at every spp up to its own).
    #[arg(long)]
    pub key_progressive: bool,
}

impl KeyArgs {
    /// The spec of a `tile × tile` key table for `dim` dimensions at `spp`.
    pub fn spec(&self, tile: usize, dim: usize, spp: usize, seed: u64) -> KeySpec {
        let d = KeySpec::default();
        KeySpec {
            width: tile,
            height: tile,
            dim,
            spp,
            seed,
            integrands: self.key_integrands.unwrap_or(d.integrands),
            edge_width: self.key_edge_width.unwrap_or(d.edge_width),
            attempts_per_pixel: self.key_attempts.unwrap_or(d.attempts_per_pixel),
            sigma_image: self.key_sigma_i.unwrap_or(d.sigma_image),
            local_radius: self.key_radius.unwrap_or(d.local_radius),
            local_fraction: self.key_local_fraction.unwrap_or(d.local_fraction),
            start_acceptance: self.key_start_acceptance.unwrap_or(d.start_acceptance),
            end_ratio: self.key_end_ratio.unwrap_or(d.end_ratio),
            progressive: self.key_progressive,
        }
    }
}

/// A sampler as named on the command line: a registry kind, a mask file, or the oracle.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum SamplerChoice {
    /// A sampler of the registry, with the label it is reported under (`paper` or `blue` kept
    /// as typed, the registry's name otherwise).
    Kind(SamplerKind, &'static str),
    /// Keys arranged with the scene's own errors against its reference (`render::oracle_keys`):
    /// a bound for screen-space samplers, measured by `report` only.
    Oracle,
    /// A mask file shifting the paper's pattern.
    File(PathBuf),
}

impl SamplerChoice {
    /// Parses a registry name, `oracle`, or a path.
    pub(crate) fn parse(text: &str) -> Self {
        match (text, SamplerKind::parse(text)) {
            ("blue", Some(kind)) => SamplerChoice::Kind(kind, "blue"),
            (_, Some(kind)) => SamplerChoice::Kind(kind, kind.name()),
            ("oracle", None) => SamplerChoice::Oracle,
            (path, None) => SamplerChoice::File(PathBuf::from(path)),
        }
    }

    /// The registry kind, if it is one.
    pub(crate) fn kind(&self) -> Option<SamplerKind> {
        match self {
            SamplerChoice::Kind(kind, _) => Some(*kind),
            _ => None,
        }
    }

    /// The label used in reports and messages.
    pub(crate) fn label(&self) -> String {
        match self {
            SamplerChoice::Kind(_, label) => (*label).into(),
            SamplerChoice::Oracle => "oracle".into(),
            SamplerChoice::File(p) => p
                .file_stem()
                .map_or("file".into(), |s| s.to_string_lossy().into_owned()),
        }
    }

    /// Whether the sampler depends on the spp (a table per spp).
    pub(crate) fn per_spp(&self) -> bool {
        match self {
            SamplerChoice::Kind(kind, _) => kind.per_spp(),
            SamplerChoice::Oracle => true,
            SamplerChoice::File(_) => false,
        }
    }

    /// The sampler for `dim` dimensions at `spp` samples per pixel, with a `tile`-sided mask
    /// or key table; generated ones are cached under `cache`. For a sampler that serves every
    /// spp (not [`SamplerChoice::per_spp`]) pass the largest spp it will render. The registry
    /// checks the dimensions and spp (the renderer checks the dimensions again only for a
    /// mask file).
    pub(crate) fn sampler(
        &self,
        dim: usize,
        spp: usize,
        tile: usize,
        seed: u64,
        cache: &Path,
        keys: &KeyArgs,
    ) -> anyhow::Result<Sampler> {
        let kind = match self {
            SamplerChoice::Kind(kind, _) => *kind,
            SamplerChoice::Oracle => anyhow::bail!(
                "the oracle arranges keys with a scene's reference image: only `report` measures it"
            ),
            SamplerChoice::File(path) => {
                return Ok(Sampler::Shifted(Offsets::Blue(crate::io::read_mask(path)?)))
            }
        };
        kind.check(dim, spp)?;
        let mut inputs = SamplerInputs::new(dim, spp, tile, seed);
        match kind.needs() {
            SamplerNeeds::Nothing => {}
            SamplerNeeds::Mask => inputs.mask = Some(blue_mask(dim, tile, seed, cache)?),
            SamplerNeeds::Keys { progressive } => {
                let spec = KeySpec {
                    progressive: progressive || keys.key_progressive,
                    ..keys.spec(tile, dim, spp, seed)
                };
                inputs.keys = Some(optimised_keys(&spec, Some(&cache.join("keys")), false)?);
            }
            SamplerNeeds::ErrorMask { pattern } => {
                let spec = error_mask_spec(pattern, dim, spp, tile, seed, keys);
                inputs.mask = Some(error_mask(&spec, Some(&cache.join("error-masks")), false)?);
            }
        }
        Ok(kind.build(inputs)?)
    }
}

/// The registry's names, for help and error messages: `paper, white, none, ...`.
pub(crate) fn sampler_names() -> String {
    SamplerKind::ALL.map(SamplerKind::name).join(", ")
}

/// A blue mask of dimension `dim`, generated once and cached in `cache/masks`.
pub(crate) fn blue_mask(dim: usize, side: usize, seed: u64, cache: &Path) -> anyhow::Result<Mask> {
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

/// FNV-1a of `bytes`: a stable cache key.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Where the keys of `spec` are cached in `dir`.
fn keys_path(dir: &Path, spec: &KeySpec) -> PathBuf {
    // Plain parameters always serialise.
    let json = serde_json::to_string(spec).expect("a key spec serialises");
    let json = format!("{json} v{}", crate::sampling::KEY_OPTIMISER_VERSION);
    dir.join(format!(
        "keys-{}x{}-d{}-spp{}-{:016x}.npy",
        spec.width,
        spec.height,
        spec.dim,
        spec.spp,
        fnv1a(json.as_bytes())
    ))
}

/// The spec of the `tile × tile` mask annealed on the error of `pattern` at `spp` in `dim`
/// dimensions, with the key optimiser's settings `keys` (integrands, σ_i, schedule).
pub(crate) fn error_mask_spec(
    pattern: crate::sampling::PatternKind,
    dim: usize,
    spp: usize,
    tile: usize,
    seed: u64,
    keys: &KeyArgs,
) -> ErrorMaskSpec {
    ErrorMaskSpec::new(pattern, spp, keys.spec(tile, dim, spp, seed))
}

/// Where the mask of `spec` is cached in `dir`.
fn error_mask_path(dir: &Path, spec: &ErrorMaskSpec) -> PathBuf {
    // Plain parameters always serialise.
    let json = serde_json::to_string(spec).expect("an error-mask spec serialises");
    let json = format!("{json} v{}", crate::sampling::ERROR_MASK_VERSION);
    let a = &spec.anneal;
    dir.join(format!(
        "{}-{}x{}-d{}-n{}-{:016x}.npy",
        spec.pattern.name(),
        a.width,
        a.height,
        a.dim,
        a.spp,
        fnv1a(json.as_bytes())
    ))
}

/// The mask of `spec` annealed on its pattern's error: read from `cache` when it holds it,
/// otherwise annealed (with a progress bar on a terminal unless `quiet`) and stored there.
pub(crate) fn error_mask(
    spec: &ErrorMaskSpec,
    cache: Option<&Path>,
    quiet: bool,
) -> anyhow::Result<Mask> {
    spec.validate()?;
    let a = &spec.anneal;
    let path = cache.map(|dir| error_mask_path(dir, spec));
    if let Some(path) = &path {
        if let Ok(mask) = crate::io::read_npy(path) {
            if (mask.width(), mask.height(), mask.dim()) == (a.width, a.height, a.dim) {
                return Ok(mask);
            }
        }
        if !quiet {
            eprintln!(
                "annealing a {}x{} d = {} mask on the error of a {}-point {} (cached as {})",
                a.width,
                a.height,
                a.dim,
                a.spp,
                spec.pattern.name(),
                path.display()
            );
        }
    }
    let (mask, _) = anneal_error_mask(spec, quiet)?;
    if let (Some(dir), Some(path)) = (cache, &path) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        crate::io::write_npy(path, &mask, true)?;
    }
    Ok(mask)
}

/// Anneals the mask of `spec` with a progress bar (unless `quiet`); returns it with the
/// optimiser's last stats.
pub(crate) fn anneal_error_mask(
    spec: &ErrorMaskSpec,
    quiet: bool,
) -> anyhow::Result<(Mask, crate::sampling::KeyStats)> {
    let mut opt = ErrorMaskOptimiser::new(spec)?;
    let pixels = spec.anneal.width * spec.anneal.height;
    let stats = run_schedule(pixels, quiet, "annealed on error", |n| {
        (opt.step(n), opt.finished())
    });
    Ok((opt.mask(), stats))
}

/// The volume `spec` describes, annealed on the filtered frames' error (progress bar and closing
/// line as for the masks), with the last stats and the time lattice's generator.
pub(crate) fn anneal_error_volume(
    spec: &crate::sampling::ErrorVolumeSpec,
    quiet: bool,
) -> anyhow::Result<(crate::mask::Volume, crate::sampling::KeyStats, Vec<usize>)> {
    let mut opt = crate::sampling::ErrorVolumeOptimiser::new(spec)?;
    let pixels = spec.anneal.width * spec.anneal.height;
    let stats = run_schedule(
        pixels,
        quiet,
        "annealed on the filtered frames' error",
        |n| (opt.step(n), opt.finished()),
    );
    Ok((opt.volume(), stats, opt.generator().to_vec()))
}

/// Steps an error-driven optimiser (`step(budget)` returns its stats and whether its schedule
/// has ended) to the end in chunks of 4 attempts per pixel, with a progress bar on a terminal,
/// and unless `quiet` says `done` with the final E/E_random and time; returns the last stats.
fn run_schedule(
    pixels: usize,
    quiet: bool,
    done: &str,
    mut step: impl FnMut(u64) -> (crate::sampling::KeyStats, bool),
) -> crate::sampling::KeyStats {
    let bar = progress_bar(quiet);
    let (mut stats, mut finished) = step(0);
    while !finished {
        (stats, finished) = step(pixels as u64 * 4);
        bar.set_position((stats.progress * 1000.0) as u64);
        bar.set_message(format!(
            "E/E_random = {:.4}  acceptance {:.3}",
            stats.energy_ratio, stats.acceptance
        ));
    }
    bar.finish_and_clear();
    if !quiet {
        eprintln!(
            "{done}: E/E_random {:.4}, {:.2} s",
            stats.energy_ratio, stats.seconds
        );
    }
    stats
}

/// The optimised keys of `spec`: read from `cache` when it holds them, otherwise optimised
/// (with a progress bar on a terminal unless `quiet`) and stored there.
pub(crate) fn optimised_keys(
    spec: &KeySpec,
    cache: Option<&Path>,
    quiet: bool,
) -> anyhow::Result<SobolKeys> {
    spec.validate()?;
    let path = cache.map(|dir| keys_path(dir, spec));
    if let Some(path) = &path {
        if let Ok((shape, keys)) = read_u32_array(path) {
            if shape == [spec.height, spec.width] {
                let table = SobolKeys::new(spec.width, spec.height, spec.dim, spec.spp, spec.seed)?;
                if let Ok(table) = table.with_keys(keys) {
                    return Ok(table);
                }
            }
        }
        if !quiet {
            eprintln!(
                "optimising {}x{} keys for d = {} at {} spp (cached as {})",
                spec.width,
                spec.height,
                spec.dim,
                spec.spp,
                path.display()
            );
        }
    }
    let mut opt = KeyOptimiser::new(spec)?;
    run_schedule(spec.width * spec.height, quiet, "optimised", |n| {
        (opt.step(n), opt.finished())
    });
    let keys = opt.keys();
    if let (Some(dir), Some(path)) = (cache, &path) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let bytes = encode_u32_array(&[spec.height, spec.width], keys.keys());
        crate::io::write_atomic(path, &bytes, true)?;
    }
    Ok(keys)
}
