//! Per-pixel Owen-scrambled Sobol sequences chosen by a key per pixel.
//!
//! One Sobol sequence in d dimensions is Owen-scrambled once (a seed per dimension) and cut
//! into aligned blocks of N = 2^m points. Pixel p of a W × H tile holds a key `keys[p]`, the
//! block it draws its first N samples from; the block's points are visited in an order
//! shuffled per block (an Owen scramble of the index), so every prefix of 2^j samples is
//! itself an aligned block: a (t, j, d)-net, stratified in every 1-D projection and (t = 0) in
//! the first pair. Past N, pass k uses block `key XOR ⌊k / N⌋`: the first 2^j·N passes of a
//! pixel fill the aligned group of 2^j blocks around its key, so every power-of-two prefix of
//! its sequence stays a net and the pixel keeps converging at the sequence's rate. (Blocks
//! `⌊k / N⌋ · P + key` would not: indices that differ only in bits above P·N give points that
//! agree in their top bits, so those passes would repeat the first N samples.) Pixels whose
//! keys share such a group draw the same points at that spp, in other orders.
//!
//! With the keys a permutation of `0..P`, the tile's first N samples are the first P·N points
//! of the sequence, a net as a whole, and each point is uniform on [0,1)^d (the Owen
//! scramble), so every pixel's estimator is unbiased over the scrambling seeds whatever
//! permutation the keys are. [`super::KeyOptimiser`] chooses that permutation.

use std::sync::{Arc, OnceLock};

use crate::error::{Error, Result};
use crate::mask::{check_shape, MAX_DIM};
use crate::rng::{derive_seed, Rng};

use super::sobol::{fraction_to_f32, hash3, owen_scramble, shuffle_index, sobol};

/// Largest block size (samples per pixel a key table is made for).
pub const MAX_KEY_SPP: usize = 1 << 16;

const DIM_SEED_STREAM: u64 = 0x5CA3_B1E5;
const SHUFFLE_STREAM: u64 = 0x0B10_C4ED;
const START_STREAM: u64 = 0x57A2_7000;

/// Most floats a tile's first-block table may hold (64 MiB); larger tiles compute every sample.
const MAX_CACHED_FLOATS: usize = 1 << 24;

/// The first block's samples of every pixel of a tile, made once per key table and shared by
/// its clones (a renderer's pass reads them instead of computing the Sobol points and their
/// scrambles). It is a cache of what [`SobolKeys::sample_of_key`] gives: it takes no part in
/// equality.
#[derive(Clone, Debug, Default)]
struct FirstBlock(Arc<OnceLock<Vec<f32>>>);

impl PartialEq for FirstBlock {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// A tile of per-pixel keys into one scrambled Sobol sequence (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct SobolKeys {
    width: usize,
    height: usize,
    dim: usize,
    block_bits: u32,
    seed: u64,
    dim_seeds: [u32; MAX_DIM],
    shuffle_seed: u64,
    keys: Vec<u32>,
    first_block: FirstBlock,
}

/// Checks the parameters shared by key tables and their optimiser.
pub(crate) fn check_tile(width: usize, height: usize, dim: usize, spp: usize) -> Result<()> {
    // The tile's sides obey the masks' limits (dim 1 is always valid there).
    check_shape(width, height, 1)?;
    if dim == 0 || dim > MAX_DIM {
        return Err(Error::invalid(
            "dims",
            dim,
            format!("must be between 1 and {MAX_DIM}"),
        ));
    }
    if spp == 0 || spp > MAX_KEY_SPP {
        return Err(Error::invalid(
            "spp",
            spp,
            format!("must be between 1 and {MAX_KEY_SPP}"),
        ));
    }
    let pixels = width as u64 * height as u64;
    if pixels * (spp.next_power_of_two() as u64) > 1 << 32 {
        return Err(Error::invalid(
            "spp",
            spp,
            format!(
                "a {width}x{height} tile at {spp} spp needs more than 2^32 points of the \
                 sequence; use a smaller tile or fewer samples per pixel"
            ),
        ));
    }
    Ok(())
}

impl SobolKeys {
    /// A `width × height` tile for `dim` dimensions whose blocks hold `spp` samples (rounded
    /// up to a power of two), with keys in a random order decided by `seed` (the white-noise
    /// arrangement the optimiser starts from).
    pub fn new(width: usize, height: usize, dim: usize, spp: usize, seed: u64) -> Result<Self> {
        check_tile(width, height, dim, spp)?;
        let mut keys: Vec<u32> = (0..(width * height) as u32).collect();
        Rng::new(derive_seed(seed, START_STREAM)).shuffle(&mut keys);
        let dim_seeds = std::array::from_fn(|k| hash3(seed, DIM_SEED_STREAM, k as u64));
        Ok(SobolKeys {
            width,
            height,
            dim,
            block_bits: spp.next_power_of_two().trailing_zeros(),
            seed,
            dim_seeds,
            shuffle_seed: derive_seed(seed, SHUFFLE_STREAM),
            keys,
            first_block: FirstBlock::default(),
        })
    }

