//! Rays, the two shapes scenes are built from, and the sample warps (square → disk,
//! square → cosine-weighted hemisphere) that keep a stratified pattern stratified.

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

/// A ray `origin + t · dir`; `dir` need not be normalised (t is then in units of `dir`).
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    /// Start point.
    pub origin: Vec3,
    /// Direction.
    pub dir: Vec3,
    /// Component-wise 1 / dir (±inf where dir is 0), for the slab test.
    pub inv_dir: Vec3,
}

impl Ray {
    /// A ray from `origin` along `dir`.
    #[inline]
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Ray {
            origin,
            dir,
            inv_dir: dir.recip(),
        }
    }

    /// The same ray with its origin moved by `by` (used to test a shape moved by −by).
    #[inline]
    pub fn shifted(&self, by: Vec3) -> Self {
        Ray {
            origin: self.origin + by,
            ..*self
        }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.dir
    }
}

/// A shape: a sphere or an axis-aligned box. A box may be flat along one axis (min = max
/// there), which makes it a rectangle: walls and floors are flat boxes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// A sphere.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius (> 0).
        radius: f32,
    },
    /// An axis-aligned box from `min` to `max` (min ≤ max per axis; equal on one axis for a
    /// rectangle).
    Cuboid {
        /// Lowest corner.
        min: Vec3,
        /// Highest corner.
        max: Vec3,
    },
}

impl Shape {
    /// The nearest hit with `t_min < t < t_max`: its parameter and the unit normal facing the
    /// ray (surfaces are two-sided).
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<(f32, Vec3)> {
        match *self {
            Shape::Sphere { center, radius } => {
                let oc = ray.origin - center;
                let a = ray.dir.length_squared();
                let b = oc.dot(ray.dir);
                let c = oc.length_squared() - radius * radius;
                let disc = b * b - a * c;
                if disc.is_nan() || disc < 0.0 {
                    return None;
                }
                let root = disc.sqrt();
                let mut t = (-b - root) / a;
                if !inside(t, t_min, t_max) {
                    t = (-b + root) / a;
                    if !inside(t, t_min, t_max) {
                        return None;
                    }
                }
                let n = (ray.at(t) - center) / radius;
                Some((t, if n.dot(ray.dir) > 0.0 { -n } else { n }))
            }
            Shape::Cuboid { min, max } => {
                let t0 = (min - ray.origin) * ray.inv_dir;
                let t1 = (max - ray.origin) * ray.inv_dir;
                let near = t0.min(t1);
                let far = t0.max(t1);
                let t_near = near.max_element();
                let t_far = far.min_element();
                // NaN (a ray exactly in a face's plane) fails these comparisons: a miss.
                if !(t_near <= t_far && inside_closed_far(t_near, t_far, t_min, t_max)) {
                    return None;
                }
                let (t, axis_of) = if t_near > t_min {
                    (t_near, near)
                } else if t_far < t_max {
                    (t_far, far)
                } else {
                    return None;
                };
                let axis = if axis_of.x == t {
                    0
                } else if axis_of.y == t {
                    1
                } else {
                    2
                };
                let mut n = Vec3::ZERO;
                n[axis] = if ray.dir[axis] > 0.0 { -1.0 } else { 1.0 };
                Some((t, n))
            }
        }
    }

    /// Whether the shape is hit with `t_min < t < t_max`.
    #[inline]
    pub fn occludes(&self, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        match *self {
            Shape::Cuboid { min, max } => {
                let t0 = (min - ray.origin) * ray.inv_dir;
                let t1 = (max - ray.origin) * ray.inv_dir;
                let t_near = t0.min(t1).max_element().max(t_min);
                let t_far = t0.max(t1).min_element().min(t_max);
                t_near <= t_far
            }
            Shape::Sphere { .. } => self.intersect(ray, t_min, t_max).is_some(),
        }
    }
}

/// Whether t_min < t < t_max (false for NaN).
#[inline]
fn inside(t: f32, t_min: f32, t_max: f32) -> bool {
    t > t_min && t < t_max
}

/// Whether the interval [t_near, t_far] reaches into (t_min, t_max).
#[inline]
fn inside_closed_far(t_near: f32, t_far: f32, t_min: f32, t_max: f32) -> bool {
    t_far > t_min && t_near < t_max
}

