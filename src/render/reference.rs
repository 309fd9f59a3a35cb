//! Reference images: a converged render of a scene, computed on demand and cached in a folder
//! the caller chooses, reused when every parameter matches.
//!
//! A reference is rendered with white offsets and one pattern of `spp` points (a full
//! stratification per pixel), from a seed stream independent of the renders it is compared
//! with. Its error at 4096 spp is far below the 1–64 spp errors it measures (jittered
//! sampling of a soft shadow converges faster than 1/√spp).
//!
//! Cache files, for key K (FNV-1a 64 of the JSON of format version, scene data, size, spp and
//! seed): `NAME-WxH-SPPspp-K.f32` holds W·H·3 little-endian f32 (row-major RGB, linear) and
//! `….json` a header with the same parameters. Writes are atomic (temporary file, rename).

use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::image::LinearImage;
use super::renderer::Renderer;
use super::scene::Scene;
use crate::error::{Error, Result};
use crate::io::write_atomic;
use crate::rng::derive_seed;
use crate::sampling::Offsets;

/// Samples per pixel of a reference unless told otherwise.
pub const DEFAULT_REFERENCE_SPP: usize = 4096;
/// Version of the cache format and of the reference rule; part of the key.
pub const REFERENCE_FORMAT: u32 = 1;

/// Renders the converged reference of `scene` at `width × height` with `spp` samples per pixel.
pub fn render_reference(
    scene: &Scene,
    width: usize,
    height: usize,
    spp: usize,
    seed: u64,
) -> Result<LinearImage> {
    let mut r = reference_renderer(scene, width, height, spp, seed)?;
    r.add_passes(spp as u64);
    Ok(r.image())
}

/// The renderer of [`render_reference`], to run its `spp` passes step by step (its image
/// after them is the reference, whatever the steps).
pub fn reference_renderer(
    scene: &Scene,
    width: usize,
    height: usize,
    spp: usize,
    seed: u64,
) -> Result<Renderer> {
    let offsets = Offsets::White {
        seed: derive_seed(seed, 0x5EF0),
    };
    Renderer::new(scene, width, height, offsets, derive_seed(seed, 0x5EF1))?.with_pattern_size(spp)
}

/// The header stored beside a cached reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceHeader {
    /// Cache format version.
    pub format: u32,
    /// The cache key, hexadecimal.
    pub key: String,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Channels per pixel (3, linear RGB).
    pub channels: usize,
    /// Samples per pixel.
    pub spp: usize,
    /// Seed of the reference render.
    pub seed: u64,
    /// How the data file stores values.
    pub encoding: String,
    /// The scene rendered.
    pub scene: Scene,
}

/// FNV-1a, 64 bits: a hash that never changes between Rust versions or platforms.
pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The cache key of a reference.
pub fn reference_key(scene: &Scene, width: usize, height: usize, spp: usize, seed: u64) -> u64 {
    // Serialising plain data (numbers, strings, vectors) cannot fail.
    let text = serde_json::to_string(&(REFERENCE_FORMAT, scene, width, height, spp, seed))
        .expect("scene data serialises");
    fnv1a(text.as_bytes())
}

/// A folder of cached references.
#[derive(Clone, Debug)]
pub struct ReferenceCache {
    dir: PathBuf,
}

impl ReferenceCache {
    /// A cache in `dir` (created when the first reference is stored).
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        ReferenceCache { dir: dir.into() }
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The data and header paths of a reference.
    pub fn paths(
        &self,
        scene: &Scene,
        width: usize,
        height: usize,
        spp: usize,
        seed: u64,
    ) -> (PathBuf, PathBuf) {
        let key = reference_key(scene, width, height, spp, seed);
        let name: String = scene
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let stem = format!("{name}-{width}x{height}-{spp}spp-{key:016x}");
        (
            self.dir.join(format!("{stem}.f32")),
            self.dir.join(format!("{stem}.json")),
        )
    }

