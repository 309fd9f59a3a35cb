//! Experiment behind a method the annealer does *not* use (docs/notes/convergence.md, "A
//! low-rank surrogate of the sample kernel"): anneal on a Fourier approximation of the sample-space
//! kernel, whose ΔE costs J multiply-adds instead of a window of `exp`s, then judge the mask with
//! the exact energy.
//!
//! The sample term g(Δ) = exp(−‖Δ‖^{d/2}/σ_s²) with Δ in (−1, 1)^d is expanded in the Fourier
//! series of period 2, cut at |m_k| ≤ M: g(s − t) ≈ c₀ + Σ_m 2c_m (cos πm·s cos πm·t +
//! sin πm·s sin πm·t). Each pixel keeps its J features φ(s) and the field F(p) = Σ_q w(p−q) φ(s_q)
//! of its window, so a swap's surrogate ΔE is 2⟨c∘δ, F(p) − F(q) − w(p−q)·δ⟩ with δ = φ(s_q) − φ(s_p),
//! and an accepted swap updates the two windows' fields.
//!
//! `cargo run --release --no-default-features --features research --example surrogate_kernel -- size=64 dim=2 m=3
//! spp=1024 polish=32 erandom=3.222166e4 ebest=3.108751e4 lfbest=0.0115`
//!
//! `erandom`, `ebest`, `lfbest`: the convergence references (benches/references.json) that the
//! excess and LF ratio are reported against; `polish`: greedy attempts/px with the exact energy
//! afterwards.

mod common;
use common::list;

use std::f64::consts::PI;
use std::time::Instant;

use bluenoise::mask::{AnnealConfig, Annealer, Budget, EnergyParams, ImageKernel, Mask, Schedule};
use bluenoise::rng::Rng;
use bluenoise::tooling::converge::mask_figures;
use bluenoise::tooling::research::sample_term_f64;

/// The truncated Fourier series of the sample term.
struct FourierKernel {
    /// One frequency of each ±m pair, m ≠ 0.
    freqs: Vec<Vec<i32>>,
    /// 2·c_m per frequency.
    coef: Vec<f64>,
}

impl FourierKernel {
    fn new(dim: usize, m: i32, sigma_s: f64, grid: usize) -> Self {
        let side = (2 * m + 1) as usize;
        let freqs: Vec<Vec<i32>> = (0..side.pow(dim as u32))
            .map(|idx| {
                (0..dim)
                    .map(|k| ((idx / side.pow(k as u32)) % side) as i32 - m)
                    .collect::<Vec<i32>>()
            })
            .filter(|f| matches!(f.iter().find(|&&x| x != 0), Some(&x) if x > 0))
            .collect();
        // c_m = 2^−d ∫_{[−1,1]^d} g(Δ) cos(πm·Δ) dΔ by the midpoint rule.
        let h = 2.0 / grid as f64;
        let mut coef = vec![0.0; freqs.len()];
        let mut delta = vec![0.0; dim];
        for cell in 0..grid.pow(dim as u32) {
            for (k, x) in delta.iter_mut().enumerate() {
                *x = -1.0 + h * (((cell / grid.pow(k as u32)) % grid) as f64 + 0.5);
            }
            let norm = delta.iter().map(|x| x * x).sum::<f64>().sqrt();
            let g = (-norm.powf(dim as f64 / 2.0) / (sigma_s * sigma_s)).exp();
            for (f, c) in freqs.iter().zip(coef.iter_mut()) {
                let dot: f64 = f.iter().zip(&delta).map(|(&a, &b)| a as f64 * b).sum();
                *c += g * (PI * dot).cos();
            }
        }
        let scale = 2.0 * (h / 2.0).powi(dim as i32);
        coef.iter_mut().for_each(|c| *c *= scale);
        FourierKernel { freqs, coef }
    }

    /// J, the number of features.
    fn len(&self) -> usize {
        2 * self.freqs.len()
    }

    /// √|2c_m|·(cos πm·s, sin πm·s) per frequency.
    fn features(&self, s: &[f32], out: &mut [f32]) {
        for (i, f) in self.freqs.iter().enumerate() {
            let dot: f64 = f.iter().zip(s).map(|(&a, &b)| a as f64 * b as f64).sum();
            let a = self.coef[i].abs().sqrt();
            out[2 * i] = (a * (PI * dot).cos()) as f32;
            out[2 * i + 1] = (a * (PI * dot).sin()) as f32;
        }
    }

    /// The sign of each feature's coefficient.
    fn signs(&self) -> Vec<f32> {
        self.coef
            .iter()
            .flat_map(|&c| [if c < 0.0 { -1.0 } else { 1.0 }; 2])
            .collect()
    }
}

