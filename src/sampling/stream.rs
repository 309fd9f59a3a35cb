//! The samples every pixel of an image gets at every pass, for any [`Sampler`]: what the
//! renderer consumes and what `bluenoise samples` writes.

use super::offsets::{shifted_sample, Offsets};
use super::pattern::Pattern;
use super::registry::Sampler;
use crate::error::Result;
use crate::mask::{check_shape, MAX_DIM};
use crate::rng::derive_seed;

/// Per-pixel samples of a `width × height` image in `dim` dimensions.
///
/// For [`Sampler::Shifted`], pass k gives pixel (x, y) `wrap_add(P_b[k mod N], o(x, y))`: P_b
/// is the [`Pattern`] of N points of block b = ⌊k / N⌋ (seeded by `derive_seed(seed, b)`),
/// shared by all pixels, and o(x, y) the pixel's offset. The other samplers give each pixel
/// its own sequence. Call [`Self::prepare`] for a pass before reading its samples.
#[derive(Clone, Debug)]
pub struct PixelSamples {
    sampler: Sampler,
    width: usize,
    height: usize,
    dim: usize,
    seed: u64,
    /// Offsets of a shifted sampler, row-major, dimensions interleaved (empty otherwise).
    offset_table: Vec<f32>,
    pattern: Pattern,
    /// The block whose pattern `pattern` is.
    pattern_block: u64,
    /// Pixel (x, y) reads the sampler at (x + shift.0, y + shift.1) (see [`Self::with_shift`]).
    shift: (usize, usize),
}

impl PixelSamples {
    /// Samples of `sampler` for a `width × height` image in `dim` dimensions, with patterns of
    /// `pattern_size` points (shifted samplers) and every random choice decided by `seed`.
    pub fn new(
        sampler: Sampler,
        width: usize,
        height: usize,
        dim: usize,
        pattern_size: usize,
        seed: u64,
    ) -> Result<Self> {
        // The tile's sides obey the masks' limits (dim 1 is always valid there).
        check_shape(width, height, 1)?;
        sampler.check_dim(dim)?;
        let sampler = sampler.for_image(width, height)?;
        let pattern = match &sampler {
            Sampler::ShiftedPattern { pattern, .. } => pattern.clone(),
            _ => Pattern::new(pattern_size, dim, derive_seed(seed, 0))?,
        };
        let offset_table = match &sampler {
            Sampler::Shifted(offsets) | Sampler::ShiftedPattern { offsets, .. } => {
                offsets.table(width, height, dim)?
            }
            Sampler::Sobol(keys) => {
                keys.cache_first_block();
                Vec::new()
            }
            _ => Vec::new(),
        };
        Ok(PixelSamples {
            sampler,
            width,
            height,
            dim,
            seed,
            offset_table,
            pattern,
            pattern_block: 0,
            shift: (0, 0),
        })
    }

    /// The same samples with patterns of `size` points (shifted samplers), from pass 0. A
    /// sampler with a pattern of its own ([`Sampler::ShiftedPattern`]) keeps it.
    pub fn with_pattern_size(mut self, size: usize) -> Result<Self> {
        if let Sampler::ShiftedPattern { pattern, .. } = &self.sampler {
            self.pattern = pattern.clone();
        } else {
            self.pattern = Pattern::new(size, self.dim, derive_seed(self.seed, 0))?;
        }
        self.pattern_block = 0;
        Ok(self)
    }

    /// The same samples moved by (dx, dy) pixels: pixel (x, y) gets what pixel (x + dx,
    /// y + dy) would (the image wraps around for the shifted samplers' offsets, the key
    /// tables wrap at their own tile). Another pixel-to-sequence assignment with the same
    /// statistics: measurements average over such shifts to see past one arrangement.
    pub fn with_shift(mut self, dx: usize, dy: usize) -> Self {
        self.shift = (dx % self.width, dy % self.height);
        self
    }

    /// The shift of [`Self::with_shift`].
    pub fn shift(&self) -> (usize, usize) {
        self.shift
    }

    /// The sampler.
    pub fn sampler(&self) -> &Sampler {
        &self.sampler
    }

    /// The offsets, when the sampler is the paper's shifted pattern.
    pub fn offsets(&self) -> Option<&Offsets> {
        match &self.sampler {
            Sampler::Shifted(o) | Sampler::ShiftedPattern { offsets: o, .. } => Some(o),
            _ => None,
        }
    }

    /// Dimensions per sample.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Pattern size N of a shifted sampler.
    pub fn pattern_size(&self) -> usize {
        self.pattern.size()
    }

    /// Makes the pattern of `pass`'s block current (a shifted sampler draws one per block; one
    /// with a pattern of its own shifts it by a random vector per block after the first).
    pub fn prepare(&mut self, pass: u64) {
        let n = self.pattern.size() as u64;
        let block = pass / n;
        if block != self.pattern_block {
            self.pattern = match &self.sampler {
                Sampler::ShiftedPattern { pattern, .. } if block == 0 => pattern.clone(),
                Sampler::ShiftedPattern { pattern, .. } => {
                    let mut rng = crate::rng::Rng::new(derive_seed(self.seed, block));
                    let shift: Vec<f32> = (0..self.dim).map(|_| rng.next_f32()).collect();
                    pattern.shifted(&shift)
                }
                // Same size and dimension as the pattern it replaces, which was valid.
                _ => Pattern::new(n as usize, self.dim, derive_seed(self.seed, block))
                    .expect("pattern size and dimension were validated"),
            };
            self.pattern_block = block;
        }
    }

    /// The sample of pixel (x, y) at `pass` (whose block must be prepared), written to
    /// `out[..dim]`.
    #[inline]
    pub fn sample(&self, x: usize, y: usize, pass: u64, out: &mut [f32]) {
        let dim = self.dim;
        let (x, y) = (x + self.shift.0, y + self.shift.1);
        match &self.sampler {
            Sampler::Shifted(_) | Sampler::ShiftedPattern { .. } => {
                debug_assert_eq!(pass / self.pattern.size() as u64, self.pattern_block);
                let point = self
                    .pattern
                    .point((pass % self.pattern.size() as u64) as usize);
                let i = (y % self.height) * self.width + x % self.width;
                let offset = &self.offset_table[i * dim..(i + 1) * dim];
                shifted_sample(point, offset, &mut out[..dim]);
            }
            per_pixel => per_pixel.sample_per_pixel(self.seed, x, y, pass, &mut out[..dim]),
        }
    }

    /// All samples of passes `0..passes`, shape (height, width, passes, dim), row-major.
    pub fn table(&mut self, passes: usize) -> Vec<f32> {
        let dim = self.dim;
        let mut out = vec![0.0f32; self.width * self.height * passes * dim];
        let mut s = [0.0f32; MAX_DIM];
        for k in 0..passes {
            self.prepare(k as u64);
            for y in 0..self.height {
                for x in 0..self.width {
                    self.sample(x, y, k as u64, &mut s);
                    let i = ((y * self.width + x) * passes + k) * dim;
                    out[i..i + dim].copy_from_slice(&s[..dim]);
                }
            }
        }
        out
    }
}
