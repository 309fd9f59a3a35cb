//! `bluenoise generate --frames T`: a spatiotemporal volume, written as one .npy of shape
//! (T, H, W, d) or as PNG slices, with its sidecar; `--from` a volume's sidecar makes it again.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::io::{check_volume_destination, write_volume, Format, VolumeSidecar};
use crate::mask::{
    generate_volume_with_progress, Combine, Filter, Method, VolumeEnergy, VolumeSpec, VolumeStart,
    VolumeStats, DEFAULT_SIGMA_TIME,
};

use super::generate::{out_format, progress_bar, Args};

/// The volume flags of `generate`.
#[derive(clap::Args, Debug, Clone)]
pub struct VolumeArgs {
    /// Make a spatiotemporal volume of this many frames (1..=256; 64 is the published sets'
    /// size): every frame a blue 2-D mask, every pixel's sequence blue in time (or adapted to
    /// --temporal). Swaps stay within a frame, so every frame keeps its stratified values.
    #[arg(long)]
    pub frames: Option<usize>,
    /// The energy: for volumes `paper` (the in-frame energy plus exp(−Δt²/σ_t² − ‖Δs‖^{d/2}/σ_s²)
    /// for each pixel's pairs over time) or `filter` (the squared response to --spatial and
    /// --temporal, Donnelly et al. 2024; a filter flag implies it) or `error` (every pixel walks
    /// a rank-1 lattice over the frames from its base value, the base mask arranged on the error
    /// of the frames at --spp each accumulated by --temporal, ema:0.1 by default); for 2-D masks
    /// `error` (the values arranged on the error of the --pattern they shift at --spp, after
    /// Belcour & Heitz 2021; the paper's energy otherwise).
    #[arg(long = "energy", value_enum)]
    pub volume_energy: Option<VolumeEnergyArg>,
    /// σ_t of the paper's energy, in frames.
    #[arg(long = "sigma-t", allow_negative_numbers = true)]
    pub sigma_t: Option<f64>,
    /// The filter energy's spatial filter: gauss:σ, box:n or binomial:n (gauss:1 by default).
    #[arg(long)]
    pub spatial: Option<String>,
    /// The filter energy's temporal filter: ema:α, gauss:σ, box:n or binomial:n (gauss:1 by
    /// default); ema:0.1 adapts the volume to an exponential moving average of α = 0.1. With
    /// --energy error, the filter the frames are accumulated with (ema:0.1 by default).
    #[arg(long)]
    pub temporal: Option<String>,
    /// How the filter energy combines the two: separate:w (w·spatial + (1 − w)·temporal,
    /// separate:0.5 by default) or product (the filter k_s(x, y)·k_t(t)).
    #[arg(long)]
    pub combine: Option<String>,
    /// How the volume's frames start: `frames` (each its own --init, the default) or `golden`
    /// (the 2-D mask of the same settings shifted by the golden ratio / R2 / R_d each frame:
    /// the golden method's offsets, which the anneal then improves for its energy).
    #[arg(long, value_enum)]
    pub start: Option<VolumeStartArg>,
}

/// `--start` values.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum VolumeStartArg {
    /// Every frame its own start.
    Frames,
    /// The golden-shifted 2-D mask.
    Golden,
}

/// `--energy` values.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum VolumeEnergyArg {
    /// The paper's energy carried to volumes.
    Paper,
    /// The filter-adapted energy.
    Filter,
    /// A 2-D mask annealed on the error of the pattern it shifts (`--pattern`, `--spp`).
    Error,
}

/// The volume `args` ask for, or `None` for a 2-D mask: from --frames and its flags, or from
/// a `--from` volume sidecar.
pub fn volume_run(args: &Args) -> anyhow::Result<Option<VolumeSpec>> {
    if let Some(from) = &args.from {
        return volume_sidecar_at(from).map(|s| s.and_then(|s| s.spec));
    }
    let v = &args.volume;
    let Some(frames) = v.frames else {
        let given = [
            (
                v.volume_energy.is_some_and(|e| e != VolumeEnergyArg::Error),
                "--energy",
            ),
            (v.sigma_t.is_some(), "--sigma-t"),
            (v.spatial.is_some(), "--spatial"),
            (v.temporal.is_some(), "--temporal"),
            (v.combine.is_some(), "--combine"),
            (v.start.is_some(), "--start"),
        ];
        if let Some((_, flag)) = given.iter().find(|(g, _)| *g) {
            anyhow::bail!("{flag} is a volume flag: it needs --frames T");
        }
        return Ok(None);
    };
    if args.swaps.is_some() || args.seconds.is_some() {
        anyhow::bail!("a volume runs its schedule to the end: use --swaps-per-pixel, not --swaps or --seconds");
    }
    let mask = args.spec()?;
    if mask.method != Method::Anneal {
        anyhow::bail!(
            "a volume is annealed: --method {} makes 2-D masks only",
            mask.method
        );
    }
    let filter_given = v.spatial.is_some() || v.temporal.is_some() || v.combine.is_some();
    let kind = match (v.volume_energy, filter_given) {
        (Some(VolumeEnergyArg::Paper), true) => {
            anyhow::bail!("--spatial, --temporal and --combine are options of --energy filter")
        }
        (Some(k), _) => k,
        (None, true) => VolumeEnergyArg::Filter,
        (None, false) => VolumeEnergyArg::Paper,
    };
    let energy = match kind {
        VolumeEnergyArg::Error => {
            // `generate_error::error_volume_run` takes these runs before this point.
            anyhow::bail!("--energy error --frames is made by the error annealer")
        }
        VolumeEnergyArg::Paper => VolumeEnergy::Paper {
            params: mask.params,
            sigma_time: v.sigma_t.unwrap_or(DEFAULT_SIGMA_TIME),
        },
        VolumeEnergyArg::Filter => {
            if v.sigma_t.is_some() {
                anyhow::bail!(
                    "--sigma-t is an option of --energy paper (the filter energy takes --temporal)"
                );
            }
            VolumeEnergy::Filter {
                spatial: Filter::parse(v.spatial.as_deref().unwrap_or("gauss:1"), false)
                    .context("--spatial")?,
                temporal: Filter::parse(v.temporal.as_deref().unwrap_or("gauss:1"), true)
                    .context("--temporal")?,
                combine: Combine::parse(v.combine.as_deref().unwrap_or("separate:0.5"))
                    .context("--combine")?,
            }
        }
    };
    let spec = VolumeSpec {
        width: mask.width,
        height: mask.height,
        frames,
        dim: mask.dim,
        energy,
        seed: mask.seed,
        init: mask.init,
        start: match v.start {
            Some(VolumeStartArg::Golden) => VolumeStart::Golden,
            Some(VolumeStartArg::Frames) | None => VolumeStart::Frames,
        },
        proposal: mask.proposal,
        value_moves: mask.value_moves,
        schedule: mask.schedule,
        tolerance: mask.tolerance,
        threads: mask.threads,
    };
    spec.validate()?;
    Ok(Some(spec))
}

