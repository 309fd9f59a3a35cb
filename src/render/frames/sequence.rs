//! [`FrameRenderer`]: a scene rendered frame after frame at k samples per pixel with a
//! per-frame method, and accumulated by a temporal filter.

use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use super::accumulate::{Accumulate, History};
use super::method::{frame_offsets, rd_alpha, rd_point, FrameMethod};
use crate::error::{Error, Result};
use crate::mask::{check_shape, MAX_DIM};
use crate::render::image::LinearImage;
use crate::render::integrator::{Hit, Prepared};
use crate::render::renderer::DEFAULT_PATTERN_SIZE;
use crate::render::scene::Scene;
use crate::sampling::{wrap_add, PixelSamples};

/// Largest number of samples per pixel in one frame.
pub const MAX_FRAME_SPP: usize = 256;
/// Largest number of frames a measured sequence may have.
pub const MAX_SEQUENCE_FRAMES: usize = 1 << 16;

/// Checks a sequence's frame count, naming a bad one.
pub fn check_sequence_frames(frames: usize) -> Result<()> {
    if frames == 0 || frames > MAX_SEQUENCE_FRAMES {
        return Err(Error::invalid(
            "frames",
            frames,
            format!("must be between 1 and {MAX_SEQUENCE_FRAMES}"),
        ));
    }
    Ok(())
}

/// What one frame did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameStats {
    /// The frame's index t (0 for the first).
    pub frame: u64,
    /// Wall time of the frame (render and accumulation), seconds.
    pub seconds: f64,
    /// Samples whose radiance was not finite and was counted as black (0 for valid scenes).
    pub non_finite: u64,
}

/// Where a frame's samples come from.
#[derive(Clone, Debug)]
enum Source {
    /// R_d points shifted by the frame's per-pixel offsets (the offset methods).
    Offsets {
        /// The frame's offsets, row-major, dimensions interleaved.
        table: Vec<f32>,
        /// The within-frame points q_j = frac(j · α), k × d.
        points: Vec<f32>,
    },
    /// A per-pixel sampler's sequence, read at pass t · k + j.
    Sampler(Box<PixelSamples>),
}

/// A frame sequence of one scene (see [`FrameMethod`] for which samples frame t takes and
/// [`Accumulate`] for how frames are combined). Like [`crate::render::Renderer`], every pixel
/// adds its samples in order, so the images are the same bit for bit for a given seed whatever
/// the thread count.
#[derive(Clone, Debug)]
pub struct FrameRenderer {
    prepared: Prepared,
    cache: Option<Vec<Option<Hit>>>,
    width: usize,
    height: usize,
    dim: usize,
    spp: usize,
    method: FrameMethod,
    seed: u64,
    shift: (usize, usize),
    alpha: Vec<f64>,
    source: Source,
    /// The current frame's sum of samples per value.
    frame_sum: Vec<f64>,
    /// The current frame's mean per value.
    raw: Vec<f64>,
    history: History,
    frames: u64,
    exposure: f32,
}

impl FrameRenderer {
    /// Frames of `scene` at `width × height`, `spp` samples per pixel each, chosen by `method`
    /// and accumulated by `accumulate`, with every random choice of a sampler decided by
    /// `seed`. Fails on an invalid scene, size, spp or filter, or a method whose d is not the
    /// scene's.
    pub fn new(
        scene: &Scene,
        width: usize,
        height: usize,
        spp: usize,
        method: FrameMethod,
        accumulate: Accumulate,
        seed: u64,
    ) -> Result<Self> {
        scene.validate()?;
        check_shape(width, height, 1)?;
        if spp == 0 || spp > MAX_FRAME_SPP {
            return Err(Error::invalid(
                "spp",
                spp,
                format!("samples per pixel per frame must be between 1 and {MAX_FRAME_SPP}"),
            ));
        }
        accumulate.validate()?;
        let dim = scene.dim();
        method.check_dim(dim)?;
        let alpha = rd_alpha(dim);
        let source = match &method {
            FrameMethod::Sampler(s) => Source::Sampler(Box::new(PixelSamples::new(
                s.clone(),
                width,
                height,
                dim,
                DEFAULT_PATTERN_SIZE,
                seed,
            )?)),
            _ => {
                let mut points = vec![0.0f32; spp * dim];
                for (j, q) in points.chunks_exact_mut(dim).enumerate() {
                    rd_point(j as u64, &alpha, q);
                }
                Source::Offsets {
                    table: vec![0.0; width * height * dim],
                    points,
                }
            }
        };
        let prepared = Prepared::new(scene, width, height);
        let cache = prepared.primary_hit_cache(width, height);
        let n = width * height * 3;
        Ok(FrameRenderer {
            prepared,
            cache,
            width,
            height,
            dim,
            spp,
            method,
            seed,
            shift: (0, 0),
            alpha,
            source,
            frame_sum: vec![0.0; n],
            raw: vec![0.0; n],
            history: History::new(accumulate, n),
            frames: 0,
            exposure: scene.exposure,
        })
    }

    /// The same sequence with its method read (dx, dy) pixels away (masks and volumes wrap at
    /// their size, white offsets at the image's, samplers as
    /// [`PixelSamples::with_shift`]), restarted: another arrangement with the same statistics.
    pub fn with_shift(mut self, dx: usize, dy: usize) -> Self {
        self.shift = (dx % self.width, dy % self.height);
        if let Source::Sampler(s) = &mut self.source {
            **s = s.as_ref().clone().with_shift(dx, dy);
        }
        self.reset();
        self
    }

    /// Drops all frames.
    pub fn reset(&mut self) {
        self.history = History::new(self.history.filter(), self.frame_sum.len());
        self.frames = 0;
    }

