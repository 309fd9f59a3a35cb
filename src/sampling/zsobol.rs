//! Ahmed & Wonka 2020, "Screen-Space Blue-Noise Diffusion of Monte Carlo Sampling Error via
//! Hierarchical Ordering of Pixels": one Owen-scrambled Sobol sequence shared by the whole
//! image, its indices handed out along the pixels' Morton (Z) order with the base-4 digits of
//! that order permuted by a hash of the digits above them. pbrt-v4's default sampler
//! (`ZSobolSampler`, followed here) and the one Cycles uses.
//!
//! With N = 2^m samples per pixel and a 2^L × 2^L square holding the image, pixel p's sample
//! k has the "Morton index" `M = (morton(p) << m) | k`; each base-4 digit of M (and, for odd m,
//! the last bit) is permuted by one of the 24 permutations of {0, 1, 2, 3}, chosen by a hash of
//! the digits above it, the dimension and the seed; the result is the Sobol index. Four pixels
//! of a Morton quad therefore take four disjoint quarters of an aligned block of the sequence,
//! so their samples are stratified *together* (the error diffuses as blue noise). A pixel's
//! own samples are an aligned block (a net) at N and at every prefix of 4^j (2 · 4^j when m is
//! odd) samples; the other prefixes take two of the four quarters of a block, not necessarily
//! a stratified pair. Each pair of dimensions takes the first two Sobol dimensions under its
//! own index permutation and Owen scramble (pbrt's padding), so any number of dimensions is
//! served; an odd last dimension takes the first.
//!
//! No table: the image may have any size, and any spp (rounded up to a power of two: the
//! blocks are aligned). Past N passes, block b = ⌊k / N⌋ takes the indices above those of
//! the blocks before it (b as the Morton index's top digits, not permuted), so every block of
//! N passes is again an aligned block per pixel; the 32-bit index wraps after
//! 2^(32 − 2L − m) blocks.
//!
//! Two departures from pbrt-v4: the seed enters the digit permutations as well as the
//! scrambles (so seeds give other arrangements of the pixels, not only other scrambles), and
//! the scrambles are this crate's hash-based Owen scramble ([`super::sobol::owen_scramble`]).

use crate::error::{Error, Result};

use super::sobol::{fraction_to_f32, hash3, owen_scramble, sobol};

/// Stream of the per-dimension Owen scramble seeds.
const SCRAMBLE_STREAM: u64 = 0x2503_B000;

/// The 24 permutations of four digits.
const PERMUTATIONS: [[u8; 4]; 24] = [
    [0, 1, 2, 3],
    [0, 1, 3, 2],
    [0, 2, 1, 3],
    [0, 2, 3, 1],
    [0, 3, 2, 1],
    [0, 3, 1, 2],
    [1, 0, 2, 3],
    [1, 0, 3, 2],
    [1, 2, 0, 3],
    [1, 2, 3, 0],
    [1, 3, 2, 0],
    [1, 3, 0, 2],
    [2, 1, 0, 3],
    [2, 1, 3, 0],
    [2, 0, 1, 3],
    [2, 0, 3, 1],
    [2, 3, 0, 1],
    [2, 3, 1, 0],
    [3, 1, 2, 0],
    [3, 1, 0, 2],
    [3, 2, 1, 0],
    [3, 2, 0, 1],
    [3, 0, 2, 1],
    [3, 0, 1, 2],
];

/// The Ahmed & Wonka 2020 screen-space Sobol sampler (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ZSobol {
    /// m: samples per pixel 2^m.
    spp_bits: u32,
    /// L: the image fits a 2^L × 2^L square (set by [`Self::for_image`]).
    side_bits: u32,
    seed: u64,
}

/// pbrt-v4's `MixBits` (a 64-bit finaliser).
#[inline]
fn mix_bits(mut v: u64) -> u64 {
    v ^= v >> 31;
    v = v.wrapping_mul(0x7fb5_d329_728e_a185);
    v ^= v >> 27;
    v = v.wrapping_mul(0x81da_def4_bc2d_d44d);
    v ^= v >> 33;
    v
}

