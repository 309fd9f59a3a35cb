//! The oracle: keys arranged with the scene's own errors, a bound for every screen-space
//! sampler of the same sequences.
//!
//! An a-priori sampler (the optimised tables, Heitz et al. 2019's) arranges per-pixel
//! sequences without knowing the image; a posteriori methods (Heitz & Belcour 2019 permute
//! seeds between frames from the last frame's estimates) know it approximately. The oracle
//! knows it exactly: over the image's own W × H tile of Sobol keys ([`SobolKeys`]) it anneals
//! swaps of neighbouring pixels' keys to minimise the measured quantity itself, the squared
//! low-pass error Σ_p ‖(g ∗ e)(p)‖² of the render against the reference, with e(p) pixel p's
//! error (RGB) with the key it holds. With A = g ⋆ g (the autocorrelation of the low-pass
//! kernel, separable), that is Σ_p Σ_q A(p − q) ⟨e(p), e(q)⟩, and a swap changes it by
//! `2 δ_p·F(p) + 2 δ_q·F(q) + A(0) (‖δ_p‖² + ‖δ_q‖²) + 2 A(p − q) δ_p·δ_q` with F = A ∗ e.
//! Each attempt renders the two pixels with each other's keys (2N samples).
//!
//! No renderer can use it (it needs the reference); `report --masks oracle` measures how far
//! below the a-priori samplers a permutation of the same sequences could go on a scene.

use glam::Vec3;
use rayon::prelude::*;

use super::frames::MAX_SEQUENCE_FRAMES;
use super::image::LinearImage;
use super::integrator::{Hit, Prepared};
use super::metrics::gaussian_kernel;
use super::scene::Scene;
use crate::error::{Error, Result};
use crate::mask::MAX_DIM;
use crate::mask::{check_frames, wrap_add, Filter, Mask, Volume};
use crate::rng::{derive_seed, Rng};
use crate::sampling::{frame_shifts, lattice_volume, time_lattice, SobolKeys};

const ANNEAL_STREAM: u64 = 0x0AC1_E000;
const VALUES_STREAM: u64 = 0x0AC1_E7A1;
const ALIGN_STREAM: u64 = 0x0AC1_EA11;

/// Settings of [`oracle_keys`].
#[derive(Clone, Debug, PartialEq)]
pub struct OracleSpec {
    /// Samples per pixel the keys are arranged for.
    pub spp: usize,
    /// Seed of the sequence, the start and the swaps.
    pub seed: u64,
    /// σ of the low-pass Gaussian whose error is minimised, pixels.
    pub sigma: f64,
    /// Swap attempts per pixel.
    pub attempts_per_pixel: f64,
    /// Partners are drawn within this many pixels along each axis.
    pub radius: usize,
}

impl OracleSpec {
    fn swaps(&self) -> Swaps {
        Swaps {
            sigma: self.sigma,
            attempts_per_pixel: self.attempts_per_pixel,
            radius: self.radius,
            seed: self.seed,
        }
    }

    /// Defaults for `spp` and `seed`: σ = 1, 64 attempts per pixel, radius 3.
    pub fn new(spp: usize, seed: u64) -> Self {
        OracleSpec {
            spp,
            seed,
            sigma: 1.0,
            attempts_per_pixel: 64.0,
            radius: 3,
        }
    }
}

/// The 1-D autocorrelation of the normalised Gaussian of σ truncated at ⌈4σ⌉ (the kernel of
/// `metrics::blur_wrapped`), offsets −2r..=2r.
fn autocorrelation(sigma: f64) -> Vec<f64> {
    let g = gaussian_kernel(sigma);
    let n = g.len() as i64;
    (-(n - 1)..n)
        .map(|d| {
            (0..n)
                .filter(|&i| (0..n).contains(&(i + d)))
                .map(|i| g[i as usize] * g[(i + d) as usize])
                .sum()
        })
        .collect()
}

struct Image<'a> {
    prepared: Prepared,
    cache: Option<Vec<Option<Hit>>>,
    reference: &'a LinearImage,
    keys: SobolKeys,
    width: usize,
    height: usize,
    dim: usize,
    spp: usize,
}

