//! `bluenoise bench`: the annealer's throughput and convergence, the live analysis cost and the
//! preview speed, printed as markdown
//! tables (medians of several runs), the source of BENCHMARKS.md.

use std::time::Instant;

use anyhow::Context;

use crate::mask::energy::delta::swap_delta_scalar;
use crate::mask::{
    generate_with_progress, AnnealConfig, Annealer, Budget, EnergyParams, GenerateSpec,
    ImageKernel, Init, Mask, Proposal, Schedule, ValueMoves, DEFAULT_LOCAL_RADIUS,
};
use crate::rng::Rng;
use crate::simd::{set_simd_max, simd_level, SimdLevel};
use crate::tooling::converge::{
    mask_figures, measure_reference, ConvergenceReference, LONG_RUN_FACTOR,
};

/// Arguments of `bluenoise bench`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// What to measure: `throughput`, `converge`, `spectrum`, `render`, `frames`, `tables` or
    /// `all`.
    #[arg(long, default_value = "all")]
    pub only: String,
    /// Mask sides for the throughput table.
    #[arg(long, value_delimiter = ',', default_value = "64,128,256")]
    pub sizes: Vec<usize>,
    /// Sample dimensions for the throughput table.
    #[arg(long, value_delimiter = ',', default_value = "1,2,4")]
    pub dims: Vec<usize>,
    /// Thread counts for the throughput table.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// Runs per figure (the median is printed).
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Convergence cases as SIDExD (e.g. 64x1,64x2,128x2,256x2).
    #[arg(long, value_delimiter = ',', default_value = "64x1,64x2,128x2,256x2")]
    pub cases: Vec<String>,
    /// Length of the reference run relative to the default schedule.
    #[arg(long, default_value_t = LONG_RUN_FACTOR)]
    pub long_factor: f64,
    /// Schedule lengths (swap attempts per pixel) judged against the reference; the default
    /// schedule's length when not given.
    #[arg(long, value_delimiter = ',')]
    pub swaps_per_pixel: Vec<f64>,
    /// JSON file of reference runs: each case's reference is read from it when there (same
    /// size, d, parameters, schedule, factor and threads) and written to it once measured, so
    /// the slow 100× runs are made once.
    #[arg(long)]
    pub references: Option<std::path::PathBuf>,
    /// Starting mask of the convergence runs (and of their reference run).
    #[arg(long, value_enum, default_value_t = super::generate::InitArg::Stratified)]
    pub init: super::generate::InitArg,
    /// Greedy swaps (T = 0) instead of the annealing schedule, for the convergence runs and
    /// their reference.
    #[arg(long)]
    pub greedy: bool,
    /// The value moves of every annealer the bench runs.
    #[command(flatten)]
    pub value_moves: super::generate::ValueMoveArgs,
}

/// Runs `bluenoise bench`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.repeats == 0 {
        anyhow::bail!("repeats = 0 is invalid: must be at least 1");
    }
    println!(
        "bluenoise {} bench; {}",
        env!("CARGO_PKG_VERSION"),
        machine()
    );
    match args.only.as_str() {
        "throughput" => throughput(&args),
        "converge" => converge(&args),
        "spectrum" => spectrum(&args),
        "render" => render(&args),
        "frames" => super::frames::bench(args.repeats),
        "tables" => tables(args.repeats),
        "all" => throughput(&args)
            .and_then(|_| tables(args.repeats))
            .and_then(|_| spectrum(&args))
            .and_then(|_| render(&args))
            .and_then(|_| super::frames::bench(args.repeats))
            .and_then(|_| converge(&args)),
        other => anyhow::bail!(
            "only = {other} is invalid: must be throughput, converge, spectrum, render, frames, tables or all"
        ),
    }
}

fn machine() -> String {
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    format!(
        "{cpu}, {cores} logical cores, hot loops built for {}",
        simd_level()
    )
}

pub(super) fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

