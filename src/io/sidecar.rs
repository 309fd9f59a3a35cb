//! The JSON sidecar written beside every exported mask (`mask.npy` → `mask.json`): the mask's
//! shape and format, every generation parameter and every result.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::mask::{EnergyParams, Init, Mask};

/// The version of bluenoise that writes sidecars.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Parameters and results of a mask, stored as JSON beside it. Every field has a default, so
/// sidecars from older or newer versions (with fields missing or added) still load; anything
/// without a field of its own goes in `extra`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Sidecar {
    /// Version of bluenoise that wrote the file.
    pub version: String,
    /// Mask width in pixels.
    pub width: usize,
    /// Mask height in pixels.
    pub height: usize,
    /// Sample dimension d.
    pub dim: usize,
    /// Format of the mask file: "npy", "png8", "png16" or "exr".
    pub format: String,
    /// How values were stored: exact float32, or the PNG quantisation rule.
    pub quantisation: String,
    /// Generation method, e.g. "anneal", "void-and-cluster", "white".
    pub method: Option<String>,
    /// Seed of every random choice.
    pub seed: Option<u64>,
    /// The energy's parameters (σ_i, σ_s, sample distance).
    pub params: Option<EnergyParams>,
    /// Starting mask.
    pub init: Option<Init>,
    /// Swaps tried.
    pub swaps: Option<u64>,
    /// Swaps accepted.
    pub swaps_accepted: Option<u64>,
    /// Wall time of the generation, seconds.
    pub seconds: Option<f64>,
    /// Final energy E(M).
    pub energy: Option<f64>,
    /// Low-frequency power per dimension (see `spectrum::low_frequency_power`).
    pub low_frequency_power: Vec<f64>,
    /// Anything else (schedule, convergence figures, source of an imported mask...).
    pub extra: serde_json::Map<String, serde_json::Value>,
}

impl Default for Sidecar {
    fn default() -> Self {
        Sidecar {
            version: VERSION.to_string(),
            width: 0,
            height: 0,
            dim: 0,
            format: String::new(),
            quantisation: String::new(),
            method: None,
            seed: None,
            params: None,
            init: None,
            swaps: None,
            swaps_accepted: None,
            seconds: None,
            energy: None,
            low_frequency_power: Vec::new(),
            extra: serde_json::Map::new(),
        }
    }
}

impl Sidecar {
    /// A sidecar holding `mask`'s shape and the current version; everything else empty.
    pub fn for_mask(mask: &Mask) -> Self {
        Sidecar {
            width: mask.width(),
            height: mask.height(),
            dim: mask.dim(),
            ..Sidecar::default()
        }
    }

    /// Checks that every number is finite (JSON has no NaN or infinity; serde_json would
    /// silently write `null`), naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let mut numbers: Vec<(&'static str, f64)> = Vec::new();
        if let Some(s) = self.seconds {
            numbers.push(("seconds", s));
        }
        if let Some(e) = self.energy {
            numbers.push(("energy", e));
        }
        if let Some(p) = &self.params {
            numbers.push(("sigma_i", p.sigma_image));
            numbers.push(("sigma_s", p.sigma_sample));
        }
        numbers.extend(
            self.low_frequency_power
                .iter()
                .map(|&x| ("low_frequency_power", x)),
        );
        match numbers.into_iter().find(|(_, x)| !x.is_finite()) {
            Some((name, x)) => Err(Error::invalid(
                name,
                x,
                "a sidecar holds finite numbers only",
            )),
            None => Ok(()),
        }
    }

    /// Pretty-printed JSON, after [`Sidecar::validate`].
    pub fn to_json(&self) -> Result<String> {
        self.validate()?;
        serde_json::to_string_pretty(self)
            .map_err(|e| Error::invalid("sidecar", "?", format!("cannot be written as JSON: {e}")))
    }

    /// Parses a sidecar; `path` names the file in errors.
    pub fn from_json(text: &str, path: &Path) -> Result<Self> {
        serde_json::from_str(text)
            .map_err(|e| Error::file(path, format!("not a valid sidecar: {e}")))
    }
}

/// The sidecar's path for a mask file: the same name with the extension `.json`.
pub fn sidecar_path(mask_path: &Path) -> PathBuf {
    mask_path.with_extension("json")
}

/// Reads the sidecar beside `mask_path`, if there is one.
pub fn read_sidecar(mask_path: &Path) -> Result<Option<Sidecar>> {
    let path = sidecar_path(mask_path);
    match std::fs::read_to_string(&path) {
        Ok(text) => Sidecar::from_json(&text, &path).map(Some),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(Error::file(&path, format!("cannot be read: {e}"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sidecar_round_trips_through_json_and_tolerates_unknown_fields() {
        let mask = Mask::white(4, 3, 2, 1).unwrap();
        let mut s = Sidecar::for_mask(&mask);
        s.method = Some("anneal".into());
        s.seed = Some(7);
        s.params = Some(EnergyParams::default());
        s.energy = Some(1234.5);
        s.low_frequency_power = vec![0.01, 0.02];
        s.extra
            .insert("schedule".into(), serde_json::json!({"t0": 1e-3}));
        let text = s.to_json().unwrap();
        assert_eq!(Sidecar::from_json(&text, Path::new("m.json")).unwrap(), s);
        let old = r#"{"width": 4, "future_field": true}"#;
        let parsed = Sidecar::from_json(old, Path::new("m.json")).unwrap();
        assert_eq!(parsed.width, 4);
        assert_eq!(parsed.seed, None);
    }

    #[test]
    fn non_finite_numbers_are_refused_by_name() {
        let mut s = Sidecar {
            energy: Some(f64::NAN),
            ..Sidecar::default()
        };
        let e = s.to_json().unwrap_err().to_string();
        assert!(e.contains("energy"), "{e}");
        s.energy = None;
        s.low_frequency_power = vec![0.1, f64::INFINITY];
        assert!(s
            .to_json()
            .unwrap_err()
            .to_string()
            .contains("low_frequency_power"));
        let e = Sidecar::from_json("{ nope", Path::new("x.json"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.json"), "{e}");
    }

    #[test]
    fn sidecar_sits_beside_the_mask() {
        assert_eq!(
            sidecar_path(Path::new("out/mask.npy")),
            PathBuf::from("out/mask.json")
        );
        assert_eq!(sidecar_path(Path::new("m.png")), PathBuf::from("m.json"));
    }
}
