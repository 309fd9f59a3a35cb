//! The built-in scenes. Each is plain data built here; edit a copy to make a variant.

use glam::{Vec2, Vec3};

use super::geometry::Shape;
use super::scene::{Camera, Checker, RectLight, Scene, Shading, Surface, ThinLens};
use crate::error::{Error, Result};

/// The built-in scenes by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum SceneId {
    /// Cornell-like room, rectangular ceiling light, soft shadows (d = 2: light). The default.
    #[default]
    SoftShadows,
    /// Checker floor and spheres seen through a thin lens (d = 2: lens).
    DepthOfField,
    /// Spheres and a box moving during the shutter (d = 1: time).
    MotionBlur,
    /// Objects on a floor under a white sky, ambient occlusion (d = 2: hemisphere).
    AmbientOcclusion,
    /// The soft-shadow room seen through a thin lens (d = 4: lens, then light).
    AreaLightDof,
}

impl SceneId {
    /// Every built-in scene, the default first.
    pub const ALL: [SceneId; 5] = [
        SceneId::SoftShadows,
        SceneId::DepthOfField,
        SceneId::MotionBlur,
        SceneId::AmbientOcclusion,
        SceneId::AreaLightDof,
    ];

    /// The scene's command-line name.
    pub fn name(self) -> &'static str {
        match self {
            SceneId::SoftShadows => "soft-shadows",
            SceneId::DepthOfField => "depth-of-field",
            SceneId::MotionBlur => "motion-blur",
            SceneId::AmbientOcclusion => "ambient-occlusion",
            SceneId::AreaLightDof => "area-light-dof",
        }
    }

    /// The scene's data.
    pub fn scene(self) -> Scene {
        match self {
            SceneId::SoftShadows => soft_shadows(),
            SceneId::DepthOfField => depth_of_field(),
            SceneId::MotionBlur => motion_blur(),
            SceneId::AmbientOcclusion => ambient_occlusion(),
            SceneId::AreaLightDof => area_light_dof(),
        }
    }
}

impl std::fmt::Display for SceneId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for SceneId {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        SceneId::ALL
            .into_iter()
            .find(|id| id.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = SceneId::ALL.iter().map(|id| id.name()).collect();
                Error::invalid("scene", s, format!("must be one of {}", names.join(", ")))
            })
    }
}

/// All built-in scenes, the default first.
pub fn scenes() -> Vec<Scene> {
    SceneId::ALL.iter().map(|id| id.scene()).collect()
}

fn surface(shape: Shape, albedo: Vec3) -> Surface {
    Surface {
        shape,
        albedo,
        checker: None,
        velocity: None,
    }
}

fn cuboid(min: [f32; 3], max: [f32; 3], albedo: Vec3) -> Surface {
    surface(
        Shape::Cuboid {
            min: Vec3::from(min),
            max: Vec3::from(max),
        },
        albedo,
    )
}

fn sphere(center: [f32; 3], radius: f32, albedo: Vec3) -> Surface {
    surface(
        Shape::Sphere {
            center: Vec3::from(center),
            radius,
        },
        albedo,
    )
}

const WHITE: Vec3 = Vec3::new(0.73, 0.73, 0.73);

/// The room [−1, 1] × [0, 2] × [−1, 1], open at the front (+z), a tall box and a sphere.
fn cornell_surfaces() -> Vec<Surface> {
    vec![
        cuboid([-1.0, 0.0, -1.0], [1.0, 0.0, 1.0], WHITE), // floor
        cuboid([-1.0, 2.0, -1.0], [1.0, 2.0, 1.0], WHITE), // ceiling
        cuboid([-1.0, 0.0, -1.0], [1.0, 2.0, -1.0], WHITE), // back wall
        cuboid(
            [-1.0, 0.0, -1.0],
            [-1.0, 2.0, 1.0],
            Vec3::new(0.63, 0.065, 0.05),
        ), // left, red
        cuboid(
            [1.0, 0.0, -1.0],
            [1.0, 2.0, 1.0],
            Vec3::new(0.14, 0.45, 0.091),
        ), // right, green
        cuboid([-0.7, 0.0, -0.65], [-0.1, 1.2, -0.05], WHITE), // tall box
        sphere([0.45, 0.4, 0.3], 0.4, WHITE),
    ]
}

