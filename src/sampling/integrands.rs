//! Random test integrands over [0,1)^d: the functions whose estimation errors the key
//! optimiser spreads as blue noise (Heitz et al. 2019 use heavisides the same way).
//!
//! Dimensions are grouped as the renderer pairs them: (0, 1), (2, 3), …, and an odd last
//! dimension alone. A test integrand is a heaviside in one group (a random half-plane through
//! a uniform point of the pair's square, or a step at a uniform point of a single dimension)
//! or, when there are several groups, the product of heavisides in two different groups (an
//! edge in the lens times an edge in the light, say). Half of them are products then.

use crate::rng::{derive_seed, Rng};

const STREAM: u64 = 0x7E57_F00D;

/// A heaviside in one group of dimensions.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Edge {
    /// First dimension of the group.
    dim: usize,
    /// Whether the group is a pair (else a single dimension).
    pair: bool,
    /// Normal of the half-plane (pair) or 1 (single).
    nx: f32,
    ny: f32,
    /// The point is inside when n · x ≥ c.
    c: f32,
}

impl Edge {
    fn random(rng: &mut Rng, dim: usize, pair: bool) -> Self {
        if pair {
            let theta = std::f64::consts::TAU * rng.next_f64();
            let (px, py) = (rng.next_f64(), rng.next_f64());
            let (nx, ny) = (theta.cos(), theta.sin());
            Edge {
                dim,
                pair,
                nx: nx as f32,
                ny: ny as f32,
                c: (nx * px + ny * py) as f32,
            }
        } else {
            Edge {
                dim,
                pair,
                nx: 1.0,
                ny: 0.0,
                c: rng.next_f64() as f32,
            }
        }
    }

    /// 1 inside, 0 outside; with `inv_width` finite, a linear ramp of width 1/inv_width
    /// centred on the edge.
    #[inline]
    fn eval(&self, x: &[f32], inv_width: f32) -> f32 {
        let s = if self.pair {
            self.nx * x[self.dim] + self.ny * x[self.dim + 1]
        } else {
            x[self.dim]
        };
        if inv_width.is_finite() {
            ((s - self.c) * inv_width + 0.5).clamp(0.0, 1.0)
        } else {
            f32::from(u8::from(s >= self.c))
        }
    }
}

/// A set of test integrands for `dim` dimensions.
#[derive(Clone, Debug, PartialEq)]
pub struct TestIntegrands {
    dim: usize,
    /// 1 / width of the edges' ramps (infinite: hard edges).
    inv_width: f32,
    /// Each integrand is the product of its edges (one or two).
    terms: Vec<[Option<Edge>; 2]>,
}

impl TestIntegrands {
    /// `count` integrands over `dim` dimensions drawn from `seed`, with hard edges.
    pub fn new(dim: usize, count: usize, seed: u64) -> Self {
        Self::with_edge_width(dim, count, seed, 0.0)
    }

    /// `count` integrands whose edges are linear ramps of `width` (0: hard edges).
    pub fn with_edge_width(dim: usize, count: usize, seed: u64, width: f64) -> Self {
        let groups: Vec<(usize, bool)> = (0..dim).step_by(2).map(|k| (k, k + 1 < dim)).collect();
        let mut rng = Rng::new(derive_seed(seed, STREAM));
        let terms = (0..count)
            .map(|t| {
                if groups.len() > 1 && t % 2 == 1 {
                    let a = rng.index(groups.len());
                    let b = (a + 1 + rng.index(groups.len() - 1)) % groups.len();
                    let ea = Edge::random(&mut rng, groups[a].0, groups[a].1);
                    let eb = Edge::random(&mut rng, groups[b].0, groups[b].1);
                    [Some(ea), Some(eb)]
                } else {
                    let g = groups[(t / 2) % groups.len()];
                    [Some(Edge::random(&mut rng, g.0, g.1)), None]
                }
            })
            .collect();
        let inv_width = if width > 0.0 {
            (1.0 / width) as f32
        } else {
            f32::INFINITY
        };
        TestIntegrands {
            dim,
            inv_width,
            terms,
        }
    }

    /// Number of integrands.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Dimensions of a sample.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Adds integrand values at sample `x` to `sums` (one per integrand).
    #[inline]
    pub fn accumulate(&self, x: &[f32], sums: &mut [f32]) {
        for (s, term) in sums.iter_mut().zip(&self.terms) {
            *s += term
                .iter()
                .flatten()
                .map(|e| e.eval(x, self.inv_width))
                .product::<f32>();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mean of a heaviside over a fine grid is the area of its half-plane in the square:
    /// checks the evaluation against the geometry for single-edge integrands (the grid's
    /// error is below one row of cells, 1/256).
    #[test]
    fn edges_cut_the_square_by_their_half_plane() {
        let t = TestIntegrands::new(2, 8, 3);
        let n = 256;
        let mut sums = vec![0.0f32; 8];
        for i in 0..n {
            for j in 0..n {
                let x = [(i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32];
                t.accumulate(&x, &mut sums);
            }
        }
        for (k, term) in t.terms.iter().enumerate() {
            let e = term[0].unwrap();
            // The area by a much finer 1-D integration along x of the cut's height.
            let m = 20_000;
            let mut area = 0.0f64;
            for i in 0..m {
                let x = (i as f64 + 0.5) / m as f64;
                let mut inside = 0.0;
                for j in 0..200 {
                    let y = (j as f64 + 0.5) / 200.0;
                    if (e.nx as f64) * x + (e.ny as f64) * y >= e.c as f64 {
                        inside += 1.0;
                    }
                }
                area += inside / 200.0 / m as f64;
            }
            let mean = sums[k] as f64 / (n * n) as f64;
            assert!(
                (mean - area).abs() < 2.0 / n as f64,
                "{k}: {mean} vs {area}"
            );
        }
    }

    #[test]
    fn several_groups_give_products_over_two_groups() {
        let t = TestIntegrands::new(5, 16, 1);
        let products = t.terms.iter().filter(|p| p[1].is_some()).count();
        assert_eq!(products, 8);
        for p in t.terms.iter().filter(|p| p[1].is_some()) {
            assert_ne!(p[0].unwrap().dim, p[1].unwrap().dim);
        }
        let single = TestIntegrands::new(2, 16, 1);
        assert!(single.terms.iter().all(|p| p[1].is_none()));
        assert_eq!(t, TestIntegrands::new(5, 16, 1));
    }
}
