//! The random starts: white noise and the stratified (multi-jittered) set.

use crate::error::Result;
use crate::mask::sample_mask::{check_shape, unit_f32, Mask};
use crate::rng::Rng;

impl Mask {
    /// Independent uniform values (white noise).
    pub fn white(width: usize, height: usize, dim: usize, seed: u64) -> Result<Self> {
        check_shape(width, height, dim)?;
        let mut rng = Rng::new(seed);
        let values = (0..width * height * dim).map(|_| rng.next_f32()).collect();
        Mask::new(width, height, dim, values)
    }

    /// A stratified point set shuffled over the pixels.
    ///
    /// d = 1: the exact ranks (i + 0.5)/N. d ≥ 2: dimensions are taken in pairs, each pair a
    /// multi-jittered set (Chiu, Shirley & Wang 1994; centred, so each axis holds the exact
    /// ranks (i + 0.5)/N and the pair is also stratified on an a×b grid, a·b = N); an odd last
    /// dimension holds shuffled exact ranks. Each pair uses its own random shuffles.
    pub fn stratified(width: usize, height: usize, dim: usize, seed: u64) -> Result<Self> {
        check_shape(width, height, dim)?;
        let n = width * height;
        let mut rng = Rng::new(seed);
        let mut values = vec![0.0f32; n * dim];
        let mut k = 0;
        while k < dim {
            if k + 1 < dim {
                let (xs, ys) = multi_jittered(n, &mut rng);
                for i in 0..n {
                    values[i * dim + k] = xs[i];
                    values[i * dim + k + 1] = ys[i];
                }
                k += 2;
            } else {
                let mut ranks: Vec<f32> = (0..n)
                    .map(|i| unit_f32((i as f64 + 0.5) / n as f64))
                    .collect();
                rng.shuffle(&mut ranks);
                for i in 0..n {
                    values[i * dim + k] = ranks[i];
                }
                k += 1;
            }
        }
        Mask::new(width, height, dim, values)
    }
}

/// The grid a × b (a ≤ b, a · b = n, a the largest divisor of n up to √n) of a stratified pair
/// of dimensions: the masks' multi-jittered pairs and the render patterns' pairs share it.
pub fn grid_shape(n: usize) -> (usize, usize) {
    let mut a = (n as f64).sqrt() as usize;
    while a > 1 && !n.is_multiple_of(a) {
        a -= 1;
    }
    let a = a.max(1);
    (a, n / a)
}

/// A centred multi-jittered set of `n` points, with the grid a×b chosen as close to square as
/// `n`'s divisors allow. Returns the x and y coordinates, already shuffled over the indices.
fn multi_jittered(n: usize, rng: &mut Rng) -> (Vec<f32>, Vec<f32>) {
    // a columns, b rows, a * b = n, a the largest divisor ≤ sqrt(n).
    let (a, b) = grid_shape(n);
    let mut x = vec![0usize; n];
    let mut y = vec![0usize; n];
    // Canonical arrangement on integer ranks: point (i, j) has x-rank i*b + j, y-rank j*a + i.
    for j in 0..b {
        for i in 0..a {
            x[j * a + i] = i * b + j;
            y[j * a + i] = j * a + i;
        }
    }
    // Shuffle the fine x offsets within each column and the fine y offsets within each row
    // (Kensler's formulation): keeps both the N-strata and the a×b cells.
    for j in 0..b {
        for i in 0..a {
            let k = j + rng.index(b - j);
            let (p, q) = (j * a + i, k * a + i);
            // swap the within-column part (j) of the x-rank between rows j and k
            let (xp, xq) = (x[p], x[q]);
            x[p] = (xp / b) * b + (xq % b);
            x[q] = (xq / b) * b + (xp % b);
        }
    }
    for i in 0..a {
        for j in 0..b {
            let k = i + rng.index(a - i);
            let (p, q) = (j * a + i, j * a + k);
            let (yp, yq) = (y[p], y[q]);
            y[p] = (yp / a) * a + (yq % a);
            y[q] = (yq / a) * a + (yp % a);
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    rng.shuffle(&mut order);
    let to_unit = |r: usize| unit_f32((r as f64 + 0.5) / n as f64);
    let xs = order.iter().map(|&o| to_unit(x[o])).collect();
    let ys = order.iter().map(|&o| to_unit(y[o])).collect();
    (xs, ys)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted_ranks(mask: &Mask, k: usize) -> Vec<usize> {
        let n = mask.pixel_count();
        let mut r: Vec<usize> = mask
            .channel(k)
            .iter()
            .map(|&v| (v as f64 * n as f64).floor() as usize)
            .collect();
        r.sort_unstable();
        r
    }

    #[test]
    fn stratified_marginals_hold_every_rank_once() {
        for &(w, h, d) in &[(8, 8, 1), (5, 3, 2), (16, 12, 3), (7, 1, 4), (1, 1, 2)] {
            let m = Mask::stratified(w, h, d, 42).unwrap();
            let expected: Vec<usize> = (0..w * h).collect();
            for k in 0..d {
                assert_eq!(sorted_ranks(&m, k), expected, "{w}x{h} d={d} dim {k}");
            }
        }
    }

    #[test]
    fn stratified_pairs_fill_every_grid_cell() {
        // 12 = 3 x 4: each of the 3x4 cells of [0,1)^2 holds exactly one point.
        let m = Mask::stratified(4, 3, 2, 9).unwrap();
        let mut cells = vec![0; 12];
        for i in 0..12 {
            let p = m.pixel(i);
            let cx = (p[0] * 3.0) as usize;
            let cy = (p[1] * 4.0) as usize;
            cells[cy * 3 + cx] += 1;
        }
        assert!(cells.iter().all(|&c| c == 1), "{cells:?}");
    }

    #[test]
    fn the_seed_decides_the_white_mask() {
        let m = Mask::white(6, 5, 3, 1).unwrap();
        assert_eq!(Mask::white(6, 5, 3, 1).unwrap(), m);
        assert_ne!(Mask::white(6, 5, 3, 2).unwrap(), m);
        assert!(m.values().iter().all(|v| (0.0..1.0).contains(v)));
    }
}