fn cornell_light() -> RectLight {
    RectLight {
        center: Vec3::new(0.0, 1.99, 0.0),
        normal: -Vec3::Y,
        tangent: Vec3::X,
        size: Vec2::new(0.8, 0.6),
        power: 27.0,
        color: Vec3::new(1.0, 0.92, 0.8),
    }
}

fn cornell_camera() -> Camera {
    Camera {
        position: Vec3::new(0.0, 1.0, 3.8),
        look_at: Vec3::new(0.0, 1.0, 0.0),
        up: Vec3::Y,
        vfov_degrees: 40.0,
        lens: None,
    }
}

/// The default scene: direct light only, so all noise is in the penumbrae.
fn soft_shadows() -> Scene {
    Scene {
        name: "soft-shadows".into(),
        description:
            "Cornell-like room lit by a rectangular ceiling light: soft shadows, direct light only"
                .into(),
        camera: cornell_camera(),
        surfaces: cornell_surfaces(),
        light: Some(cornell_light()),
        shading: Shading::DirectLight,
        background: Vec3::ZERO,
        exposure: 1.0,
    }
}

fn area_light_dof() -> Scene {
    let mut camera = cornell_camera();
    // Focus on the sphere's front (the sphere is 3.5 units down the view axis).
    camera.lens = Some(ThinLens {
        radius: 0.1,
        focus_distance: 3.1,
    });
    Scene {
        name: "area-light-dof".into(),
        description:
            "The soft-shadow room through a thin lens focused on the sphere: light and lens, d = 4"
                .into(),
        camera,
        ..soft_shadows()
    }
}

fn checker_floor() -> Surface {
    Surface {
        checker: Some(Checker {
            albedo: Vec3::new(0.15, 0.15, 0.17),
            size: 0.5,
        }),
        ..cuboid(
            [-30.0, 0.0, -40.0],
            [30.0, 0.0, 10.0],
            Vec3::new(0.8, 0.78, 0.72),
        )
    }
}

fn sunlight() -> Shading {
    Shading::Flat {
        sun_direction: Vec3::new(0.4, 1.0, 0.6),
        sun: Vec3::new(0.85, 0.8, 0.72),
        ambient: Vec3::new(0.22, 0.25, 0.32),
    }
}

fn depth_of_field() -> Scene {
    Scene {
        name: "depth-of-field".into(),
        description: "Checker floor and spheres at several depths through a thin lens focused on the middle one".into(),
        camera: Camera {
            position: Vec3::new(0.0, 1.0, 5.0),
            look_at: Vec3::new(0.0, 0.5, 0.0),
            up: Vec3::Y,
            vfov_degrees: 35.0,
            lens: Some(ThinLens {
                radius: 0.15,
                focus_distance: 5.0,
            }),
        },
        surfaces: vec![
            checker_floor(),
            sphere([-0.9, 0.5, 2.2], 0.5, Vec3::new(0.8, 0.25, 0.2)),
            sphere([0.0, 0.5, 0.0], 0.5, Vec3::new(0.9, 0.85, 0.3)),
            sphere([1.3, 0.5, -3.0], 0.5, Vec3::new(0.25, 0.45, 0.85)),
            sphere([-1.8, 0.5, -6.0], 0.5, Vec3::new(0.3, 0.75, 0.35)),
        ],
        light: None,
        shading: sunlight(),
        background: Vec3::new(0.55, 0.7, 0.9),
        exposure: 1.0,
    }
}

