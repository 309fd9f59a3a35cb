//! Experiment: value moves *guided* by a first-order estimate of ΔE, with the plain scalar ΔE,
//! compared at equal attempts (docs/notes/value-moves.md, "Guided value moves").
//!
//! With F_p(s) = Σ_q k(p,q) g(s, s_q) (pixel p's potential for the value s) and G_p = ∇F_p(s_p),
//! a value move a ↔ b (b outside a's window) has ΔE ≈ 2 (G_a − G_b)·(s_b − s_a). The annealer of
//! this example (64×64 or any size, d = 2, plain distance, 30% local swaps among the 8
//! neighbours, 70% value moves among the `k` exact nearest values, geometric cooling from start
//! acceptance `acc` to `end` × T₀) picks each value move's partner by `guide`:
//!
//! - `guide=0`: one of the k nearest values, uniformly (the library's value move);
//! - `guide=1`: a's side only, the first of up to 32 draws with G_a·δ < 0;
//! - `guide=2`: a's side only, the best G_a·δ of `m` draws;
//! - `guide=3`: both sides, the best (G_a − G_b)·δ of `m` draws, G computed exactly per draw;
//! - `guide=4`: as 3 from a stored field recomputed every `refresh` attempts per pixel (and, with
//!   `upd=1`, at both pixels of every accepted swap);
//! - `guide=5`: the best (B_a − B_b)·δ of `m` draws, B the mask's values minus ½ blurred by a
//!   wrapped Gaussian of σ = `blur` pixels (2 by default), recomputed every `refresh` attempts
//!   per pixel: steering towards a balanced mask, what the annealer's steered value moves do
//!   (`mask::balance`).
//!
//! `out=DIR` writes each run's mask there (`g{guide}_m{m}_s{seed}_spp{spp}.npy`).
//!
//! `cargo run --release --no-default-features --features research --example guided_moves -- size=64 spp=192
//! guide=0,3 m=8 seeds=1000,1001 erandom=3.222166e4 ebest=3.104147e4 lfbest=0.0025`

mod common;
use common::{list, metropolis_swap};

use std::time::Instant;

use bluenoise::mask::{EnergyParams, ImageKernel, Mask};
use bluenoise::rng::Rng;
use bluenoise::tooling::converge::mask_figures;
use bluenoise::tooling::research::swap_delta_scalar;

/// The model of one run: kernel offsets, the exact nearest values, the mask and its holders.
struct Run<'a> {
    size: usize,
    offsets: &'a [(i64, i64, f64)],
    knn: &'a [Vec<usize>],
    start: &'a Mask,
    sigma_s2: f64,
    /// σ of the low-pass filter of `guide=5`, in pixels.
    blur: f64,
    /// A folder to write each run's mask to, if any.
    out: Option<String>,
}

impl Run<'_> {
    /// G at pixel p (up to a positive factor): Σ_q k g(‖s_q − s_p‖) (s_q − s_p)/‖s_q − s_p‖.
    fn gradient(&self, mask: &Mask, p: usize) -> [f64; 2] {
        let s = self.size as i64;
        let (px, py) = ((p % self.size) as i64, (p / self.size) as i64);
        let sp = mask.pixel(p);
        let mut g = [0.0; 2];
        for &(dx, dy, w) in self.offsets {
            let q = ((py + dy).rem_euclid(s) * s + (px + dx).rem_euclid(s)) as usize;
            let sq = mask.pixel(q);
            let (ex, ey) = ((sq[0] - sp[0]) as f64, (sq[1] - sp[1]) as f64);
            let r = (ex * ex + ey * ey).sqrt();
            if r > 0.0 {
                let f = w * (-r / self.sigma_s2).exp() / r;
                g[0] += f * ex;
                g[1] += f * ey;
            }
        }
        g
    }
}

struct Guide {
    kind: u32,
    m: usize,
}

