//! `bluenoise analyze`: size, energy and spectral figures of a mask file.

use std::path::PathBuf;

use crate::io::{read_mask, read_volume};
use crate::mask::{energy_fast, EnergyParams};
use crate::spectrum::SpectrumAnalyzer;
use crate::tooling::converge::random_energy;

/// Arguments of `bluenoise analyze`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The mask file (.npy, .png, .exr; other tools' masks too).
    pub file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// The energy evaluated.
    #[command(flatten)]
    pub energy: super::EnergyArgs,
    /// Random permutations averaged for E_random (0 skips it).
    #[arg(long, default_value_t = 4)]
    pub permutations: usize,
    /// Analyse a volume: FILE is a .npy of shape (T, H, W, d) (found without this flag too) or
    /// one slice of a set `prefix_0.png … prefix_{T-1}.png` (the whole set is read).
    #[arg(long)]
    pub volume: bool,
    /// The number of slices the volume must have (a set with a slice missing is refused).
    #[arg(long)]
    pub frames: Option<usize>,
}

/// The figures `analyze` prints.
#[derive(Debug, serde::Serialize)]
pub struct Analysis {
    /// The file analysed.
    pub file: String,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Sample dimension.
    pub dim: usize,
    /// The energy's parameters.
    pub params: EnergyParams,
    /// E(M) (fast evaluator at the default tolerance).
    pub energy: f64,
    /// Bound on |E − exact E|.
    pub energy_bound: f64,
    /// Mean energy of random permutations of the same values, if computed.
    pub energy_random: Option<f64>,
    /// E / E_random.
    pub energy_ratio: Option<f64>,
    /// Low-frequency power of each dimension (white noise ≈ 1).
    pub low_frequency_power: Vec<f64>,
    /// Per dimension, per threshold layer: (threshold, low-frequency power).
    pub layers: Vec<Vec<(f32, f64)>>,
    /// Centre frequency (cycles per pixel) of each ring of the radial profiles.
    pub radial_frequency: Vec<f64>,
    /// Per dimension, the radially averaged power of each ring (white noise ≈ 1; JSON only).
    pub radial_power: Vec<Vec<f64>>,
}

/// Runs `bluenoise analyze`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let params = args.energy.params();
    params.validate()?;
    let is_npy = args
        .file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    let volume = if args.volume || args.frames.is_some() {
        Some(read_volume(&args.file, args.frames)?)
    } else if is_npy {
        read_volume(&args.file, None).ok()
    } else {
        None
    };
    if let Some(volume) = volume {
        let name = args.file.display().to_string();
        let a = super::analyze_volume::analyze_volume(&name, &volume, &params, args.permutations)?;
        if args.json {
            println!("{}", serde_json::to_string_pretty(&a)?);
        } else {
            print!("{}", super::analyze_volume::text(&a));
        }
        return Ok(());
    }
    let mask = read_mask(&args.file)?;
    let energy = energy_fast(&mask, &params)?;
    let energy_random = match args.permutations {
        0 => None,
        n => Some(random_energy(&mask, &params, n, 1)?),
    };
    let spectra = SpectrumAnalyzer::new().analyze(&mask);
    let analysis = Analysis {
        file: args.file.display().to_string(),
        width: mask.width(),
        height: mask.height(),
        dim: mask.dim(),
        params,
        energy: energy.value,
        energy_bound: energy.neglected_bound + energy.rounding_bound,
        energy_random,
        energy_ratio: energy_random.map(|r| energy.value / r),
        low_frequency_power: spectra.low_frequency_powers(),
        layers: spectra
            .dims
            .iter()
            .map(|d| {
                d.layers
                    .iter()
                    .map(|l| (l.threshold, l.channel.low_frequency_power))
                    .collect()
            })
            .collect(),
        radial_frequency: spectra
            .dims
            .first()
            .map(|d| d.values.radial.frequency.clone())
            .unwrap_or_default(),
        radial_power: spectra
            .dims
            .iter()
            .map(|d| d.values.radial.power.clone())
            .collect(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&analysis)?);
    } else {
        print!("{}", text(&analysis));
    }
    Ok(())
}

fn text(a: &Analysis) -> String {
    let mut out = String::new();
    out += &format!("file: {}\n", a.file);
    out += &format!("size: {}x{}, d = {}\n", a.width, a.height, a.dim);
    out += &format!(
        "energy: {:.9e} (sigma_i = {}, sigma_s = {}, {} sample distance; bound {:.1e})\n",
        a.energy,
        a.params.sigma_image,
        a.params.sigma_sample,
        a.params.sample_distance,
        a.energy_bound
    );
    if let (Some(r), Some(ratio)) = (a.energy_random, a.energy_ratio) {
        out += &format!("energy of random permutations: {r:.9e}; E / E_random = {ratio:.5}\n");
    }
    out += "low-frequency power (white noise = 1):\n";
    for (k, lf) in a.low_frequency_power.iter().enumerate() {
        out += &format!("  dim {k}: {lf:.5}");
        let layers: Vec<String> = a.layers[k]
            .iter()
            .map(|(t, p)| format!("t={t}: {p:.5}"))
            .collect();
        if !layers.is_empty() {
            out += &format!("   layers: {}", layers.join(", "));
        }
        out += "\n";
    }
    out
}