    /// The same sequence with other keys; fails unless `keys` is a permutation of `0..W·H`.
    pub fn with_keys(mut self, keys: Vec<u32>) -> Result<Self> {
        let n = self.width * self.height;
        let mut seen = vec![false; n];
        if keys.len() != n {
            return Err(Error::invalid(
                "keys",
                format!("{} keys", keys.len()),
                format!("a {}x{} tile needs {n}", self.width, self.height),
            ));
        }
        for &k in &keys {
            let slot = seen.get_mut(k as usize).filter(|s| !**s);
            match slot {
                Some(s) => *s = true,
                None => {
                    return Err(Error::invalid(
                        "keys",
                        k,
                        format!("keys must be a permutation of 0..{n}"),
                    ))
                }
            }
        }
        self.keys = keys;
        self.first_block = FirstBlock::default();
        Ok(self)
    }

    /// Tile width.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Tile height.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Dimensions per sample.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Samples per block N (a power of two).
    pub fn block_size(&self) -> usize {
        1 << self.block_bits
    }

    /// The seed of the sequence's scrambling and of the starting order.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The keys, row-major.
    pub fn keys(&self) -> &[u32] {
        &self.keys
    }

    /// Sample `pass` of the pixel holding key `key`, written to `out` (`dim` values in
    /// [0, 1)).
    #[inline]
    pub fn sample_of_key(&self, key: u32, pass: u64, out: &mut [f32]) {
        let n = 1u64 << self.block_bits;
        // Blocks are numbered below 2^(32 − m): indices stay 32-bit.
        let blocks = (1u64 << (32 - self.block_bits)) - 1;
        let block = ((pass >> self.block_bits) & blocks) ^ key as u64;
        let k = (pass & (n - 1)) as u32;
        let shuffle = hash3(self.shuffle_seed, block, 0);
        let index = (block * n + shuffle_index(k, self.block_bits, shuffle) as u64) as u32;
        for (j, v) in out.iter_mut().enumerate().take(self.dim) {
            *v = fraction_to_f32(owen_scramble(sobol(index, j), self.dim_seeds[j]));
        }
    }

    /// Makes the table of every pixel's first block (W·H·N·d floats, once per key table and
    /// its clones; none beyond 64 MiB), so that [`Self::sample`] reads passes below N from
    /// it. The samples are the same either way (tested).
    pub fn cache_first_block(&self) {
        let n = 1usize << self.block_bits;
        let floats = self.keys.len().saturating_mul(n).saturating_mul(self.dim);
        if floats > MAX_CACHED_FLOATS {
            return;
        }
        self.first_block.0.get_or_init(|| {
            let mut table = vec![0.0f32; floats];
            for (cell, &key) in table.chunks_exact_mut(n * self.dim).zip(&self.keys) {
                for (k, s) in cell.chunks_exact_mut(self.dim).enumerate() {
                    self.sample_of_key(key, k as u64, s);
                }
            }
            table
        });
    }

