//! Scenes as plain data (serde): camera, surfaces, an optional rectangular light and the
//! shading rule. A scene's structure decides which sample dimensions it consumes:
//!
//! | dimensions | present when | meaning |
//! |---|---|---|
//! | lens u, lens v | `camera.lens` is set | point on the thin lens (concentric disk map) |
//! | time | a surface has a `velocity` | shutter time in [0, 1): the surface is at `shape + t · velocity` |
//! | light u, light v | `shading` is `DirectLight` | point on the rectangular light |
//! | hemisphere u, v | `shading` is `AmbientOcclusion` | cosine-weighted direction |
//!
//! in that order. Rays go through pixel centres (no anti-aliasing dimension) and only direct
//! light is computed (no bounces). Parameters that make a dimension degenerate (lens radius 0,
//! zero velocity, a light of zero size) keep the dimension, so the mask's d does not change
//! with a slider: the dimension is then simply without effect and the render noise-free in it.

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

use super::geometry::Shape;
use crate::error::{Error, Result};

/// A scene: everything the renderer needs, as plain serialisable data.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Short name, e.g. `soft-shadows`.
    pub name: String,
    /// One line saying what the scene shows.
    pub description: String,
    /// The camera.
    pub camera: Camera,
    /// Diffuse surfaces.
    pub surfaces: Vec<Surface>,
    /// The rectangular area light (needed by `Shading::DirectLight`).
    pub light: Option<RectLight>,
    /// How a visible surface point is shaded.
    pub shading: Shading,
    /// Radiance of rays that hit nothing (and the sky colour for ambient occlusion).
    pub background: Vec3,
    /// Scale applied before tonemapping to sRGB.
    pub exposure: f32,
}

/// A pinhole camera, or a thin-lens one when `lens` is set.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// Eye (lens centre) position.
    pub position: Vec3,
    /// The point looked at.
    pub look_at: Vec3,
    /// Up direction (need not be orthogonal to the view direction).
    pub up: Vec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub vfov_degrees: f32,
    /// Thin lens; adds the two lens dimensions.
    pub lens: Option<ThinLens>,
}

/// A thin lens: rays start on a disk and meet at the focus plane.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThinLens {
    /// Lens radius (≥ 0; 0 gives a pinhole render, noise-free).
    pub radius: f32,
    /// Distance from the lens to the plane in focus, along the view direction (> 0).
    pub focus_distance: f32,
}

/// A diffuse surface.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Surface {
    /// Its shape (at shutter time 0).
    pub shape: Shape,
    /// Diffuse reflectance per channel, in [0, 1].
    pub albedo: Vec3,
    /// An optional checkerboard in the x–z plane (for floors).
    pub checker: Option<Checker>,
    /// Displacement over the shutter; adds the time dimension.
    pub velocity: Option<Vec3>,
}

/// A checkerboard in the x–z plane alternating the surface's albedo with another.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checker {
    /// The other squares' albedo, in [0, 1].
    pub albedo: Vec3,
    /// Side of a square (> 0).
    pub size: f32,
}

/// A one-sided rectangular Lambertian emitter, given by its total power so that shrinking it
/// makes it brighter: a tiny light is very bright, and a light of size zero is the point-light
/// limit (hard shadows, exact in one sample; it is then invisible to the camera).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RectLight {
    /// Centre of the rectangle.
    pub center: Vec3,
    /// Direction it emits into (normalised by the renderer).
    pub normal: Vec3,
    /// Direction of the first edge (projected onto the light's plane by the renderer).
    pub tangent: Vec3,
    /// Edge lengths along the tangent and along normal × tangent (≥ 0).
    pub size: Vec2,
    /// Emitted power (flux) Φ ≥ 0; radiance is Φ / (π · area) per unit colour.
    pub power: f32,
    /// Colour multiplying the power, each channel ≥ 0.
    pub color: Vec3,
}

