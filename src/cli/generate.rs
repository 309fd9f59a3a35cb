//! `bluenoise generate`: make a mask and write it with its JSON sidecar.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::io::{check_mask_destination, read_sidecar, write_mask, Format, RunRecord, Sidecar};
use crate::mask::{
    generate_with_progress, Budget, GenerateSpec, Init, Method, Proposal, Schedule, StepStats,
    ValueMoves, DEFAULT_LOCAL_RADIUS,
};

/// The flags that describe a run, refused beside `--from` (the sidecar describes the run).
const RUN_FLAGS: [&str; 29] = [
    "size",
    "width",
    "height",
    "dim",
    "sigma_i",
    "sigma_s",
    "toroidal",
    "seed",
    "method",
    "init",
    "radius",
    "swaps",
    "seconds",
    "swaps_per_pixel",
    "threads",
    "greedy",
    "value_fraction",
    "value_neighbours",
    "value_candidates",
    "frames",
    "volume_energy",
    "sigma_t",
    "spatial",
    "temporal",
    "combine",
    "pattern",
    "spp",
    "progressive",
    "integrands",
];

/// Arguments of `bluenoise generate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Make the mask a sidecar describes again, bit for bit: a `.json` sidecar written by
    /// `generate` or the explorer (or the mask file beside it). Only --out, --overwrite and
    /// --quiet may go with it; a sidecar of an imported mask, of a run changed while it ran
    /// or of a --seconds run is refused with the reason.
    #[arg(long, value_name = "SIDECAR", conflicts_with_all = RUN_FLAGS)]
    pub from: Option<PathBuf>,
    /// Width and height in pixels (overridden by --width / --height).
    #[arg(long, default_value_t = 64)]
    pub size: usize,
    /// Width in pixels.
    #[arg(long)]
    pub width: Option<usize>,
    /// Height in pixels.
    #[arg(long)]
    pub height: Option<usize>,
    /// Sample dimension d (1..=8).
    #[arg(long, default_value_t = 2)]
    pub dim: usize,
    /// The energy annealed.
    #[command(flatten)]
    pub energy: super::EnergyArgs,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// How the mask is made.
    #[arg(long, value_enum, default_value_t = MethodArg::Anneal)]
    pub method: MethodArg,
    /// Starting mask of the annealer.
    #[arg(long, value_enum, default_value_t = InitArg::Stratified)]
    pub init: InitArg,
    /// Partner radius of local swaps; 0 picks partners anywhere (the paper).
    #[arg(long, default_value_t = DEFAULT_LOCAL_RADIUS)]
    pub radius: usize,
    /// Swap attempts (the schedule is fitted to them; on 2 or more threads the run ends with
    /// its last parallel phase, up to about a quarter of the pixels in local attempts plus their
    /// share of value moves past the count, under one attempt per pixel by default; the
    /// sidecar records the attempts made). Without --swaps or --seconds the annealer runs its
    /// schedule to the end (64 attempts per pixel unless --swaps-per-pixel says otherwise).
    #[arg(long, conflicts_with = "seconds")]
    pub swaps: Option<u64>,
    /// Wall-time budget in seconds (the schedule is fitted to it).
    #[arg(long, allow_negative_numbers = true)]
    pub seconds: Option<f64>,
    /// Length of the schedule in swap attempts per pixel (64 by default), run to its end: 192
    /// meet BENCHMARKS.md's convergence rule at 128×128 d = 2 (excess ≤ 2% over a run 100×
    /// longer). The sidecar records the schedule.
    #[arg(long, allow_negative_numbers = true, conflicts_with_all = ["swaps", "seconds"])]
    pub swaps_per_pixel: Option<f64>,
    /// Annealing threads: more than 1 makes the local swaps in parallel tiles and the value
    /// moves in parallel strips (the result depends on the seed, not on the thread count, for
    /// any count ≥ 2; 1 runs the sequential annealer, another equally good mask). The default,
    /// 2, uses both cores of a typical machine and gives the same mask on any machine.
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
    /// Only accept swaps that lower the energy (T = 0).
    #[arg(long)]
    pub greedy: bool,
    /// The value moves.
    #[command(flatten)]
    pub value_moves: ValueMoveArgs,
    /// The volume flags (--frames and its energy).
    #[command(flatten)]
    pub volume: super::generate_volume::VolumeArgs,
    /// The flags of `--energy error`.
    #[command(flatten)]
    pub error: super::generate_error::ErrorArgs,
    /// Output file: .npy (float32, shape (H, W, d); a volume's (T, H, W, d)), .png (16-bit
    /// unless --bits 8; a volume's slices as name_0.png … name_{T-1}.png) or .exr; the sidecar
    /// goes beside it with the extension .json.
    #[arg(long, default_value = "mask.npy")]
    pub out: PathBuf,
    /// Bits per channel of PNG output: 16 (the default) or 8 (like the published sets; loses
    /// ranks beyond 256 values).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(["8", "16"]))]
    pub bits: Option<String>,
    /// Replace existing files (`--force` is the same flag, as in `render`).
    #[arg(long, visible_alias = "force")]
    pub overwrite: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// The `--value-fraction`, `--value-neighbours` and `--value-candidates` flags (generate and
