//! The sample pattern shared by all pixels: N points in [0,1)^d, stratified.
//!
//! Dimensions are taken in pairs, each pair a jittered grid of a × b cells (a · b = N, a the
//! largest divisor of N not above √N, so N = 1, 4, 9, 16, … gives square grids); an odd last
//! dimension is stratified into N equal intervals. Every cell holds one point, uniform inside
//! it. Each pair (and the odd dimension) visits its cells in its own random order, so the
//! pairs are combined by random *padding* (Kollig & Keller 2002): every 2-D projection of
//! consecutive dimensions is stratified, and the whole set is decided by the seed.
//!
//! The random cell order also makes every prefix of the pattern useful: point `i` alone is
//! uniform on [0,1)^d (a uniformly chosen cell, uniform inside it), so a render that stops
//! after any number of points is unbiased, and a full pattern is a complete stratification.

use crate::error::{Error, Result};
use crate::mask::{unit_f32, MAX_DIM};
use crate::rng::Rng;

/// The grid of a stratified pair of dimensions (shared with the masks' stratified start).
pub use crate::mask::grid_shape;

/// Largest pattern size accepted (samples per pattern).
pub const MAX_PATTERN_SIZE: usize = 1 << 20;

/// N stratified points in [0,1)^d, stored point-major (`values[i * dim + k]`).
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    size: usize,
    dim: usize,
    values: Vec<f32>,
}

impl Pattern {
    /// A pattern of `size` points in `dim` dimensions drawn from `seed`.
    pub fn new(size: usize, dim: usize, seed: u64) -> Result<Self> {
        if size == 0 || size > MAX_PATTERN_SIZE {
            return Err(Error::invalid(
                "pattern size",
                size,
                format!("must be between 1 and {MAX_PATTERN_SIZE}"),
            ));
        }
        if dim == 0 || dim > MAX_DIM {
            return Err(Error::invalid(
                "dim",
                dim,
                format!("must be between 1 and {MAX_DIM}"),
            ));
        }
        let mut rng = Rng::new(seed);
        let mut values = vec![0.0f32; size * dim];
        let mut order: Vec<usize> = (0..size).collect();
        let mut k = 0;
        while k < dim {
            rng.shuffle(&mut order);
            if k + 1 < dim {
                let (a, b) = grid_shape(size);
                for (i, &cell) in order.iter().enumerate() {
                    let (cx, cy) = (cell % a, cell / a);
                    values[i * dim + k] = unit_f32((cx as f64 + rng.next_f64()) / a as f64);
                    values[i * dim + k + 1] = unit_f32((cy as f64 + rng.next_f64()) / b as f64);
                }
                k += 2;
            } else {
                for (i, &cell) in order.iter().enumerate() {
                    values[i * dim + k] = unit_f32((cell as f64 + rng.next_f64()) / size as f64);
                }
                k += 1;
            }
        }
        Ok(Pattern { size, dim, values })
    }

    /// Number of points N.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Dimension d.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Point `i` (`i < size`).
    #[inline]
    pub fn point(&self, i: usize) -> &[f32] {
        &self.values[i * self.dim..(i + 1) * self.dim]
    }
}

pub use crate::mask::wrap_add;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_shapes_are_as_square_as_divisors_allow() {
        assert_eq!(grid_shape(1), (1, 1));
        assert_eq!(grid_shape(2), (1, 2));
        assert_eq!(grid_shape(9), (3, 3));
        assert_eq!(grid_shape(12), (3, 4));
        assert_eq!(grid_shape(64), (8, 8));
    }

    #[test]
    fn every_pair_fills_every_cell_and_odd_dimension_every_stratum() {
        for &(n, d) in &[(9, 2), (16, 3), (12, 4), (7, 1), (1, 5)] {
            let p = Pattern::new(n, d, 5).unwrap();
            let (a, b) = grid_shape(n);
            let mut k = 0;
            while k < d {
                let mut seen = vec![0; n];
                for i in 0..n {
                    let x = p.point(i);
                    assert!(x.iter().all(|v| (0.0..1.0).contains(v)));
                    let cell = if k + 1 < d {
                        (x[k + 1] * b as f32) as usize * a + (x[k] * a as f32) as usize
                    } else {
                        (x[k] * n as f32) as usize
                    };
                    seen[cell] += 1;
                }
                assert!(
                    seen.iter().all(|&c| c == 1),
                    "n={n} d={d} dims {k}: {seen:?}"
                );
                k += 2;
            }
        }
    }

    #[test]
    fn first_point_is_uniform_over_seeds() {
        // Point 0 of a 4-point 1-D pattern, over 4000 seeds: each quarter ~ Binomial(4000, 1/4),
        // sd = 27.4; allow 5 sd. A fixed cell order would put every first point in one quarter.
        let mut counts = [0u32; 4];
        for seed in 0..4000 {
            let p = Pattern::new(4, 1, seed).unwrap();
            counts[(p.point(0)[0] * 4.0) as usize] += 1;
        }
        for c in counts {
            assert!((c as f64 - 1000.0).abs() < 5.0 * 27.4, "{counts:?}");
        }
    }

    #[test]
    fn seed_decides_the_pattern_and_bad_sizes_are_named() {
        assert_eq!(
            Pattern::new(16, 2, 3).unwrap(),
            Pattern::new(16, 2, 3).unwrap()
        );
        assert_ne!(
            Pattern::new(16, 2, 3).unwrap(),
            Pattern::new(16, 2, 4).unwrap()
        );
        let e = Pattern::new(0, 2, 0).unwrap_err().to_string();
        assert!(e.contains("pattern size = 0"), "{e}");
        let e = Pattern::new(4, 9, 0).unwrap_err().to_string();
        assert!(e.contains("dim = 9"), "{e}");
    }

    #[test]
    fn wrap_add_stays_in_unit_interval() {
        let below_one = crate::mask::BELOW_ONE;
        for &(a, b) in &[
            (0.0, 0.0),
            (below_one, below_one),
            (0.5, 0.5),
            (0.75, 0.3),
            (below_one, 1e-8),
        ] {
            let s = wrap_add(a, b);
            assert!((0.0..1.0).contains(&s), "{a} + {b} -> {s}");
        }
        assert!((wrap_add(0.75, 0.5) - 0.25).abs() < 1e-7);
    }
}
