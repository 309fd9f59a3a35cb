//! The built-in scenes: JSON data files in `assets/scenes/` (one per scene, the format of
//! [`Scene`] and of `--scene file.json`), embedded in the binary with `include_str!`. Copy one
//! to make a variant.

use super::scene::Scene;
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

    /// The scene's JSON text, as shipped in `assets/scenes/NAME.json`.
    pub fn json(self) -> &'static str {
        match self {
            SceneId::SoftShadows => include_str!("../../assets/scenes/soft-shadows.json"),
            SceneId::DepthOfField => include_str!("../../assets/scenes/depth-of-field.json"),
            SceneId::MotionBlur => include_str!("../../assets/scenes/motion-blur.json"),
            SceneId::AmbientOcclusion => {
                include_str!("../../assets/scenes/ambient-occlusion.json")
            }
            SceneId::AreaLightDof => include_str!("../../assets/scenes/area-light-dof.json"),
        }
    }

    /// The scene's data.
    pub fn scene(self) -> Scene {
        let source = format!("assets/scenes/{}.json", self.name());
        match Scene::from_json(self.json(), &source) {
            Ok(scene) => scene,
            // Invariant: the shipped files parse and validate (tested below for every scene).
            Err(e) => panic!("{e}"),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Shape;
    use glam::{Vec2, Vec3};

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
    fn every_shipped_json_parses_and_a_bad_one_names_its_field() {
        for id in SceneId::ALL {
            let source = format!("assets/scenes/{id}.json");
            let scene = Scene::from_json(id.json(), &source).unwrap();
            assert_eq!(scene.name, id.name());
        }
        let text =
            SceneId::DepthOfField
                .json()
                .replacen("\"radius\": 0.15", "\"radius\": \"wide\"", 1);
        assert_ne!(text, SceneId::DepthOfField.json(), "the lens radius moved");
        let e = Scene::from_json(&text, "bad.json").unwrap_err().to_string();
        assert!(
            e.contains("bad.json") && e.contains("camera.lens.radius"),
            "{e}"
        );
        let text = SceneId::SoftShadows.json().replacen(
            "\"albedo\": [0.73, 0.73, 0.73]",
            "\"albedo\": [0.73, 0.73]",
            1,
        );
        let e = Scene::from_json(&text, "short.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("surfaces[0].albedo"), "{e}");
        let text = SceneId::SoftShadows
            .json()
            .replacen("\"exposure\"", "\"exposur\"", 1);
        let e = Scene::from_json(&text, "missing.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("exposure"), "{e}");
        let text = SceneId::SoftShadows
            .json()
            .replacen("\"power\": 27.0", "\"power\": -1.0", 1);
        let e = Scene::from_json(&text, "dark.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("dark.json") && e.contains("light.power"), "{e}");
    }

    #[test]
    fn bad_parameters_are_rejected_by_name() {
        let mut s = SceneId::SoftShadows.scene();
        s.light.as_mut().unwrap().power = f32::NAN;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("light.power = NaN"));
        let mut s = SceneId::SoftShadows.scene();
        s.light.as_mut().unwrap().size = Vec2::new(1e-20, 1e-20);
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("light.size") && e.contains("radiance"), "{e}");
        let mut s = SceneId::DepthOfField.scene();
        s.camera.lens.as_mut().unwrap().radius = -0.1;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("lens.radius = -0.1"));
        let mut s = SceneId::SoftShadows.scene();
        s.surfaces[6].shape = Shape::Sphere {
            center: Vec3::ZERO,
            radius: 0.0,
        };
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("sphere.radius = 0"));
        let mut s = SceneId::SoftShadows.scene();
        s.light = None;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("needs a light"));
        let mut s = SceneId::DepthOfField.scene();
        s.camera.lens = None;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("no sample dimension"));
        let mut s = SceneId::SoftShadows.scene();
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