/// An annealer a quarter into the default schedule (a typical temperature).
fn warm_annealer(
    size: usize,
    dim: usize,
    threads: usize,
    value_moves: ValueMoves,
) -> anyhow::Result<Annealer> {
    let config = AnnealConfig {
        threads,
        value_moves,
        ..AnnealConfig::default()
    };
    let mut a = Annealer::new(Mask::stratified(size, size, dim, 1)?, config)?;
    a.step(Budget::Swaps(a.schedule_attempts() / 4));
    Ok(a)
}

/// Swap attempts per second of the annealer, and ΔE evaluations per second of the scalar
/// baseline over the same kind of local pairs. Each repeat times every variant of a row once,
/// back to back, so that the ratios compare timings taken moments apart (this host's speed
/// drifts over seconds); rates and ratios are the medians over the repeats.
fn throughput(args: &Args) -> anyhow::Result<()> {
    let vm = args.value_moves.value_moves();
    println!(
        "\n## Throughput (swap attempts/s, median of {} interleaved runs; value moves {:?})\n",
        args.repeats, vm
    );
    let mut header = String::from("| mask | d |");
    let mut rule = String::from("|---|---|");
    for t in &args.threads {
        header += &format!(" annealer, {t} thread{} |", if *t == 1 { "" } else { "s" });
        rule += "---|";
    }
    // The same 1-thread annealer capped at each narrower instruction set the CPU has.
    let top = simd_level();
    let narrower: Vec<SimdLevel> = [SimdLevel::Avx2, SimdLevel::Baseline]
        .into_iter()
        .filter(|&l| l < top)
        .collect();
    for l in &narrower {
        header += &format!(" 1 thread, {l} build |");
        rule += "---|";
    }
    if !narrower.is_empty() {
        header += &format!(" {top} gain over baseline |");
        rule += "---|";
    }
    header += " scalar ΔE baseline | ratio (1 thread) |";
    rule += "---|---|";
    println!("{header}\n{rule}");
    for &size in &args.sizes {
        for &dim in &args.dims {
            println!("{}", throughput_row(size, dim, args, vm, top, &narrower)?);
        }
    }
    Ok(())
}

/// One row of the throughput table (see `throughput`).
fn throughput_row(
    size: usize,
    dim: usize,
    args: &Args,
    vm: ValueMoves,
    top: SimdLevel,
    narrower: &[SimdLevel],
) -> anyhow::Result<String> {
    let n = (size * size) as u64;
    let swaps = (4 * n).max(200_000);
    // The annealers: one per thread count, then the 1-thread one at each narrower level
    // (a 1-thread annealer at the top level is always there, for the ratios).
    let mut variants: Vec<(Annealer, SimdLevel)> = Vec::new();
    let mut counts = args.threads.clone();
    if !counts.contains(&1) {
        counts.push(1);
    }
    for &threads in &counts {
        variants.push((warm_annealer(size, dim, threads, vm)?, top));
    }
    for &l in narrower {
        variants.push((warm_annealer(size, dim, 1, vm)?, l));
    }
    let single = counts.iter().position(|&t| t == 1).unwrap_or(0);
    let scalar = ScalarBaseline::new(size, dim)?;
    let mut rates = vec![Vec::with_capacity(args.repeats); variants.len()];
    let mut scalar_rates = Vec::with_capacity(args.repeats);
    for _ in 0..args.repeats {
        for ((annealer, level), out) in variants.iter_mut().zip(&mut rates) {
            set_simd_max(*level);
            let s = annealer.step(Budget::Swaps(swaps));
            set_simd_max(top);
            out.push(s.swaps_tried as f64 / s.elapsed_seconds);
        }
        scalar_rates.push(scalar.rate());
    }
    // Ratios per repeat (timings moments apart), then their median.
    let ratio =
        |num: &[f64], den: &[f64]| median(num.iter().zip(den).map(|(a, b)| a / b).collect());
    let mut row = format!("| {size}×{size} | {dim} |");
    // The thread counts asked for, then the narrower levels (skipping an added 1-thread one).
    let first_narrow = counts.len();
    let shown = (0..args.threads.len()).chain(first_narrow..rates.len());
    for r in shown.map(|i| &rates[i]) {
        row += &format!(" {} |", si(median(r.clone())));
    }
    if !narrower.is_empty() {
        let baseline = &rates[first_narrow + narrower.len() - 1];
        row += &format!(" {:.1}× |", ratio(&rates[single], baseline));
    }
    row += &format!(
        " {} | {:.0}× |",
        si(median(scalar_rates.clone())),
        ratio(&rates[single], &scalar_rates)
    );
    Ok(row)
}