/// How a visible point is shaded.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shading {
    /// Direct light from the scene's rectangular light with a shadow ray (2 dimensions).
    DirectLight,
    /// Ambient occlusion: albedo × background × the cosine-weighted fraction of directions not
    /// blocked within `distance` (2 dimensions).
    AmbientOcclusion {
        /// Rays longer than this are not blocked (> 0).
        distance: f32,
    },
    /// Deterministic shading: albedo × (ambient + sun · max(0, n · sun_direction)), no shadows
    /// (0 dimensions; for scenes whose randomness is the camera or time).
    Flat {
        /// Direction towards the sun (non-zero).
        sun_direction: Vec3,
        /// Sun radiance scale per channel (≥ 0).
        sun: Vec3,
        /// Ambient term per channel (≥ 0).
        ambient: Vec3,
    },
}

/// One sample dimension a scene consumes: its name and meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleDimension {
    /// Short name, e.g. `light u`.
    pub name: &'static str,
    /// What the value in [0, 1) decides.
    pub meaning: &'static str,
}

/// Where each group of dimensions starts in a sample vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct DimensionLayout {
    /// First of the two lens dimensions.
    pub lens: Option<usize>,
    /// The time dimension.
    pub time: Option<usize>,
    /// First of the two shading dimensions (light or hemisphere).
    pub shading: Option<usize>,
    /// Total d.
    pub total: usize,
}

impl Scene {
    /// Where each group of sample dimensions sits (lens, time, shading, in that order).
    pub fn layout(&self) -> DimensionLayout {
        let mut l = DimensionLayout::default();
        if self.camera.lens.is_some() {
            l.lens = Some(l.total);
            l.total += 2;
        }
        if self.surfaces.iter().any(|s| s.velocity.is_some()) {
            l.time = Some(l.total);
            l.total += 1;
        }
        if !matches!(self.shading, Shading::Flat { .. }) {
            l.shading = Some(l.total);
            l.total += 2;
        }
        l
    }

    /// The number of sample dimensions d this scene consumes (the mask's d).
    pub fn dim(&self) -> usize {
        self.layout().total
    }

    /// The sample dimensions in order, with their meaning.
    pub fn dims(&self) -> Vec<SampleDimension> {
        let l = self.layout();
        let mut out = Vec::with_capacity(l.total);
        let dim = |name, meaning| SampleDimension { name, meaning };
        if l.lens.is_some() {
            out.push(dim(
                "lens u",
                "lens point, first coordinate of the concentric disk map",
            ));
            out.push(dim(
                "lens v",
                "lens point, second coordinate of the concentric disk map",
            ));
        }
        if l.time.is_some() {
            out.push(dim("time", "shutter time in [0, 1)"));
        }
        match self.shading {
            Shading::DirectLight => {
                out.push(dim("light u", "position along the light's first edge"));
                out.push(dim("light v", "position along the light's second edge"));
            }
            Shading::AmbientOcclusion { .. } => {
                out.push(dim(
                    "hemisphere u",
                    "cosine-weighted direction, disk coordinate 1",
                ));
                out.push(dim(
                    "hemisphere v",
                    "cosine-weighted direction, disk coordinate 2",
                ));
            }
            Shading::Flat { .. } => {}
        }
        out
    }