/// A mask annealed on the surrogate: values, features and fields per pixel.
struct Surrogate {
    size: usize,
    dim: usize,
    j: usize,
    signs: Vec<f32>,
    /// (dx, dy, w) of the image kernel's window (without 0).
    offsets: Vec<(i32, i32, f32)>,
    kernel: ImageKernel,
    values: Vec<f32>,
    phi: Vec<f32>,
    field: Vec<f32>,
    delta: Vec<f32>,
}

impl Surrogate {
    fn new(mask: &Mask, fourier: &FourierKernel, kernel: ImageKernel) -> Self {
        let (size, dim, j) = (mask.width(), mask.dim(), fourier.len());
        let reach = 8;
        let offsets: Vec<(i32, i32, f32)> = (-reach..=reach)
            .flat_map(|dy| (-reach..=reach).map(move |dx| (dx, dy)))
            .filter_map(|(dx, dy)| {
                let w = kernel.weight(dx, dy);
                (w > 0.0).then_some((dx, dy, w))
            })
            .collect();
        let n = size * size;
        let values = mask.values().to_vec();
        let mut phi = vec![0f32; n * j];
        for p in 0..n {
            fourier.features(
                &values[p * dim..(p + 1) * dim],
                &mut phi[p * j..(p + 1) * j],
            );
        }
        let mut s = Surrogate {
            size,
            dim,
            j,
            signs: fourier.signs(),
            offsets,
            kernel,
            values,
            phi,
            field: vec![0f32; n * j],
            delta: vec![0f32; j],
        };
        for p in 0..n {
            let (px, py) = s.xy(p);
            for &(dx, dy, w) in &s.offsets {
                let q = s.index(px + dx, py + dy);
                for i in 0..j {
                    s.field[p * j + i] += w * s.phi[q * j + i];
                }
            }
        }
        s
    }

    fn xy(&self, p: usize) -> (i32, i32) {
        ((p % self.size) as i32, (p / self.size) as i32)
    }

    fn index(&self, x: i32, y: i32) -> usize {
        let s = self.size as i32;
        y.rem_euclid(s) as usize * self.size + x.rem_euclid(s) as usize
    }

    /// Surrogate ΔE of swapping p and q; leaves δ in `self.delta` for [`Surrogate::apply`].
    fn swap_delta(&mut self, p: usize, q: usize) -> f64 {
        let ((px, py), (qx, qy)) = (self.xy(p), self.xy(q));
        let s = self.size as i32;
        let wrap = |d: i32| {
            let d = d.rem_euclid(s);
            if d > s / 2 {
                d - s
            } else {
                d
            }
        };
        let w = self.kernel.weight(wrap(qx - px), wrap(qy - py));
        let j = self.j;
        let mut sum = 0f32;
        for i in 0..j {
            let d = self.phi[q * j + i] - self.phi[p * j + i];
            self.delta[i] = d;
            sum += self.signs[i] * d * (self.field[p * j + i] - self.field[q * j + i] - w * d);
        }
        2.0 * sum as f64
    }

    /// Swaps p and q (after [`Surrogate::swap_delta`] of the same pair).
    fn apply(&mut self, p: usize, q: usize) {
        let ((px, py), (qx, qy)) = (self.xy(p), self.xy(q));
        let j = self.j;
        for &(dx, dy, w) in &self.offsets {
            let a = self.index(px + dx, py + dy);
            let b = self.index(qx + dx, qy + dy);
            for i in 0..j {
                self.field[a * j + i] += w * self.delta[i];
                self.field[b * j + i] -= w * self.delta[i];
            }
        }
        for i in 0..j {
            self.phi.swap(p * j + i, q * j + i);
        }
        for k in 0..self.dim {
            self.values.swap(p * self.dim + k, q * self.dim + k);
        }
    }
}

