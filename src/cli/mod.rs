//! The headless subcommands of the `bluenoise` binary. `main` wraps [`run`], printing an error
//! once, as one line, with its causes.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod analyze;
pub mod analyze_volume;
pub mod bench;
pub mod frames;
pub mod generate;
pub mod generate_error;
pub mod generate_volume;
pub mod licences;
pub mod render;
pub mod report;
pub mod samplers;
pub mod samples;
pub mod stability;

/// The energy's flags, shared by the subcommands that evaluate or anneal it.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct EnergyArgs {
    /// σ_i, the image-space kernel width in pixels.
    #[arg(long = "sigma-i", default_value_t = crate::mask::DEFAULT_SIGMA_IMAGE, allow_negative_numbers = true)]
    pub sigma_i: f64,
    /// σ_s, the sample-space kernel width.
    #[arg(long = "sigma-s", default_value_t = crate::mask::DEFAULT_SIGMA_SAMPLE, allow_negative_numbers = true)]
    pub sigma_s: f64,
    /// Measure sample distances on the torus (wrapped) instead of plainly.
    #[arg(long)]
    pub toroidal: bool,
}

impl EnergyArgs {
    /// The energy parameters these flags name (not yet validated).
    pub fn params(&self) -> crate::mask::EnergyParams {
        crate::mask::EnergyParams {
            sigma_image: self.sigma_i,
            sigma_sample: self.sigma_s,
            sample_distance: if self.toroidal {
                crate::mask::SampleDistance::Toroidal
            } else {
                crate::mask::SampleDistance::Plain
            },
        }
    }
}

/// Command-line interface of `bluenoise`. With no subcommand it opens the explorer.
#[derive(Parser, Debug)]
#[command(
    name = "bluenoise",
    version,
    about = "Blue-noise dithered sampling: masks, analysis, rendering"
)]
pub struct Cli {
    /// Print the licences and the third-party notices of what the binary contains, and exit.
    #[arg(long, visible_alias = "licenses")]
    pub licences: bool,
    /// What to do; the explorer opens when none is given.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Generate a mask and write it with a JSON sidecar.
    Generate(generate::Args),
    /// Print size, energy and spectral figures of a mask file.
    Analyze(analyze::Args),
    /// Render a scene with a mask and write a PNG.
    Render(render::Args),
    /// Error against run time for several masks: CSV, plots and images.
    Report(report::Args),
    /// Write the exact per-pixel sample values a sampler gives, as .npy (H, W, N, dims).
    Samples(samples::Args),
    /// The numerical-stability sweep.
    Stability(stability::Args),
    /// Throughput and convergence benchmarks, printed as a table.
    Bench(bench::Args),
    /// Open the explorer (the default).
    Explore,
}

/// Parses the arguments and runs the chosen subcommand.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    if cli.licences {
        print!("{}", licences::text());
        return Ok(());
    }
    match cli.command {
        Some(Command::Generate(a)) => generate::run(a),
        Some(Command::Analyze(a)) => analyze::run(a),
        Some(Command::Render(a)) => render::run(a),
        Some(Command::Report(a)) => report::run(a),
        Some(Command::Samples(a)) => samples::run(a),
        Some(Command::Stability(a)) => stability::run(a),
        Some(Command::Bench(a)) => bench::run(a),
        Some(Command::Explore) | None => explore(),
    }
}

#[cfg(feature = "gui")]
fn explore() -> anyhow::Result<()> {
    crate::app::run()
}

#[cfg(not(feature = "gui"))]
fn explore() -> anyhow::Result<()> {
    anyhow::bail!(
        "this build has no explorer (built without the `gui` feature); see `bluenoise --help`"
    )
}

/// Entry point of the binary: errors are printed once with their causes and exit code 1.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // clap prints help/version to stdout (exit 0) and usage errors to stderr (exit 2).
            let _ = e.print();
            return ExitCode::from(e.exit_code().clamp(0, 255) as u8);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
