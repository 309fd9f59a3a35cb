//! `bluenoise generate --energy error`: a mask whose values are arranged on the error of the
//! pattern they shift ([`crate::sampling::ErrorMaskOptimiser`], after Belcour & Heitz 2021),
//! written with its sidecar; `--from` such a sidecar makes it again bit for bit.

use std::path::Path;

use anyhow::Context;

use crate::io::{
    check_mask_destination, check_volume_destination, write_mask, write_volume, Sidecar,
    VolumeSidecar,
};
use crate::mask::Filter;
use crate::sampling::{
    volume_stats, ErrorMaskSpec, ErrorVolumeSpec, KeySpec, PatternKind, ERROR_MASK_VERSION,
    ERROR_VOLUME_VERSION,
};
use crate::spectrum::SpectrumAnalyzer;

use super::generate::{out_format, Args};

/// The sidecar's `method` of an error-annealed mask.
pub const ERROR_METHOD: &str = "error-anneal";

/// The flags of `generate --energy error`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct ErrorArgs {
    /// --energy error: the pattern the mask shifts: lattice (a rank-1 lattice, the default),
    /// sobol (the first N points of an Owen-scrambled Sobol sequence) or grid (the paper's
    /// jittered grid).
    #[arg(long)]
    pub pattern: Option<String>,
    /// --energy error: the pattern's size N, the spp the mask is made for [default: 16]; with
    /// --frames, the samples per pixel per frame (1..=16) [default: 1].
    #[arg(long)]
    pub spp: Option<usize>,
    /// --energy error: spread every power-of-two prefix of the pattern (and N) at once, so the
    /// mask serves every such spp.
    #[arg(long)]
    pub progressive: bool,
    /// --energy error: the width of the test integrands' edges, as a ramp (0: hard edges)
    /// [default: 0.3].
    #[arg(long)]
    pub edge_width: Option<f64>,
    /// --energy error: the number of test integrands [default: 64; 256 for a volume].
    #[arg(long)]
    pub integrands: Option<usize>,
}

/// The error-annealed mask `args` ask for, or `None` for another kind of run: from
/// `--energy error` and its flags, or from a `--from` sidecar of such a mask.
pub fn error_run(args: &Args) -> anyhow::Result<Option<ErrorMaskSpec>> {
    if let Some(from) = &args.from {
        return spec_from(from);
    }
    let e = &args.error;
    let wanted = args.volume.volume_energy == Some(super::generate_volume::VolumeEnergyArg::Error);
    if !wanted {
        let given = [
            (e.pattern.is_some(), "--pattern"),
            (e.spp.is_some(), "--spp"),
            (e.progressive, "--progressive"),
            (e.integrands.is_some(), "--integrands"),
            (e.edge_width.is_some(), "--edge-width"),
        ];
        if let Some((_, flag)) = given.iter().find(|(g, _)| *g) {
            anyhow::bail!("{flag} is an option of --energy error");
        }
        return Ok(None);
    }
    if args.swaps.is_some() || args.seconds.is_some() {
        anyhow::bail!(
            "an error-annealed mask runs its schedule to the end: use --swaps-per-pixel, not --swaps or --seconds"
        );
    }
    refuse_paper_flags(args)?;
    let pattern = match e.pattern.as_deref() {
        None => PatternKind::Lattice,
        Some(name) => PatternKind::parse(name).with_context(|| {
            format!("--pattern {name} is not a pattern: lattice, sobol or grid")
        })?,
    };
    let spec = ErrorMaskSpec::new(pattern, e.spp.unwrap_or(16), anneal_settings(args));
    spec.validate()?;
    Ok(Some(spec))
}

/// Refuses the paper annealer's flags that an error-annealed run cannot honour: another
/// --method or --init (it starts from the stratified values and anneals them).
fn refuse_paper_flags(args: &Args) -> anyhow::Result<()> {
    use super::generate::{InitArg, MethodArg};
    if args.method != MethodArg::Anneal {
        anyhow::bail!(
            "--method is not an option of --energy error: its values are annealed on the error"
        );
    }
    if args.init != InitArg::Stratified {
        anyhow::bail!(
            "--init is not an option of --energy error: it starts from the stratified values"
        );
    }
    Ok(())
}

