//! Experiment: mix "value-local" proposals (swap a pixel with the pixel holding one of its
//! value's K nearest values, anywhere in the mask) into the local ones, with the plain scalar
//! ΔE, and compare the exact figures at equal attempts.
//!
//! `cargo run --release --no-default-features --features research --example value_moves -- size=64 spp=256
//! frac=0,0.2 k=8 erandom=3.222166e4 ebest=3.108751e4 lfbest=0.0115`

mod common;
use common::{list, metropolis_swap};

use std::time::Instant;

use bluenoise::mask::{EnergyParams, ImageKernel, Mask};
use bluenoise::rng::Rng;
use bluenoise::tooling::converge::mask_figures;
use bluenoise::tooling::research::{curve_key, swap_delta_scalar};

fn main() -> anyhow::Result<()> {
    let args = common::args();
    let size = list(&args, "size", "64")[0] as usize;
    let dim = list(&args, "dim", "2")[0] as usize;
    let k = list(&args, "k", "8")[0] as usize;
    let seed = list(&args, "seed", "1000")[0] as u64;
    let e_random = list(&args, "erandom", "1")[0];
    let e_best = list(&args, "ebest", "0")[0];
    let lf_best = list(&args, "lfbest", "1")[0];
    // 0: value partners anywhere; D > 0: among the pixels within Chebyshev distance D.
    let reach = list(&args, "reach", "0")[0] as i64;
    let params = EnergyParams::default();
    let kernel = ImageKernel::new(size, size, params.sigma_image, 1e-2)?;
    let n = size * size;
    let start = Mask::stratified(size, size, dim, seed)?;
    let curve = list(&args, "curve", "0")[0] > 0.0;
    // Positions along the ordered start's curve (Hilbert at d = 2).
    let mut by_curve: Vec<(u128, usize)> = (0..n).map(|i| (curve_key(start.pixel(i)), i)).collect();
    by_curve.sort_unstable();
    let mut curve_rank = vec![0usize; n];
    for (r, &(_, i)) in by_curve.iter().enumerate() {
        curve_rank[i] = r;
    }
    // K nearest values of each value (ids = start pixels), or its K curve neighbours.
    let knn: Vec<Vec<usize>> = (0..n)
        .map(|i| {
            if curve {
                let r = curve_rank[i] as i64;
                let half = (k / 2) as i64;
                return (-half..=half)
                    .filter(|&o| o != 0)
                    .map(|o| {
                        let t = r + o;
                        let t = if t < 0 || t >= n as i64 { r - o } else { t };
                        by_curve[t as usize].1
                    })
                    .collect();
            }
            let v = start.pixel(i);
            let mut d: Vec<(f32, usize)> = (0..n)
                .filter(|&j| j != i)
                .map(|j| {
                    let u = start.pixel(j);
                    (v.iter().zip(u).map(|(a, b)| (a - b) * (a - b)).sum(), j)
                })
                .collect();
            d.select_nth_unstable_by(k, |a, b| a.0.total_cmp(&b.0));
            d[..k].iter().map(|&(_, j)| j).collect()
        })
        .collect();
    for spp in list(&args, "spp", "256") {
        for frac in list(&args, "frac", "0,0.2") {
            let t = Instant::now();
            let mut mask = start.clone();
            let mut pos: Vec<usize> = (0..n).collect();
            let mut id: Vec<usize> = (0..n).collect();
            let mut rng = Rng::new(seed);
            let radius = 3i64;
            let side = 2 * radius + 1;
            let propose = |rng: &mut Rng,
                           pos: &[usize],
                           id: &[usize],
                           mask: &Mask|
             -> (usize, usize) {
                let a = rng.index(n);
                if rng.next_f64() < frac {
                    if reach == 0 {
                        let j = knn[id[a]][rng.index(k)];
                        return (a, pos[j]);
                    }
                    let v = mask.pixel(a);
                    let s = size as i64;
                    let (ax, ay) = ((a % size) as i64, (a / size) as i64);
                    let mut near: Vec<(f32, usize)> = Vec::new();
                    for dy in -reach..=reach {
                        for dx in -reach..=reach {
                            if (dx, dy) == (0, 0) {
                                continue;
                            }
                            let b =
                                ((ay + dy).rem_euclid(s) * s + (ax + dx).rem_euclid(s)) as usize;
                            let u = mask.pixel(b);
                            near.push((v.iter().zip(u).map(|(x, y)| (x - y) * (x - y)).sum(), b));
                        }
                    }
                    near.select_nth_unstable_by(k, |x, y| x.0.total_cmp(&y.0));
                    return (a, near[rng.index(k)].1);
                }
                loop {
                    let o = rng.index((side * side) as usize) as i64;
                    let (dx, dy) = (o % side - radius, o / side - radius);
                    if (dx, dy) != (0, 0) {
                        let s = size as i64;
                        let x = ((a % size) as i64 + dx).rem_euclid(s);
                        let y = ((a / size) as i64 + dy).rem_euclid(s);
                        return (a, (y * s + x) as usize);
                    }
                }
            };
            let uphill: Vec<f64> = (0..2000)
                .map(|_| {
                    let (a, b) = propose(&mut rng, &pos, &id, &mask);
                    swap_delta_scalar(&mask, &kernel, &params, a, b)
                })
                .filter(|&d| d > 0.0)
                .collect();
            let t0 = uphill.iter().sum::<f64>() / uphill.len() as f64 / 5f64.ln();
            let total = (spp * n as f64) as u64;
            let mut accepted = [0u64; 2];
            let mut tried = [0u64; 2];
            for t in 0..total {
                let temperature = t0 * 1e-3f64.powf(t as f64 / total as f64);
                let (a, b) = propose(&mut rng, &pos, &id, &mask);
                if a == b {
                    continue;
                }
                let kind = usize::from(
                    (a % size)
                        .abs_diff(b % size)
                        .min(size - (a % size).abs_diff(b % size))
                        > 3
                        || (a / size)
                            .abs_diff(b / size)
                            .min(size - (a / size).abs_diff(b / size))
                            > 3,
                );
                tried[kind] += 1;
                let d = swap_delta_scalar(&mask, &kernel, &params, a, b);
                if metropolis_swap(
                    &mut mask,
                    (&mut id, &mut pos),
                    &mut rng,
                    (a, b),
                    d,
                    temperature,
                ) {
                    accepted[kind] += 1;
                }
            }
            let secs = t.elapsed().as_secs_f64();
            let f = mask_figures(&mask, &params)?;
            println!(
                "spp {spp} frac {frac} k {k} reach {reach}: {secs:.1} s, E/E_random {:.5}, excess {:.2}%, LF {:.4} \
                 ({:.2}x); acceptance local {:.4}, far {:.4}",
                f.energy / e_random,
                100.0 * (f.energy - e_best) / (e_random - e_best),
                f.low_frequency_power,
                f.low_frequency_power / lf_best,
                accepted[0] as f64 / tried[0].max(1) as f64,
                accepted[1] as f64 / tried[1].max(1) as f64,
            );
        }
    }
    Ok(())
}
