//! Experiment: masks over time under an exponential moving average (TAA-like accumulation).
//!
//! Every pixel p of a W×H image estimates ∫ f_p(u) du with one sample a frame, u the mask's
//! value at p for that frame used directly (no shift), and the frames are blended by an EMA
//! y_t = α f_p(u_t) + (1 − α) y_{t−1} (y_0 = the first frame's estimate). The error image
//! e_t = y_t − ∫ f_p is measured over frames 16..64: RMSE, and the low-pass RMSE (e_t blurred by
//! a wrapped Gaussian of σ = 1 px, as `render::metrics`). Samplers: white noise; one 2-D mask
//! unchanged every frame; the same mask shifted every frame by the R2 sequence (golden ratio at
//! d = 1); and volumes made by `generate_volume` with the paper's energy and the filter energy
//! adapted to the EMA. Ratios are to the R2-shifted mask.
//!
//! `cargo run --release --no-default-features --features research --example temporal_ema -- size=64 dim=1
//! alpha=0.1 spp=64 product=1`

use std::time::Instant;

use bluenoise::mask::{
    generate, generate_volume, Combine, Filter, GenerateSpec, Mask, Schedule, Volume, VolumeEnergy,
    VolumeSpec,
};
use bluenoise::render::blur_wrapped;
use bluenoise::rng::Rng;

fn arg(name: &str, default: &str) -> String {
    std::env::args()
        .skip(1)
        .find_map(|a| a.strip_prefix(&format!("{name}=")).map(str::to_string))
        .unwrap_or_else(|| default.to_string())
}

/// The test integrands: f_p(u), smooth in p so that neighbouring pixels integrate alike.
fn integrand(kind: usize, x: f64, y: f64, u: &[f32]) -> f64 {
    let tau = std::f64::consts::TAU;
    match kind {
        // A step whose threshold moves across the image (a shadow edge over a light's extent).
        0 => {
            let theta = 0.5 + 0.35 * (tau * x).sin() * (tau * y).cos();
            f64::from(u[0] as f64 <= theta)
        }
        // A smooth lobe whose centre moves.
        1 => {
            let c = 0.5 + 0.3 * (tau * (x + y)).cos();
            let d = u[0] as f64 - c;
            (-(d * d) / (2.0 * 0.12 * 0.12)).exp()
        }
        // d = 2: a disk light seen from moving positions (visibility of a soft shadow).
        _ => {
            let (cx, cy) = (0.5 + 0.3 * (tau * x).cos(), 0.5 + 0.3 * (tau * y).sin());
            let (dx, dy) = (u[0] as f64 - cx, u.get(1).map_or(0.5, |v| *v as f64) - cy);
            f64::from(dx * dx + dy * dy <= 0.3 * 0.3)
        }
    }
}

fn reference(kind: usize, x: f64, y: f64, dim: usize) -> f64 {
    let n = if dim == 1 { 8192 } else { 384 };
    let mut sum = 0.0;
    let count = if dim == 1 { n } else { n * n };
    for i in 0..count {
        let u = [
            ((i % n) as f64 + 0.5) as f32 / n as f32,
            ((i / n) as f64 + 0.5) as f32 / n as f32,
        ];
        sum += integrand(kind, x, y, &u[..dim]);
    }
    sum / count as f64
}

/// One frame's samples: the values each pixel uses at frame t.
type Sampler<'a> = Box<dyn Fn(usize, usize) -> Vec<f32> + 'a>;

fn measure(
    sampler: &Sampler,
    kind: usize,
    size: usize,
    dim: usize,
    alpha: f64,
    refs: &[f64],
) -> (f64, f64) {
    let n = size * size;
    let mut ema = vec![0.0f64; n];
    let (mut se, mut sl, mut count) = (0.0, 0.0, 0usize);
    for t in 0..64 {
        let u = sampler(t, n);
        for p in 0..n {
            let (x, y) = (
                (p % size) as f64 / size as f64,
                (p / size) as f64 / size as f64,
            );
            let f = integrand(kind, x, y, &u[p * dim..(p + 1) * dim]);
            ema[p] = if t == 0 {
                f
            } else {
                alpha * f + (1.0 - alpha) * ema[p]
            };
        }
        if t >= 16 {
            let mut err: Vec<f64> = (0..n).map(|p| ema[p] - refs[p]).collect();
            se += err.iter().map(|e| e * e).sum::<f64>();
            blur_wrapped(&mut err, size, size, 1, 1.0);
            sl += err.iter().map(|e| e * e).sum::<f64>();
            count += n;
        }
    }
    ((se / count as f64).sqrt(), (sl / count as f64).sqrt())
}