    /// Checks every value, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        let c = &self.camera;
        finite_vec("camera.position", c.position)?;
        finite_vec("camera.look_at", c.look_at)?;
        nonzero_vec("camera.up", c.up)?;
        let forward = c.look_at - c.position;
        nonzero_vec("camera.look_at - camera.position", forward)?;
        if forward.normalize().cross(c.up.normalize()).length() < 1e-4 {
            return Err(Error::invalid(
                "camera.up",
                fmt_vec(c.up),
                "must not be parallel to the view direction",
            ));
        }
        if !(c.vfov_degrees > 0.0 && c.vfov_degrees < 179.0) {
            return Err(Error::invalid(
                "camera.vfov_degrees",
                c.vfov_degrees,
                "must be in (0, 179)",
            ));
        }
        if let Some(lens) = c.lens {
            non_negative("lens.radius", lens.radius)?;
            positive("lens.focus_distance", lens.focus_distance)?;
        }
        for s in &self.surfaces {
            match s.shape {
                Shape::Sphere { center, radius } => {
                    finite_vec("sphere.center", center)?;
                    positive("sphere.radius", radius)?;
                }
                Shape::Cuboid { min, max } => {
                    finite_vec("cuboid.min", min)?;
                    finite_vec("cuboid.max", max)?;
                    if min.cmpgt(max).any() {
                        return Err(Error::invalid(
                            "cuboid.min",
                            fmt_vec(min),
                            format!("must not exceed cuboid.max = {}", fmt_vec(max)),
                        ));
                    }
                }
            }
            unit_vec("surface.albedo", s.albedo)?;
            if let Some(ch) = s.checker {
                unit_vec("checker.albedo", ch.albedo)?;
                positive("checker.size", ch.size)?;
            }
            if let Some(v) = s.velocity {
                finite_vec("surface.velocity", v)?;
            }
        }
        if let Some(l) = self.light {
            finite_vec("light.center", l.center)?;
            nonzero_vec("light.normal", l.normal)?;
            nonzero_vec("light.tangent", l.tangent)?;
            if l.normal.normalize().cross(l.tangent.normalize()).length() < 1e-4 {
                return Err(Error::invalid(
                    "light.tangent",
                    fmt_vec(l.tangent),
                    "must not be parallel to light.normal",
                ));
            }
            non_negative("light.size.x", l.size.x)?;
            non_negative("light.size.y", l.size.y)?;
            non_negative("light.power", l.power)?;
            for v in l.color.to_array() {
                non_negative("light.color", v)?;
            }
            let area = l.size.x as f64 * l.size.y as f64;
            if area > 0.0 {
                let radiance =
                    l.power as f64 * l.color.max_element() as f64 / (std::f64::consts::PI * area);
                if radiance > MAX_RADIANCE {
                    return Err(Error::invalid(
                        "light.size",
                        format!("{} x {}", l.size.x, l.size.y),
                        format!("is so small for light.power = {} that its radiance {radiance:e} exceeds {MAX_RADIANCE:e}; use size 0 for a point light", l.power),
                    ));
                }
            }
        }
        match self.shading {
            Shading::DirectLight if self.light.is_none() => {
                return Err(Error::invalid("shading", "direct_light", "needs a light"));
            }
            Shading::AmbientOcclusion { distance } => {
                positive("ambient_occlusion.distance", distance)?
            }
            Shading::Flat {
                sun_direction,
                sun,
                ambient,
            } => {
                nonzero_vec("flat.sun_direction", sun_direction)?;
                for v in sun.to_array().into_iter().chain(ambient.to_array()) {
                    non_negative("flat.sun/ambient", v)?;
                }
            }
            Shading::DirectLight => {}
        }
        for v in self.background.to_array() {
            non_negative("background", v)?;
        }
        positive("exposure", self.exposure)?;
        if self.dim() == 0 {
            return Err(Error::invalid(
                "scene",
                &self.name,
                "consumes no sample dimension (flat shading, no lens, nothing moving)",
            ));
        }
        Ok(())
    }
}

/// Largest light radiance accepted: far beyond any display, far below f32 overflow.
pub const MAX_RADIANCE: f64 = 1e30;

fn fmt_vec(v: Vec3) -> String {
    format!("({}, {}, {})", v.x, v.y, v.z)
}

fn finite_vec(name: &'static str, v: Vec3) -> Result<()> {
    if !v.is_finite() {
        return Err(Error::invalid(name, fmt_vec(v), "must be finite"));
    }
    Ok(())
}

fn nonzero_vec(name: &'static str, v: Vec3) -> Result<()> {
    finite_vec(name, v)?;
    if v.length_squared() < 1e-12 {
        return Err(Error::invalid(name, fmt_vec(v), "must not be (near) zero"));
    }
    Ok(())
}

fn unit_vec(name: &'static str, v: Vec3) -> Result<()> {
    if !v.to_array().iter().all(|c| (0.0..=1.0).contains(c)) {
        return Err(Error::invalid(
            name,
            fmt_vec(v),
            "each channel must be in [0, 1]",
        ));
    }
    Ok(())
}

fn positive(name: &'static str, v: f32) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(Error::invalid(name, v, "must be finite and greater than 0"));
    }
    Ok(())
}

fn non_negative(name: &'static str, v: f32) -> Result<()> {
    if !(v.is_finite() && v >= 0.0) {
        return Err(Error::invalid(name, v, "must be finite and at least 0"));
    }
    Ok(())
}
