//! The per-sample estimator: a scene prepared for fast evaluation (camera frame, light frame,
//! static and moving surfaces split) and the radiance of one pixel for one sample vector.

use glam::Vec3;

use super::geometry::{concentric_disk, cosine_hemisphere, tangent_basis, Ray, Shape};
use super::scene::{DimensionLayout, Scene, Shading, Surface};

/// Ray offset along the normal and the shadow-ray end margin, in scene units (scenes are a
/// few units across).
const EPS: f32 = 1e-4;

/// A visible surface point.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hit {
    /// Ray parameter.
    pub t: f32,
    /// World position.
    pub position: Vec3,
    /// Unit normal facing the incoming ray.
    pub normal: Vec3,
    /// Albedo at the point (checker applied).
    pub albedo: Vec3,
    /// Emitted radiance seen by the ray (the light's front side), if the light was hit.
    pub emitted: Option<Vec3>,
}

/// The light in the form the estimator uses.
#[derive(Clone, Copy, Debug)]
struct LightFrame {
    center: Vec3,
    normal: Vec3,
    /// Full edge vectors (size × unit axis).
    edge_u: Vec3,
    edge_v: Vec3,
    half_u: f32,
    half_v: f32,
    axis_u: Vec3,
    axis_v: Vec3,
    /// Φ · colour / π: radiance × area, finite for any size.
    intensity: Vec3,
    /// Φ · colour / (π · area); `None` for a light of zero area (invisible to the camera).
    radiance: Option<Vec3>,
}

/// A scene prepared for rendering.
#[derive(Clone, Debug)]
pub(crate) struct Prepared {
    layout: DimensionLayout,
    origin: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    lens: Option<(f32, f32)>,
    statics: Vec<Surface>,
    moving: Vec<(Surface, Vec3)>,
    light: Option<LightFrame>,
    shading: Shading,
    background: Vec3,
}

impl Prepared {
    /// Prepares a validated scene for a `width × height` image.
    pub fn new(scene: &Scene, width: usize, height: usize) -> Self {
        let c = &scene.camera;
        let forward = (c.look_at - c.position).normalize();
        let right = forward.cross(c.up).normalize();
        let up = right.cross(forward);
        let half_h = (c.vfov_degrees.to_radians() * 0.5).tan();
        let half_w = half_h * width as f32 / height as f32;
        let light = scene.light.map(|l| {
            let normal = l.normal.normalize();
            let axis_u = (l.tangent - normal * l.tangent.dot(normal)).normalize();
            let axis_v = normal.cross(axis_u);
            let intensity = l.power * l.color / std::f32::consts::PI;
            let area = l.size.x * l.size.y;
            LightFrame {
                center: l.center,
                normal,
                edge_u: axis_u * l.size.x,
                edge_v: axis_v * l.size.y,
                half_u: 0.5 * l.size.x,
                half_v: 0.5 * l.size.y,
                axis_u,
                axis_v,
                intensity,
                radiance: (area > 0.0).then(|| intensity / area),
            }
        });
        let (moving, statics): (Vec<_>, Vec<_>) =
            scene.surfaces.iter().partition(|s| s.velocity.is_some());
        Prepared {
            layout: scene.layout(),
            origin: c.position,
            forward,
            right: right * half_w,
            up: up * half_h,
            lens: c.lens.map(|l| (l.radius, l.focus_distance)),
            statics,
            moving: moving
                .into_iter()
                .map(|s| (s, s.velocity.unwrap_or(Vec3::ZERO)))
                .collect(),
            light,
            shading: scene.shading,
            background: scene.background,
        }
    }

    /// Whether the camera ray and its first static hit are the same for every sample, so they
    /// can be computed once per pixel.
    pub fn caches_primary_hits(&self) -> bool {
        self.lens.is_none()
    }

