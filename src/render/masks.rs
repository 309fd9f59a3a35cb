//! Blue masks for scenes: a mask of exactly the scene's d, made by the annealer
//! ([`crate::mask::generate`], run to its convergence rule) and cached as .npy in a folder the
//! caller chooses, keyed by every generation parameter.

use std::path::{Path, PathBuf};

use super::reference::fnv1a;
use crate::error::Result;
use crate::mask::{generate, GenerateSpec, Mask};

/// Side of the blue mask made for a scene unless told otherwise (it tiles the image).
pub const DEFAULT_MASK_SIDE: usize = 128;

/// The generation parameters of the blue mask for a scene of dimension `dim`: a `side × side`
/// annealed mask with the paper's energy and the annealer's defaults.
pub fn blue_mask_spec(dim: usize, side: usize, seed: u64) -> GenerateSpec {
    GenerateSpec {
        width: side,
        height: side,
        dim,
        seed,
        ..GenerateSpec::default()
    }
}

/// Where the mask of `spec` is cached in `dir`.
pub fn blue_mask_path(dir: &Path, spec: &GenerateSpec) -> PathBuf {
    // Serialising plain parameters cannot fail.
    let key = fnv1a(
        serde_json::to_string(spec)
            .expect("spec serialises")
            .as_bytes(),
    );
    dir.join(format!(
        "blue-{}x{}-d{}-{key:016x}.npy",
        spec.width, spec.height, spec.dim
    ))
}

/// The mask `spec` describes: read from `cache` when it holds it, otherwise generated and (with
/// a cache) stored there. A damaged or mismatched cache file is regenerated and overwritten.
pub fn blue_mask(spec: &GenerateSpec, cache: Option<&Path>) -> Result<Mask> {
    let Some(dir) = cache else {
        return generate(spec);
    };
    let path = blue_mask_path(dir, spec);
    if let Ok(mask) = crate::io::read_npy(&path) {
        if (mask.width(), mask.height(), mask.dim()) == (spec.width, spec.height, spec.dim) {
            return Ok(mask);
        }
    }
    let mask = generate(spec)?;
    std::fs::create_dir_all(dir).map_err(|e| crate::Error::file(dir, e.to_string()))?;
    crate::io::write_npy(&path, &mask, true)?;
    Ok(mask)
}