/// The error annealer's settings the flags give (its `spp` is set by the caller).
fn anneal_settings(args: &Args) -> KeySpec {
    let d = KeySpec::default();
    KeySpec {
        width: args.width.unwrap_or(args.size),
        height: args.height.unwrap_or(args.size),
        dim: args.dim,
        seed: args.seed,
        sigma_image: args.energy.sigma_i,
        integrands: args.error.integrands.unwrap_or(d.integrands),
        edge_width: args.error.edge_width.unwrap_or(d.edge_width),
        attempts_per_pixel: args.swaps_per_pixel.unwrap_or(d.attempts_per_pixel),
        progressive: args.error.progressive,
        ..d
    }
}

/// The error-annealed volume `args` ask for (`--energy error --frames T`), or `None` for another
/// kind of run: from the flags, or from a `--from` sidecar of such a volume.
pub fn error_volume_run(args: &Args) -> anyhow::Result<Option<ErrorVolumeSpec>> {
    if let Some(from) = &args.from {
        return volume_spec_from(from);
    }
    let v = &args.volume;
    let Some(frames) = v.frames else {
        return Ok(None);
    };
    if v.volume_energy != Some(super::generate_volume::VolumeEnergyArg::Error) {
        return Ok(None);
    }
    let refused = [
        (
            args.error.pattern.is_some(),
            "--pattern",
            "the frames' pattern is the time lattice",
        ),
        (
            args.error.progressive,
            "--progressive",
            "a volume is made for its --spp per frame",
        ),
        (
            v.spatial.is_some(),
            "--spatial",
            "the spatial filter is σ_i's Gaussian",
        ),
        (
            v.combine.is_some(),
            "--combine",
            "there is one error energy",
        ),
        (
            v.sigma_t.is_some(),
            "--sigma-t",
            "σ_t belongs to --energy paper",
        ),
        (
            v.start.is_some(),
            "--start",
            "the base mask starts stratified",
        ),
    ];
    if let Some((_, flag, why)) = refused.iter().find(|(g, _, _)| *g) {
        anyhow::bail!("{flag} is not an option of --energy error --frames: {why}");
    }
    if args.swaps.is_some() || args.seconds.is_some() {
        anyhow::bail!(
            "an error-annealed volume runs its schedule to the end: use --swaps-per-pixel, not --swaps or --seconds"
        );
    }
    refuse_paper_flags(args)?;
    let temporal =
        Filter::parse(v.temporal.as_deref().unwrap_or("ema:0.1"), true).context("--temporal")?;
    let anneal = KeySpec {
        spp: args.error.spp.unwrap_or(1),
        integrands: args
            .error
            .integrands
            .unwrap_or(crate::sampling::DEFAULT_VOLUME_INTEGRANDS),
        ..anneal_settings(args)
    };
    let spec = ErrorVolumeSpec {
        frames,
        temporal,
        anneal,
    };
    spec.validate()?;
    Ok(Some(spec))
}

/// The spec a volume sidecar at `path` (or beside the volume or slice `path`) records, when it
/// is an error-annealed volume's; `None` for other files.
fn volume_spec_from(path: &Path) -> anyhow::Result<Option<ErrorVolumeSpec>> {
    let json = super::generate_volume::sidecar_of(path);
    let Ok(text) = std::fs::read_to_string(&json) else {
        return Ok(None);
    };
    let Ok(sidecar) = VolumeSidecar::from_json(&text, &json) else {
        return Ok(None);
    };
    let Some(spec) = sidecar.error_volume else {
        return Ok(None);
    };
    if sidecar.error_volume_version != Some(ERROR_VOLUME_VERSION) {
        anyhow::bail!(
            "{} was made by version {} of the volume error annealer and this build makes \
             version {ERROR_VOLUME_VERSION}: it cannot be made again bit for bit",
            json.display(),
            sidecar
                .error_volume_version
                .map_or("?".to_string(), |v| v.to_string())
        );
    }
    spec.validate()
        .with_context(|| format!("{} cannot be made again", json.display()))?;
    Ok(Some(spec))
}

