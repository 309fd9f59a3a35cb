//! Import and export of masks (.npy, PNG 8/16-bit, OpenEXR) with a JSON sidecar; atomic writes.
//!
//! | format | channels | values | exact? |
//! |---|---|---|---|
//! | `.npy` | any d, shape (H, W, d), `<f4` | float32 as is | yes |
//! | OpenEXR | d ≤ 4, float32 (Y / RG / RGB / RGBA) | float32 as is | yes |
//! | PNG 16-bit | d ≤ 4: grey, grey+alpha, RGB, RGBA | code ⌊v·65536⌋, read as (code+0.5)/65536 | ≤ ½ LSB |
//! | PNG 8-bit | same | code ⌊v·256⌋, read as (code+0.5)/256 | ≤ ½ LSB |
//!
//! See [`values`] for the quantisation rule and why 8 bits lose ranks beyond 16×16. At d = 2 a
//! PNG holds grey + alpha (not RGB with an empty blue): the channel count then says d on
//! import without guessing, and it is the layout of the most used public 2-D blue-noise
//! textures (and of the reference masks). Writes go to a temporary file in the
//! same folder and are renamed into place; an existing file is kept unless `overwrite`.
//! Reads detect the format from the file's signature (not its extension), check the shape
//! and every value, and report problems as [`Error::File`] naming the file.

pub mod arrays;
mod atomic;
mod exr;
mod npy;
mod png;
mod run_sidecar;
mod sidecar;
pub mod values;
mod volume;
mod volume_files;

use std::path::Path;

pub use atomic::write_atomic;
pub use npy::{encode_npy, read_npy, write_npy};
pub use run_sidecar::RunRecord;
pub use sidecar::{read_sidecar, sidecar_path, Sidecar, VERSION};
pub use volume::{encode_volume_npy, read_volume_npy, write_volume_npy};
pub use volume_files::{
    check_volume_destination, read_volume, slice_set, volume_paths, write_volume,
    AnnealerRevisions, VolumeSidecar,
};

use crate::error::{Error, Result};
use crate::mask::Mask;

/// A mask file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Format {
    /// NumPy .npy, float32, shape (H, W, d): exact, any d.
    Npy,
    /// PNG with 8 bits per channel (d ≤ 4).
    Png8,
    /// PNG with 16 bits per channel (d ≤ 4).
    Png16,
    /// OpenEXR, float32 channels (d ≤ 4): exact.
    Exr,
}

impl Format {
    /// The format a path's extension asks for: `.npy`, `.exr`, `.png` (16-bit: 8 bits must be
    /// asked for by name, since it loses ranks). Case-insensitive.
    pub fn from_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "npy" => Ok(Format::Npy),
            "png" => Ok(Format::Png16),
            "exr" => Ok(Format::Exr),
            _ => Err(Error::file(
                path,
                "unknown mask format: the extension must be .npy, .png or .exr",
            )),
        }
    }

    /// The format's short name, as in the sidecar.
    pub fn name(self) -> &'static str {
        match self {
            Format::Npy => "npy",
            Format::Png8 => "png8",
            Format::Png16 => "png16",
            Format::Exr => "exr",
        }
    }

    /// How the format stores values, in words (written into the sidecar).
    pub fn quantisation(self) -> &'static str {
        match self {
            Format::Npy | Format::Exr => "float32, exact",
            Format::Png8 => "8-bit: code = floor(v * 256), read back as (code + 0.5) / 256",
            Format::Png16 => "16-bit: code = floor(v * 65536), read back as (code + 0.5) / 65536",
        }
    }
}

/// The bytes of `mask` in `format`; the error names `path` and says why (e.g. d > 4 for PNG).
pub fn encode_mask(mask: &Mask, format: Format, path: &Path) -> Result<Vec<u8>> {
    match format {
        Format::Npy => Ok(encode_npy(mask)),
        Format::Png8 => png::encode_png(mask, 8),
        Format::Png16 => png::encode_png(mask, 16),
        Format::Exr => exr::encode_exr(mask),
    }
    .map_err(|problem| Error::file(path, problem))
}