/// Shirley & Chiu's concentric map of [0,1)² onto the unit disk: area-preserving and
/// continuous, so strata stay compact and a stratified pattern stays stratified.
#[inline]
pub fn concentric_disk(u: f32, v: f32) -> Vec2 {
    let a = 2.0 * u - 1.0;
    let b = 2.0 * v - 1.0;
    if a == 0.0 && b == 0.0 {
        return Vec2::ZERO;
    }
    let quarter = std::f32::consts::FRAC_PI_4;
    let (r, phi) = if a * a > b * b {
        (a, quarter * (b / a))
    } else {
        (b, 2.0 * quarter - quarter * (a / b))
    };
    Vec2::new(r * phi.cos(), r * phi.sin())
}

/// A cosine-weighted direction about +z from [0,1)² (Malley: lift the concentric disk).
#[inline]
pub fn cosine_hemisphere(u: f32, v: f32) -> Vec3 {
    let d = concentric_disk(u, v);
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

/// Two unit tangents completing the unit normal `n` to an orthonormal basis (Duff et al. 2017).
#[inline]
pub fn tangent_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_and_box_hits_have_the_right_distance_and_facing_normal() {
        let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -2.0));
        let s = Shape::Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        };
        let (t, n) = s.intersect(&ray, 1e-4, f32::MAX).unwrap();
        assert!((t - 2.0).abs() < 1e-6 && (n - Vec3::Z).length() < 1e-6);
        let b = Shape::Cuboid {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let (t, n) = b.intersect(&ray, 1e-4, f32::MAX).unwrap();
        assert!((t - 2.0).abs() < 1e-6 && n == Vec3::Z);
        // From inside, the exit face is hit and its normal faces the ray.
        let inside = Ray::new(Vec3::ZERO, Vec3::X);
        let (t, n) = b.intersect(&inside, 1e-4, f32::MAX).unwrap();
        assert!((t - 1.0).abs() < 1e-6 && n == -Vec3::X);
        assert!(b.occludes(&ray, 1e-4, 2.5) && !b.occludes(&ray, 1e-4, 1.5));
        assert!(s.occludes(&ray, 1e-4, 2.5) && !s.occludes(&ray, 1e-4, 1.5));
    }

    #[test]
    fn flat_box_is_a_rectangle_and_parallel_rays_miss_it() {
        let floor = Shape::Cuboid {
            min: Vec3::new(-1.0, 0.0, -1.0),
            max: Vec3::new(1.0, 0.0, 1.0),
        };
        let down = Ray::new(Vec3::new(0.3, 2.0, 0.2), Vec3::new(0.0, -1.0, 0.0));
        let (t, n) = floor.intersect(&down, 1e-4, f32::MAX).unwrap();
        assert!((t - 2.0).abs() < 1e-6 && n == Vec3::Y);
        let outside = Ray::new(Vec3::new(3.0, 2.0, 0.0), Vec3::new(0.0, -1.0, 0.0));
        assert!(floor.intersect(&outside, 1e-4, f32::MAX).is_none());
        let parallel = Ray::new(Vec3::new(-3.0, 1e-3, 0.0), Vec3::X);
        assert!(floor.intersect(&parallel, 1e-4, f32::MAX).is_none());
        assert!(!floor.occludes(&parallel, 1e-4, f32::MAX));
    }

    #[test]
    fn warps_stay_on_the_disk_and_basis_is_orthonormal() {
        for i in 0..16 {
            for j in 0..16 {
                let (u, v) = ((i as f32 + 0.5) / 16.0, (j as f32 + 0.5) / 16.0);
                assert!(concentric_disk(u, v).length() <= 1.0 + 1e-6);
                let w = cosine_hemisphere(u, v);
                assert!((w.length() - 1.0).abs() < 1e-5 && w.z >= 0.0);
            }
        }
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(0.3, -0.5, 0.81).normalize(),
        ] {
            let (t, b) = tangent_basis(n);
            assert!(t.dot(n).abs() < 1e-6 && b.dot(n).abs() < 1e-6 && t.dot(b).abs() < 1e-6);
            assert!((t.length() - 1.0).abs() < 1e-6 && (b.length() - 1.0).abs() < 1e-6);
        }
    }
}
