//! The progressive renderer: one sample per pixel per pass, accumulated in linear HDR.
//!
//! Pass k gives pixel (x, y) the sample `wrap_add(P_b[k mod N], o(x, y))`: P_b is the
//! [`Pattern`] of N points of block b = ⌊k / N⌋ (seeded by `derive_seed(seed, b)`), shared by
//! all pixels, and o(x, y) the pixel's offset. Why this order:
//! - After each full block every pixel holds a complete stratification of [0,1)^d (a jittered
//!   grid, or padded grids for d > 2); a fresh pattern per block keeps the estimate
//!   converging past N instead of repeating the same samples.
//! - Each pattern visits its strata in random order, so any prefix is unbiased.
//! - At every pass, all pixels use the *same* pattern point, shifted by their offsets. With a
//!   blue-noise mask, neighbouring pixels' samples are therefore spread evenly over the
//!   domain at every pass, not only when a block completes: the error of each pass is
//!   blue noise, so the preview is already high-frequency at 1 spp, and the mask keeps
//!   helping (less and less, as the per-pixel error shrinks) as passes add up.
//!
//! Other samplers ([`Sampler::Sobol`], [`Sampler::Heitz2019`]) give each pixel its own sample
//! sequence instead ([`PixelSamples`]); the accumulation is the same.
//!
//! Pixels are independent and each adds its samples in pass order, so the image is the same
//! bit for bit for a given seed whatever the thread count (rayon over rows).

use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use super::image::LinearImage;
use super::integrator::{Hit, Prepared};
use super::scene::Scene;
use crate::error::{Error, Result};
use crate::mask::{MAX_DIM, MAX_SIDE};
use crate::sampling::{Offsets, PixelSamples, Sampler};

/// Pattern size used unless [`Renderer::with_pattern_size`] says otherwise.
pub const DEFAULT_PATTERN_SIZE: usize = 16;

/// What one pass did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassStats {
    /// Passes accumulated so far (= samples per pixel).
    pub passes: u64,
    /// Wall time of this pass, seconds.
    pub seconds: f64,
    /// Wall time of all passes since the last reset, seconds.
    pub total_seconds: f64,
    /// Samples evaluated in this pass (one per pixel).
    pub samples: u64,
    /// Samples whose radiance was not finite and was counted as black (0 for valid scenes;
    /// kept as a guard so no NaN can reach an image).
    pub non_finite: u64,
}

/// A progressive renderer of one scene at one size with one kind of offsets.
#[derive(Clone, Debug)]
pub struct Renderer {
    scene: Scene,
    prepared: Prepared,
    width: usize,
    height: usize,
    dim: usize,
    samples: PixelSamples,
    seed: u64,
    cache: Option<Vec<Option<Hit>>>,
    accum: Vec<f64>,
    passes: u64,
    seconds: f64,
}

impl Renderer {
    /// A renderer of `scene` at `width × height`, shifting samples by `offsets`, with every
    /// random choice decided by `seed`. Fails on an invalid scene or size, or a mask whose
    /// dimension is not the scene's.
    pub fn new(
        scene: &Scene,
        width: usize,
        height: usize,
        offsets: Offsets,
        seed: u64,
    ) -> Result<Self> {
        Self::with_sampler(scene, width, height, Sampler::Shifted(offsets), seed)
    }

    /// A renderer of `scene` at `width × height` whose per-pixel samples come from `sampler`,
    /// with every random choice decided by `seed`. Fails on an invalid scene or size, or a
    /// sampler that cannot give the scene's dimensions.
    pub fn with_sampler(
        scene: &Scene,
        width: usize,
        height: usize,
        sampler: Sampler,
        seed: u64,
    ) -> Result<Self> {
        scene.validate()?;
        for (name, v) in [("width", width), ("height", height)] {
            if v == 0 || v > MAX_SIDE {
                return Err(Error::invalid(
                    name,
                    v,
                    format!("must be between 1 and {MAX_SIDE}"),
                ));
            }
        }
        let dim = scene.dim();
        let samples = PixelSamples::new(sampler, width, height, dim, DEFAULT_PATTERN_SIZE, seed)?;
        let prepared = Prepared::new(scene, width, height);
        let cache = prepared.primary_hit_cache(width, height);
        Ok(Renderer {
            scene: scene.clone(),
            prepared,
            width,
            height,
            dim,
            samples,
            seed,
            cache,
            accum: vec![0.0; width * height * 3],
            passes: 0,
            seconds: 0.0,
        })
    }

