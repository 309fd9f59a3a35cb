//! The Sobol sequence in up to 8 dimensions and hash-based Owen scrambling (Burley 2020,
//! "Practical Hash-based Owen Scrambling", with Vegdahl's improved Laine–Karras hash).
//!
//! Values are 32-bit binary fractions (`x / 2³²`). The direction numbers are Joe & Kuo's
//! (new-joe-kuo-6.21201) for dimensions 2–8; dimension 1 is van der Corput's. Every aligned
//! block of 2^m consecutive indices is a (t, m, d)-net, with t = 0 for the first two
//! dimensions, so every 1-D projection of it holds one point in each interval of width 2^-m.
//!
//! An Owen scramble ([`owen_scramble`]) keeps every such net property and makes each point
//! uniformly distributed on [0,1); the same scramble applied to an index of m bits
//! ([`shuffle_index`]) permutes a block so that each of its prefixes of length 2^j is itself
//! an aligned block (a net) of the sequence.

use std::sync::OnceLock;

use crate::mask::MAX_DIM;

/// Dimensions the sequence has.
pub const SOBOL_DIMS: usize = MAX_DIM;

/// (degree s, coefficients a, initial m_1..m_s) of dimensions 2..=8 (Joe & Kuo).
const JOE_KUO: [(u32, u32, &[u32]); SOBOL_DIMS - 1] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
];

/// The 32 direction numbers (generator-matrix columns, most significant bit first) of every
/// dimension.
fn directions() -> &'static [[u32; 32]; SOBOL_DIMS] {
    static TABLE: OnceLock<[[u32; 32]; SOBOL_DIMS]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut v = [[0u32; 32]; SOBOL_DIMS];
        for (i, slot) in v[0].iter_mut().enumerate() {
            *slot = 1 << (31 - i);
        }
        for (dim, &(s, a, m)) in JOE_KUO.iter().enumerate() {
            let s = s as usize;
            let col = &mut v[dim + 1];
            for i in 0..s {
                col[i] = m[i] << (31 - i);
            }
            for i in s..32 {
                let mut x = col[i - s] ^ (col[i - s] >> s);
                for k in 1..s {
                    if (a >> (s - 1 - k)) & 1 == 1 {
                        x ^= col[i - k];
                    }
                }
                col[i] = x;
            }
        }
        v
    })
}

/// Dimension `dim` (0-based, below [`SOBOL_DIMS`]) of Sobol point `index`, as a 32-bit
/// fraction.
#[inline]
pub fn sobol(index: u32, dim: usize) -> u32 {
    let v = &directions()[dim];
    let mut x = 0;
    // One step per set bit of the index (its lowest each time), not per bit.
    let mut i = index;
    while i != 0 {
        x ^= v[i.trailing_zeros() as usize];
        i &= i - 1;
    }
    x
}

/// A bijection of u32 in which each bit depends only on the bits below it (a Laine–Karras
/// permutation, in Vegdahl's variant): an Owen scramble in reversed bit order.
#[inline]
fn lk_permutation(mut x: u32, seed: u32) -> u32 {
    x ^= x.wrapping_mul(0x3d20_adea);
    x = x.wrapping_add(seed);
    x = x.wrapping_mul((seed >> 16) | 1);
    x ^= x.wrapping_mul(0x0552_6c56);
    x ^= x.wrapping_mul(0x53a2_2864);
    x
}

/// The Owen scramble of a 32-bit fraction decided by `seed`: each bit is flipped or not
/// depending on the bits above it (a nested uniform scramble, hashed).
#[inline]
pub fn owen_scramble(x: u32, seed: u32) -> u32 {
    lk_permutation(x.reverse_bits(), seed).reverse_bits()
}

/// A permutation of `0..2^bits` (an Owen scramble of `bits`-digit numbers) decided by `seed`.
/// The first 2^j outputs for inputs `0..2^j` are an aligned block of 2^j consecutive numbers.
#[inline]
pub fn shuffle_index(k: u32, bits: u32, seed: u32) -> u32 {
    if bits == 0 {
        return 0;
    }
    owen_scramble(k << (32 - bits), seed) >> (32 - bits)
}