impl Image<'_> {
    /// Pixel p's error (RGB, f64) with key `key`.
    fn error(&self, p: usize, key: u32) -> [f64; 3] {
        let (x, y) = (p % self.width, p / self.width);
        let mut s = [0.0f32; MAX_DIM];
        let mut sum = Vec3::ZERO;
        for k in 0..self.spp as u64 {
            self.keys.sample_of_key(key, k, &mut s[..self.dim]);
            let hit = self.cache.as_ref().map(|c| &c[p]);
            let c = self
                .prepared
                .radiance(x, y, self.width, self.height, hit, &s[..self.dim]);
            if c.is_finite() {
                sum += c;
            }
        }
        let m = sum / self.spp as f32;
        let r = &self.reference.data[p * 3..p * 3 + 3];
        [
            f64::from(m.x - r[0]),
            f64::from(m.y - r[1]),
            f64::from(m.z - r[2]),
        ]
    }
}

fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Keys of a `reference`-sized tile arranged to minimise the low-pass error of `scene`'s
/// render against `reference` (see the module docs). Fails on an invalid scene, a scene of no
/// sample dimensions, or settings out of range.
pub fn oracle_keys(scene: &Scene, reference: &LinearImage, spec: &OracleSpec) -> Result<SobolKeys> {
    let img = Image::new(scene, reference, spec)?;
    let (perm, _, _) = anneal(&img, spec);
    img.keys.with_keys(perm)
}

impl<'a> Image<'a> {
    /// Validates the settings and prepares the scene (see [`oracle_keys`]).
    fn new(scene: &Scene, reference: &'a LinearImage, spec: &OracleSpec) -> Result<Self> {
        let (width, height) = (reference.width, reference.height);
        check_swaps(scene, width, height, spec.swaps())?;
        let dim = scene.dim();
        let keys = SobolKeys::new(width, height, dim, spec.spp, spec.seed)?;
        let (prepared, cache) = prepare(scene, width, height);
        Ok(Image {
            prepared,
            cache,
            reference,
            keys,
            width,
            height,
            dim,
            spp: spec.spp,
        })
    }
}

/// Checks what every oracle takes, naming a bad value: a valid scene with sample dimensions, σ
/// in (0, 16], attempts per pixel in [0, 10⁴], a partner radius that fits the image.
fn check_swaps(scene: &Scene, width: usize, height: usize, swaps: Swaps) -> Result<()> {
    let Swaps {
        sigma,
        attempts_per_pixel,
        radius,
        ..
    } = swaps;
    scene.validate()?;
    if scene.dim() == 0 {
        return Err(Error::invalid(
            "scene",
            &scene.name,
            "it consumes no sample dimensions: every arrangement of keys renders the same",
        ));
    }
    if !(sigma.is_finite() && sigma > 0.0 && sigma <= 16.0) {
        return Err(Error::invalid("oracle sigma", sigma, "must be in (0, 16]"));
    }
    if !(attempts_per_pixel.is_finite() && (0.0..=1e4).contains(&attempts_per_pixel)) {
        return Err(Error::invalid(
            "oracle attempts per pixel",
            attempts_per_pixel,
            "must be in [0, 10000]",
        ));
    }
    if radius == 0 || 2 * radius + 1 > width.min(height) {
        return Err(Error::invalid(
            "oracle radius",
            radius,
            format!("must be at least 1 and fit a {width}x{height} image"),
        ));
    }
    Ok(())
}

/// The scene prepared for `width × height`, with its primary hits when it caches them.
fn prepare(scene: &Scene, width: usize, height: usize) -> (Prepared, Option<Vec<Option<Hit>>>) {
    let prepared = Prepared::new(scene, width, height);
    let cache = prepared.caches_primary_hits().then(|| {
        (0..width * height)
            .into_par_iter()
            .map(|p| {
                prepared.static_hit(&prepared.pinhole_ray(p % width, p / width, width, height))
            })
            .collect()
    });
    (prepared, cache)
}

/// Frames of a [`VolumeOracleSpec`] whose accumulated error is minimised.
pub const VOLUME_ORACLE_FRAMES: usize = 8;

/// Settings of [`oracle_volume`].
#[derive(Clone, Debug, PartialEq)]
pub struct VolumeOracleSpec {
    /// Frames T of the volume (its time lattice's period).
    pub frames: usize,
    /// The EMA's weight on the new frame.
    pub alpha: f64,
    /// The first and last frames of the sequence measured; the energy is the squared low-pass
    /// error of the accumulated image at [`VOLUME_ORACLE_FRAMES`] frames spread evenly between.
    pub first: usize,
    /// See `first`.
    pub last: usize,
    /// Seed of the base values and the swaps.
    pub seed: u64,
    /// σ of the low-pass Gaussian, pixels.
    pub sigma: f64,
    /// Swap attempts per pixel (of the tile, when tiled).
    pub attempts_per_pixel: f64,
    /// Partners within this many pixels along each axis.
    pub radius: usize,
    /// The side of a square tile of base values repeated over the image (dividing both of its
    /// sides), or `None` for base values of the image's own size. A tile arranged on the
    /// scene's error bounds every a-priori tile of that size at the alignments it was arranged
    /// for (see `alignments`), not at others.
    pub tile: Option<usize>,
    /// With a tile: the alignments of the image to the tile it is arranged for, at once (their
    /// errors summed): the first unshifted, the others drawn from the seed. One alignment gives
    /// the best tile for that alignment; an a-priori tile meets the image at any, so several
    /// approach the best tile for a random one.
    pub alignments: usize,
}