    /// The same renderer with patterns of `size` points (N), restarted.
    pub fn with_pattern_size(mut self, size: usize) -> Result<Self> {
        self.samples = self.samples.with_pattern_size(size)?;
        self.reset();
        Ok(self)
    }

    /// The same renderer with its sampler read (dx, dy) pixels away (see
    /// [`PixelSamples::with_shift`]), restarted.
    pub fn with_sampler_shift(mut self, dx: usize, dy: usize) -> Self {
        self.samples = self.samples.clone().with_shift(dx, dy);
        self.reset();
        self
    }

    /// Replaces the sampler and restarts.
    pub fn set_sampler(&mut self, sampler: Sampler) -> Result<()> {
        let (size, (dx, dy)) = (self.samples.pattern_size(), self.samples.shift());
        self.samples =
            PixelSamples::new(sampler, self.width, self.height, self.dim, size, self.seed)?
                .with_shift(dx, dy);
        self.reset();
        Ok(())
    }

    /// Drops all passes.
    pub fn reset(&mut self) {
        self.accum.iter_mut().for_each(|v| *v = 0.0);
        self.passes = 0;
        self.seconds = 0.0;
    }

    /// Adds one sample per pixel.
    pub fn add_pass(&mut self) -> PassStats {
        let start = Instant::now();
        let pass = self.passes;
        self.samples.prepare(pass);
        let (width, height, dim) = (self.width, self.height, self.dim);
        let (prepared, samples, cache) = (&self.prepared, &self.samples, self.cache.as_deref());
        let non_finite: u64 = self
            .accum
            .par_chunks_mut(width * 3)
            .enumerate()
            .map(|(y, row)| {
                let mut bad = 0;
                let mut sample = [0.0f32; MAX_DIM];
                for x in 0..width {
                    samples.sample(x, y, pass, &mut sample);
                    let hit = cache.map(|c| &c[y * width + x]);
                    let mut c = prepared.radiance(x, y, width, height, hit, &sample[..dim]);
                    if !c.is_finite() {
                        bad += 1;
                        c = Vec3::ZERO;
                    }
                    row[3 * x] += c.x as f64;
                    row[3 * x + 1] += c.y as f64;
                    row[3 * x + 2] += c.z as f64;
                }
                bad
            })
            .sum();
        self.passes += 1;
        let seconds = start.elapsed().as_secs_f64();
        self.seconds += seconds;
        PassStats {
            passes: self.passes,
            seconds,
            total_seconds: self.seconds,
            samples: (width * height) as u64,
            non_finite,
        }
    }

    /// Adds `count` passes; returns the last pass's statistics (None if `count` is 0).
    pub fn add_passes(&mut self, count: u64) -> Option<PassStats> {
        (0..count).map(|_| self.add_pass()).last()
    }

    /// The current estimate: the mean of all passes (black before the first).
    pub fn image(&self) -> LinearImage {
        let scale = if self.passes == 0 {
            0.0
        } else {
            1.0 / self.passes as f64
        };
        LinearImage {
            width: self.width,
            height: self.height,
            data: self.accum.iter().map(|&v| (v * scale) as f32).collect(),
        }
    }

    /// The current estimate tonemapped to sRGB with the scene's exposure.
    pub fn image_srgb(&self) -> image::RgbImage {
        self.image().to_srgb(self.scene.exposure)
    }

    /// Passes so far (samples per pixel).
    pub fn passes(&self) -> u64 {
        self.passes
    }

    /// Wall time of all passes so far, seconds.
    pub fn total_seconds(&self) -> f64 {
        self.seconds
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The offsets in use, when the sampler is the paper's shifted pattern.
    pub fn offsets(&self) -> Option<&Offsets> {
        self.samples.offsets()
    }

    /// The sampler in use.
    pub fn sampler(&self) -> &Sampler {
        self.samples.sampler()
    }

    /// Pattern size N (of the paper's shifted pattern).
    pub fn pattern_size(&self) -> usize {
        self.samples.pattern_size()
    }

    /// Image width.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Image height.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The sample dimension d (the scene's).
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The render seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }
}
