//! Benchmarks of the mask core: energy evaluators, the annealer's swap attempts, and the fast
//! ΔE against the plain scalar implementation of the same ΔE (the baseline).

use std::hint::black_box;

use bluenoise::mask::{
    energy_exact, AnnealConfig, Annealer, Budget, EnergyParams, FastEnergy, ImageKernel, Mask,
    Schedule, DEFAULT_ANNEAL_TOLERANCE, DEFAULT_TOLERANCE,
};
use bluenoise::rng::Rng;
use bluenoise::tooling::research::swap_delta_scalar;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn energy(c: &mut Criterion) {
    let params = EnergyParams::default();
    let mut group = c.benchmark_group("energy_exact");
    for size in [16usize, 32] {
        let mask = Mask::white(size, size, 2, 1).unwrap();
        group.bench_function(format!("{size}x{size}_d2"), |b| {
            b.iter(|| energy_exact(black_box(&mask), &params))
        });
    }
    group.finish();
    let mut group = c.benchmark_group("energy_fast");
    for size in [64usize, 128] {
        let mask = Mask::white(size, size, 2, 1).unwrap();
        let eval = FastEnergy::new(size, size, 2, &params, DEFAULT_TOLERANCE).unwrap();
        group.bench_function(format!("{size}x{size}_d2"), |b| {
            b.iter(|| eval.evaluate(black_box(&mask)).unwrap())
        });
    }
    // At the annealer's tolerance: its recomputes of the running energy.
    let mask = Mask::white(128, 128, 2, 1).unwrap();
    let eval = FastEnergy::new(128, 128, 2, &params, DEFAULT_ANNEAL_TOLERANCE).unwrap();
    group.bench_function("128x128_d2_anneal_tolerance", |b| {
        b.iter(|| eval.evaluate(black_box(&mask)).unwrap())
    });
    group.finish();
}

/// An annealer in the middle of a long schedule (so the temperature barely moves while
/// criterion samples it).
fn annealer(size: usize, dim: usize) -> Annealer {
    let config = AnnealConfig {
        schedule: Schedule::Geometric {
            swaps_per_pixel: 1e6,
            start_acceptance: 0.05,
            end_ratio: 1e-3,
        },
        ..AnnealConfig::default()
    };
    let mut a = Annealer::new(Mask::stratified(size, size, dim, 1).unwrap(), config).unwrap();
    a.step(Budget::Swaps(16 * (size * size) as u64));
    a
}

fn anneal_swap(c: &mut Criterion) {
    let mut group = c.benchmark_group("anneal_swap");
    const SWAPS: u64 = 20_000;
    group.throughput(Throughput::Elements(SWAPS));
    for (size, dim) in [(64usize, 1usize), (128, 2), (128, 4)] {
        let mut a = annealer(size, dim);
        group.bench_function(format!("{size}x{size}_d{dim}"), |b| {
            b.iter(|| a.step(Budget::Swaps(SWAPS)))
        });
    }
    group.finish();
}

fn swap_delta(c: &mut Criterion) {
    const PAIRS: usize = 2_000;
    for (size, dim) in [(64usize, 1usize), (128, 2)] {
        let mut a = annealer(size, dim);
        let mut rng = Rng::new(3);
        let n = size * size;
        // Local pairs as the annealer proposes them (partner within ±3 px).
        let pairs: Vec<(usize, usize)> = (0..PAIRS)
            .map(|_| {
                let p = rng.index(n);
                let (x, y) = (p % size, p / size);
                let dx = rng.index(7) as i64 - 3;
                let dy = rng.index(7) as i64 - 3;
                let qx = (x as i64 + dx).rem_euclid(size as i64) as usize;
                let qy = (y as i64 + dy).rem_euclid(size as i64) as usize;
                (p, qy * size + qx)
            })
            .collect();
        let params = EnergyParams::default();
        let kernel =
            ImageKernel::new(size, size, params.sigma_image, DEFAULT_ANNEAL_TOLERANCE).unwrap();
        let mask = a.mask().clone();
        let mut group = c.benchmark_group("swap_delta");
        group.throughput(Throughput::Elements(PAIRS as u64));
        group.bench_function(format!("{size}x{size}_d{dim}"), |b| {
            b.iter(|| pairs.iter().map(|&(p, q)| a.swap_delta(p, q)).sum::<f64>())
        });
        group.finish();
        let mut group = c.benchmark_group("swap_delta_scalar");
        group.throughput(Throughput::Elements(PAIRS as u64));
        group.bench_function(format!("{size}x{size}_d{dim}"), |b| {
            b.iter(|| {
                pairs
                    .iter()
                    .map(|&(p, q)| swap_delta_scalar(&mask, &kernel, &params, p, q))
                    .sum::<f64>()
            })
        });
        group.finish();
    }
}

criterion_group!(benches, energy, anneal_swap, swap_delta);
criterion_main!(benches);