impl VolumeOracleSpec {
    fn swaps(&self) -> Swaps {
        Swaps {
            sigma: self.sigma,
            attempts_per_pixel: self.attempts_per_pixel,
            radius: self.radius,
            seed: self.seed,
        }
    }

    /// The report's frames: T = 64, ema:0.1, frames 16–63, σ = 1, 32 attempts per pixel,
    /// radius 3.
    pub fn new(seed: u64) -> Self {
        VolumeOracleSpec {
            frames: 64,
            alpha: 0.1,
            first: 16,
            last: 63,
            seed,
            sigma: 1.0,
            attempts_per_pixel: 32.0,
            radius: 3,
            tile: None,
            alignments: 1,
        }
    }

    /// The frames whose accumulated error the energy holds.
    pub fn measured(&self) -> [usize; VOLUME_ORACLE_FRAMES] {
        let span = self.last - self.first;
        std::array::from_fn(|k| self.first + k * span / (VOLUME_ORACLE_FRAMES - 1))
    }
}

/// A bound for the volumes of `generate --energy error --frames T`: a `reference`-sized volume
/// whose pixels walk the same time lattice (V(p, t) = m(p) ⊕ frac(t·z/T), z chosen for the
/// EMA's weights), with the base values (a stratified set) arranged over the image by swaps of
/// neighbouring pixels to minimise the squared low-pass error of `scene`'s frames at 1 spp,
/// accumulated by the EMA, at the frames of [`VolumeOracleSpec::measured`]: each attempt
/// renders the two pixels' whole sequences with each other's values (with a
/// [`VolumeOracleSpec::tile`], every copy of the two tile pixels'). It knows the image, so no
/// renderer can use it; a tile annealed on test integrands can only come as low. The volume is
/// the tile's size (the image's without one).
pub fn oracle_volume(
    scene: &Scene,
    reference: &LinearImage,
    spec: &VolumeOracleSpec,
) -> Result<Volume> {
    let (width, height) = (reference.width, reference.height);
    check_swaps(scene, width, height, spec.swaps())?;
    check_frames(spec.frames)?;
    if !(spec.alpha > 0.0 && spec.alpha <= 1.0) {
        return Err(Error::invalid("alpha", spec.alpha, "must be in (0, 1]"));
    }
    if spec.last < spec.first + VOLUME_ORACLE_FRAMES - 1 || spec.last > MAX_SEQUENCE_FRAMES {
        return Err(Error::invalid(
            "oracle frames",
            format!("{}..{}", spec.first, spec.last),
            format!(
                "need at least {VOLUME_ORACLE_FRAMES} frames, the last at most {MAX_SEQUENCE_FRAMES}"
            ),
        ));
    }
    if spec.alignments == 0 || spec.alignments > 64 || (spec.tile.is_none() && spec.alignments > 1)
    {
        return Err(Error::invalid(
            "oracle alignments",
            spec.alignments,
            "must be 1 without a tile, 1 to 64 with one",
        ));
    }
    let tile = match spec.tile {
        None => Tiling::whole(width, height),
        Some(side) => {
            Tiling::new(width, height, side, spec.radius, spec.sigma)?.with_layers(spec.alignments)
        }
    };
    // Layer k is the image read shifted by the alignment: its pixel v is the image's v − s_k.
    let mut rng = Rng::new(derive_seed(spec.seed, ALIGN_STREAM));
    let alignments: Vec<(usize, usize)> = (0..tile.layers)
        .map(|k| {
            if k == 0 {
                (0, 0)
            } else {
                (rng.index(tile.width), rng.index(tile.height))
            }
        })
        .collect();
    let pixel_of = |v: usize| -> usize {
        let (sx, sy) = alignments[v / (width * height)];
        let (x, y) = (v % width, v % (width * height) / width);
        ((y + height - sy) % height) * width + (x + width - sx) % width
    };
    let dim = scene.dim();
    let t = spec.frames;
    let values = Mask::stratified(
        tile.width,
        tile.height,
        dim,
        derive_seed(spec.seed, VALUES_STREAM),
    )?;
    let z = time_lattice(t, dim, 1, &Filter::Ema { alpha: spec.alpha }.wrapped(t));
    let shifts = frame_shifts(t, &z);
    let (prepared, cache) = prepare(scene, width, height);
    let measured = spec.measured();
    let alpha = spec.alpha as f32;
    let error = |v: usize, item: u32| -> [f64; 3 * VOLUME_ORACLE_FRAMES] {
        let p = pixel_of(v);
        let (x, y) = (p % width, p / width);
        let v = values.pixel(item as usize);
        let hit = cache.as_ref().map(|c| &c[p]);
        let r = &reference.data[p * 3..p * 3 + 3];
        let mut out = [0.0f64; 3 * VOLUME_ORACLE_FRAMES];
        let mut s = [0.0f32; MAX_DIM];
        let mut acc = Vec3::ZERO;
        let mut k = 0;
        for frame in 0..=spec.last {
            for (j, o) in s[..dim].iter_mut().enumerate() {
                *o = wrap_add(v[j], shifts[(frame % t) * dim + j]);
            }
            let c = prepared.radiance(x, y, width, height, hit, &s[..dim]);
            let c = if c.is_finite() { c } else { Vec3::ZERO };
            acc = if frame == 0 {
                c
            } else {
                acc * (1.0 - alpha) + c * alpha
            };
            if k < VOLUME_ORACLE_FRAMES && frame == measured[k] {
                for ch in 0..3 {
                    out[3 * k + ch] = f64::from(acc[ch] - r[ch]);
                }
                k += 1;
            }
        }
        out
    };
    let start: Vec<u32> = (0..(tile.width * tile.height) as u32).collect();
    let (perm, ..) = anneal_items(width, height, tile, start, spec.swaps(), error);
    let base: Vec<f32> = perm
        .iter()
        .flat_map(|&item| values.pixel(item as usize).iter().copied())
        .collect();
    Ok(lattice_volume(
        &Mask::new(tile.width, tile.height, dim, base)?,
        t,
        &z,
    ))
}