/// The scalar ΔE baseline (`mask::swap_delta_scalar`) over 5000 local pairs of a warm mask.
struct ScalarBaseline {
    mask: Mask,
    kernel: ImageKernel,
    params: EnergyParams,
    pairs: Vec<(usize, usize)>,
}

impl ScalarBaseline {
    fn new(size: usize, dim: usize) -> anyhow::Result<Self> {
        let params = EnergyParams::default();
        let a = warm_annealer(size, dim, 1, ValueMoves::OFF)?;
        let kernel = ImageKernel::new(size, size, params.sigma_image, a.config().tolerance)?;
        let mut rng = Rng::new(7);
        let pairs = (0..5_000)
            .map(|_| local_pair(&mut rng, size, DEFAULT_LOCAL_RADIUS))
            .collect();
        Ok(ScalarBaseline {
            mask: a.mask().clone(),
            kernel,
            params,
            pairs,
        })
    }

    /// ΔE evaluations per second, one timing.
    fn rate(&self) -> f64 {
        let start = Instant::now();
        let sum: f64 = self
            .pairs
            .iter()
            .map(|&(p, q)| swap_delta_scalar(&self.mask, &self.kernel, &self.params, p, q))
            .sum();
        std::hint::black_box(sum);
        self.pairs.len() as f64 / start.elapsed().as_secs_f64()
    }
}

/// Cost of the explorer's live analysis: the full spectrum set (per dimension the 2D power
/// spectrum, radial profile, anisotropy, low-frequency power and 4 threshold layers).
fn spectrum(args: &Args) -> anyhow::Result<()> {
    println!(
        "\n## Live analysis (full spectrum set, median of {} runs)\n",
        args.repeats
    );
    println!("| mask | d | time per analysis | analyses/s |\n|---|---|---|---|");
    for (side, dim) in [(64, 1), (128, 2), (256, 2)] {
        let mask = Mask::stratified(side, side, dim, 1)?;
        let mut analyzer = crate::spectrum::SpectrumAnalyzer::new();
        std::hint::black_box(analyzer.analyze(&mask));
        let times: Vec<f64> = (0..args.repeats)
            .map(|_| {
                let start = Instant::now();
                for _ in 0..10 {
                    std::hint::black_box(analyzer.analyze(&mask));
                }
                start.elapsed().as_secs_f64() / 10.0
            })
            .collect();
        let t = median(times);
        println!(
            "| {side}×{side} | {dim} | {:.2} ms | {:.0} |",
            1e3 * t,
            1.0 / t
        );
    }
    Ok(())
}

/// Preview speed: passes (one sample per pixel) per second of every scene at 512×512 and of
/// the default scene at 256×256, with the renderer's own worker threads.
fn render(args: &Args) -> anyhow::Result<()> {
    use crate::render::{Renderer, SceneId};
    println!(
        "\n## Preview (passes/s of 8-pass runs, median of {} runs)\n",
        args.repeats
    );
    println!("| scene | d | size | passes/s | samples/s |\n|---|---|---|---|---|");
    let mut cases: Vec<(SceneId, usize)> = SceneId::ALL.iter().map(|&id| (id, 512)).collect();
    cases.push((SceneId::SoftShadows, 256));
    for (id, side) in cases {
        let scene = id.scene();
        let mask = Mask::stratified(128, 128, scene.dim(), 1)?;
        let mut r = Renderer::new(&scene, side, side, crate::sampling::Offsets::Blue(mask), 1)?;
        r.add_pass();
        let rates: Vec<f64> = (0..args.repeats)
            .map(|_| {
                let start = Instant::now();
                for _ in 0..8 {
                    r.add_pass();
                }
                8.0 / start.elapsed().as_secs_f64()
            })
            .collect();
        let rate = median(rates);
        println!(
            "| {id} | {} | {side}×{side} | {rate:.0} | {:.1} M |",
            scene.dim(),
            rate * (side * side) as f64 / 1e6
        );
    }
    render_samplers(args.repeats)
}

