//! Rank-1 lattice rules: N points x_k = frac(k · z / N), k = 0..N, for a generating vector z
//! of d integers coprime with N (so every 1-D projection is the N strata 0, 1/N, …, (N−1)/N).
//!
//! The vector is chosen by N and d ([`generating_vector`]):
//! - N a Fibonacci number F_m and d ≥ 2: the Fibonacci lattice z = (1, F_{m−1}) in the first
//!   two dimensions, the best 2-D lattice for smooth integrands (Niederreiter 1992, §5.3);
//! - N ≤ [`MAX_SEARCHED_LATTICE`]: component-by-component construction (Sloan & Reztsov 2002)
//!   of every other component, minimising the worst-case error P₂ of the unweighted Korobov
//!   space of smoothness α = 2, e² = −1 + (1/N) Σ_k Π_j (1 + 2π² B₂({k z_j / N})),
//!   B₂(x) = x² − x + 1/6;
//! - larger powers of two (d ≤ 4): Hickernell, Hong, L'Écuyer and Lemieux's extensible vector
//!   (1, 364981, 245389, 97823) reduced mod N (2000, "Extensible lattice sequences for
//!   quasi-Monte Carlo quadrature"; the vector OpenQMC's lattice samplers use at every N).
//!
//! A vector searched for its own N beats the extensible one where they differ: on random
//! half-plane edges in 2-D the randomly shifted 32-point lattice has half the mean squared error
//! with the searched z₂ = 7 as with the extensible one's 21 (docs/notes/samplers.md).
//!
//! Points are ordered by the bit reversal of k (over ⌈log₂ N⌉ bits): for N = 2^m this is the
//! radical-inverse ordering, whose first 2^j points are the lattice of 2^j points with
//! z mod 2^j (a progressive ordering: every power-of-two prefix is a lattice); for other N it
//! still spreads every prefix along the first dimension.

use crate::error::{Error, Result};
use crate::mask::MAX_DIM;

/// Hickernell et al. 2000's extensible base-2 generating vector (the one OpenQMC uses).
pub const HICKERNELL_VECTOR: [u64; 4] = [1, 364_981, 245_389, 97_823];

/// The largest N whose generating vector is searched component by component (the search costs
/// O(d N²)); larger powers of two take the extensible vector up to d = 4.
pub const MAX_SEARCHED_LATTICE: usize = 1 << 13;

/// The Fibonacci number index m with F_m = n (F_1 = F_2 = 1), for n ≥ 2.
fn fibonacci_index(n: u64) -> Option<(u64, u64)> {
    // Returns (F_{m−1}, F_m) with F_m = n.
    let (mut a, mut b) = (1u64, 2u64);
    while b < n {
        (a, b) = (b, a + b);
    }
    (b == n).then_some((a, b))
}