/// The Morton code of (x, y) below 2^16 each: x in the even bits, y in the odd.
#[inline]
fn morton2(x: u32, y: u32) -> u64 {
    fn spread(v: u32) -> u64 {
        let mut v = v as u64 & 0xffff;
        v = (v | (v << 8)) & 0x00ff_00ff;
        v = (v | (v << 4)) & 0x0f0f_0f0f;
        v = (v | (v << 2)) & 0x3333_3333;
        v = (v | (v << 1)) & 0x5555_5555;
        v
    }
    spread(x) | (spread(y) << 1)
}

impl ZSobol {
    /// The sampler for `spp` samples per pixel (rounded up to a power of two), its
    /// permutations and scrambles decided by `seed`; the image size is set by
    /// [`Self::for_image`] (the renderer does it).
    pub fn new(spp: usize, seed: u64) -> Result<Self> {
        if spp == 0 || spp > 1 << 20 {
            return Err(Error::invalid(
                "spp",
                spp,
                "zsobol gives 1 to 2^20 samples per pixel",
            ));
        }
        Ok(ZSobol {
            spp_bits: spp.next_power_of_two().trailing_zeros(),
            side_bits: 0,
            seed,
        })
    }

    /// The same sampler laid over a `width × height` image; fails when the image's pixels
    /// times the spp need more than 2^32 indices of the sequence.
    pub fn for_image(mut self, width: usize, height: usize) -> Result<Self> {
        let side = width.max(height).max(1).next_power_of_two();
        self.side_bits = side.trailing_zeros();
        if 2 * self.side_bits + self.spp_bits > 32 {
            return Err(Error::invalid(
                "spp",
                self.samples_per_pixel(),
                format!(
                    "zsobol over a {width}x{height} image at this spp needs more than 2^32 \
                     points of its sequence; use fewer samples per pixel or a smaller image"
                ),
            ));
        }
        Ok(self)
    }

