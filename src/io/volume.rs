//! Volumes (spatiotemporal masks) as .npy: little-endian float32 of shape (T, H, W, d), read as
//! float32 or float64 of shape (T, H, W, d), C order, every value checked as for a mask.

use std::path::Path;

use crate::error::{Error, Result};
use crate::mask::{check_frames, check_shape, Volume};

use super::arrays::encode_f32_array;
use super::npy::{decode_array, read_values};
use super::values::to_mask;

/// The .npy bytes of `volume`: `'<f4'`, C order, shape (T, H, W, d). Exact.
pub fn encode_volume_npy(volume: &Volume) -> Vec<u8> {
    encode_f32_array(
        &[
            volume.frames(),
            volume.height(),
            volume.width(),
            volume.dim(),
        ],
        volume.values(),
    )
}

/// Writes `volume` as .npy to `path`, atomically; an existing file is kept unless `overwrite`.
pub fn write_volume_npy(path: &Path, volume: &Volume, overwrite: bool) -> Result<()> {
    super::atomic::write_atomic(path, &encode_volume_npy(volume), overwrite)
}

/// Reads a volume from a .npy file of shape (T, H, W, d).
pub fn read_volume_npy(path: &Path) -> Result<Volume> {
    let bytes =
        std::fs::read(path).map_err(|e| Error::file(path, format!("cannot be read: {e}")))?;
    decode_volume_npy(&bytes).map_err(|problem| Error::file(path, problem))
}

/// Parses .npy bytes of shape (T, H, W, d) into a volume; the error is the problem in words.
pub(crate) fn decode_volume_npy(bytes: &[u8]) -> std::result::Result<Volume, String> {
    let (shape, data, itemsize) = decode_array(bytes)?;
    let (t, h, w, d) = match shape[..] {
        [t, h, w, d] => (t, h, w, d),
        [_, _, _] | [_, _] => {
            return Err(format!(
                "shape {shape:?} is a 2-D mask's (H, W, d), not a volume's (T, H, W, d)"
            ))
        }
        _ => return Err(format!("shape {shape:?} is not (T, H, W, d)")),
    };
    check_shape(w, h, d).map_err(|e| format!("shape (T, H, W, d) = ({t}, {h}, {w}, {d}): {e}"))?;
    check_frames(t).map_err(|e| format!("shape (T, H, W, d) = ({t}, {h}, {w}, {d}): {e}"))?;
    let values = read_values(data, t * w * h * d, itemsize, || {
        format!("shape ({t}, {h}, {w}, {d})")
    })?;
    let slice = w * h * d;
    let mut out = Vec::with_capacity(values.len());
    for (f, chunk) in values.chunks_exact(slice).enumerate() {
        let mask = to_mask(w, h, d, chunk).map_err(|e| format!("frame {f}: {e}"))?;
        out.extend_from_slice(mask.values());
    }
    Volume::new(w, h, t, d, out).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::encode_npy;
    use crate::mask::Mask;

    #[test]
    fn round_trip_is_exact_and_masks_are_told_apart() {
        let slices: Vec<Mask> = (0..3).map(|s| Mask::white(5, 4, 2, s).unwrap()).collect();
        let v = Volume::from_slices(&slices).unwrap();
        let bytes = encode_volume_npy(&v);
        assert_eq!(decode_volume_npy(&bytes).unwrap(), v);
        let e = decode_volume_npy(&encode_npy(&slices[0])).unwrap_err();
        assert!(e.contains("2-D mask"), "{e}");
        let mut bad = bytes.clone();
        let n = bad.len();
        bad[n - 4..].copy_from_slice(&f32::NAN.to_le_bytes());
        let e = decode_volume_npy(&bad).unwrap_err();
        assert!(e.contains("frame 2") && e.contains("NaN"), "{e}");
        let e = decode_volume_npy(&bytes[..n - 4]).unwrap_err();
        assert!(e.contains("truncated"), "{e}");
    }
}