/// Runs `bluenoise generate --energy error --frames T` (or `--from` such a volume's sidecar).
pub fn run_volume(args: &Args, spec: ErrorVolumeSpec) -> anyhow::Result<()> {
    let format = super::generate_volume::volume_format(args)?;
    check_volume_destination(&args.out, format, spec.frames, args.overwrite)
        .with_context(|| format!("writing {}", args.out.display()))?;
    let (volume, stats, z) = super::samplers::anneal_error_volume(&spec, args.quiet)?;
    let mut sidecar = VolumeSidecar::for_run(
        &volume,
        None,
        Some(volume_stats(&stats, true)),
        Some(stats.seconds),
        "bluenoise generate",
    );
    sidecar.error_volume = Some(spec.clone());
    sidecar.error_volume_version = Some(ERROR_VOLUME_VERSION);
    write_volume(&args.out, &volume, format, &sidecar, args.overwrite)
        .with_context(|| format!("writing {}", args.out.display()))?;
    if !args.quiet {
        eprintln!(
            "wrote {} ({}x{}x{}, d = {}, time lattice z = {z:?}, on the error of {} spp per frame under {}: E/E_random {:.4}, {:.2} s)",
            args.out.display(),
            volume.width(),
            volume.height(),
            volume.frames(),
            volume.dim(),
            spec.anneal.spp,
            spec.temporal,
            stats.energy_ratio,
            stats.seconds
        );
    }
    Ok(())
}

/// The spec a sidecar at `path` (or beside the mask `path`) records, when it is an
/// error-annealed mask's; `None` for other sidecars (or none: the 2-D path says so).
fn spec_from(path: &Path) -> anyhow::Result<Option<ErrorMaskSpec>> {
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let json = if is_json {
        path.to_path_buf()
    } else {
        crate::io::sidecar_path(path)
    };
    let Ok(text) = std::fs::read_to_string(&json) else {
        return Ok(None);
    };
    let Ok(sidecar) = Sidecar::from_json(&text, &json) else {
        return Ok(None);
    };
    if sidecar.method.as_deref() != Some(ERROR_METHOD) {
        return Ok(None);
    }
    let version = sidecar
        .extra
        .get("error_mask_version")
        .and_then(|v| v.as_u64());
    if version != Some(ERROR_MASK_VERSION as u64) {
        anyhow::bail!(
            "{} was made by version {} of the error annealer and this build makes version \
             {ERROR_MASK_VERSION}: it cannot be made again bit for bit",
            json.display(),
            version.map_or("?".to_string(), |v| v.to_string())
        );
    }
    let spec = sidecar
        .extra
        .get("error_mask")
        .context("no error_mask field")
        .and_then(|v| {
            serde_json::from_value::<ErrorMaskSpec>(v.clone()).context("error_mask does not parse")
        })
        .with_context(|| format!("{} cannot be made again", json.display()))?;
    spec.validate()?;
    Ok(Some(spec))
}

/// Runs `bluenoise generate --energy error` (or `--from` such a mask's sidecar).
pub fn run(args: &Args, spec: ErrorMaskSpec) -> anyhow::Result<()> {
    let format = out_format(args)?;
    check_mask_destination(&args.out, args.overwrite)
        .with_context(|| format!("writing {}", args.out.display()))?;
    let (mask, stats) = super::samplers::anneal_error_mask(&spec, args.quiet)?;
    let spectra = SpectrumAnalyzer::new().analyze(&mask);
    let mut sidecar = Sidecar::for_mask(&mask);
    sidecar.method = Some(ERROR_METHOD.into());
    sidecar.seed = Some(spec.anneal.seed);
    sidecar.swaps = Some(stats.attempts);
    sidecar.swaps_accepted = Some(stats.accepted);
    sidecar.seconds = Some(stats.seconds);
    sidecar.low_frequency_power = spectra.low_frequency_powers();
    let extra = &mut sidecar.extra;
    extra.insert("error_mask".into(), serde_json::to_value(&spec)?);
    extra.insert("error_mask_version".into(), ERROR_MASK_VERSION.into());
    if stats.energy.is_finite() && stats.energy_ratio.is_finite() {
        extra.insert("error_energy".into(), stats.energy.into());
        extra.insert("error_energy_ratio".into(), stats.energy_ratio.into());
    }
    extra.insert("tool".into(), "bluenoise generate".into());
    write_mask(&args.out, &mask, format, &sidecar, args.overwrite)
        .with_context(|| format!("writing {}", args.out.display()))?;
    if !args.quiet {
        eprintln!(
            "wrote {} ({}x{}, d = {}, on the error of a {}-point {}: E/E_random {:.4}, {:.2} s)",
            args.out.display(),
            mask.width(),
            mask.height(),
            mask.dim(),
            spec.anneal.spp,
            spec.pattern.name(),
            stats.energy_ratio,
            stats.seconds
        );
    }
    Ok(())
}