fn main() -> anyhow::Result<()> {
    let args = common::args();
    let size = list(&args, "size", "64")[0] as usize;
    let dim = list(&args, "dim", "2")[0] as usize;
    let m = list(&args, "m", "3")[0] as i32;
    let spp = list(&args, "spp", "1024")[0];
    let acc = list(&args, "acc", "0.2")[0];
    let end = list(&args, "end", "1e-3")[0];
    let radius = list(&args, "radius", "3")[0] as i32;
    let seed = list(&args, "seed", "1000")[0] as u64;
    let e_random = list(&args, "erandom", "NaN")[0];
    let e_best = list(&args, "ebest", "NaN")[0];
    let lf_best = list(&args, "lfbest", "NaN")[0];
    anyhow::ensure!(
        size >= 17,
        "size must be at least 17 (the window must not wrap)"
    );
    let params = EnergyParams::default();

    let fourier = FourierKernel::new(dim, m, params.sigma_sample, if dim <= 2 { 400 } else { 40 });
    // The approximation's error on random pairs, less its mean (a constant drops out of ΔE).
    let mut rng = Rng::new(5);
    let (mut fa, mut fb) = (vec![0f32; fourier.len()], vec![0f32; fourier.len()]);
    let signs = fourier.signs();
    let errors: Vec<f64> = (0..20_000)
        .map(|_| {
            let a: Vec<f32> = (0..dim).map(|_| rng.next_f32()).collect();
            let b: Vec<f32> = (0..dim).map(|_| rng.next_f32()).collect();
            fourier.features(&a, &mut fa);
            fourier.features(&b, &mut fb);
            let approx: f64 = (0..fa.len())
                .map(|i| (signs[i] * fa[i] * fb[i]) as f64)
                .sum();
            sample_term_f64(&a, &b, params.sigma_sample, params.sample_distance) - approx
        })
        .collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let rms = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / errors.len() as f64).sqrt();
    let max = errors.iter().map(|e| (e - mean).abs()).fold(0.0, f64::max);
    println!(
        "M = {m}: {} features, sample-term error on random pairs rms {rms:.4}, max {max:.4}",
        fourier.len()
    );

    let start = Mask::stratified(size, size, dim, seed)?;
    let kernel = ImageKernel::new(size, size, params.sigma_image, 1e-2)?;
    let n = size * size;
    let t1 = Instant::now();
    let mut sur = Surrogate::new(&start, &fourier, kernel);
    let side = 2 * radius + 1;
    let propose = |rng: &mut Rng| loop {
        let p = rng.index(n);
        let o = rng.index((side * side) as usize) as i32;
        let (dx, dy) = (o % side - radius, o / side - radius);
        if (dx, dy) != (0, 0) {
            let (px, py) = ((p % size) as i32, (p / size) as i32);
            let s = size as i32;
            return (
                p,
                ((py + dy).rem_euclid(s) * s + (px + dx).rem_euclid(s)) as usize,
            );
        }
    };
    let mut rng = Rng::new(seed ^ 0x5eed);
    // T₀ as the annealer sets it: the mean uphill ΔE accepted with probability `acc`.
    let uphill: Vec<f64> = (0..2000)
        .map(|_| {
            let (p, q) = propose(&mut rng);
            sur.swap_delta(p, q)
        })
        .filter(|&d| d > 0.0)
        .collect();
    let t0 = uphill.iter().sum::<f64>() / uphill.len().max(1) as f64 / (1.0 / acc).ln();
    let total = (spp * n as f64) as u64;
    let mut accepted = 0u64;
    for t in 0..total {
        let temperature = t0 * end.powf(t as f64 / total as f64);
        let (p, q) = propose(&mut rng);
        let d = sur.swap_delta(p, q);
        let x = d / temperature;
        if d <= 0.0 || (x < 37.0 && rng.next_f64() < (-x).exp()) {
            sur.apply(p, q);
            accepted += 1;
        }
    }
    let secs = t1.elapsed().as_secs_f64();
    let mask = Mask::new(size, size, dim, sur.values)?;
    let report = |label: String, mask: &Mask| -> anyhow::Result<()> {
        let f = mask_figures(mask, &params)?;
        println!(
            "{label}: E/E_random {:.5}, excess {:.2}%, LF {:.4} ({:.2}x LF_best)",
            f.energy / e_random,
            100.0 * (f.energy - e_best) / (e_random - e_best),
            f.low_frequency_power,
            f.low_frequency_power / lf_best
        );
        Ok(())
    };
    report(
        format!(
            "surrogate, {spp} attempts/px: {secs:.3} s ({:.2} M attempts/s, 1 thread, scalar), \
             acceptance {:.3}",
            total as f64 / secs / 1e6,
            accepted as f64 / total as f64
        ),
        &mask,
    )?;
    // Greedy swaps with the exact (truncated) energy from the surrogate's mask.
    let polish = list(&args, "polish", "0")[0];
    if polish > 0.0 {
        let t2 = Instant::now();
        let config = AnnealConfig {
            schedule: Schedule::Greedy {
                swaps_per_pixel: polish,
            },
            seed,
            ..AnnealConfig::default()
        };
        let mut annealer = Annealer::new(mask, config)?;
        annealer.step(Budget::Swaps((polish * n as f64) as u64));
        let label = format!(
            "+ exact greedy, {polish} attempts/px: {:.3} s",
            t2.elapsed().as_secs_f64()
        );
        report(label, annealer.mask())?;
    }
    Ok(())
}