/// One pass of the default scene at 256² under every sampler of the registry, 16 spp tables
/// and 128² tiles (keys in random order: a pass costs the same whatever the arrangement), as
/// the explorer's preview renders them; passes 0–15, inside every table's block.
fn render_samplers(repeats: usize) -> anyhow::Result<()> {
    use crate::render::{Renderer, SceneId};
    use crate::sampling::{SamplerInputs, SamplerKind, SamplerNeeds, SobolKeys};
    println!(
        "\n## Preview passes by sampler (soft-shadows 256×256, 16 spp tables, 128² tiles; \
         median of {repeats} runs of 16 passes)\n"
    );
    println!("| sampler | ms per pass | passes/s | against heitz2019 |\n|---|---|---|---|");
    let scene = SceneId::SoftShadows.scene();
    let (dim, spp, tile) = (scene.dim(), 16, 128);
    let mut rows = Vec::new();
    for kind in SamplerKind::ALL {
        let mut inputs = SamplerInputs::new(dim, spp, tile, 1);
        match kind.needs() {
            // A pass costs the same whatever the mask's arrangement.
            SamplerNeeds::Mask | SamplerNeeds::ErrorMask { .. } => {
                inputs.mask = Some(Mask::stratified(tile, tile, dim, 1)?)
            }
            SamplerNeeds::Keys { .. } => {
                inputs.keys = Some(SobolKeys::new(tile, tile, dim, spp, 1)?);
            }
            SamplerNeeds::Nothing => {}
        }
        let mut r = Renderer::with_sampler(&scene, 256, 256, kind.build(inputs)?, 1)?;
        let times: Vec<f64> = (0..repeats)
            .map(|_| {
                r.reset();
                let start = Instant::now();
                for _ in 0..spp {
                    r.add_pass();
                }
                start.elapsed().as_secs_f64() / spp as f64
            })
            .collect();
        rows.push((kind, median(times)));
    }
    let heitz = rows
        .iter()
        .find(|(k, _)| *k == SamplerKind::Heitz2019)
        .map_or(f64::NAN, |r| r.1);
    for (kind, t) in rows {
        println!(
            "| {} | {:.2} | {:.0} | {:.2}× |",
            kind.name(),
            1e3 * t,
            1.0 / t,
            t / heitz
        );
    }
    Ok(())
}

