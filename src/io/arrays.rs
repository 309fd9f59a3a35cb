//! Plain .npy arrays besides masks: float32 sample tables of any shape (`bluenoise samples`)
//! and uint32 key tables (the optimised samplers' cache).

use std::path::Path;

use crate::error::{Error, Result};

const MAGIC: &[u8] = b"\x93NUMPY";

/// The .npy header (version 1.0, C order) for `descr` and `shape`, padded to 64 bytes.
fn header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|s| s.to_string()).collect();
    let shape = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    let unpadded = MAGIC.len() + 4 + dict.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    let mut out = Vec::with_capacity(unpadded + pad);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    // A shape of a few numbers keeps the dict far below u16::MAX.
    out.extend_from_slice(&((dict.len() + pad + 1) as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out.extend(std::iter::repeat_n(b' ', pad));
    out.push(b'\n');
    out
}

/// The .npy bytes of little-endian float32 `values` of `shape` (C order).
pub fn encode_f32_array(shape: &[usize], values: &[f32]) -> Vec<u8> {
    debug_assert_eq!(shape.iter().product::<usize>(), values.len());
    let mut out = header("<f4", shape);
    out.reserve(values.len() * 4);
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// The .npy bytes of little-endian uint32 `values` of `shape` (C order).
pub fn encode_u32_array(shape: &[usize], values: &[u32]) -> Vec<u8> {
    debug_assert_eq!(shape.iter().product::<usize>(), values.len());
    let mut out = header("<u4", shape);
    out.reserve(values.len() * 4);
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// Reads a .npy uint32 array (as [`encode_u32_array`] writes it): its shape and values.
pub fn read_u32_array(path: &Path) -> Result<(Vec<usize>, Vec<u32>)> {
    let bytes =
        std::fs::read(path).map_err(|e| Error::file(path, format!("cannot be read: {e}")))?;
    decode_u32_array(&bytes).map_err(|p| Error::file(path, p))
}

fn decode_u32_array(bytes: &[u8]) -> std::result::Result<(Vec<usize>, Vec<u32>), String> {
    if bytes.len() < 10 || &bytes[..6] != MAGIC || bytes[6] != 1 {
        return Err("not a version 1 .npy file".into());
    }
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let dict = bytes
        .get(10..10 + len)
        .and_then(|d| std::str::from_utf8(d).ok())
        .ok_or("truncated .npy header")?;
    if !dict.contains("'descr': '<u4'") || !dict.contains("'fortran_order': False") {
        return Err(format!(
            "expected a C-order '<u4' array, found {}",
            dict.trim()
        ));
    }
    let shape_text = dict
        .split("'shape': (")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .ok_or("no shape in the .npy header")?;
    let shape: Vec<usize> = shape_text
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<usize>()
                .map_err(|_| format!("bad shape entry {s:?}"))
        })
        .collect::<std::result::Result<_, _>>()?;
    let count = shape
        .iter()
        .try_fold(1usize, |a, &s| a.checked_mul(s))
        .ok_or("shape too large")?;
    let data = &bytes[10 + len..];
    if data.len() != count.saturating_mul(4) {
        return Err(format!(
            "shape {shape:?} needs {} bytes of data, the file has {}",
            count.saturating_mul(4),
            data.len()
        ));
    }
    let values = data
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    Ok((shape, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn u32_arrays_round_trip_and_bad_files_are_described() {
        let values: Vec<u32> = (0..12).map(|i| i * 7919).collect();
        let bytes = encode_u32_array(&[3, 4], &values);
        assert_eq!((bytes.len() - 12 * 4) % 64, 0, "header padded to 64 bytes");
        assert_eq!(decode_u32_array(&bytes).unwrap(), (vec![3, 4], values));
        let f = encode_f32_array(&[2, 1, 3, 2], &[0.5; 12]);
        assert!(decode_u32_array(&f).unwrap_err().contains("'<u4'"));
        let cut = &bytes[..bytes.len() - 4];
        assert!(decode_u32_array(cut)
            .unwrap_err()
            .contains("needs 48 bytes"));
        assert!(decode_u32_array(b"hello").is_err());
    }
}
