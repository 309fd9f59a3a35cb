//! The mean squared error of a randomly shifted N-point 2-D rank-1 lattice (1, z₂) on random
//! half-plane heavisides (a uniform direction through a uniform point of the unit square), for
//! every odd z₂: the searched vector (`sampling::lattice::generating_vector`) against the
//! extensible one's z₂ = 364981 mod N, and iid points as the reference. Behind the choice of
//! searched vectors up to 8192 points (docs/notes/samplers.md, "Lattice vectors").
//!
//! `cargo run --release --features research --example lattice_edges`

use bluenoise::sampling::lattice::{generating_vector, HICKERNELL_VECTOR};

/// Area of {x ∈ [0,1]² : n · x ≥ c} (the square clipped by the half-plane).
fn area(nx: f64, ny: f64, c: f64) -> f64 {
    let corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
    let mut poly: Vec<(f64, f64)> = Vec::new();
    for i in 0..4 {
        let (a, b) = (corners[i], corners[(i + 1) % 4]);
        let fa = nx * a.0 + ny * a.1 - c;
        let fb = nx * b.0 + ny * b.1 - c;
        if fa >= 0.0 {
            poly.push(a);
        }
        if (fa >= 0.0) != (fb >= 0.0) {
            let t = fa / (fa - fb);
            poly.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
        }
    }
    let mut s = 0.0;
    for i in 0..poly.len() {
        let ((x0, y0), (x1, y1)) = (poly[i], poly[(i + 1) % poly.len()]);
        s += x0 * y1 - x1 * y0;
    }
    s.abs() / 2.0
}

fn main() {
    let trials = 4000;
    let mut rng = bluenoise::rng::Rng::new(7);
    println!(
        "| N | searched z₂ | its MSE | extensible z₂ | its MSE | best z₂ | its MSE | iid MSE |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for n in [8u64, 16, 32, 64, 128] {
        // (normal, offset, shift) per trial.
        let cases: Vec<(f64, f64, f64, f64, f64)> = (0..trials)
            .map(|_| {
                let theta = std::f64::consts::TAU * rng.next_f64();
                let (px, py) = (rng.next_f64(), rng.next_f64());
                let (nx, ny) = (theta.cos(), theta.sin());
                (nx, ny, nx * px + ny * py, rng.next_f64(), rng.next_f64())
            })
            .collect();
        let mse = |z2: u64| {
            cases
                .iter()
                .map(|&(nx, ny, c, sx, sy)| {
                    let inside = (0..n)
                        .filter(|&k| {
                            let x = (k as f64 / n as f64 + sx).fract();
                            let y = ((k * z2 % n) as f64 / n as f64 + sy).fract();
                            nx * x + ny * y >= c
                        })
                        .count();
                    let e = inside as f64 / n as f64 - area(nx, ny, c);
                    e * e
                })
                .sum::<f64>()
                / trials as f64
        };
        let searched = generating_vector(n as usize, 2).expect("a valid lattice")[1];
        let extensible = HICKERNELL_VECTOR[1] % n;
        let (best, best_mse) = (1..n)
            .step_by(2)
            .map(|z| (z, mse(z)))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let iid = cases
            .iter()
            .map(|&(nx, ny, c, _, _)| {
                let inside = (0..n)
                    .filter(|_| nx * rng.next_f64() + ny * rng.next_f64() >= c)
                    .count();
                (inside as f64 / n as f64 - area(nx, ny, c)).powi(2)
            })
            .sum::<f64>()
            / trials as f64;
        println!(
            "| {n} | {searched} | {:.3e} | {extensible} | {:.3e} | {best} | {best_mse:.3e} | {iid:.3e} |",
            mse(searched),
            mse(extensible)
        );
    }
}
