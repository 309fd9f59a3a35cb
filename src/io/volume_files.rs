//! Volumes as files: one .npy of shape (T, H, W, d), or PNG slices `name_0.png …
//! name_{T-1}.png` (8 or 16 bits, like the published sets), with a JSON sidecar `name.json`
//! holding the spec that makes the volume again. Reading takes a .npy or any slice of a set
//! (the set is every `prefix_<k>.<ext>` beside it, k = 0..T−1 without gaps).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::mask::{Volume, VolumeSpec, VolumeStats, MAX_FRAMES};
use crate::sampling::ErrorVolumeSpec;

use super::atomic::{check_overwrite, TempFile};
use super::sidecar::{sidecar_path, VERSION};
use super::volume::encode_volume_npy;
use super::{encode_mask, read_mask, Format};

/// The sidecar of a volume: its shape and files, the spec that made it and the results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VolumeSidecar {
    /// Version of bluenoise that wrote the file.
    pub version: String,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Frames T.
    pub frames: usize,
    /// Sample dimension d.
    pub dim: usize,
    /// "npy", "png8" or "png16".
    pub format: String,
    /// How values were stored.
    pub quantisation: String,
    /// The files, frame 0 first (one for .npy).
    pub files: Vec<String>,
    /// The spec that made the volume (`None` for a volume not made by bluenoise).
    pub spec: Option<VolumeSpec>,
    /// The run's last statistics.
    pub stats: Option<VolumeStats>,
    /// Wall time of the generation, seconds.
    pub seconds: Option<f64>,
    /// What wrote it.
    pub tool: String,
    /// The spec of a volume annealed on the filtered frames' error (its `spec` is `None`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_volume: Option<ErrorVolumeSpec>,
    /// The version of that annealer ([`crate::sampling::ERROR_VOLUME_VERSION`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_volume_version: Option<u32>,
    /// The revisions of the annealers that made a volume with a `spec`: the volume annealer's
    /// ([`crate::mask::VOLUME_ANNEALER_REVISION`]) and the 2-D one's, which makes one-frame
    /// volumes ([`crate::mask::ANNEALER_REVISION`]). `None` in sidecars written before they
    /// were recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub annealer_revisions: Option<AnnealerRevisions>,
}

/// The annealer revisions a volume sidecar records (see [`VolumeSidecar::annealer_revisions`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct AnnealerRevisions {
    /// [`crate::mask::VOLUME_ANNEALER_REVISION`] of the build that made it.
    pub volume: u32,
    /// [`crate::mask::ANNEALER_REVISION`] of the build that made it.
    pub mask: u32,
}

impl AnnealerRevisions {
    /// This build's.
    pub fn current() -> Self {
        AnnealerRevisions {
            volume: crate::mask::VOLUME_ANNEALER_REVISION,
            mask: crate::mask::ANNEALER_REVISION,
        }
    }
}

impl VolumeSidecar {
    /// A sidecar for `volume` made from `spec`.
    pub fn for_run(
        volume: &Volume,
        spec: Option<VolumeSpec>,
        stats: Option<VolumeStats>,
        seconds: Option<f64>,
        tool: &str,
    ) -> Self {
        VolumeSidecar {
            version: VERSION.to_string(),
            width: volume.width(),
            height: volume.height(),
            frames: volume.frames(),
            dim: volume.dim(),
            format: String::new(),
            quantisation: String::new(),
            files: Vec::new(),
            spec,
            stats,
            seconds,
            tool: tool.to_string(),
            error_volume: None,
            error_volume_version: None,
            annealer_revisions: spec.map(|_| AnnealerRevisions::current()),
        }
    }

