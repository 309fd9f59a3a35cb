//! Making a mask and writing it for other tools.
//!
//! Anneals a 64×64 mask with d = 2 values per pixel (the paper's energy and parameters, the
//! default schedule), reports its energy against a random arrangement of the same values and
//! its low-frequency power, and writes it as float32 `.npy` and 16-bit PNG, each with a JSON
//! sidecar recording how it was made.
//!
//! ```sh
//! cargo run --release --example generate_and_export [out-dir]
//! ```

use std::path::PathBuf;

use bluenoise::io::{write_mask, Format, Sidecar};
use bluenoise::mask::{energy_fast, generate, EnergyParams, GenerateSpec};
use bluenoise::spectrum::SpectrumAnalyzer;

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("bluenoise-example"));
    std::fs::create_dir_all(&out)?;

    // Everything has a default; name what you change. The seed decides the mask.
    let spec = GenerateSpec {
        width: 64,
        height: 64,
        dim: 2,
        seed: 42,
        threads: 2,
        ..GenerateSpec::default()
    };
    let mask = generate(&spec)?;

    let energy = energy_fast(&mask, &EnergyParams::default())?;
    // Per dimension: 1 for white noise, far less for a blue-noise mask.
    let low_frequency: Vec<f64> = SpectrumAnalyzer::new()
        .analyze(&mask)
        .dims
        .iter()
        .map(|d| d.values.low_frequency_power)
        .collect();
    println!(
        "{}x{} d = {}: energy {:.1}, low-frequency power {low_frequency:.3?}",
        mask.width(),
        mask.height(),
        mask.dim(),
        energy.value,
    );

    let sidecar = Sidecar {
        method: Some(spec.method.to_string()),
        seed: Some(spec.seed),
        params: Some(spec.params),
        init: Some(spec.init),
        energy: Some(energy.value),
        low_frequency_power: low_frequency,
        ..Sidecar::for_mask(&mask)
    };
    for (name, format) in [("mask.npy", Format::Npy), ("mask.png", Format::Png16)] {
        let path = out.join(name);
        write_mask(&path, &mask, format, &sidecar, true)?;
        println!("wrote {} and its .json sidecar", path.display());
    }
    Ok(())
}