    /// Every pixel's first static hit of a `width × height` image, row-major, made once (in
    /// parallel) when [`Self::caches_primary_hits`]; `None` for scenes with a lens.
    pub fn primary_hit_cache(&self, width: usize, height: usize) -> Option<Vec<Option<Hit>>> {
        use rayon::prelude::*;
        self.caches_primary_hits().then(|| {
            let mut cache = vec![None; width * height];
            cache
                .par_chunks_mut(width)
                .enumerate()
                .for_each(|(y, row)| {
                    for (x, slot) in row.iter_mut().enumerate() {
                        *slot = self.static_hit(&self.pinhole_ray(x, y, width, height));
                    }
                });
            cache
        })
    }

    /// The pinhole ray through the centre of pixel (x, y) (y = 0 at the top).
    #[inline]
    fn pixel_dir(&self, x: usize, y: usize, width: usize, height: usize) -> Vec3 {
        let sx = 2.0 * (x as f32 + 0.5) / width as f32 - 1.0;
        let sy = 1.0 - 2.0 * (y as f32 + 0.5) / height as f32;
        self.forward + sx * self.right + sy * self.up
    }

    /// The nearest hit of the static surfaces and the light.
    pub fn static_hit(&self, ray: &Ray) -> Option<Hit> {
        let mut best: Option<(f32, Vec3, &Surface)> = None;
        let mut t_max = f32::MAX;
        for s in &self.statics {
            if let Some((t, n)) = s.shape.intersect(ray, EPS, t_max) {
                t_max = t;
                best = Some((t, n, s));
            }
        }
        let mut hit = best.map(|(t, n, s)| surface_hit(ray, t, n, s));
        if let Some(l) = &self.light {
            if let Some(r) = l.radiance {
                let denom = ray.dir.dot(l.normal);
                if denom != 0.0 {
                    let t = (l.center - ray.origin).dot(l.normal) / denom;
                    if t > EPS && t < t_max {
                        let local = ray.at(t) - l.center;
                        if local.dot(l.axis_u).abs() <= l.half_u
                            && local.dot(l.axis_v).abs() <= l.half_v
                        {
                            // One-sided emitter: black seen from behind.
                            let emitted = if denom < 0.0 { r } else { Vec3::ZERO };
                            hit = Some(Hit {
                                t,
                                position: ray.at(t),
                                normal: -l.normal * denom.signum(),
                                albedo: Vec3::ZERO,
                                emitted: Some(emitted),
                            });
                        }
                    }
                }
            }
        }
        hit
    }

    /// The camera ray of pixel (x, y) for a sample vector.
    #[inline]
    pub fn camera_ray(
        &self,
        x: usize,
        y: usize,
        width: usize,
        height: usize,
        sample: &[f32],
    ) -> Ray {
        let dir = self.pixel_dir(x, y, width, height);
        match (self.lens, self.layout.lens) {
            (Some((radius, focus)), Some(k)) => {
                let d = concentric_disk(sample[k], sample[k + 1]) * radius;
                let offset = d.x * self.right.normalize() + d.y * self.up.normalize();
                // dir has unit forward component, so the focus plane is at origin + focus · dir.
                let target = self.origin + focus * dir;
                Ray::new(self.origin + offset, target - (self.origin + offset))
            }
            _ => Ray::new(self.origin, dir),
        }
    }