fn motion_blur() -> Scene {
    let moving = |mut s: Surface, v: [f32; 3]| {
        s.velocity = Some(Vec3::from(v));
        s
    };
    Scene {
        name: "motion-blur".into(),
        description:
            "A sphere and a box moving during the shutter over a checker floor, pinhole camera"
                .into(),
        camera: Camera {
            position: Vec3::new(0.0, 1.2, 5.0),
            look_at: Vec3::new(0.0, 0.5, 0.0),
            up: Vec3::Y,
            vfov_degrees: 35.0,
            lens: None,
        },
        surfaces: vec![
            checker_floor(),
            moving(
                sphere([-1.2, 0.5, 0.5], 0.45, Vec3::new(0.8, 0.25, 0.2)),
                [1.2, 0.0, 0.0],
            ),
            moving(
                cuboid(
                    [0.6, 0.0, -0.8],
                    [1.3, 0.7, -0.1],
                    Vec3::new(0.25, 0.45, 0.85),
                ),
                [0.0, 0.6, 0.0],
            ),
            sphere([0.0, 0.35, -1.5], 0.35, Vec3::new(0.9, 0.85, 0.3)),
        ],
        light: None,
        shading: sunlight(),
        background: Vec3::new(0.55, 0.7, 0.9),
        exposure: 1.0,
    }
}

fn ambient_occlusion() -> Scene {
    let grey = Vec3::splat(0.8);
    Scene {
        name: "ambient-occlusion".into(),
        description:
            "Spheres and boxes on a floor under a white sky: ambient occlusion within 1 unit".into(),
        camera: Camera {
            position: Vec3::new(0.0, 2.2, 4.5),
            look_at: Vec3::new(0.0, 0.4, 0.0),
            up: Vec3::Y,
            vfov_degrees: 40.0,
            lens: None,
        },
        surfaces: vec![
            cuboid([-20.0, 0.0, -20.0], [20.0, 0.0, 20.0], grey),
            sphere([-0.8, 0.6, 0.0], 0.6, grey),
            sphere([0.45, 0.3, 0.6], 0.3, grey),
            cuboid([0.3, 0.0, -1.2], [1.5, 0.9, -0.3], grey),
            cuboid([-0.1, 0.0, 1.0], [0.25, 0.35, 1.35], grey),
        ],
        light: None,
        shading: Shading::AmbientOcclusion { distance: 1.0 },
        background: Vec3::ONE,
        exposure: 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scene_is_valid_and_declares_its_dimensions() {
        let expected = [2, 2, 1, 2, 4];
        for (id, d) in SceneId::ALL.into_iter().zip(expected) {
            let s = id.scene();
            s.validate().unwrap();
            assert_eq!(s.dim(), d, "{id}");
            assert_eq!(s.dims().len(), d, "{id}");
            assert_eq!(s.name, id.name());
            assert_eq!(id.name().parse::<SceneId>().unwrap(), id);
        }
        let names: Vec<_> = SceneId::AreaLightDof
            .scene()
            .dims()
            .iter()
            .map(|d| d.name)
            .collect();
        assert_eq!(names, ["lens u", "lens v", "light u", "light v"]);
        let e = "cornell".parse::<SceneId>().unwrap_err().to_string();
        assert!(
            e.contains("scene = cornell") && e.contains("soft-shadows"),
            "{e}"
        );
    }

    #[test]
    fn bad_parameters_are_rejected_by_name() {
        let mut s = soft_shadows();
        s.light.as_mut().unwrap().power = f32::NAN;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("light.power = NaN"));
        let mut s = soft_shadows();
        s.light.as_mut().unwrap().size = Vec2::new(1e-20, 1e-20);
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("light.size") && e.contains("radiance"), "{e}");
        let mut s = depth_of_field();
        s.camera.lens.as_mut().unwrap().radius = -0.1;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("lens.radius = -0.1"));
        let mut s = soft_shadows();
        s.surfaces[6].shape = Shape::Sphere {
            center: Vec3::ZERO,
            radius: 0.0,
        };
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("sphere.radius = 0"));
        let mut s = soft_shadows();
        s.light = None;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("needs a light"));
        let mut s = depth_of_field();
        s.camera.lens = None;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("no sample dimension"));
        let mut s = soft_shadows();
        s.camera.up = Vec3::Z;
        assert!(s.validate().unwrap_err().to_string().contains("camera.up"));
    }

    #[test]
    fn scenes_round_trip_through_json() {
        for s in scenes() {
            let text = serde_json::to_string(&s).unwrap();
            let back: Scene = serde_json::from_str(&text).unwrap();
            assert_eq!(back, s);
        }
    }
}