    /// Sample `pass` of pixel (x, y) of the image (the tile wraps), written to `out`.
    #[inline]
    pub fn sample(&self, x: usize, y: usize, pass: u64, out: &mut [f32]) {
        let p = (y % self.height) * self.width + x % self.width;
        let n = 1u64 << self.block_bits;
        if let (true, Some(table)) = (pass < n, self.first_block.0.get()) {
            let i = (p * n as usize + pass as usize) * self.dim;
            out[..self.dim].copy_from_slice(&table[i..i + self.dim]);
            return;
        }
        self.sample_of_key(self.keys[p], pass, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cells of 1/n that pixel (x, y)'s first n samples fall in along dimension d, sorted:
    /// `0..n` when the prefix is stratified.
    fn cells(keys: &SobolKeys, (x, y): (usize, usize), n: usize, d: usize) -> Vec<usize> {
        let mut s = [0.0f32; MAX_DIM];
        let mut cells: Vec<usize> = (0..n as u64)
            .map(|k| {
                keys.sample(x, y, k, &mut s[..keys.dim()]);
                (s[d] * n as f32) as usize
            })
            .collect();
        cells.sort_unstable();
        cells
    }

    /// A pixel's first N samples are stratified in every dimension at every power-of-two
    /// prefix, and the first N samples of all pixels are the whole block set.
    #[test]
    fn every_prefix_of_a_pixel_is_stratified() {
        let keys = SobolKeys::new(4, 4, 4, 16, 3).unwrap();
        for y in 0..4 {
            for x in 0..4 {
                for j in 0..=4u32 {
                    let n = 1usize << j;
                    for d in 0..4 {
                        let want: Vec<usize> = (0..n).collect();
                        assert_eq!(cells(&keys, (x, y), n, d), want, "pixel {x},{y} dim {d}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_tile_at_one_spp_is_stratified_as_a_whole() {
        let keys = SobolKeys::new(16, 16, 2, 1, 5).unwrap();
        let mut s = [0.0f32; 2];
        let mut cells = vec![false; 256];
        for y in 0..16 {
            for x in 0..16 {
                keys.sample(x, y, 0, &mut s);
                let c = (s[0] * 16.0) as usize * 16 + (s[1] * 16.0) as usize;
                assert!(!cells[c], "two pixels in cell {c}");
                cells[c] = true;
            }
        }
    }

    #[test]
    fn keys_must_be_a_permutation_and_sizes_are_checked() {
        let keys = SobolKeys::new(2, 2, 2, 4, 1).unwrap();
        assert!(keys.clone().with_keys(vec![3, 2, 1, 0]).is_ok());
        let e = keys.clone().with_keys(vec![0, 0, 1, 2]).unwrap_err();
        assert!(e.to_string().contains("permutation"), "{e}");
        assert!(keys.with_keys(vec![0, 1]).is_err());
        let e = SobolKeys::new(4096, 4096, 2, 512, 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("2^32"), "{e}");
        assert!(SobolKeys::new(8, 8, 9, 1, 1)
            .unwrap_err()
            .to_string()
            .contains("dims"));
        assert!(SobolKeys::new(8, 8, 2, 0, 1)
            .unwrap_err()
            .to_string()
            .contains("spp"));
    }

    /// The first-block table gives exactly the computed samples, below the block and past it
    /// (where it is not used), and is dropped with new keys.
    #[test]
    fn the_cached_first_block_gives_the_computed_samples() {
        let keys = SobolKeys::new(8, 4, 3, 8, 5).unwrap();
        let cached = keys.clone();
        cached.cache_first_block();
        assert!(cached.first_block.0.get().is_some() && keys.first_block.0.get().is_some());
        let fresh = SobolKeys::new(8, 4, 3, 8, 5).unwrap();
        let (mut a, mut b) = ([0.0f32; 3], [0.0f32; 3]);
        for (x, y) in [(0, 0), (7, 3), (9, 6)] {
            for pass in 0..20 {
                cached.sample(x, y, pass, &mut a);
                fresh.sample(x, y, pass, &mut b);
                assert_eq!(a, b, "pixel {x},{y} pass {pass}");
            }
        }
        let mut order: Vec<u32> = (0..32).collect();
        order.reverse();
        let moved = cached.clone().with_keys(order.clone()).unwrap();
        assert!(moved.first_block.0.get().is_none());
        let refreshed = fresh.with_keys(order).unwrap();
        moved.cache_first_block();
        for pass in 0..8 {
            moved.sample(3, 1, pass, &mut a);
            refreshed.sample(3, 1, pass, &mut b);
            assert_eq!(a, b, "pass {pass}");
        }
    }

    #[test]
    fn samples_past_the_block_come_from_fresh_blocks() {
        let keys = SobolKeys::new(4, 4, 2, 4, 9).unwrap();
        let (mut a, mut b) = ([0.0f32; 2], [0.0f32; 2]);
        keys.sample(1, 2, 0, &mut a);
        keys.sample(1, 2, 4, &mut b);
        assert_ne!(a, b);
        keys.sample(1 + 4, 2 + 8, 0, &mut b);
        assert_eq!(a, b, "the tile wraps");
    }

    /// Past its block a pixel's sequence stays stratified: with 4-spp keys, every prefix of
    /// 8 to 1024 passes holds one sample per 1/n of every dimension (and distinct points), so
    /// the estimate keeps converging (passes that repeated the block would fail at 8).
    #[test]
    fn a_pixel_stays_stratified_far_past_its_block() {
        let keys = SobolKeys::new(128, 128, 3, 4, 11).unwrap();
        for (x, y) in [(0, 0), (37, 101), (127, 127)] {
            for j in 3..=10u32 {
                let n = 1usize << j;
                for d in 0..3 {
                    let want: Vec<usize> = (0..n).collect();
                    assert_eq!(
                        cells(&keys, (x, y), n, d),
                        want,
                        "pixel {x},{y}, {n} passes, dim {d}"
                    );
                }
            }
        }
    }
}