    /// Samples per pixel N the Morton order is laid out for (a power of two).
    pub fn samples_per_pixel(&self) -> usize {
        1 << self.spp_bits
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The Sobol index of Morton index `morton` (pixel and sample bits, block above) for the
    /// dimension pair starting at `dimension` (pbrt's `GetSampleIndex`).
    #[inline]
    fn sample_index(&self, morton: u64, dimension: u64) -> u32 {
        let m = self.spp_bits;
        let odd = m & 1 == 1;
        let digits = self.side_bits + m.div_ceil(2);
        let salt =
            0x5555_5555u64.wrapping_mul(dimension) ^ self.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let mut index = 0u64;
        let last = u32::from(odd);
        for i in (last..digits).rev() {
            let shift = 2 * i - u32::from(odd);
            let digit = (morton >> shift) & 3;
            let higher = morton >> (shift + 2);
            let p = ((mix_bits(higher ^ salt) >> 24) % 24) as usize;
            index |= (PERMUTATIONS[p][digit as usize] as u64) << shift;
        }
        if odd {
            let bit = morton & 1;
            index |= bit ^ (mix_bits((morton >> 1) ^ salt) & 1);
        }
        // The blocks past the first N passes sit above the permuted digits, unpermuted.
        let low_bits = 2 * self.side_bits + m;
        index |= (morton >> low_bits) << low_bits;
        index as u32
    }

    /// Sample `pass` of pixel (x, y) (wrapped on the 2^L square), written to `out`: one value
    /// per dimension.
    #[inline]
    pub fn sample(&self, x: usize, y: usize, pass: u64, out: &mut [f32]) {
        let side = (1u64 << self.side_bits) - 1;
        let (x, y) = ((x as u64 & side) as u32, (y as u64 & side) as u32);
        let n = 1u64 << self.spp_bits;
        let low_bits = 2 * self.side_bits + self.spp_bits;
        // The 32-bit index holds 2^(32 − 2L − m) blocks of N passes.
        let blocks = (1u64 << (32 - low_bits)) - 1;
        let block = (pass >> self.spp_bits) & blocks;
        let morton = (block << low_bits) | (morton2(x, y) << self.spp_bits) | (pass & (n - 1));
        let mut d = 0;
        while d < out.len() {
            let index = self.sample_index(morton, d as u64);
            let scramble = |k: u64| hash3(self.seed, SCRAMBLE_STREAM + d as u64, k);
            out[d] = fraction_to_f32(owen_scramble(sobol(index, 0), scramble(0)));
            if d + 1 < out.len() {
                out[d + 1] = fraction_to_f32(owen_scramble(sobol(index, 1), scramble(1)));
            }
            d += 2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each pixel's first 4^j samples (2 · 4^j at odd m) hold one value per 1/n of every
    /// dimension.
    #[test]
    fn power_of_four_prefixes_of_a_pixel_are_stratified() {
        for (spp, prefixes) in [(16, &[0u32, 2, 4][..]), (8, &[0, 1, 3][..])] {
            let z = ZSobol::new(spp, 3).unwrap().for_image(8, 8).unwrap();
            let mut s = [0.0f32; 5];
            for (x, y) in [(0, 0), (3, 5), (7, 7)] {
                for &j in prefixes {
                    let n = 1usize << j;
                    for d in 0..5 {
                        let mut cells: Vec<usize> = (0..n as u64)
                            .map(|k| {
                                z.sample(x, y, k, &mut s);
                                (s[d] * n as f32) as usize
                            })
                            .collect();
                        cells.sort_unstable();
                        assert_eq!(cells, (0..n).collect::<Vec<_>>(), "({x}, {y}) {n} dim {d}");
                    }
                }
            }
        }
    }

    /// At 1 spp the four pixels of every Morton quad share an aligned block of four Sobol
    /// points: one in each quarter of the first dimension, and the whole 16 × 16 image is a
    /// net of 256 points (one per 1/16 × 1/16 cell of the first pair).
    #[test]
    fn neighbouring_pixels_are_stratified_together() {
        let z = ZSobol::new(1, 9).unwrap().for_image(16, 16).unwrap();
        let mut s = [0.0f32; 2];
        let mut cells = vec![false; 256];
        for y in 0..16 {
            for x in 0..16 {
                z.sample(x, y, 0, &mut s);
                let c = (s[0] * 16.0) as usize * 16 + (s[1] * 16.0) as usize;
                assert!(!cells[c], "two pixels in cell {c}");
                cells[c] = true;
            }
        }
        for (qx, qy) in [(0, 0), (4, 2), (14, 14)] {
            let mut q: Vec<usize> = [(0, 0), (1, 0), (0, 1), (1, 1)]
                .iter()
                .map(|(dx, dy)| {
                    z.sample(qx + dx, qy + dy, 0, &mut s);
                    (s[0] * 4.0) as usize
                })
                .collect();
            q.sort_unstable();
            assert_eq!(q, [0, 1, 2, 3], "quad at ({qx}, {qy})");
        }
    }

    /// Passes past N come from fresh blocks, and sizes beyond 2^32 indices are refused.
    #[test]
    fn later_blocks_differ_and_oversized_layouts_are_refused() {
        let z = ZSobol::new(4, 1).unwrap().for_image(16, 16).unwrap();
        let (mut a, mut b) = ([0.0f32; 2], [0.0f32; 2]);
        z.sample(3, 3, 1, &mut a);
        z.sample(3, 3, 5, &mut b);
        assert_ne!(a, b);
        let e = ZSobol::new(1 << 20, 1)
            .unwrap()
            .for_image(4096, 4096)
            .unwrap_err()
            .to_string();
        assert!(e.contains("2^32"), "{e}");
        assert!(ZSobol::new(0, 1).is_err());
        assert_eq!(ZSobol::new(5, 1).unwrap().samples_per_pixel(), 8);
    }
}