/// bench).
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct ValueMoveArgs {
    /// Share of swap attempts that pair a pixel with the holder of a nearby value anywhere in
    /// the mask (value moves; 0 turns them off).
    #[arg(long, default_value_t = ValueMoves::default().fraction)]
    pub value_fraction: f64,
    /// About how many of the nearest values a value move's partner is drawn from in a mask of
    /// up to 128×128 pixels (a larger mask draws from as large a share of the value space:
    /// proportionally more values).
    #[arg(long, default_value_t = ValueMoves::default().neighbours)]
    pub value_neighbours: usize,
    /// Partners drawn per value move: above 1 each move tries the one whose swap lowers the
    /// mask's low-frequency content most (steered value moves); 1 draws one.
    #[arg(long, default_value_t = ValueMoves::default().candidates)]
    pub value_candidates: usize,
}

impl ValueMoveArgs {
    /// The library's value-move settings (validated by the library when it runs).
    pub fn value_moves(&self) -> ValueMoves {
        ValueMoves {
            fraction: self.value_fraction,
            neighbours: self.value_neighbours,
            candidates: self.value_candidates,
        }
    }
}

/// `--method` values.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodArg {
    /// Simulated annealing of the paper's energy.
    Anneal,
    /// Ulichney's void-and-cluster (d = 1).
    VoidAndCluster,
    /// White noise.
    White,
}

/// `--init` values.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitArg {
    /// Independent uniform values (the paper).
    White,
    /// Stratified values, shuffled (exactly uniform marginals).
    Stratified,
    /// Stratified values in void-and-cluster order (blue before any swap; best for d = 1).
    Ordered,
}

impl From<InitArg> for Init {
    fn from(init: InitArg) -> Self {
        match init {
            InitArg::White => Init::White,
            InitArg::Stratified => Init::Stratified,
            InitArg::Ordered => Init::Ordered,
        }
    }
}

impl Args {
    /// The generation the flags ask for (validated by the library when it runs), or the one
    /// the `--from` sidecar records.
    pub fn spec(&self) -> anyhow::Result<GenerateSpec> {
        if let Some(from) = &self.from {
            return spec_from(from);
        }
        let method = match self.method {
            MethodArg::Anneal => Method::Anneal,
            MethodArg::VoidAndCluster => Method::VoidAndCluster,
            MethodArg::White => Method::White,
        };
        let budget = match (self.swaps, self.seconds) {
            (Some(n), _) => Some(Budget::Swaps(n)),
            (None, Some(s)) => {
                if !(s.is_finite() && s > 0.0) {
                    anyhow::bail!("seconds = {s} is invalid: must be a positive number");
                }
                Some(Budget::Seconds(s))
            }
            (None, None) => None,
        };
        let proposal = if self.radius == 0 {
            Proposal::Global
        } else {
            Proposal::Local {
                radius: self.radius,
            }
        };
        let defaults = Schedule::default();
        let schedule = if self.greedy {
            Schedule::Greedy {
                swaps_per_pixel: defaults.swaps_per_pixel(),
            }
        } else {
            defaults
        };
        // Checked (positive, finite, not too long) by the library when it runs.
        let schedule = match self.swaps_per_pixel {
            Some(spp) => schedule.with_swaps_per_pixel(spp),
            None => schedule,
        };
        Ok(GenerateSpec {
            width: self.width.unwrap_or(self.size),
            height: self.height.unwrap_or(self.size),
            dim: self.dim,
            method,
            params: self.energy.params(),
            seed: self.seed,
            init: self.init.into(),
            proposal,
            value_moves: self.value_moves.value_moves(),
            schedule,
            budget,
            threads: self.threads,
            ..GenerateSpec::default()
        })
    }
}

