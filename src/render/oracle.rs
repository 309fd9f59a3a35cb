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

use super::image::LinearImage;
use super::integrator::{Hit, Prepared};
use super::metrics::gaussian_kernel;
use super::scene::Scene;
use crate::error::{Error, Result};
use crate::mask::MAX_DIM;
use crate::rng::{derive_seed, Rng};
use crate::sampling::SobolKeys;

const ANNEAL_STREAM: u64 = 0x0AC1_E000;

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

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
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
        scene.validate()?;
        let (width, height) = (reference.width, reference.height);
        let dim = scene.dim();
        if dim == 0 {
            return Err(Error::invalid(
                "scene",
                &scene.name,
                "it consumes no sample dimensions: every arrangement of keys renders the same",
            ));
        }
        if !(spec.sigma.is_finite() && spec.sigma > 0.0 && spec.sigma <= 16.0) {
            return Err(Error::invalid(
                "oracle sigma",
                spec.sigma,
                "must be in (0, 16]",
            ));
        }
        if !(spec.attempts_per_pixel.is_finite()
            && spec.attempts_per_pixel >= 0.0
            && spec.attempts_per_pixel <= 1e4)
        {
            return Err(Error::invalid(
                "oracle attempts per pixel",
                spec.attempts_per_pixel,
                "must be in [0, 10000]",
            ));
        }
        if spec.radius == 0 || 2 * spec.radius + 1 > width.min(height) {
            return Err(Error::invalid(
                "oracle radius",
                spec.radius,
                format!("must be at least 1 and fit a {width}x{height} image"),
            ));
        }
        let keys = SobolKeys::new(width, height, dim, spec.spp, spec.seed)?;
        let prepared = Prepared::new(scene, width, height);
        let cache = prepared.caches_primary_hits().then(|| {
            (0..width * height)
                .into_par_iter()
                .map(|p| {
                    prepared.static_hit(&prepared.pinhole_ray(p % width, p / width, width, height))
                })
                .collect()
        });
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

/// The anneal of [`oracle_keys`]: the final keys, each pixel's error with its key and F = A ∗ e.
#[allow(clippy::type_complexity)]
fn anneal(img: &Image, spec: &OracleSpec) -> (Vec<u32>, Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let (width, height) = (img.width, img.height);
    let pixels = width * height;
    let mut perm: Vec<u32> = img.keys.keys().to_vec();
    let mut err: Vec<[f64; 3]> = (0..pixels)
        .into_par_iter()
        .map(|p| img.error(p, perm[p]))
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
    let mut field = vec![[0.0f64; 3]; pixels];
    field.par_iter_mut().enumerate().for_each(|(p, f)| {
        for (q, w) in window(p) {
            for c in 0..3 {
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
                 err: &[[f64; 3]],
                 field: &[[f64; 3]]| {
        let ep = img.error(p, perm[q]);
        let eq = img.error(q, perm[p]);
        let dp = [ep[0] - err[p][0], ep[1] - err[p][1], ep[2] - err[p][2]];
        let dq = [eq[0] - err[q][0], eq[1] - err[q][1], eq[2] - err[q][2]];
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
                for c in 0..3 {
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