/// 2π² B₂(x) for x = i / n in [0, 1): the Korobov kernel of smoothness 2 at the point.
#[inline]
fn korobov_kernel(i: u64, n: u64) -> f64 {
    let x = i as f64 / n as f64;
    2.0 * std::f64::consts::PI * std::f64::consts::PI * (x * x - x + 1.0 / 6.0)
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// The squared worst-case error P₂ of the lattice of `n` points with vector `z` (the quantity
/// the component-by-component search minimises), in f64.
pub fn worst_case_error2(n: usize, z: &[u64]) -> f64 {
    let n = n as u64;
    let sum: f64 = (0..n)
        .map(|k| {
            z.iter()
                .map(|&zj| 1.0 + korobov_kernel(k * zj % n, n))
                .product::<f64>()
        })
        .sum();
    sum / n as f64 - 1.0
}

/// Checks a lattice's size and dimension, naming the bad one.
pub fn check_lattice(n: usize, dim: usize) -> Result<()> {
    if dim == 0 || dim > MAX_DIM {
        return Err(Error::invalid(
            "dim",
            dim,
            format!("a rank-1 lattice here has 1 to {MAX_DIM} dimensions"),
        ));
    }
    let tabled = (n.is_power_of_two() && dim <= HICKERNELL_VECTOR.len())
        || (dim <= 2 && fibonacci_index(n as u64).is_some());
    let searched = !tabled;
    if n == 0 || n > super::MAX_PATTERN_SIZE || (searched && n > MAX_SEARCHED_LATTICE) {
        let why = if n == 0 || n > super::MAX_PATTERN_SIZE {
            format!("a lattice has 1 to {} points", super::MAX_PATTERN_SIZE)
        } else {
            format!(
                "a lattice of more than {MAX_SEARCHED_LATTICE} points needs a power of two (d ≤ {}) \
                 or, in 2-D, a Fibonacci number",
                HICKERNELL_VECTOR.len()
            )
        };
        return Err(Error::invalid("lattice size", n, why));
    }
    Ok(())
}

/// The generating vector of the `n`-point lattice in `dim` dimensions (see the module docs).
pub fn generating_vector(n: usize, dim: usize) -> Result<Vec<u64>> {
    check_lattice(n, dim)?;
    let nn = n as u64;
    if n == 1 {
        return Ok(vec![0; dim]);
    }
    let mut z: Vec<u64> = Vec::with_capacity(dim);
    if n > MAX_SEARCHED_LATTICE && n.is_power_of_two() {
        z.extend(HICKERNELL_VECTOR.iter().take(dim).map(|&g| g % nn));
    } else if let (Some((previous, _)), true) = (fibonacci_index(nn), dim >= 2) {
        z.extend([1, previous]);
    } else {
        z.push(1);
    }
    if z.len() < dim {
        // Component by component: keep Π_j (1 + ω(k z_j)) per point and pick each next
        // component to minimise the sum over the points (ties go to the smallest candidate).
        let mut product: Vec<f64> = (0..nn)
            .map(|k| {
                z.iter()
                    .map(|&zj| 1.0 + korobov_kernel(k * zj % nn, nn))
                    .product()
            })
            .collect();
        let kernel: Vec<f64> = (0..nn).map(|i| 1.0 + korobov_kernel(i, nn)).collect();
        while z.len() < dim {
            let mut best = (f64::INFINITY, 1u64);
            // z and n − z give the same lattice (mirrored): search half.
            for c in (1..=nn / 2).filter(|&c| gcd(c, nn) == 1) {
                let mut s = 0.0;
                let mut i = 0u64;
                for p in &product {
                    s += p * kernel[i as usize];
                    i += c;
                    if i >= nn {
                        i -= nn;
                    }
                }
                if s < best.0 {
                    best = (s, c);
                }
            }
            let c = best.1;
            for (k, p) in product.iter_mut().enumerate() {
                *p *= kernel[(k as u64 * c % nn) as usize];
            }
            z.push(c);
        }
    }
    Ok(z)
}

/// The order in which the lattice's points are listed: k sorted by the bit reversal of k over
/// ⌈log₂ n⌉ bits (the radical inverse for powers of two).
pub fn point_order(n: usize) -> Vec<u64> {
    let bits = n.next_power_of_two().trailing_zeros();
    let mut order: Vec<u64> = (0..n as u64).collect();
    if bits > 0 {
        order.sort_by_key(|&k| k.reverse_bits() >> (64 - bits));
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fibonacci_numbers_are_recognised() {
        assert_eq!(fibonacci_index(13), Some((8, 13)));
        assert_eq!(fibonacci_index(89), Some((55, 89)));
        assert_eq!(fibonacci_index(2), Some((1, 2)));
        assert_eq!(fibonacci_index(12), None);
    }

    #[test]
    fn vectors_follow_the_rules_and_are_coprime() {
        assert_eq!(generating_vector(13, 2).unwrap(), vec![1, 8]);
        assert_eq!(generating_vector(89, 3).unwrap()[..2], [1, 55]);
        assert_eq!(
            generating_vector(1 << 20, 4).unwrap(),
            HICKERNELL_VECTOR.to_vec()
        );
        for &(n, d) in &[(12usize, 3usize), (100, 6), (64, 8), (89, 5), (7, 2)] {
            let z = generating_vector(n, d).unwrap();
            assert_eq!(z.len(), d);
            assert!(z.iter().all(|&c| gcd(c, n as u64) == 1), "{n}: {z:?}");
        }
    }

    /// The search finds the Fibonacci lattice's component itself, which is the best 2-D
    /// choice for Fibonacci N: searching the second component for N = 89 returns 34 (the
    /// mirror of 55) or a vector of no larger error.
    #[test]
    fn the_search_matches_the_fibonacci_lattice_where_it_is_known() {
        for &n in &[21usize, 34, 55, 89] {
            let fib = generating_vector(n, 2).unwrap();
            // A 2-D search from z₁ = 1: the vector for n points in 2-D without the Fibonacci
            // rule is what dimension 3 of an (n, 3) search would see; run it directly.
            let nn = n as u64;
            let best = (1..nn)
                .filter(|&c| gcd(c, nn) == 1)
                .map(|c| worst_case_error2(n, &[1, c]))
                .fold(f64::INFINITY, f64::min);
            let e = worst_case_error2(n, &fib);
            assert!(
                e <= best * (1.0 + 1e-12),
                "n {n}: Fibonacci {e} vs best {best}"
            );
        }
    }

    /// Each added component is the best given the ones before: no other coprime candidate
    /// gives a smaller worst-case error.
    #[test]
    fn each_searched_component_minimises_the_error() {
        let (n, d) = (30usize, 3usize);
        let z = generating_vector(n, d).unwrap();
        let e = worst_case_error2(n, &z);
        for c in (1..n as u64).filter(|&c| gcd(c, n as u64) == 1) {
            let other = worst_case_error2(n, &[z[0], z[1], c]);
            assert!(
                e <= other * (1.0 + 1e-12),
                "{z:?}: {e} vs z₃ = {c}: {other}"
            );
        }
        // And the error is far below a poor lattice's (all components equal).
        assert!(e < 0.5 * worst_case_error2(n, &[1, 1, 1]));
    }

    #[test]
    fn the_order_is_a_permutation_and_the_radical_inverse_for_powers_of_two() {
        assert_eq!(point_order(8), vec![0, 4, 2, 6, 1, 5, 3, 7]);
        let mut o = point_order(12);
        o.sort_unstable();
        assert_eq!(o, (0..12).collect::<Vec<u64>>());
        assert_eq!(point_order(1), vec![0]);
    }

    #[test]
    fn bad_sizes_and_dimensions_are_named() {
        let e = check_lattice(0, 2).unwrap_err().to_string();
        assert!(e.starts_with("lattice size = 0"), "{e}");
        let e = check_lattice(16, 9).unwrap_err().to_string();
        assert!(e.starts_with("dim = 9"), "{e}");
        let e = check_lattice(10_000, 3).unwrap_err().to_string();
        assert!(e.contains("power of two"), "{e}");
        assert!(check_lattice(1 << 16, 4).is_ok());
        assert!(check_lattice(121_393, 2).is_ok(), "a Fibonacci number");
    }
}