/// The run description recorded by the sidecar `path` (or by the sidecar beside the mask file
/// `path`).
pub fn spec_from(path: &std::path::Path) -> anyhow::Result<GenerateSpec> {
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let sidecar = if is_json {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("could not read {}", path.display()))?;
        Sidecar::from_json(&text, path)?
    } else {
        read_sidecar(path)?
            .with_context(|| format!("{} has no sidecar beside it", path.display()))?
    };
    let spec = sidecar
        .spec()
        .with_context(|| format!("{} cannot be made again", path.display()))?;
    if let Some(caution) = sidecar.revision_caution() {
        eprintln!("note: {}: {caution}", path.display());
    }
    Ok(spec)
}

/// Runs `bluenoise generate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(spec) = super::generate_error::error_volume_run(&args)? {
        return super::generate_error::run_volume(&args, spec);
    }
    if let Some(spec) = super::generate_error::error_run(&args)? {
        return super::generate_error::run(&args, spec);
    }
    if let Some(volume) = super::generate_volume::volume_run(&args)? {
        return super::generate_volume::run(&args, volume);
    }
    let spec = args.spec()?;
    let format = out_format(&args)?;
    check_mask_destination(&args.out, args.overwrite)
        .with_context(|| format!("writing {}", args.out.display()))?;
    let bar = progress_bar(args.quiet);
    let generated = generate_with_progress(&spec, |s: &StepStats| {
        bar.set_position((s.progress * 1000.0) as u64);
        bar.set_message(format!("E = {:.6e}  T = {:.2e}", s.energy, s.temperature));
    })?;
    bar.finish_and_clear();
    let run = RunRecord {
        stats: generated.stats,
        accepted: generated.accepted,
        seconds: generated.seconds,
        tool: "bluenoise generate".into(),
        edits: Vec::new(),
    };
    let mask = generated.mask;
    let sidecar = Sidecar::for_run(&mask, &spec, &run)?;
    write_mask(&args.out, &mask, format, &sidecar, args.overwrite)
        .with_context(|| format!("writing {}", args.out.display()))?;
    if !args.quiet {
        eprintln!(
            "wrote {} ({}x{}, d = {}, E = {:.6e}, {:.2} s)",
            args.out.display(),
            mask.width(),
            mask.height(),
            mask.dim(),
            sidecar.energy.unwrap_or(f64::NAN),
            generated.seconds
        );
    }
    Ok(())
}

/// The output format: the extension's, with 8-bit PNG when --bits 8 asks for it.
pub(crate) fn out_format(args: &Args) -> anyhow::Result<Format> {
    let format = Format::from_path(&args.out)?;
    Ok(match (format, args.bits.as_deref()) {
        (Format::Png16, Some("8")) => Format::Png8,
        (Format::Png16, _) | (_, None) => format,
        (_, Some(bits)) => anyhow::bail!(
            "--bits {bits} is for PNG output; {} is {}",
            args.out.display(),
            format.name()
        ),
    })
}

/// A bar on a terminal, nothing otherwise (or with --quiet).
pub(crate) fn progress_bar(quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {percent:>3}% {elapsed_precise} {msg}")
    {
        bar.set_style(style);
    }
    bar
}
