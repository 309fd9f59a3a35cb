//! The sample pattern shared by all pixels: N points in [0,1)^d, of one of three kinds
//! ([`PatternKind`]): the paper's jittered grid (below), a rank-1 lattice (`lattice.rs`) or the
//! first N points of an Owen-scrambled Sobol sequence.
//!
//! The jittered grid:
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

/// The kinds of shared pattern.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum PatternKind {
    /// The paper's jittered grid with random padding, drawn from the seed.
    #[default]
    Grid,
    /// A rank-1 lattice (the seed is not used: the lattice is decided by N and d).
    Lattice,
    /// The first N points of the Sobol sequence, Owen-scrambled by the seed.
    Sobol,
}

impl PatternKind {
    /// Every kind.
    pub const ALL: [PatternKind; 3] = [PatternKind::Grid, PatternKind::Lattice, PatternKind::Sobol];

    /// The name on the command line and in sidecars.
    pub fn name(self) -> &'static str {
        match self {
            PatternKind::Grid => "grid",
            PatternKind::Lattice => "lattice",
            PatternKind::Sobol => "sobol",
        }
    }

    /// The kind named `name`.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// N points in [0,1)^d, stored point-major (`values[i * dim + k]`).
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    size: usize,
    dim: usize,
    values: Vec<f32>,
}

impl Pattern {
    /// A pattern of `size` points in `dim` dimensions drawn from `seed`.
    pub fn new(size: usize, dim: usize, seed: u64) -> Result<Self> {
        check_size_and_dim(size, dim)?;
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

    /// A pattern of `kind` with `size` points in `dim` dimensions; `seed` draws the grid's
    /// jitter and the Sobol points' scramble.
    pub fn of_kind(kind: PatternKind, size: usize, dim: usize, seed: u64) -> Result<Self> {
        match kind {
            PatternKind::Grid => Self::new(size, dim, seed),
            PatternKind::Lattice => Self::lattice(size, dim),
            PatternKind::Sobol => Self::sobol(size, dim, seed),
        }
    }

    /// The rank-1 lattice of `size` points in `dim` dimensions, in its progressive order
    /// (`lattice.rs`): point i is frac(k_i · z / N).
    pub fn lattice(size: usize, dim: usize) -> Result<Self> {
        let z = super::lattice::generating_vector(size, dim)?;
        let n = size as u64;
        let mut values = Vec::with_capacity(size * dim);
        for k in super::lattice::point_order(size) {
            for &zj in &z {
                values.push(unit_f32((k * zj % n) as f64 / n as f64));
            }
        }
        Ok(Pattern { size, dim, values })
    }

    /// The first `size` points of the Sobol sequence in `dim` dimensions, each dimension
    /// Owen-scrambled with a seed of its own drawn from `seed`.
    pub fn sobol(size: usize, dim: usize, seed: u64) -> Result<Self> {
        check_size_and_dim(size, dim)?;
        use super::sobol::{fraction_to_f32, hash3, owen_scramble, sobol};
        let seeds: Vec<u32> = (0..dim).map(|j| hash3(seed, j as u64, 0x50B0)).collect();
        let mut values = Vec::with_capacity(size * dim);
        for i in 0..size as u32 {
            for (j, &s) in seeds.iter().enumerate() {
                values.push(fraction_to_f32(owen_scramble(sobol(i, j), s)));
            }
        }
        Ok(Pattern { size, dim, values })
    }

    /// The pattern toroidally shifted by `shift` (one value per dimension).
    pub fn shifted(&self, shift: &[f32]) -> Self {
        let mut values = self.values.clone();
        for p in values.chunks_mut(self.dim) {
            for (v, &s) in p.iter_mut().zip(shift) {
                *v = wrap_add(*v, s);
            }
        }
        Pattern {
            size: self.size,
            dim: self.dim,
            values,
        }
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

/// Checks a pattern's size and dimension, naming the bad one.
fn check_size_and_dim(size: usize, dim: usize) -> Result<()> {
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
    Ok(())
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

    /// The Fibonacci lattice of 13 points and the extensible vector's 16 points, listed: point
    /// order k = bit reversal of 0..N, values frac(k z / N).
    #[test]
    fn lattice_points_are_the_published_rules() {
        let p = Pattern::lattice(13, 2).unwrap();
        let order = crate::sampling::lattice::point_order(13);
        for (i, &k) in order.iter().enumerate() {
            let want = [k as f32 / 13.0, ((8 * k) % 13) as f32 / 13.0];
            assert!(
                (p.point(i)[0] - want[0]).abs() < 1e-6 && (p.point(i)[1] - want[1]).abs() < 1e-6
            );
        }
        // Above the searched sizes, (1, 364981, 245389, 97823) mod 2^14, all odd: point 1 is
        // k = 2^13, so every value is 1/2; point 2 is k = 2^12, (1, 1, 1, 3) mod 4 / 4.
        let p = Pattern::lattice(1 << 14, 4).unwrap();
        assert_eq!(p.point(0), &[0.0, 0.0, 0.0, 0.0]);
        assert_eq!(p.point(1), &[0.5, 0.5, 0.5, 0.5]);
        assert_eq!(p.point(2), &[0.25, 0.25, 0.25, 0.75]);
        // A searched vector's points are frac(k z / N) in the same order.
        let z = crate::sampling::lattice::generating_vector(24, 3).unwrap();
        let p = Pattern::lattice(24, 3).unwrap();
        for (i, &k) in crate::sampling::lattice::point_order(24).iter().enumerate() {
            for (j, &zj) in z.iter().enumerate() {
                assert!((p.point(i)[j] - ((k * zj) % 24) as f32 / 24.0).abs() < 1e-6);
            }
        }
    }

    /// Every 1-D projection of a rank-1 lattice (components coprime with N) holds one point
    /// per stratum 1/N, and for N = 2^m every power-of-two prefix does at its own size; a Sobol
    /// pattern's first 2^m points too (a (0, m, 2)-net in its first two dimensions).
    #[test]
    fn lattice_and_sobol_projections_are_stratified() {
        // A lattice's values are j / N up to f32 rounding (whose product with N may fall just
        // below j): its strata are read by rounding; the Sobol points' by flooring.
        let strata_of = |p: &Pattern, n: usize, k: usize, round: bool| {
            let mut seen = vec![0; n];
            for i in 0..n {
                let v = p.point(i)[k] as f64 * n as f64;
                let j = if round {
                    v.round() as usize % n
                } else {
                    v as usize
                };
                seen[j] += 1;
            }
            seen.iter().all(|&c| c == 1)
        };
        let strata = |p: &Pattern, n: usize, k: usize| strata_of(p, n, k, true);
        for &(n, d) in &[(64usize, 4usize), (89, 2), (12, 3), (32, 8), (100, 5)] {
            let p = Pattern::lattice(n, d).unwrap();
            for k in 0..d {
                assert!(strata(&p, n, k), "lattice n {n} d {d} dim {k}");
            }
        }
        let p = Pattern::lattice(256, 4).unwrap();
        for m in [1, 4, 16, 64] {
            for k in 0..4 {
                assert!(strata(&p, m, k), "prefix {m} dim {k}");
            }
        }
        let s = Pattern::sobol(64, 3, 9).unwrap();
        for m in [4, 16, 64] {
            for k in 0..3 {
                assert!(strata_of(&s, m, k, false), "sobol prefix {m} dim {k}");
            }
        }
        assert_ne!(s, Pattern::sobol(64, 3, 10).unwrap());
        let e = Pattern::of_kind(PatternKind::Lattice, 9000, 3, 0)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("lattice size = 9000"), "{e}");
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