    /// Radiance of pixel (x, y) for one sample vector. `cached` is the pixel's static hit when
    /// [`Self::caches_primary_hits`] holds (then `Some(None)` means the ray misses).
    #[inline]
    pub fn radiance(
        &self,
        x: usize,
        y: usize,
        width: usize,
        height: usize,
        cached: Option<&Option<Hit>>,
        sample: &[f32],
    ) -> Vec3 {
        let time = self.layout.time.map_or(0.0, |k| sample[k]);
        let ray;
        let mut hit = match cached {
            Some(h) => {
                ray = None;
                *h
            }
            None => {
                let r = self.camera_ray(x, y, width, height, sample);
                let h = self.static_hit(&r);
                ray = Some(r);
                h
            }
        };
        if !self.moving.is_empty() {
            let r =
                ray.unwrap_or_else(|| Ray::new(self.origin, self.pixel_dir(x, y, width, height)));
            let mut t_max = hit.map_or(f32::MAX, |h| h.t);
            for (s, v) in &self.moving {
                let shifted = r.shifted(-time * *v);
                if let Some((t, n)) = s.shape.intersect(&shifted, EPS, t_max) {
                    t_max = t;
                    hit = Some(surface_hit(&r, t, n, s));
                }
            }
        }
        let Some(hit) = hit else {
            return self.background;
        };
        if let Some(e) = hit.emitted {
            return e;
        }
        let k = self.layout.shading.unwrap_or(0);
        match self.shading {
            Shading::DirectLight => self.direct_light(&hit, time, sample[k], sample[k + 1]),
            Shading::AmbientOcclusion { distance } => {
                let w = cosine_hemisphere(sample[k], sample[k + 1]);
                let (t, b) = tangent_basis(hit.normal);
                let dir = w.x * t + w.y * b + w.z * hit.normal;
                let r = Ray::new(hit.position + EPS * hit.normal, dir);
                if self.occluded(&r, distance, time) {
                    Vec3::ZERO
                } else {
                    hit.albedo * self.background
                }
            }
            Shading::Flat {
                sun_direction,
                sun,
                ambient,
            } => hit.albedo * (ambient + sun * hit.normal.dot(sun_direction.normalize()).max(0.0)),
        }
    }

    /// One light-sample estimate of the reflected direct light.
    #[inline]
    fn direct_light(&self, hit: &Hit, time: f32, u: f32, v: f32) -> Vec3 {
        let Some(l) = &self.light else {
            return Vec3::ZERO;
        };
        let point = l.center + (u - 0.5) * l.edge_u + (v - 0.5) * l.edge_v;
        let to_light = point - hit.position;
        let r2 = to_light.length_squared();
        // A point on the light itself: both cosines vanish there; no light (and no 0/0).
        if r2 < 1e-12 {
            return Vec3::ZERO;
        }
        let inv_r = r2.sqrt().recip();
        let cos_x = hit.normal.dot(to_light) * inv_r;
        let cos_y = -l.normal.dot(to_light) * inv_r;
        if cos_x <= 0.0 || cos_y <= 0.0 {
            return Vec3::ZERO;
        }
        let origin = hit.position + EPS * hit.normal;
        let shadow = Ray::new(origin, point - origin);
        if self.occluded(&shadow, 1.0 - EPS, time) {
            return Vec3::ZERO;
        }
        hit.albedo * l.intensity * (cos_x * cos_y / (r2 * std::f32::consts::PI))
    }

    /// Whether anything blocks `ray` for 0 < t < t_max at shutter time `time`.
    #[inline]
    fn occluded(&self, ray: &Ray, t_max: f32, time: f32) -> bool {
        self.statics.iter().any(|s| occludes(&s.shape, ray, t_max))
            || self
                .moving
                .iter()
                .any(|(s, v)| occludes(&s.shape, &ray.shifted(-time * *v), t_max))
    }

    /// The primary ray of pixel (x, y) when it does not depend on the sample.
    pub fn pinhole_ray(&self, x: usize, y: usize, width: usize, height: usize) -> Ray {
        Ray::new(self.origin, self.pixel_dir(x, y, width, height))
    }
}

#[inline]
fn occludes(shape: &Shape, ray: &Ray, t_max: f32) -> bool {
    shape.occludes(ray, 0.0, t_max)
}

#[inline]
fn surface_hit(ray: &Ray, t: f32, normal: Vec3, s: &Surface) -> Hit {
    let position = ray.at(t);
    let albedo = match s.checker {
        Some(c) => {
            let parity = ((position.x / c.size).floor() + (position.z / c.size).floor()) as i64;
            if parity.rem_euclid(2) == 0 {
                s.albedo
            } else {
                c.albedo
            }
        }
        None => s.albedo,
    };
    Hit {
        t,
        position,
        normal,
        albedo,
        emitted: None,
    }
}