/// The checks [`write_mask`] makes of `path` before it writes anything: not the sidecar's .json
/// extension, and neither the mask file nor its sidecar existing unless `overwrite`. Commands
/// make them before long work too, so that a run is not lost at the end to a name in use.
pub fn check_mask_destination(path: &Path, overwrite: bool) -> Result<()> {
    let json_path = sidecar_path(path);
    if json_path == path {
        return Err(Error::file(
            path,
            "a mask file cannot have the .json extension of its sidecar",
        ));
    }
    atomic::check_overwrite(path, overwrite)?;
    atomic::check_overwrite(&json_path, overwrite)
}

/// Writes `mask` to `path` in `format` and `sidecar` (completed with the mask's shape, the
/// format, its quantisation and this version) to [`sidecar_path`]`(path)`, both atomically.
/// If either file exists and `overwrite` is false, nothing is written. Both files are fully
/// written to temporary files before either is moved into place.
pub fn write_mask(
    path: &Path,
    mask: &Mask,
    format: Format,
    sidecar: &Sidecar,
    overwrite: bool,
) -> Result<()> {
    check_mask_destination(path, overwrite)?;
    let json_path = sidecar_path(path);
    let mut sidecar = sidecar.clone();
    sidecar.width = mask.width();
    sidecar.height = mask.height();
    sidecar.dim = mask.dim();
    sidecar.format = format.name().to_string();
    sidecar.quantisation = format.quantisation().to_string();
    sidecar.version = VERSION.to_string();
    let json = sidecar.to_json()?;
    let bytes = encode_mask(mask, format, path)?;
    let mask_temp = atomic::TempFile::write(path, |f| std::io::Write::write_all(f, &bytes))?;
    let json_temp = atomic::TempFile::write(&json_path, |f| {
        std::io::Write::write_all(f, json.as_bytes())
    })?;
    mask_temp.commit(path)?;
    json_temp.commit(&json_path)
}

/// Reads a mask file written by this crate or another tool: .npy (float32/float64, (H, W) or
/// (H, W, d)), PNG (8/16-bit grey, grey+alpha, RGB, RGBA) or OpenEXR, detected by signature.
pub fn read_mask(path: &Path) -> Result<Mask> {
    let bytes =
        std::fs::read(path).map_err(|e| Error::file(path, format!("cannot be read: {e}")))?;
    read_mask_bytes(&bytes, path)
}

/// Parses a mask from bytes, detecting the format by its signature; `path` names the source in
/// errors. Never panics, whatever the bytes.
pub fn read_mask_bytes(bytes: &[u8], path: &Path) -> Result<Mask> {
    let decoded = if bytes.starts_with(b"\x93NUMPY") {
        npy::decode_npy(bytes)
    } else if bytes.starts_with(b"\x89PNG") {
        guarded("PNG", || png::decode_png(bytes))
    } else if bytes.starts_with(&[0x76, 0x2f, 0x31, 0x01]) {
        guarded("EXR", || exr::decode_exr(bytes))
    } else if bytes.is_empty() {
        Err("is empty".to_string())
    } else {
        Err("is not a .npy, PNG or OpenEXR file (unknown signature)".to_string())
    };
    decoded.map_err(|problem| Error::file(path, problem))
}

/// Runs a third-party decoder, turning a panic inside it into an error: a last line of
/// defence so that no file, however malformed, can crash the explorer or the CLI. The tests
/// fuzz every decoder and count such cases separately (they should be zero).
fn guarded(what: &str, decode: impl FnOnce() -> Result<Mask, String>) -> Result<Mask, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(decode)).unwrap_or_else(|_| {
        Err(format!(
            "{what} decoder failed on malformed data (internal panic)"
        ))
    })
}
