//! `bluenoise generate --energy error`: a mask whose values are arranged on the error of the
//! pattern they shift ([`crate::sampling::ErrorMaskOptimiser`], after Belcour & Heitz 2021),
//! written with its sidecar; `--from` such a sidecar makes it again bit for bit.

use std::path::Path;

use anyhow::Context;

use crate::io::{write_mask, Sidecar};
use crate::sampling::{ErrorMaskSpec, KeySpec, PatternKind, ERROR_MASK_VERSION};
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
    /// --energy error: the pattern's size N, the spp the mask is made for [default: 16].
    #[arg(long)]
    pub spp: Option<usize>,
    /// --energy error: spread every power-of-two prefix of the pattern (and N) at once, so the
    /// mask serves every such spp.
    #[arg(long)]
    pub progressive: bool,
    /// --energy error: the number of test integrands T [default: 64].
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
        ];
        if let Some((_, flag)) = given.iter().find(|(g, _)| *g) {
            anyhow::bail!("{flag} is an option of --energy error");
        }
        return Ok(None);
    }
    if args.volume.frames.is_some() {
        anyhow::bail!(
            "--energy error makes 2-D masks: drop --frames (volumes take paper or filter)"
        );
    }
    if args.swaps.is_some() || args.seconds.is_some() {
        anyhow::bail!(
            "an error-annealed mask runs its schedule to the end: use --swaps-per-pixel, not --swaps or --seconds"
        );
    }
    let pattern = match e.pattern.as_deref() {
        None => PatternKind::Lattice,
        Some(name) => PatternKind::parse(name).with_context(|| {
            format!("--pattern {name} is not a pattern: lattice, sobol or grid")
        })?,
    };
    let d = KeySpec::default();
    let anneal = KeySpec {
        width: args.width.unwrap_or(args.size),
        height: args.height.unwrap_or(args.size),
        dim: args.dim,
        seed: args.seed,
        sigma_image: args.energy.sigma_i,
        integrands: e.integrands.unwrap_or(d.integrands),
        attempts_per_pixel: args.swaps_per_pixel.unwrap_or(d.attempts_per_pixel),
        progressive: e.progressive,
        ..d
    };
    let spec = ErrorMaskSpec::new(pattern, e.spp.unwrap_or(16), anneal);
    spec.validate()?;
    Ok(Some(spec))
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