    /// Renders the next frame (t = [`Self::frames`]) and folds it into the accumulation.
    pub fn render_frame(&mut self) -> FrameStats {
        let start = Instant::now();
        let t = self.frames;
        let (width, height, dim, k) = (self.width, self.height, self.dim, self.spp);
        if let Source::Offsets { table, .. } = &mut self.source {
            frame_offsets(
                &self.method,
                width,
                height,
                dim,
                k,
                t,
                self.shift,
                &self.alpha,
                table,
            );
        }
        self.frame_sum.iter_mut().for_each(|v| *v = 0.0);
        let mut non_finite = 0;
        let with_sums = self.history.wants_samples();
        for j in 0..k {
            let pass = t * k as u64 + j as u64;
            if let Source::Sampler(s) = &mut self.source {
                s.prepare(pass);
            }
            let (prepared, cache, source) = (&self.prepared, self.cache.as_deref(), &self.source);
            let row_pass = |y: usize, frame_row: &mut [f64], sum_row: Option<&mut [f64]>| {
                let mut bad = 0;
                let mut sample = [0.0f32; MAX_DIM];
                let mut sum_row = sum_row;
                for x in 0..width {
                    write_sample(source, width, dim, x, y, j, pass, &mut sample);
                    let hit = cache.map(|c| &c[y * width + x]);
                    let mut c = prepared.radiance(x, y, width, height, hit, &sample[..dim]);
                    if !c.is_finite() {
                        bad += 1;
                        c = Vec3::ZERO;
                    }
                    let c = [c.x as f64, c.y as f64, c.z as f64];
                    for ch in 0..3 {
                        frame_row[3 * x + ch] += c[ch];
                    }
                    if let Some(s) = sum_row.as_deref_mut() {
                        for ch in 0..3 {
                            s[3 * x + ch] += c[ch];
                        }
                    }
                }
                bad
            };
            non_finite += if with_sums {
                self.frame_sum
                    .par_chunks_mut(width * 3)
                    .zip(self.history.sums_mut().par_chunks_mut(width * 3))
                    .enumerate()
                    .map(|(y, (f, s))| row_pass(y, f, Some(s)))
                    .sum::<u64>()
            } else {
                self.frame_sum
                    .par_chunks_mut(width * 3)
                    .enumerate()
                    .map(|(y, f)| row_pass(y, f, None))
                    .sum::<u64>()
            };
        }
        let scale = 1.0 / k as f64;
        for (r, &s) in self.raw.iter_mut().zip(&self.frame_sum) {
            *r = s * scale;
        }
        self.history.push(&self.raw, k as u64);
        self.frames += 1;
        FrameStats {
            frame: t,
            seconds: start.elapsed().as_secs_f64(),
            non_finite,
        }
    }

    /// The sample j (< k) of pixel (x, y) at frame t, written to `out[..dim]`: what
    /// [`Self::render_frame`] evaluates (for inspection and tests; it recomputes the frame's
    /// offsets, so it is slow).
    pub fn sample(&self, x: usize, y: usize, t: u64, j: usize, out: &mut [f32]) {
        let (width, height, dim, k) = (self.width, self.height, self.dim, self.spp);
        let pass = t * k as u64 + j as u64;
        let source = match &self.source {
            Source::Offsets { points, .. } => {
                let mut table = vec![0.0; width * height * dim];
                let m = &self.method;
                frame_offsets(
                    m,
                    width,
                    height,
                    dim,
                    k,
                    t,
                    self.shift,
                    &self.alpha,
                    &mut table,
                );
                Source::Offsets {
                    table,
                    points: points.clone(),
                }
            }
            Source::Sampler(s) => {
                let mut s = s.clone();
                s.prepare(pass);
                Source::Sampler(s)
            }
        };
        write_sample(&source, width, dim, x, y, j, pass, out);
    }

    /// The last frame as rendered (the mean of its k samples per pixel; black before the
    /// first frame).
    pub fn raw_image(&self) -> LinearImage {
        let data = if self.frames == 0 {
            vec![0.0; self.raw.len()]
        } else {
            self.raw.iter().map(|&v| v as f32).collect()
        };
        LinearImage {
            width: self.width,
            height: self.height,
            data,
        }
    }

    /// The accumulated image after the last frame (black before the first).
    pub fn image(&self) -> LinearImage {
        LinearImage {
            width: self.width,
            height: self.height,
            data: self.history.image_values(),
        }
    }

    /// The accumulated image tonemapped to sRGB with the scene's exposure.
    pub fn image_srgb(&self) -> image::RgbImage {
        self.image().to_srgb(self.exposure)
    }

    /// Frames rendered so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Samples per pixel per frame (k).
    pub fn spp(&self) -> usize {
        self.spp
    }

    /// The per-frame method.
    pub fn method(&self) -> &FrameMethod {
        &self.method
    }

    /// The temporal filter.
    pub fn accumulate(&self) -> Accumulate {
        self.history.filter()
    }

    /// The render seed.
    pub fn seed(&self) -> u64 {
        self.seed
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
}

/// Sample j of pixel (x, y) at `pass` (= t · k + j) from a prepared source.
#[allow(clippy::too_many_arguments)]
#[inline]
fn write_sample(
    source: &Source,
    width: usize,
    dim: usize,
    x: usize,
    y: usize,
    j: usize,
    pass: u64,
    out: &mut [f32],
) {
    match source {
        Source::Offsets { table, points } => {
            let i = (y * width + x) * dim;
            let (o, q) = (&table[i..i + dim], &points[j * dim..(j + 1) * dim]);
            for k in 0..dim {
                out[k] = wrap_add(o[k], q[k]);
            }
        }
        Source::Sampler(s) => s.sample(x, y, pass, out),
    }
}