/// How an oracle's items cover the image: a `width × height` tile repeated over it (the
/// image's own size when it is not tiled), in each of `layers` copies of the image (the image
/// at other alignments to the tile, stacked: pixel p of layer k is pixel k·W·H + p; windows and
/// partners wrap within a layer).
#[derive(Clone, Copy, Debug)]
struct Tiling {
    width: usize,
    height: usize,
    layers: usize,
}

impl Tiling {
    /// One tile the size of the image.
    fn whole(width: usize, height: usize) -> Self {
        Tiling {
            width,
            height,
            layers: 1,
        }
    }

    /// A `side²` tile repeated over a `width × height` image: `side` must divide both sides and
    /// keep the copies of a pixel out of each other's low-pass reach (so that a swap's ΔE sums
    /// over its copies), with room for the partner radius.
    fn new(width: usize, height: usize, side: usize, radius: usize, sigma: f64) -> Result<Self> {
        let reach = autocorrelation(sigma).len() / 2;
        if side == 0 || !width.is_multiple_of(side) || !height.is_multiple_of(side) {
            return Err(Error::invalid(
                "oracle tile",
                side,
                format!("must divide the {width}x{height} image"),
            ));
        }
        if side < reach + radius + 1 || 2 * radius + 1 > side {
            return Err(Error::invalid(
                "oracle tile",
                side,
                format!(
                    "must be at least {} pixels: the low-pass reach {reach} and the partner radius {radius}",
                    reach + radius + 1
                ),
            ));
        }
        Ok(Tiling {
            width: side,
            height: side,
            layers: 1,
        })
    }

    /// The same tiling over `layers` (at least 1) copies of the image.
    fn with_layers(self, layers: usize) -> Self {
        debug_assert!(layers >= 1);
        Tiling { layers, ..self }
    }
}

/// The swaps of an oracle's anneal: how many per pixel, how far, the low-pass σ and the seed.
#[derive(Clone, Copy, Debug)]
struct Swaps {
    sigma: f64,
    attempts_per_pixel: f64,
    radius: usize,
    seed: u64,
}