/// The volume sidecar `path` names (a .json, or the sidecar of a volume's .npy or of one of its
/// slices), or `None` when it is a 2-D mask's. A volume sidecar without a spec is refused.
fn volume_sidecar_at(path: &Path) -> anyhow::Result<Option<VolumeSidecar>> {
    let json = sidecar_of(path);
    let Ok(text) = std::fs::read_to_string(&json) else {
        // Not a volume's: the 2-D path reports a missing sidecar in its own words.
        return Ok(None);
    };
    let value: serde_json::Value = match serde_json::from_str(&text) {
        Ok(v) => v,
        Err(_) => return Ok(None),
    };
    if value.get("frames").is_none() {
        return Ok(None);
    }
    let sidecar = VolumeSidecar::from_json(&text, &json)?;
    if sidecar.spec.is_none() {
        anyhow::bail!(
            "{} describes a volume that was not generated here (no spec): it cannot be made again",
            json.display()
        );
    }
    let caution = sidecar
        .check_revisions()
        .with_context(|| format!("{} cannot be made again", json.display()))?;
    if let Some(caution) = caution {
        eprintln!("note: {}: {caution}", json.display());
    }
    Ok(Some(sidecar))
}

/// The sidecar path of `path`: itself for .json; `prefix.json` for a slice `prefix_<k>.png`
/// when that exists; else the file with the extension .json.
pub(super) fn sidecar_of(path: &Path) -> PathBuf {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
    {
        return path.to_path_buf();
    }
    if let Some(stem) = path.file_stem().map(|s| s.to_string_lossy().into_owned()) {
        if let Some((prefix, k)) = stem.rsplit_once('_') {
            let candidate = path.with_file_name(format!("{prefix}.json"));
            if !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()) && candidate.exists() {
                return candidate;
            }
        }
    }
    path.with_extension("json")
}

/// The format of `--out` for a volume: .npy or PNG slices, EXR refused.
pub(super) fn volume_format(args: &Args) -> anyhow::Result<Format> {
    let format = out_format(args)?;
    if format == Format::Exr {
        anyhow::bail!(
            "{}: a volume is written as .npy or PNG slices, not EXR",
            args.out.display()
        );
    }
    Ok(format)
}

/// Makes and writes the volume `spec` describes.
pub fn run(args: &Args, spec: VolumeSpec) -> anyhow::Result<()> {
    let format = volume_format(args)?;
    check_volume_destination(&args.out, format, spec.frames, args.overwrite)
        .with_context(|| format!("writing {}", args.out.display()))?;
    let bar = progress_bar(args.quiet);
    let generated = generate_volume_with_progress(&spec, |s: &VolumeStats| {
        bar.set_position((s.progress * 1000.0) as u64);
        bar.set_message(format!("E = {:.6e}  T = {:.2e}", s.energy, s.temperature));
    })?;
    bar.finish_and_clear();
    let volume = generated.volume;
    let sidecar = VolumeSidecar::for_run(
        &volume,
        Some(spec),
        Some(generated.stats),
        Some(generated.seconds),
        "bluenoise generate",
    );
    write_volume(&args.out, &volume, format, &sidecar, args.overwrite)
        .with_context(|| format!("writing {}", args.out.display()))?;
    if !args.quiet {
        eprintln!(
            "wrote {} ({}x{}x{}, d = {}, E = {:.6e}, {:.2} s)",
            args.out.display(),
            volume.width(),
            volume.height(),
            volume.frames(),
            volume.dim(),
            generated.stats.energy,
            generated.seconds
        );
    }
    Ok(())
}