    /// The cached reference, if present and matching; an error names a damaged file.
    pub fn load(
        &self,
        scene: &Scene,
        width: usize,
        height: usize,
        spp: usize,
        seed: u64,
    ) -> Result<Option<LinearImage>> {
        let (data_path, header_path) = self.paths(scene, width, height, spp, seed);
        if !data_path.exists() || !header_path.exists() {
            return Ok(None);
        }
        let text = fs::read_to_string(&header_path)
            .map_err(|e| Error::file(&header_path, e.to_string()))?;
        let header: ReferenceHeader = serde_json::from_str(&text)
            .map_err(|e| Error::file(&header_path, format!("not a reference header: {e}")))?;
        let expected = self.header(scene, width, height, spp, seed);
        if header != expected {
            return Err(Error::file(
                &header_path,
                "header does not match the requested reference",
            ));
        }
        let bytes = fs::read(&data_path).map_err(|e| Error::file(&data_path, e.to_string()))?;
        let n = width * height * 3;
        if bytes.len() != n * 4 {
            return Err(Error::file(
                &data_path,
                format!(
                    "holds {} bytes, a {width}x{height} RGB f32 image needs {}",
                    bytes.len(),
                    n * 4
                ),
            ));
        }
        let data: Vec<f32> = bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        if let Some(i) = data.iter().position(|v| !v.is_finite()) {
            return Err(Error::file(&data_path, format!("value {i} is not finite")));
        }
        Ok(Some(LinearImage {
            width,
            height,
            data,
        }))
    }

    fn header(
        &self,
        scene: &Scene,
        width: usize,
        height: usize,
        spp: usize,
        seed: u64,
    ) -> ReferenceHeader {
        ReferenceHeader {
            format: REFERENCE_FORMAT,
            key: format!("{:016x}", reference_key(scene, width, height, spp, seed)),
            width,
            height,
            channels: 3,
            spp,
            seed,
            encoding: "f32 little-endian, row-major RGB".into(),
            scene: scene.clone(),
        }
    }

    /// Stores a reference (atomically: temporary files, then rename).
    pub fn store(&self, scene: &Scene, spp: usize, seed: u64, image: &LinearImage) -> Result<()> {
        let (w, h) = (image.width, image.height);
        let (data_path, header_path) = self.paths(scene, w, h, spp, seed);
        fs::create_dir_all(&self.dir).map_err(|e| Error::file(&self.dir, e.to_string()))?;
        let bytes: Vec<u8> = image.data.iter().flat_map(|v| v.to_le_bytes()).collect();
        let header = serde_json::to_string_pretty(&self.header(scene, w, h, spp, seed))
            .expect("header serialises");
        write_atomic(&data_path, &bytes, true)?;
        write_atomic(&header_path, header.as_bytes(), true)
    }

    /// The cached reference, or a fresh render stored for next time. A damaged or mismatched
    /// cache entry is rendered again and overwritten. Returns the image and whether it came
    /// from the cache.
    pub fn get_or_render(
        &self,
        scene: &Scene,
        width: usize,
        height: usize,
        spp: usize,
        seed: u64,
    ) -> Result<(LinearImage, bool)> {
        if let Ok(Some(image)) = self.load(scene, width, height, spp, seed) {
            return Ok((image, true));
        }
        let image = render_reference(scene, width, height, spp, seed)?;
        self.store(scene, spp, seed, &image)?;
        Ok((image, false))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::SceneId;

    #[test]
    fn cache_stores_reuses_and_keys_by_parameters() {
        let dir = tempfile::tempdir().unwrap();
        let cache = ReferenceCache::new(dir.path().join("refs"));
        let scene = SceneId::SoftShadows.scene();
        let (a, cached) = cache.get_or_render(&scene, 12, 8, 16, 1).unwrap();
        assert!(!cached);
        let (b, cached) = cache.get_or_render(&scene, 12, 8, 16, 1).unwrap();
        assert!(cached);
        assert_eq!(a, b);
        let mut other = scene.clone();
        other.light.as_mut().unwrap().power *= 2.0;
        assert_ne!(
            reference_key(&scene, 12, 8, 16, 1),
            reference_key(&other, 12, 8, 16, 1)
        );
        assert_ne!(
            reference_key(&scene, 12, 8, 16, 1),
            reference_key(&scene, 12, 8, 16, 2)
        );
        assert!(cache.load(&other, 12, 8, 16, 1).unwrap().is_none());
        // A truncated data file is named by load and rebuilt by get_or_render.
        let (data, _) = cache.paths(&scene, 12, 8, 16, 1);
        fs::write(&data, [0u8; 10]).unwrap();
        let e = cache.load(&scene, 12, 8, 16, 1).unwrap_err().to_string();
        assert!(e.contains("10 bytes"), "{e}");
        let (c, cached) = cache.get_or_render(&scene, 12, 8, 16, 1).unwrap();
        assert!(!cached);
        assert_eq!(c, a);
    }
}