/// A 32-bit fraction as an f32 in [0, 1): its top 24 bits, so the result is never 1.
#[inline]
pub fn fraction_to_f32(x: u32) -> f32 {
    (x >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// A 32-bit hash of `(seed, a, b)` for deriving scramble seeds.
#[inline]
pub fn hash3(seed: u64, a: u64, b: u64) -> u32 {
    let mut s =
        seed ^ a.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ b.wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    (crate::rng::splitmix64(&mut s) >> 32) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The set-bit loop is the definition: the XOR of direction k over every bit k of the
    /// index, bit by bit.
    #[test]
    fn points_are_the_xor_of_the_directions_of_the_index_bits() {
        let mut rng = crate::rng::Rng::new(5);
        let indices = (0..4096u32).chain((0..4096).map(|_| rng.next_u64() as u32));
        for i in indices.chain([u32::MAX, 1 << 31]) {
            for dim in [0, 1, 7, SOBOL_DIMS - 1] {
                let v = &directions()[dim];
                let expected = (0..32)
                    .filter(|k| (i >> k) & 1 == 1)
                    .fold(0, |x, k| x ^ v[k]);
                assert_eq!(sobol(i, dim), expected, "index {i}, dimension {dim}");
            }
        }
    }

    /// Every dimension's first 2^m points hold one value in each interval of width 2^-m.
    #[test]
    fn each_dimension_is_stratified_at_every_power_of_two() {
        for dim in 0..SOBOL_DIMS {
            for m in 0..=10u32 {
                let n = 1u32 << m;
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let cell = if m == 0 { 0 } else { sobol(i, dim) >> (32 - m) };
                    assert!(!seen[cell as usize], "dim {dim}, m {m}: cell {cell} twice");
                    seen[cell as usize] = true;
                }
            }
        }
    }

    /// Dimensions 1 and 2 form a (0, m, 2)-net: every elementary box of area 2^-m holds one
    /// point, for every split of m, in the first block and a later aligned block.
    #[test]
    fn first_two_dimensions_are_a_zero_m_two_net() {
        for m in 0..=10u32 {
            let n = 1u32 << m;
            for start in [0, 7 * n] {
                for a in 0..=m {
                    let b = m - a;
                    let mut seen = vec![false; n as usize];
                    for i in start..start + n {
                        let x = if a == 0 { 0 } else { sobol(i, 0) >> (32 - a) };
                        let y = if b == 0 { 0 } else { sobol(i, 1) >> (32 - b) };
                        let cell = (x << b | y) as usize;
                        assert!(!seen[cell], "m {m}, split {a}+{b}, start {start}");
                        seen[cell] = true;
                    }
                }
            }
        }
    }

    /// Known values of dimension 3 (Joe–Kuo, s = 2, a = 1, m = 1, 3): 1/2, 3/4, 1/4 at
    /// indices 1, 2, 3, and one of the dimensions differs from every other.
    #[test]
    fn dimension_three_starts_as_published() {
        let f = |i| sobol(i, 2) as f64 / 2f64.powi(32);
        assert_eq!([f(0), f(1), f(2), f(3)], [0.0, 0.5, 0.75, 0.25]);
        let first: Vec<Vec<u32>> = (0..SOBOL_DIMS)
            .map(|d| (0..64).map(|i| sobol(i, d)).collect())
            .collect();
        for a in 0..SOBOL_DIMS {
            for b in a + 1..SOBOL_DIMS {
                assert_ne!(first[a], first[b], "dims {a} and {b} are the same");
            }
        }
    }

    /// The scramble is a bijection that keeps prefixes: values that share their top j bits
    /// still do after scrambling.
    #[test]
    fn owen_scramble_is_nested() {
        let seed = 0x1234_5678;
        for j in 1..16u32 {
            for x in [0u32, 0xdead_beef, 0x8000_0001, 0x7fff_ffff] {
                let y = x ^ (1 << (30 - j)); // differs below the top j bits
                let (sx, sy) = (owen_scramble(x, seed), owen_scramble(y, seed));
                assert_eq!(sx >> (32 - j), sy >> (32 - j), "j {j}, x {x:#x}");
            }
        }
        let mut outs: Vec<u32> = (0..4096u32).map(|k| shuffle_index(k, 12, seed)).collect();
        outs.sort_unstable();
        assert_eq!(outs, (0..4096).collect::<Vec<_>>());
    }

    /// Each prefix of length 2^j of a shuffled block is an aligned block.
    #[test]
    fn shuffled_prefixes_are_aligned_blocks() {
        for seed in [1u32, 99, 0xffff_0000] {
            for j in 0..=8u32 {
                let mut v: Vec<u32> = (0..1u32 << j).map(|k| shuffle_index(k, 8, seed)).collect();
                v.sort_unstable();
                let base = v[0];
                assert_eq!(base % (1 << j), 0, "seed {seed}, j {j}");
                assert_eq!(v, (base..base + (1 << j)).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn fractions_stay_below_one() {
        assert!(fraction_to_f32(u32::MAX) < 1.0);
        assert_eq!(fraction_to_f32(0), 0.0);
        assert_eq!(fraction_to_f32(1 << 31), 0.5);
    }
}