/// A pixel and a partner within ±`radius` of it (wrapped), for the scalar baseline (the
/// annealer's default radius; the scalar ΔE loops over both full windows, so its cost does
/// not depend on the offset).
/// Seconds to make a 128×128 d = 2 table with the defaults: optimised keys and masks annealed
/// on the lattice's error, at a few N, median of `repeats` runs (seeds 1..=repeats), in one
/// run so that their ratios hold.
fn tables(repeats: usize) -> anyhow::Result<()> {
    use crate::sampling::{ErrorMaskOptimiser, ErrorMaskSpec, KeyOptimiser, KeySpec, PatternKind};
    println!(
        "\n## Optimising a 128×128 table (d = 2, defaults; median of {repeats} runs, set-up \
         included)\n"
    );
    println!("| table | N | seconds | E/E_random |\n|---|---|---|---|");
    let base = |n: usize, seed: u64| KeySpec {
        spp: n,
        seed,
        ..KeySpec::default()
    };
    for n in [1usize, 16] {
        let mut ratios = Vec::new();
        let times: Vec<f64> = (1..=repeats as u64)
            .map(|seed| {
                let mut opt = KeyOptimiser::new(&base(n, seed))?;
                let s = opt.run();
                ratios.push(s.energy_ratio);
                Ok(s.seconds)
            })
            .collect::<anyhow::Result<_>>()?;
        println!(
            "| optimised keys | {n} | {:.3} | {:.4} |",
            median(times),
            median(ratios)
        );
    }
    for n in [1usize, 4, 16, 32] {
        let mut ratios = Vec::new();
        let times: Vec<f64> = (1..=repeats as u64)
            .map(|seed| {
                let spec = ErrorMaskSpec::new(PatternKind::Lattice, n, base(n, seed));
                let mut opt = ErrorMaskOptimiser::new(&spec)?;
                let s = opt.run();
                ratios.push(s.energy_ratio);
                Ok(s.seconds)
            })
            .collect::<anyhow::Result<_>>()?;
        println!(
            "| lattice mask on error | {n} | {:.3} | {:.4} |",
            median(times),
            median(ratios)
        );
    }
    Ok(())
}

fn local_pair(rng: &mut Rng, size: usize, radius: usize) -> (usize, usize) {
    let p = rng.index(size * size);
    loop {
        let dx = rng.index(2 * radius + 1) as i64 - radius as i64;
        let dy = rng.index(2 * radius + 1) as i64 - radius as i64;
        if dx == 0 && dy == 0 {
            continue;
        }
        let qx = ((p % size) as i64 + dx).rem_euclid(size as i64) as usize;
        let qy = ((p / size) as i64 + dy).rem_euclid(size as i64) as usize;
        return (p, qy * size + qx);
    }
}

fn si(rate: f64) -> String {
    if rate >= 1e6 {
        format!("{:.2} M", rate / 1e6)
    } else {
        format!("{:.1} k", rate / 1e3)
    }
}

/// The value moves as the reference key spells them: unsteered ones as before steering existed
/// (`ValueMoves { fraction: …, neighbours: … }`), so the references stored then stay valid
/// (their swaps are the same), steered ones with their candidates.
fn value_moves_key(v: &ValueMoves) -> String {
    if v.candidates == 1 {
        format!(
            "ValueMoves {{ fraction: {:?}, neighbours: {:?} }}",
            v.fraction, v.neighbours
        )
    } else {
        format!("{v:?}")
    }
}

/// The stored reference runs (none when there is no file yet).
fn load_references(
    path: Option<&std::path::Path>,
) -> anyhow::Result<std::collections::BTreeMap<String, ConvergenceReference>> {
    match path {
        Some(p) if p.exists() => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            serde_json::from_str(&text)
                .with_context(|| format!("{} is not a reference file", p.display()))
        }
        _ => Ok(Default::default()),
    }
}