/// The mask's values minus their mean, blurred by a Gaussian of σ = `sigma` px (wrapped).
fn blurred(mask: &Mask, size: usize, sigma: f64) -> Vec<[f64; 2]> {
    let r = (3.0 * sigma).ceil() as i64;
    let taps: Vec<f64> = (-r..=r)
        .map(|i| (-(i * i) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let norm: f64 = taps.iter().sum();
    let n = size * size;
    let mean = [0.5, 0.5];
    let s = size as i64;
    let mut tmp = vec![[0.0; 2]; n];
    for y in 0..s {
        for x in 0..s {
            let mut acc = [0.0; 2];
            for (i, t) in taps.iter().enumerate() {
                let q = (y * s + (x + i as i64 - r).rem_euclid(s)) as usize;
                let v = mask.pixel(q);
                acc[0] += t * (v[0] as f64 - mean[0]);
                acc[1] += t * (v[1] as f64 - mean[1]);
            }
            tmp[(y * s + x) as usize] = [acc[0] / norm, acc[1] / norm];
        }
    }
    let mut out = vec![[0.0; 2]; n];
    for y in 0..s {
        for x in 0..s {
            let mut acc = [0.0; 2];
            for (i, t) in taps.iter().enumerate() {
                let q = ((y + i as i64 - r).rem_euclid(s) * s + x) as usize;
                acc[0] += t * tmp[q][0];
                acc[1] += t * tmp[q][1];
            }
            out[(y * s + x) as usize] = [acc[0] / norm, acc[1] / norm];
        }
    }
    out
}

fn main() -> anyhow::Result<()> {
    let args = common::args();
    let size = list(&args, "size", "64")[0] as usize;
    let k = list(&args, "k", "64")[0] as usize;
    let e_random = list(&args, "erandom", "1")[0];
    let e_best = list(&args, "ebest", "0")[0];
    let lf_best = list(&args, "lfbest", "1")[0];
    let acc0 = list(&args, "acc", "0.02")[0];
    let end = list(&args, "end", "3e-4")[0];
    let params = EnergyParams::default();
    let kernel = ImageKernel::new(size, size, params.sigma_image, 1e-2)?;
    let n = size * size;
    let mut offsets = Vec::new();
    for dy in -8i64..=8 {
        for dx in -8i64..=8 {
            let w = kernel.weight(dx as i32, dy as i32);
            if (dx, dy) != (0, 0) && w != 0.0 {
                offsets.push((dx, dy, w as f64));
            }
        }
    }
    println!("seed\tspp\tguide\tm\trefresh\tupd\tseconds\tE/E_random\texcess\tLF\tLF/LF_best\tacceptance");
    for seed in list(&args, "seeds", "1000") {
        let seed = seed as u64;
        let start = Mask::stratified(size, size, 2, seed)?;
        let knn: Vec<Vec<usize>> = (0..n)
            .map(|i| {
                let v = start.pixel(i);
                let mut d: Vec<(f32, usize)> = (0..n)
                    .filter(|&j| j != i)
                    .map(|j| {
                        let u = start.pixel(j);
                        ((v[0] - u[0]).powi(2) + (v[1] - u[1]).powi(2), j)
                    })
                    .collect();
                d.select_nth_unstable_by(k, |a, b| a.0.total_cmp(&b.0));
                d[..k].iter().map(|&(_, j)| j).collect()
            })
            .collect();
        let run = Run {
            size,
            offsets: &offsets,
            knn: &knn,
            start: &start,
            sigma_s2: params.sigma_sample * params.sigma_sample,
            blur: list(&args, "blur", "2")[0],
            out: args.get("out").cloned(),
        };
        for spp in list(&args, "spp", "64") {
            for kind in list(&args, "guide", "0,3") {
                for m in list(&args, "m", "8") {
                    for refresh in list(&args, "refresh", "1") {
                        for upd in list(&args, "upd", "0") {
                            let guide = Guide {
                                kind: kind as u32,
                                m: m as usize,
                            };
                            anneal(
                                &run,
                                &guide,
                                spp,
                                seed,
                                (acc0, end),
                                refresh,
                                upd > 0.0,
                                &params,
                                (e_random, e_best, lf_best),
                            )?;
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn anneal(
    run: &Run<'_>,
    guide: &Guide,
    spp: f64,
    seed: u64,
    (acc0, end): (f64, f64),
    refresh: f64,
    update: bool,
    params: &EnergyParams,
    (e_random, e_best, lf_best): (f64, f64, f64),
) -> anyhow::Result<()> {
    let (size, n, k) = (run.size, run.size * run.size, run.knn[0].len());
    let kernel = ImageKernel::new(size, size, params.sigma_image, 1e-2)?;
    let t = Instant::now();
    let mut mask = run.start.clone();
    let mut pos: Vec<usize> = (0..n).collect();
    let mut id: Vec<usize> = (0..n).collect();
    let mut rng = Rng::new(seed);
    let blur_sigma = run.blur;
    let mut field: Vec<[f64; 2]> = (0..n).map(|p| run.gradient(&mask, p)).collect();
    let s = size as i64;
    let score = |ga: [f64; 2], gb: [f64; 2], sa: &[f32], sb: &[f32]| {
        (ga[0] - gb[0]) * (sb[0] - sa[0]) as f64 + (ga[1] - gb[1]) * (sb[1] - sa[1]) as f64
    };
    let propose = |rng: &mut Rng, pos: &[usize], id: &[usize], mask: &Mask, field: &[[f64; 2]]| {
        let a = rng.index(n);
        if rng.next_f64() >= 0.7 {
            loop {
                let o = rng.index(9) as i64;
                let (dx, dy) = (o % 3 - 1, o / 3 - 1);
                if (dx, dy) != (0, 0) {
                    let x = ((a % size) as i64 + dx).rem_euclid(s);
                    let y = ((a / size) as i64 + dy).rem_euclid(s);
                    return (a, (y * s + x) as usize);
                }
            }
        }
        let cands = &run.knn[id[a]];
        let sa = mask.pixel(a);
        let draw = |rng: &mut Rng| pos[cands[rng.index(k)]];
        let zero = [0.0; 2];
        let best_of = |rng: &mut Rng, rate: &dyn Fn(usize) -> f64| {
            let mut best = draw(rng);
            let mut best_score = rate(best);
            for _ in 1..guide.m {
                let b = draw(rng);
                let sc = rate(b);
                if sc < best_score {
                    (best, best_score) = (b, sc);
                }
            }
            (a, best)
        };
        match guide.kind {
            1 => {
                let ga = run.gradient(mask, a);
                for _ in 0..32 {
                    let b = draw(rng);
                    if score(ga, zero, sa, mask.pixel(b)) < 0.0 {
                        return (a, b);
                    }
                }
                (a, draw(rng))
            }
            2 => {
                let ga = run.gradient(mask, a);
                best_of(rng, &|b| score(ga, zero, sa, mask.pixel(b)))
            }
            3 => {
                let ga = run.gradient(mask, a);
                best_of(rng, &|b| {
                    score(ga, run.gradient(mask, b), sa, mask.pixel(b))
                })
            }
            4 => best_of(rng, &|b| score(field[a], field[b], sa, mask.pixel(b))),
            // The blurred field: the swap's first-order change of Σ B² is 2 (B_a − B_b)·δ·c.
            5 => best_of(rng, &|b| score(field[a], field[b], sa, mask.pixel(b))),
            _ => (a, draw(rng)),
        }
    };
    let uphill: Vec<f64> = (0..2000)
        .map(|_| {
            let (a, b) = propose(&mut rng, &pos, &id, &mask, &field);
            swap_delta_scalar(&mask, &kernel, params, a, b)
        })
        .filter(|&d| d > 0.0)
        .collect();
    let t0 = uphill.iter().sum::<f64>() / uphill.len() as f64 / (1.0 / acc0).ln();
    let total = (spp * n as f64) as u64;
    let every = ((refresh * n as f64) as u64).max(1);
    let mut accepted = 0u64;
    for i in 0..total {
        if guide.kind == 4 && i % every == 0 {
            for (p, g) in field.iter_mut().enumerate() {
                *g = run.gradient(&mask, p);
            }
        }
        if guide.kind == 5 && i % every == 0 {
            field = blurred(&mask, size, blur_sigma);
        }
        let temperature = t0 * end.powf(i as f64 / total as f64);
        let (a, b) = propose(&mut rng, &pos, &id, &mask, &field);
        if a == b {
            continue;
        }
        let d = swap_delta_scalar(&mask, &kernel, params, a, b);
        if metropolis_swap(
            &mut mask,
            (&mut id, &mut pos),
            &mut rng,
            (a, b),
            d,
            temperature,
        ) {
            accepted += 1;
            if update && guide.kind == 4 {
                field[a] = run.gradient(&mask, a);
                field[b] = run.gradient(&mask, b);
            }
        }
    }
    let secs = t.elapsed().as_secs_f64();
    if let Some(dir) = &run.out {
        let path = format!("{dir}/g{}_m{}_s{seed}_spp{spp}.npy", guide.kind, guide.m);
        bluenoise::io::write_npy(std::path::Path::new(&path), &mask, true)?;
    }
    let f = mask_figures(&mask, params)?;
    println!(
        "{seed}\t{spp}\t{}\t{}\t{refresh}\t{}\t{secs:.1}\t{:.5}\t{:.2}%\t{:.4}\t{:.2}\t{:.3}",
        guide.kind,
        guide.m,
        u8::from(update),
        f.energy / e_random,
        100.0 * (f.energy - e_best) / (e_random - e_best),
        f.low_frequency_power,
        f.low_frequency_power / lf_best,
        accepted as f64 / total as f64,
    );
    Ok(())
}
