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
    /// Swap attempts per pixel.
    pub attempts_per_pixel: f64,
    /// Partners within this many pixels along each axis.
    pub radius: usize,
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
/// renders the two pixels' whole sequences with each other's values. It knows the image, so no
/// renderer can use it; a tile annealed on test integrands can only come as low.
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
    let dim = scene.dim();
    let t = spec.frames;
    let values = Mask::stratified(width, height, dim, derive_seed(spec.seed, VALUES_STREAM))?;
    let z = time_lattice(t, dim, 1, &Filter::Ema { alpha: spec.alpha }.wrapped(t));
    let shifts = frame_shifts(t, &z);
    let (prepared, cache) = prepare(scene, width, height);
    let measured = spec.measured();
    let alpha = spec.alpha as f32;
    let error = |p: usize, item: u32| -> [f64; 3 * VOLUME_ORACLE_FRAMES] {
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
    let start: Vec<u32> = (0..(width * height) as u32).collect();
    let (perm, _, _) = anneal_items(width, height, start, spec.swaps(), error);
    let base: Vec<f32> = perm
        .iter()
        .flat_map(|&item| values.pixel(item as usize).iter().copied())
        .collect();
    Ok(lattice_volume(&Mask::new(width, height, dim, base)?, t, &z))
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
    anneal_items(
        img.width,
        img.height,
        img.keys.keys().to_vec(),
        swaps,
        |p, key| img.error(p, key),
    )
}

/// Swaps of neighbouring pixels' items (keys, mask values) minimising Σ_p Σ_q A(p − q)
/// ⟨e(p), e(q)⟩ over error vectors of N values, `error(p, item)` pixel p's error with `item`:
/// the final items, each pixel's error with its item and F = A ∗ e.
#[allow(clippy::type_complexity)]
fn anneal_items<const N: usize>(
    width: usize,
    height: usize,
    mut perm: Vec<u32>,
    spec: Swaps,
    error: impl Fn(usize, u32) -> [f64; N] + Sync,
) -> (Vec<u32>, Vec<[f64; N]>, Vec<[f64; N]>) {
    let pixels = width * height;
    let mut err: Vec<[f64; N]> = (0..pixels)
        .into_par_iter()
        .map(|p| error(p, perm[p]))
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
    // The pixels of the window around p with their weights A(q − p).
    let window = |p: usize| {
        let (x, y) = ((p % width) as isize, (p / width) as isize);
        (-reach..=reach).flat_map(move |dy| {
            (-reach..=reach).map(move |dx| {
                let q = wrap(y + dy, height) * width + wrap(x + dx, width);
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
    let mut rng = Rng::new(derive_seed(spec.seed, ANNEAL_STREAM));
    let r = spec.radius as isize;
    let partner = |rng: &mut Rng, p: usize| -> (usize, isize, isize) {
        loop {
            let dx = rng.index(2 * spec.radius + 1) as isize - r;
            let dy = rng.index(2 * spec.radius + 1) as isize - r;
            if dx != 0 || dy != 0 {
                let (x, y) = ((p % width) as isize, (p / width) as isize);
                return (wrap(y + dy, height) * width + wrap(x + dx, width), dx, dy);
            }
        }
    };
    let delta = |p: usize,
                 q: usize,
                 dx: isize,
                 dy: isize,
                 perm: &[u32],
                 err: &[[f64; N]],
                 field: &[[f64; N]]| {
        let ep = error(p, perm[q]);
        let eq = error(q, perm[p]);
        let dp: [f64; N] = std::array::from_fn(|c| ep[c] - err[p][c]);
        let dq: [f64; N] = std::array::from_fn(|c| eq[c] - err[q][c]);
        let de = 2.0 * dot(&dp, &field[p])
            + 2.0 * dot(&dq, &field[q])
            + a0 * (dot(&dp, &dp) + dot(&dq, &dq))
            + 2.0 * at(dx) * at(dy) * dot(&dp, &dq);
        (de, ep, eq, dp, dq)
    };
    // Start temperature: the median uphill ΔE of random swaps (about half accepted at first).
    let mut uphill: Vec<f64> = (0..256)
        .filter_map(|_| {
            let p = rng.index(pixels);
            let (q, dx, dy) = partner(&mut rng, p);
            let de = delta(p, q, dx, dy, &perm, &err, &field).0;
            (de > 0.0).then_some(de)
        })
        .collect();
    uphill.sort_by(f64::total_cmp);
    let t0 = uphill.get(uphill.len() / 2).copied().unwrap_or(0.0) * 0.1;
    let total = (spec.attempts_per_pixel * pixels as f64).round() as u64;
    for i in 0..total {
        let t = crate::metropolis::geometric_temperature(i, total, t0, 1e-3);
        let p = rng.index(pixels);
        let (q, dx, dy) = partner(&mut rng, p);
        let (de, ep, eq, dp, dq) = delta(p, q, dx, dy, &perm, &err, &field);
        if !crate::metropolis::accepts(&mut rng, de, t) {
            continue;
        }
        perm.swap(p, q);
        err[p] = ep;
        err[q] = eq;
        for (s, d) in [(p, dp), (q, dq)] {
            for (t, w) in window(s) {
                for c in 0..N {
                    field[t][c] += w * d[c];
                }
            }
        }
    }
    (perm, err, field)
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
        let bad = VolumeOracleSpec { last: 8, ..spec };
        let e = oracle_volume(&scene, &reference, &bad)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("oracle frames"), "{e}");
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