    /// Whether this build's annealers make the volume of the sidecar's `spec` again: an error
    /// naming both revisions when the sidecar records others, a caution (`Ok(Some)`) when it
    /// records none (written before sidecars did), `Ok(None)` when they match.
    pub fn check_revisions(&self) -> Result<Option<String>> {
        let current = AnnealerRevisions::current();
        match self.annealer_revisions {
            Some(r) if r == current => Ok(None),
            Some(r) => Err(Error::invalid(
                "annealer_revisions",
                format!("volume {}, mask {}", r.volume, r.mask),
                format!(
                    "this build anneals with volume revision {}, mask revision {}, whose swaps \
                     differ, so it cannot make this volume again bit for bit",
                    current.volume, current.mask
                ),
            )),
            None => Ok(Some(format!(
                "the sidecar records no annealer revisions (sidecars before 25 December 2026): \
                 this build's are volume revision {}, mask revision {}, and the volume they make \
                 matches the files only if those made them",
                current.volume, current.mask
            ))),
        }
    }

    /// Parses a volume sidecar; `path` names it in errors.
    pub fn from_json(text: &str, path: &Path) -> Result<Self> {
        serde_json::from_str(text)
            .map_err(|e| Error::file(path, format!("is not a volume sidecar: {e}")))
    }
}

/// The files of a volume written to `out`: `out` itself for .npy, `stem_0.png …` beside it for
/// PNG.
pub fn volume_paths(out: &Path, format: Format, frames: usize) -> Vec<PathBuf> {
    match format {
        Format::Png8 | Format::Png16 => {
            let stem = out
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let ext = out
                .extension()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "png".into());
            (0..frames)
                .map(|t| out.with_file_name(format!("{stem}_{t}.{ext}")))
                .collect()
        }
        _ => vec![out.to_path_buf()],
    }
}

/// The checks [`write_volume`] makes before it writes anything, for a volume of `frames`
/// frames: a format volumes are written in, no file named like the sidecar, and none of the
/// files existing unless `overwrite`. Commands make them before long work too.
pub fn check_volume_destination(
    out: &Path,
    format: Format,
    frames: usize,
    overwrite: bool,
) -> Result<()> {
    if format == Format::Exr {
        return Err(Error::file(
            out,
            "volumes are written as .npy or PNG slices, not EXR",
        ));
    }
    let paths = volume_paths(out, format, frames);
    let json_path = sidecar_path(out);
    if paths.contains(&json_path) {
        return Err(Error::file(
            out,
            "a volume file cannot have the .json extension of its sidecar",
        ));
    }
    for p in paths.iter().chain(std::iter::once(&json_path)) {
        check_overwrite(p, overwrite)?;
    }
    Ok(())
}

