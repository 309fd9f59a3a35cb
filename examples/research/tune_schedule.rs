//! Sweeps annealing schedules and reports time, energy and low-frequency power per run, the
//! experiment behind the default schedule (docs/notes/schedule.md).
//!
//! `cargo run --release --no-default-features --features research --example tune_schedule -- size=64 dim=2
//! threads=2 spp=128,256 acc=0.2,0.05 end=1e-3 radius=3 tol=1e-4 seeds=1,2 ebest=3.11e4`
//!
//! Lists are comma-separated; every combination runs. `ebest=` and `lfbest=` (from a long
//! reference run) add the excess and LF ratio of the convergence rule. `init=ordered` (or
//! `white`) changes the start; `acc=0` runs greedy swaps; `vf=`, `vk=` and `vc=` (lists too) set the
//! value moves' fraction, neighbours and candidates (0.7, 64 and 1 by default; `vf=0` turns
//! them off, `vc=` above 1 steers them).

mod common;
use common::list;

use std::time::Instant;

use bluenoise::mask::{
    generate, EnergyParams, GenerateSpec, Init, Mask, Proposal, Schedule, ValueMoves,
};
use bluenoise::tooling::converge::{mask_figures, random_energy};

fn main() -> anyhow::Result<()> {
    let args = common::args();
    let size = list(&args, "size", "64")[0] as usize;
    let dim = list(&args, "dim", "2")[0] as usize;
    let threads = list(&args, "threads", "2")[0] as usize;
    let params = EnergyParams::default();
    let init = match args.get("init").map(String::as_str) {
        Some("ordered") => Init::Ordered,
        Some("white") => Init::White,
        _ => Init::Stratified,
    };
    let start = Mask::from_init(Init::Stratified, size, size, dim, 1)?;
    let e_random = match args.get("erandom") {
        Some(v) => v.parse()?,
        None => random_energy(&start, &params, 4, 7)?,
    };
    let e_best: Option<f64> = args.get("ebest").map(|v| v.parse()).transpose()?;
    let lf_best: Option<f64> = args.get("lfbest").map(|v| v.parse()).transpose()?;
    println!("size {size} dim {dim} threads {threads} E_random {e_random:.6e}");
    println!(
        "vf\tvk\tvc\tspp\tacc\tend\tradius\ttol\tseed\tseconds\tE/E_random\texcess\tLF\tLF/LF_best"
    );
    let mut moves = Vec::new();
    for fraction in list(&args, "vf", "0.7") {
        for k in list(&args, "vk", "64") {
            for c in list(&args, "vc", "1") {
                moves.push(ValueMoves {
                    fraction,
                    neighbours: k as usize,
                    candidates: c as usize,
                });
            }
        }
    }
    for value_moves in moves {
        for &spp in &list(&args, "spp", "256") {
            for &acc in &list(&args, "acc", "0.2") {
                for &end in &list(&args, "end", "1e-3") {
                    for &radius in &list(&args, "radius", "3") {
                        for &tol in &list(&args, "tol", "1e-2") {
                            for &seed in &list(&args, "seeds", "1") {
                                let spec = GenerateSpec {
                                    width: size,
                                    height: size,
                                    dim,
                                    seed: seed as u64,
                                    threads,
                                    init,
                                    tolerance: tol,
                                    value_moves,
                                    proposal: Proposal::Local {
                                        radius: radius as usize,
                                    },
                                    schedule: if acc == 0.0 {
                                        Schedule::Greedy {
                                            swaps_per_pixel: spp,
                                        }
                                    } else {
                                        Schedule::Geometric {
                                            swaps_per_pixel: spp,
                                            start_acceptance: acc,
                                            end_ratio: end,
                                        }
                                    },
                                    ..GenerateSpec::default()
                                };
                                let t = Instant::now();
                                let mask = generate(&spec)?;
                                let secs = t.elapsed().as_secs_f64();
                                let f = mask_figures(&mask, &params)?;
                                let excess = e_best
                                    .map(|b| {
                                        format!("{:.2}%", 100.0 * (f.energy - b) / (e_random - b))
                                    })
                                    .unwrap_or_default();
                                let lf = lf_best
                                    .map(|b| format!("{:.3}", f.low_frequency_power / b))
                                    .unwrap_or_default();
                                println!(
                                "{}\t{}\t{}\t{spp}\t{acc}\t{end}\t{radius}\t{tol:e}\t{seed}\t{secs:.3}\t{:.5}\t{excess}\t{:.4}\t{lf}",
                                value_moves.fraction,
                                value_moves.neighbours,
                                value_moves.candidates,
                                f.energy / e_random,
                                f.low_frequency_power
                            );
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(())
}