fn main() -> anyhow::Result<()> {
    let size: usize = arg("size", "64").parse()?;
    let dim: usize = arg("dim", "1").parse()?;
    let alpha: f64 = arg("alpha", "0.1").parse()?;
    let spp: f64 = arg("spp", "64").parse()?;
    let seed: u64 = arg("seed", "1").parse()?;
    let product = arg("product", "0") == "1";
    let frames = 64;
    let schedule = Schedule::default().with_swaps_per_pixel(spp);
    let start = Instant::now();
    let mask = generate(&GenerateSpec {
        width: size,
        height: size,
        dim,
        seed,
        schedule,
        threads: 2,
        ..GenerateSpec::default()
    })?;
    eprintln!("2-D mask: {:.2} s", start.elapsed().as_secs_f64());
    let base = VolumeSpec {
        width: size,
        height: size,
        frames,
        dim,
        seed,
        schedule,
        threads: 2,
        ..VolumeSpec::default()
    };
    let mut volumes: Vec<(String, Volume)> = Vec::new();
    let ema = Filter::Ema { alpha };
    let mut energies = vec![
        ("volume paper σ_t=1.5".to_string(), VolumeEnergy::default()),
        (
            format!("volume filter gauss:1 ema:{alpha} separate:0.5"),
            VolumeEnergy::Filter {
                spatial: Filter::Gauss { sigma: 1.0 },
                temporal: ema,
                combine: Combine::Separate {
                    spatial_weight: 0.5,
                },
            },
        ),
    ];
    if product {
        energies.push((
            format!("volume filter gauss:1 ema:{alpha} product"),
            VolumeEnergy::Filter {
                spatial: Filter::Gauss { sigma: 1.0 },
                temporal: ema,
                combine: Combine::Product,
            },
        ));
    }
    for (name, energy) in energies {
        let start = Instant::now();
        let v = generate_volume(&VolumeSpec { energy, ..base })?;
        eprintln!("{name}: {:.2} s", start.elapsed().as_secs_f64());
        volumes.push((name, v));
    }
    // R2: the golden ratio at d = 1, the plastic number's powers at d = 2.
    let r2: Vec<f64> = if dim == 1 {
        vec![0.618_033_988_749_894_9]
    } else {
        let g = 1.324_717_957_244_746;
        vec![1.0 / g, 1.0 / (g * g)]
    };
    let shifted = |m: &Mask, t: usize, n: usize| -> Vec<f32> {
        (0..n * dim)
            .map(|i| {
                let v = m.values()[i] as f64 + t as f64 * r2[i % dim];
                (v.fract() as f32).min(bluenoise::mask::BELOW_ONE)
            })
            .collect()
    };
    let mut samplers: Vec<(String, Sampler)> = vec![
        (
            "white".into(),
            Box::new(|t, n| {
                let mut rng = Rng::new(1000 + t as u64);
                (0..n * dim).map(|_| rng.next_f32()).collect()
            }),
        ),
        (
            "2-D mask, same every frame".into(),
            Box::new(|_, _| mask.values().to_vec()),
        ),
        (
            "2-D mask + R2 shift".into(),
            Box::new(|t, n| shifted(&mask, t, n)),
        ),
    ];
    for (name, v) in &volumes {
        samplers.push((
            name.clone(),
            Box::new(move |t, _| v.slice_values(t % frames).to_vec()),
        ));
    }
    let kinds: Vec<usize> = if dim == 1 { vec![0, 1] } else { vec![2] };
    let names = ["step", "lobe", "disk"];
    println!("| integrand | sampler | RMSE | low-pass RMSE | RMSE / R2 | low-pass / R2 |");
    println!("|---|---|---|---|---|---|");
    for kind in kinds {
        let refs: Vec<f64> = (0..size * size)
            .map(|p| {
                let (x, y) = (
                    (p % size) as f64 / size as f64,
                    (p / size) as f64 / size as f64,
                );
                reference(kind, x, y, dim)
            })
            .collect();
        let results: Vec<(String, (f64, f64))> = samplers
            .iter()
            .map(|(name, s)| (name.clone(), measure(s, kind, size, dim, alpha, &refs)))
            .collect();
        let r2 = results[2].1;
        for (name, (rmse, low)) in &results {
            println!(
                "| {} | {name} | {rmse:.5} | {low:.5} | {:.3} | {:.3} |",
                names[kind],
                rmse / r2.0,
                low / r2.1
            );
        }
    }
    Ok(())
}