/// Time to converge by the rule of `crate::tooling::converge`, per case.
fn converge(args: &Args) -> anyhow::Result<()> {
    println!(
        "\n## Convergence (default schedule; reference run {}× longer; median of {} runs)\n",
        args.long_factor, args.repeats
    );
    println!("| mask | d | attempts/px | threads | E_random | E_best | E_best/E_random | LF_best | median time | E/E_random | excess | LF | mean LF / LF_best | converged |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut stored = load_references(args.references.as_deref())?;
    for case in &args.cases {
        let (size, dim) = case
            .split_once('x')
            .and_then(|(s, d)| Some((s.parse::<usize>().ok()?, d.parse::<usize>().ok()?)))
            .with_context(|| format!("case = {case} is invalid: must be SIDExD, e.g. 128x2"))?;
        let schedule = if args.greedy {
            Schedule::Greedy {
                swaps_per_pixel: Schedule::default().swaps_per_pixel(),
            }
        } else {
            Schedule::default()
        };
        let base = GenerateSpec {
            width: size,
            height: size,
            dim,
            init: args.init.into(),
            schedule,
            value_moves: args.value_moves.value_moves(),
            ..GenerateSpec::default()
        };
        // The reference run uses the most threads asked for (it is the slow part).
        let most = args.threads.iter().copied().max().unwrap_or(1);
        let long = GenerateSpec {
            threads: most,
            ..base
        };
        let key = format!(
            "{size}x{size} d={dim} {:?} {:?} {:?} {:?} {} tolerance={:e} seed={} threads={most} factor={} revision={}",
            long.params,
            long.init,
            long.schedule,
            long.proposal,
            value_moves_key(&long.value_moves),
            long.tolerance,
            long.seed,
            args.long_factor,
            crate::mask::ANNEALER_REVISION
        );
        let reference = match stored.get(&key) {
            Some(r) => *r,
            None => {
                let r = measure_reference(&long, args.long_factor, 4)?;
                if let Some(path) = &args.references {
                    stored.insert(key, r);
                    let text = serde_json::to_string_pretty(&stored)?;
                    std::fs::write(path, text)
                        .with_context(|| format!("cannot write {}", path.display()))?;
                }
                r
            }
        };
        let lengths = if args.swaps_per_pixel.is_empty() {
            vec![base.schedule.swaps_per_pixel()]
        } else {
            args.swaps_per_pixel.clone()
        };
        for &spp in &lengths {
            for &threads in &args.threads {
                let mut times = Vec::new();
                let mut worst = None::<(f64, f64, f64)>;
                let mut converged = 0;
                let mut lf_sum = 0.0;
                for r in 0..args.repeats {
                    let spec = GenerateSpec {
                        seed: 1000 + r as u64,
                        threads,
                        schedule: base.schedule.with_swaps_per_pixel(spp),
                        ..base
                    };
                    let g = generate_with_progress(&spec, |_| {})?;
                    times.push(g.seconds);
                    let f = mask_figures(&g.mask, &spec.params)?;
                    let excess = reference.excess(f.energy);
                    lf_sum += f.low_frequency_power;
                    if reference.is_converged(f.energy, f.low_frequency_power) {
                        converged += 1;
                    }
                    if worst.is_none_or(|w| excess > w.1) {
                        worst =
                            Some((f.energy / reference.e_random, excess, f.low_frequency_power));
                    }
                }
                let (ratio, excess, lf) = worst.unwrap_or_default();
                println!(
                    "| {size}×{size} | {dim} | {spp} | {threads} | {:.6e} | {:.6e} | {:.5} | {:.4} | {:.3} s | {ratio:.5} | {:.1}% | {lf:.4} | {:.2} | {converged}/{} |",
                    reference.e_random,
                    reference.e_best,
                    reference.e_best / reference.e_random,
                    reference.lf_best,
                    median(times),
                    100.0 * excess,
                    lf_sum / args.repeats as f64 / reference.lf_best,
                    args.repeats
                );
            }
        }
    }
    println!(
        "\n(E/E_random, excess and LF of the run with the largest excess; mean LF over the runs, whose \
         spread is 1/sqrt(runs) of one mask's. Start: {:?}; schedule: {}; proposal: {:?}; {:?})",
        Init::from(args.init),
        if args.greedy {
            "greedy".to_string()
        } else {
            format!("{:?}", Schedule::default())
        },
        Proposal::default(),
        args.value_moves.value_moves()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unsteered_value_moves_keep_the_key_of_the_stored_references() {
        // The references stored before steering existed are keyed without `candidates`.
        let stored = include_str!("../../benches/references.json");
        let key = value_moves_key(&ValueMoves {
            candidates: 1,
            ..ValueMoves::default()
        });
        assert!(stored.contains(&format!(" {key} ")), "{key}");
        let steered = value_moves_key(&ValueMoves::default());
        assert!(steered.contains("candidates"), "{steered}");
    }
}