/// The anneal of [`oracle_keys`]: the final keys, each pixel's error with its key and F = A ∗ e.
#[allow(clippy::type_complexity)]
fn anneal(img: &Image, spec: &OracleSpec) -> (Vec<u32>, Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let swaps = spec.swaps();
    let (perm, err, field, _) = anneal_items(
        img.width,
        img.height,
        Tiling::whole(img.width, img.height),
        img.keys.keys().to_vec(),
        swaps,
        |p, key| img.error(p, key),
    );
    (perm, err, field)
}

/// Swaps of neighbouring items (keys, mask values) of a tile repeated over the image (over each
/// of the tiling's layers of `width × height` pixels), minimising Σ_p Σ_q A(p − q) ⟨e(p), e(q)⟩
/// over error vectors of N values, `error(p, item)` pixel p's error with `item` (p counts on
/// through the layers): the final items (one per tile pixel, `perm` their
/// start), each image pixel's error with its item, F = A ∗ e and the sum of the accepted
/// swaps' ΔE (the energy's change, for tests). A swap of tile pixels a and b
/// changes every copy of both; the copies of a tile pixel are out of each other's reach
/// ([`Tiling::new`]), so its ΔE is the two-pixel formula summed over the copies, each copy of
/// a with the copy of b beside it.
#[allow(clippy::type_complexity)]
fn anneal_items<const N: usize>(
    width: usize,
    height: usize,
    tile: Tiling,
    mut perm: Vec<u32>,
    spec: Swaps,
    error: impl Fn(usize, u32) -> [f64; N] + Sync,
) -> (Vec<u32>, Vec<[f64; N]>, Vec<[f64; N]>, f64) {
    let layer = width * height;
    let pixels = layer * tile.layers;
    let (tw, th) = (tile.width, tile.height);
    let item_of = |p: usize| (p % layer / width % th) * tw + p % width % tw;
    let mut err: Vec<[f64; N]> = (0..pixels)
        .into_par_iter()
        .map(|p| error(p, perm[item_of(p)]))
        .collect();
    // A(dx, dy) = a(dx) a(dy); a window of offsets −R..=R per axis, wrapped.
    let a = autocorrelation(spec.sigma);
    let reach = (a.len() / 2) as isize;
    let at = |d: isize| -> f64 {
        if d.abs() <= reach {
            a[(d + reach) as usize]
        } else {
            0.0
        }
    };
    let wrap = |v: isize, n: usize| v.rem_euclid(n as isize) as usize;
    // The pixels of the window around p (in p's layer) with their weights A(q − p).
    let window = |p: usize| {
        let base = p - p % layer;
        let (x, y) = ((p % width) as isize, (p % layer / width) as isize);
        (-reach..=reach).flat_map(move |dy| {
            (-reach..=reach).map(move |dx| {
                let q = base + wrap(y + dy, height) * width + wrap(x + dx, width);
                (q, at(dx) * at(dy))
            })
        })
    };
    let mut field = vec![[0.0f64; N]; pixels];
    field.par_iter_mut().enumerate().for_each(|(p, f)| {
        for (q, w) in window(p) {
            for c in 0..N {
                f[c] += w * err[q][c];
            }
        }
    });
    let a0 = at(0) * at(0);
    // The first pixel of each layer and the top-left pixels of the tile's copies in it.
    let copies: Vec<(usize, usize, usize)> = (0..tile.layers)
        .flat_map(|k| {
            (0..height / th)
                .flat_map(move |j| (0..width / tw).map(move |i| (k * layer, i * tw, j * th)))
        })
        .collect();
    let mut rng = Rng::new(derive_seed(spec.seed, ANNEAL_STREAM));
    let r = spec.radius as isize;
    // A partner of tile pixel a within the radius, wrapped in the tile, and its offset.
    let partner = |rng: &mut Rng, a: usize| -> (usize, isize, isize) {
        loop {
            let dx = rng.index(2 * spec.radius + 1) as isize - r;
            let dy = rng.index(2 * spec.radius + 1) as isize - r;
            if dx != 0 || dy != 0 {
                let (x, y) = ((a % tw) as isize, (a / tw) as isize);
                return (wrap(y + dy, th) * tw + wrap(x + dx, tw), dx, dy);
            }
        }
    };
    // Each copy's two changed pixels, their new errors and the changes.
    type Change<const N: usize> = (usize, [f64; N], [f64; N]);
    let delta = |a: usize,
                 b: usize,
                 dx: isize,
                 dy: isize,
                 perm: &[u32],
                 err: &[[f64; N]],
                 field: &[[f64; N]]|
     -> (f64, Vec<[Change<N>; 2]>) {
        let per_copy: Vec<(f64, [Change<N>; 2])> = copies
            .par_iter()
            .map(|&(base, ox, oy)| {
                let (x, y) = (a % tw + ox, a / tw + oy);
                let p = base + y * width + x;
                let q = base + wrap(y as isize + dy, height) * width + wrap(x as isize + dx, width);
                let ep = error(p, perm[b]);
                let eq = error(q, perm[a]);
                let dp: [f64; N] = std::array::from_fn(|c| ep[c] - err[p][c]);
                let dq: [f64; N] = std::array::from_fn(|c| eq[c] - err[q][c]);
                let de = 2.0 * dot(&dp, &field[p])
                    + 2.0 * dot(&dq, &field[q])
                    + a0 * (dot(&dp, &dp) + dot(&dq, &dq))
                    + 2.0 * at(dx) * at(dy) * dot(&dp, &dq);
                (de, [(p, ep, dp), (q, eq, dq)])
            })
            .collect();
        let de = per_copy.iter().map(|c| c.0).sum();
        (de, per_copy.into_iter().map(|c| c.1).collect())
    };
    let items = tw * th;
    // Start temperature: the median uphill ΔE of random swaps (about half accepted at first).
    let mut uphill: Vec<f64> = (0..256)
        .filter_map(|_| {
            let a = rng.index(items);
            let (b, dx, dy) = partner(&mut rng, a);
            let de = delta(a, b, dx, dy, &perm, &err, &field).0;
            (de > 0.0).then_some(de)
        })
        .collect();
    uphill.sort_by(f64::total_cmp);
    let t0 = uphill.get(uphill.len() / 2).copied().unwrap_or(0.0) * 0.1;
    let total = (spec.attempts_per_pixel * items as f64).round() as u64;
    let mut change = 0.0;
    for i in 0..total {
        let t = crate::metropolis::geometric_temperature(i, total, t0, 1e-3);
        let a = rng.index(items);
        let (b, dx, dy) = partner(&mut rng, a);
        let (de, changes) = delta(a, b, dx, dy, &perm, &err, &field);
        if !crate::metropolis::accepts(&mut rng, de, t) {
            continue;
        }
        perm.swap(a, b);
        change += de;
        for (s, e, d) in changes.into_iter().flatten() {
            err[s] = e;
            for (t, w) in window(s) {
                for c in 0..N {
                    field[t][c] += w * d[c];
                }
            }
        }
    }
    (perm, err, field, change)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{measure, render_reference, Renderer, SceneId};
    use crate::sampling::Sampler;

    /// The autocorrelation sums to 1 (the kernel's sum squared) and is symmetric.
    #[test]
    fn the_autocorrelation_of_a_normalised_kernel_sums_to_one() {
        let a = autocorrelation(1.0);
        assert_eq!(a.len(), 17);
        assert!((a.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        for i in 0..a.len() {
            assert!((a[i] - a[a.len() - 1 - i]).abs() < 1e-15);
        }
    }

    /// Over a tile repeated over the image (in one layer or three), as over one tile the
    /// image's size, the anneal's state is what a recompute from its items gives (each pixel's
    /// error that of its tile pixel's item, F = A ∗ e), and the energy changed by the sum of
    /// the accepted swaps' ΔE: the sum over a swap's copies is its whole ΔE.
    #[test]
    fn a_tiled_anneal_keeps_its_state_and_its_energy_change_exact() {
        let (w, h) = (32, 32);
        // An error that depends on the pixel and the item, smooth in the pixel (so that
        // arrangements matter) and not separable.
        let error = |p: usize, item: u32| -> [f64; 2] {
            let (x, y) = ((p % w) as f64, (p / w) as f64);
            let v = f64::from(item) * 0.618_034;
            [
                (v + 0.1 * x).sin() * (0.2 * y).cos(),
                (1.7 * v - 0.05 * y).cos() - 0.3 * (0.3 * x).sin(),
            ]
        };
        let a = autocorrelation(1.0);
        let reach = (a.len() / 2) as isize;
        // Over every layer of w × h pixels, wrapped within it.
        let energy_of = |err: &[[f64; 2]]| -> (f64, Vec<[f64; 2]>) {
            let mut energy = 0.0;
            let mut fields = Vec::new();
            for p in 0..err.len() {
                let base = p - p % (w * h);
                let (x, y) = ((p % w) as isize, (p % (w * h) / w) as isize);
                let mut f = [0.0f64; 2];
                for dy in -reach..=reach {
                    for dx in -reach..=reach {
                        let wt = a[(dx + reach) as usize] * a[(dy + reach) as usize];
                        let q = base
                            + (y + dy).rem_euclid(h as isize) as usize * w
                            + (x + dx).rem_euclid(w as isize) as usize;
                        for c in 0..2 {
                            f[c] += wt * err[q][c];
                        }
                    }
                }
                energy += dot(&err[p], &f);
                fields.push(f);
            }
            (energy, fields)
        };
        let swaps = Swaps {
            sigma: 1.0,
            attempts_per_pixel: 24.0,
            radius: 3,
            seed: 5,
        };
        let tiled = Tiling::new(w, h, 16, 3, 1.0).unwrap();
        for tiling in [tiled, tiled.with_layers(3), Tiling::whole(w, h)] {
            let items = tiling.width * tiling.height;
            let n = w * h * tiling.layers;
            let item_of = |p: usize, perm: &[u32]| {
                perm[(p % (w * h) / w % tiling.height) * tiling.width + p % w % tiling.width]
            };
            let start: Vec<u32> = (0..items as u32).collect();
            let before: Vec<[f64; 2]> = (0..n).map(|p| error(p, item_of(p, &start))).collect();
            let (perm, err, field, change) = anneal_items(w, h, tiling, start, swaps, error);
            let mut sorted = perm.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..items as u32).collect::<Vec<_>>(), "{tiling:?}");
            assert_eq!(err.len(), n);
            for (p, e) in err.iter().enumerate() {
                assert_eq!(*e, error(p, item_of(p, &perm)), "{tiling:?}, pixel {p}");
            }
            let (e0, _) = energy_of(&before);
            let (e1, f1) = energy_of(&err);
            for (p, (f, g)) in f1.iter().zip(&field).enumerate() {
                for c in 0..2 {
                    assert!((f[c] - g[c]).abs() < 1e-9, "{tiling:?}: F({p})");
                }
            }
            assert!(
                change < 0.0,
                "{tiling:?}: the anneal lowers the energy ({change})"
            );
            assert!(
                (e1 - e0 - change).abs() < 1e-9 * e0.abs(),
                "{tiling:?}: {e1} − {e0} vs {change}"
            );
        }
        let e = Tiling::new(w, h, 12, 3, 1.0).unwrap_err().to_string();
        assert!(e.starts_with("oracle tile") && e.contains("divide"), "{e}");
        let e = Tiling::new(w, h, 8, 3, 1.0).unwrap_err().to_string();
        assert!(
            e.starts_with("oracle tile") && e.contains("at least 12"),
            "{e}"
        );
    }

    /// After the anneal each pixel's error is that of the key it holds, F equals A ∗ e
    /// recomputed, and Σ_p e(p)·F(p) equals the squared low-pass error of the render that
    /// `metrics` measures: the running state is the energy it claims to minimise.
    #[test]
    fn the_annealed_field_and_energy_match_a_recompute_and_the_metric() {
        let scene = SceneId::SoftShadows.scene();
        let (w, h) = (24, 20);
        let reference = render_reference(&scene, w, h, 256, 5).unwrap();
        let spec = OracleSpec::new(2, 11);
        let img = Image::new(&scene, &reference, &spec).unwrap();
        let (perm, err, field) = anneal(&img, &spec);
        for p in [0, 17, 250, w * h - 1] {
            assert_eq!(err[p], img.error(p, perm[p]), "pixel {p}");
        }
        let a = autocorrelation(spec.sigma);
        let reach = (a.len() / 2) as isize;
        let mut energy = 0.0;
        for p in 0..w * h {
            let (x, y) = ((p % w) as isize, (p / w) as isize);
            let mut f = [0.0f64; 3];
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    let wt = a[(dx + reach) as usize] * a[(dy + reach) as usize];
                    let q = (y + dy).rem_euclid(h as isize) as usize * w
                        + (x + dx).rem_euclid(w as isize) as usize;
                    for c in 0..3 {
                        f[c] += wt * err[q][c];
                    }
                }
            }
            for c in 0..3 {
                assert!(
                    (f[c] - field[p][c]).abs() < 1e-9,
                    "F({p}) {f:?} vs {:?}",
                    field[p]
                );
            }
            energy += dot(&err[p], &field[p]);
        }
        let keys = img.keys.clone().with_keys(perm).unwrap();
        let mut r = Renderer::with_sampler(&scene, w, h, Sampler::Sobol(keys), 1)
            .unwrap()
            .with_pattern_size(2)
            .unwrap();
        r.add_passes(2);
        let lowpass = measure(&r.image(), &reference, 1.0).unwrap().lowpass_rmse;
        // lowpass_rmse is the RMS over all W·H·3 values; the render sums f32 radiance in f64
        // where the oracle sums it in f32: they agree to f32 rounding (~1e-7 relative).
        let measured = lowpass * lowpass * (w * h * 3) as f64;
        assert!(
            (energy - measured).abs() < 1e-6 * measured.max(1e-12),
            "{energy} vs {measured}"
        );
    }

    /// The volume oracle's frames walk the time lattice from each pixel's base value, and the
    /// arrangement lowers the low-pass error of the accumulated frames it was made for against
    /// the same values unarranged (the stratified start: measured 0.22×; required below 0.5×).
    #[test]
    fn the_volume_oracle_lowers_the_accumulated_low_pass_error() {
        use crate::render::{measure_frames, Accumulate, FrameMethod, FrameRenderer};
        let scene = SceneId::SoftShadows.scene();
        let (w, h) = (32, 32);
        let reference = render_reference(&scene, w, h, 1024, 5).unwrap();
        let spec = VolumeOracleSpec {
            frames: 16,
            first: 4,
            last: 15,
            attempts_per_pixel: 16.0,
            ..VolumeOracleSpec::new(2)
        };
        let oracle = oracle_volume(&scene, &reference, &spec).unwrap();
        let z = time_lattice(16, 2, 1, &Filter::Ema { alpha: 0.1 }.wrapped(16));
        for t in 0..16 {
            for (a, b) in oracle
                .slice_values(t)
                .chunks(2)
                .zip(oracle.slice_values(0).chunks(2))
            {
                for j in 0..2 {
                    let step =
                        ((a[j] as f64 - b[j] as f64).rem_euclid(1.0) * 16.0).round() as usize;
                    assert_eq!(step % 16, t * z[j] % 16, "frame {t}, dimension {j}");
                }
            }
        }
        let start = Mask::stratified(w, h, 2, derive_seed(spec.seed, VALUES_STREAM)).unwrap();
        let unarranged = lattice_volume(&start, 16, &z);
        let lowpass = |v: Volume| {
            let mut r = FrameRenderer::new(
                &scene,
                w,
                h,
                1,
                FrameMethod::Volume(v),
                Accumulate::ema(0.1).unwrap(),
                1,
            )
            .unwrap();
            let records = measure_frames(&mut r, 16, &reference, 1.0).unwrap();
            spec.measured()
                .iter()
                .map(|&t| records[t].accumulated.lowpass_rmse.powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let (o, u) = (lowpass(oracle), lowpass(unarranged));
        assert!(o < 0.5 * u, "oracle {o} vs unarranged {u}");
        let bad = VolumeOracleSpec {
            alpha: 0.0,
            ..spec.clone()
        };
        let e = oracle_volume(&scene, &reference, &bad)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("alpha"), "{e}");
        let bad = VolumeOracleSpec {
            last: 8,
            ..spec.clone()
        };
        let e = oracle_volume(&scene, &reference, &bad)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("oracle frames"), "{e}");
        for (tile, alignments) in [(None, 2), (Some(16), 0), (Some(16), 65)] {
            let bad = VolumeOracleSpec {
                tile,
                alignments,
                ..spec.clone()
            };
            let e = oracle_volume(&scene, &reference, &bad)
                .unwrap_err()
                .to_string();
            assert!(
                e.starts_with("oracle alignments"),
                "{tile:?}, {alignments}: {e}"
            );
        }
    }

    /// On a small soft-shadow image the oracle's keys render with a lower low-pass error than
    /// the same keys in random order (measured 0.13×; required below half).
    #[test]
    fn oracle_keys_lower_the_low_pass_error_of_their_own_render() {
        let scene = SceneId::SoftShadows.scene();
        let (w, h) = (32, 32);
        let reference = render_reference(&scene, w, h, 1024, 5).unwrap();
        let spec = OracleSpec::new(2, 3);
        let oracle = oracle_keys(&scene, &reference, &spec).unwrap();
        let random = SobolKeys::new(w, h, scene.dim(), 2, 3).unwrap();
        let error = |keys: SobolKeys| {
            let mut r = Renderer::with_sampler(&scene, w, h, Sampler::Sobol(keys), 1)
                .unwrap()
                .with_pattern_size(2)
                .unwrap();
            r.add_passes(2);
            measure(&r.image(), &reference, 1.0).unwrap()
        };
        let (o, r) = (error(oracle), error(random));
        assert!(o.lowpass_rmse < 0.5 * r.lowpass_rmse, "{o:?} vs {r:?}");
    }
}