/// Writes `volume` to `out` (.npy, or PNG slices beside it in `format`) and `sidecar`
/// (completed with the shape, format and files) to `out` with the extension .json. If any file
/// exists and `overwrite` is false nothing is written; every file is written to a temporary
/// file before any is moved into place.
pub fn write_volume(
    out: &Path,
    volume: &Volume,
    format: Format,
    sidecar: &VolumeSidecar,
    overwrite: bool,
) -> Result<()> {
    check_volume_destination(out, format, volume.frames(), overwrite)?;
    let paths = volume_paths(out, format, volume.frames());
    let json_path = sidecar_path(out);
    let mut sidecar = sidecar.clone();
    sidecar.version = VERSION.to_string();
    sidecar.width = volume.width();
    sidecar.height = volume.height();
    sidecar.frames = volume.frames();
    sidecar.dim = volume.dim();
    sidecar.format = format.name().to_string();
    sidecar.quantisation = format.quantisation().to_string();
    sidecar.files = paths
        .iter()
        .map(|p| {
            p.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
        .collect();
    let json = serde_json::to_string_pretty(&sidecar)
        .map_err(|e| Error::file(&json_path, format!("cannot be encoded: {e}")))?;
    let mut temps = Vec::with_capacity(paths.len() + 1);
    match format {
        Format::Npy => {
            let bytes = encode_volume_npy(volume);
            temps.push(TempFile::write(out, |f| {
                std::io::Write::write_all(f, &bytes)
            })?);
        }
        _ => {
            for (t, path) in paths.iter().enumerate() {
                let bytes = encode_mask(&volume.slice(t), format, path)?;
                temps.push(TempFile::write(path, |f| {
                    std::io::Write::write_all(f, &bytes)
                })?);
            }
        }
    }
    let json_temp = TempFile::write(&json_path, |f| {
        std::io::Write::write_all(f, json.as_bytes())
    })?;
    for (temp, path) in temps.into_iter().zip(&paths) {
        temp.commit(path)?;
    }
    json_temp.commit(&json_path)
}

/// Reads a volume: a .npy of shape (T, H, W, d), or the slice set that `path` belongs to
/// (`prefix_<k>.<ext>`, every k from 0 to the largest present; a gap, a slice that does not
/// read or one of another shape is refused, naming it). With `frames`, the set must have
/// exactly that many slices.
pub fn read_volume(path: &Path, frames: Option<usize>) -> Result<Volume> {
    let is_npy = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    if is_npy {
        let v = super::read_volume_npy(path)?;
        if let Some(t) = frames {
            if v.frames() != t {
                return Err(Error::file(
                    path,
                    format!("has {} frames, not the {t} asked for", v.frames()),
                ));
            }
        }
        return Ok(v);
    }
    let slices = slice_set(path, frames)?;
    let masks = slices
        .iter()
        .map(|p| read_mask(p))
        .collect::<Result<Vec<_>>>()?;
    Volume::from_slices(&masks).map_err(|e| Error::file(path, format!("slice set: {e}")))
}

/// The slice files of the set `path` belongs to, frame 0 first.
pub fn slice_set(path: &Path, frames: Option<usize>) -> Result<Vec<PathBuf>> {
    let split = |p: &Path| -> Option<(String, usize, String)> {
        let stem = p.file_stem()?.to_string_lossy().into_owned();
        let ext = p.extension()?.to_string_lossy().to_ascii_lowercase();
        let (prefix, index) = stem.rsplit_once('_')?;
        if index.is_empty() || !index.bytes().all(|b| b.is_ascii_digit()) || index.len() > 4 {
            return None;
        }
        Some((prefix.to_string(), index.parse().ok()?, ext))
    };
    let (prefix, _, ext) = split(path).ok_or_else(|| {
        Error::file(
            path,
            "is neither a .npy volume nor a slice named prefix_<frame>.<ext> (e.g. mask_0.png)",
        )
    })?;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let entries = std::fs::read_dir(&folder)
        .map_err(|e| Error::file(&folder, format!("cannot be listed: {e}")))?;
    let mut found: Vec<(usize, PathBuf)> = Vec::new();
    for entry in entries.flatten() {
        let p = entry.path();
        if let Some((pre, k, e)) = split(&p) {
            if pre == prefix && e == ext && p.is_file() {
                found.push((k, p));
            }
        }
    }
    found.sort();
    let want = match frames {
        Some(t) => t,
        None => found.last().map_or(0, |(k, _)| k + 1),
    };
    if want == 0 || want > MAX_FRAMES {
        return Err(Error::invalid(
            "frames",
            want,
            format!("a slice set has between 1 and {MAX_FRAMES} slices"),
        ));
    }
    let mut out = Vec::with_capacity(want);
    for t in 0..want {
        match found.iter().find(|(k, _)| *k == t) {
            Some((_, p)) => out.push(p.clone()),
            None => {
                let missing = folder.join(format!("{prefix}_{t}.{ext}"));
                return Err(Error::file(
                    &missing,
                    format!("slice {t} of the set of {want} is missing"),
                ));
            }
        }
    }
    if let Some((k, p)) = found.iter().find(|(k, _)| *k >= want) {
        return Err(Error::file(
            p,
            format!("is slice {k}, beyond the {want} frames asked for"),
        ));
    }
    Ok(out)
}
