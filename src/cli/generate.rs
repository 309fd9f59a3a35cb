//! `bluenoise generate`: make a mask and write it with its JSON sidecar.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::io::{write_mask, Format, Sidecar};
use crate::mask::{
    energy_fast, generate_with_progress, Budget, GenerateSpec, Init, Method, Proposal, Schedule,
    StepStats, ValueMoves, DEFAULT_LOCAL_RADIUS,
};
use crate::spectrum::SpectrumAnalyzer;

/// Arguments of `bluenoise generate`.
#[derive(clap::Args, Debug)]
pub struct Args {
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
    /// meet BENCHMARKS.md's convergence rule at 128×128 d = 2 against the previous default's
    /// long run. The sidecar records the schedule.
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
    /// Output file: .npy (float32, shape (H, W, d)), .png (16-bit) or .exr; the sidecar goes
    /// beside it with the extension .json.
    #[arg(long, default_value = "mask.npy")]
    pub out: PathBuf,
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
    /// About how many of the nearest values a value move's partner is drawn from.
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
    /// The generation the flags ask for (validated by the library when it runs).
    pub fn spec(&self) -> anyhow::Result<GenerateSpec> {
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

/// Runs `bluenoise generate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let spec = args.spec()?;
    let format = Format::from_path(&args.out)?;
    let bar = progress_bar(args.quiet);
    let generated = generate_with_progress(&spec, |s: &StepStats| {
        bar.set_position((s.progress * 1000.0) as u64);
        bar.set_message(format!("E = {:.6e}  T = {:.2e}", s.energy, s.temperature));
    })?;
    bar.finish_and_clear();
    let mask = generated.mask;
    let energy = energy_fast(&mask, &spec.params)?;
    let spectra = SpectrumAnalyzer::new().analyze(&mask);
    let mut sidecar = Sidecar::for_mask(&mask);
    sidecar.method = Some(spec.method.to_string());
    sidecar.seed = Some(spec.seed);
    sidecar.params = Some(spec.params);
    sidecar.seconds = Some(generated.seconds);
    sidecar.energy = Some(energy.value);
    sidecar.low_frequency_power = spectra
        .dims
        .iter()
        .map(|d| d.values.low_frequency_power)
        .collect();
    if spec.method == Method::Anneal {
        let s = &generated.stats;
        sidecar.init = Some(spec.init);
        sidecar.swaps = Some(s.total_swaps);
        sidecar.swaps_accepted = Some(generated.accepted);
        let extra = serde_json::json!({
            "proposal": spec.proposal,
            "value_moves": spec.value_moves,
            "schedule": spec.schedule,
            "tolerance": spec.tolerance,
            "threads": spec.threads,
            "budget": budget_json(spec.budget),
            "converged": s.converged,
            "drift": s.drift,
            "annealed_energy": s.energy,
        });
        if let serde_json::Value::Object(map) = extra {
            sidecar.extra.extend(map);
        }
    } else if spec.method == Method::VoidAndCluster {
        sidecar
            .extra
            .insert("vac_sigma".into(), serde_json::json!(spec.vac_sigma));
    }
    sidecar.extra.insert(
        "energy_bound".into(),
        serde_json::json!(energy.neglected_bound + energy.rounding_bound),
    );
    write_mask(&args.out, &mask, format, &sidecar, args.overwrite)
        .with_context(|| format!("writing {}", args.out.display()))?;
    if !args.quiet {
        eprintln!(
            "wrote {} ({}x{}, d = {}, E = {:.6e}, {:.2} s)",
            args.out.display(),
            mask.width(),
            mask.height(),
            mask.dim(),
            energy.value,
            generated.seconds
        );
    }
    Ok(())
}

fn budget_json(budget: Option<Budget>) -> serde_json::Value {
    match budget {
        None => serde_json::json!("schedule"),
        Some(Budget::Swaps(n)) => serde_json::json!({ "swaps": n }),
        Some(Budget::Seconds(s)) => serde_json::json!({ "seconds": s }),
    }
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
