//! NumPy `.npy` files: written as little-endian float32 of shape (H, W, d); read as float32 or
//! float64, shape (H, W) or (H, W, d), little-endian, C order.

use std::path::Path;

use crate::error::{Error, Result};
use crate::mask::{check_shape, Mask};

use super::values::to_mask;

const MAGIC: &[u8] = b"\x93NUMPY";
/// Header dictionaries longer than this are refused (numpy's own are under 200 bytes).
const MAX_HEADER: usize = 1 << 16;

/// The .npy bytes of `mask`: version 1.0, `'<f4'`, C order, shape (H, W, d) for any d, header
/// padded to a multiple of 64 bytes as numpy writes it. Exact: every f32 is stored as is.
pub fn encode_npy(mask: &Mask) -> Vec<u8> {
    let dict = format!(
        "{{'descr': '<f4', 'fortran_order': False, 'shape': ({}, {}, {}), }}",
        mask.height(),
        mask.width(),
        mask.dim()
    );
    // magic (6) + version (2) + length (2) + dict + padding + '\n' ≡ 0 (mod 64)
    let unpadded = MAGIC.len() + 4 + dict.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    let header_len = dict.len() + pad + 1;
    let mut out = Vec::with_capacity(unpadded + pad + mask.values().len() * 4);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    // The dict is at most ~80 bytes, far below u16::MAX.
    out.extend_from_slice(&(header_len as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out.extend(std::iter::repeat_n(b' ', pad));
    out.push(b'\n');
    for v in mask.values() {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// Writes `mask` as .npy to `path`, atomically (no sidecar; see [`super::write_mask`]). An
/// existing file is kept unless `overwrite`.
pub fn write_npy(path: &Path, mask: &Mask, overwrite: bool) -> Result<()> {
    super::atomic::write_atomic(path, &encode_npy(mask), overwrite)
}

/// Reads a .npy mask from `path`.
pub fn read_npy(path: &Path) -> Result<Mask> {
    let bytes =
        std::fs::read(path).map_err(|e| Error::file(path, format!("cannot be read: {e}")))?;
    decode_npy(&bytes).map_err(|problem| Error::file(path, problem))
}

/// Parses .npy bytes into a mask; the error is the problem in words.
pub(crate) fn decode_npy(bytes: &[u8]) -> std::result::Result<Mask, String> {
    let (shape, data, itemsize) = decode_array(bytes)?;
    let (h, w, d) = match shape[..] {
        [h, w] => (h, w, 1),
        [h, w, d] => (h, w, d),
        _ => return Err(format!("shape {shape:?} is not (H, W) or (H, W, d)")),
    };
    check_shape(w, h, d).map_err(|e| format!("shape (H, W, d) = ({h}, {w}, {d}): {e}"))?;
    let values = read_values(data, w * h * d, itemsize, || {
        format!("shape ({h}, {w}, {d})")
    })?;
    to_mask(w, h, d, &values)
}

/// The shape of a float .npy array, its data bytes and its item size (4 or 8); checks the
/// signature, version, dtype (little-endian float32 or float64) and C order.
pub(crate) fn decode_array(
    bytes: &[u8],
) -> std::result::Result<(Vec<usize>, &[u8], usize), String> {
    if bytes.len() < 10 || &bytes[..6] != MAGIC {
        return Err("not a .npy file (no \\x93NUMPY signature)".into());
    }
    let (major, minor) = (bytes[6], bytes[7]);
    let (header_len, start) = match major {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 => {
            if bytes.len() < 12 {
                return Err("truncated .npy header".into());
            }
            let n = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
            (n as usize, 12)
        }
        _ => {
            return Err(format!(
                ".npy version {major}.{minor} is not supported (1.0 to 3.0)"
            ))
        }
    };
    if header_len > MAX_HEADER {
        return Err(format!("header of {header_len} bytes is implausibly long"));
    }
    let end = start + header_len;
    let header = bytes.get(start..end).ok_or("truncated .npy header")?;
    let header = std::str::from_utf8(header).map_err(|_| "header is not text")?;
    let dict = parse_header(header)?;
    let itemsize = match dict.descr.as_str() {
        "<f4" => 4,
        "<f8" => 8,
        ">f4" | ">f8" => {
            return Err(format!(
                "big-endian dtype '{}' is not supported",
                dict.descr
            ))
        }
        d => {
            return Err(format!(
                "dtype '{d}' is not supported (float32 or float64 expected)"
            ))
        }
    };
    if dict.fortran_order {
        return Err("Fortran-ordered arrays are not supported (C order expected)".into());
    }
    Ok((dict.shape, &bytes[end..], itemsize))
}

/// `count` values of `itemsize` bytes from `data` as f64, which must hold exactly that many;
/// `shape` describes the array in the error.
pub(crate) fn read_values(
    data: &[u8],
    count: usize,
    itemsize: usize,
    shape: impl Fn() -> String,
) -> std::result::Result<Vec<f64>, String> {
    let expected = count * itemsize;
    if data.len() < expected {
        return Err(format!(
            "truncated: {} bytes of data, {} needs {expected}",
            data.len(),
            shape()
        ));
    }
    if data.len() > expected {
        return Err(format!(
            "{} unexpected bytes after the data",
            data.len() - expected
        ));
    }
    Ok(if itemsize == 4 {
        data.chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64)
            .collect()
    } else {
        data.chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect()
    })
}

/// The three keys of a .npy header.
#[derive(Debug, Default)]
struct Header {
    descr: String,
    fortran_order: bool,
    shape: Vec<usize>,
}

/// Parses numpy's header, a Python dict literal such as
/// `{'descr': '<f4', 'fortran_order': False, 'shape': (64, 64, 2), }`.
fn parse_header(text: &str) -> std::result::Result<Header, String> {
    let bad = || format!("malformed .npy header {:?}", text.trim_end());
    let mut p = Parser {
        s: text.as_bytes(),
        i: 0,
    };
    p.eat(b'{').ok_or_else(bad)?;
    let mut header = Header::default();
    let (mut descr, mut order, mut shape) = (false, false, false);
    loop {
        p.ws();
        if p.eat(b'}').is_some() {
            break;
        }
        let key = p.string().ok_or_else(bad)?;
        p.ws();
        p.eat(b':').ok_or_else(bad)?;
        p.ws();
        match key.as_str() {
            "descr" => {
                header.descr = p.string().ok_or_else(bad)?;
                descr = true;
            }
            "fortran_order" => {
                header.fortran_order = p.boolean().ok_or_else(bad)?;
                order = true;
            }
            "shape" => {
                header.shape = p.tuple().ok_or_else(bad)?;
                shape = true;
            }
            _ => return Err(format!("unexpected key '{key}' in the .npy header")),
        }
        p.ws();
        if p.eat(b',').is_none() {
            p.ws();
            p.eat(b'}').ok_or_else(bad)?;
            break;
        }
    }
    if !(descr && order && shape) {
        return Err(format!(
            "the .npy header lacks descr, fortran_order or shape: {:?}",
            text.trim_end()
        ));
    }
    Ok(header)
}

/// A tiny cursor over the header's bytes.
struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.s.get(self.i).is_some_and(|c| c.is_ascii_whitespace()) {
            self.i += 1;
        }
    }

    fn eat(&mut self, c: u8) -> Option<()> {
        (self.s.get(self.i) == Some(&c)).then(|| self.i += 1)
    }

    fn string(&mut self) -> Option<String> {
        let quote = *self.s.get(self.i).filter(|&&q| q == b'\'' || q == b'"')?;
        let rest = self.s.get(self.i + 1..)?;
        let len = rest.iter().position(|&c| c == quote)?;
        let out = String::from_utf8(rest[..len].to_vec()).ok()?;
        self.i += len + 2;
        Some(out)
    }

    fn boolean(&mut self) -> Option<bool> {
        let rest = self.s.get(self.i..)?;
        if rest.starts_with(b"True") {
            self.i += 4;
            Some(true)
        } else if rest.starts_with(b"False") {
            self.i += 5;
            Some(false)
        } else {
            None
        }
    }

    fn tuple(&mut self) -> Option<Vec<usize>> {
        self.eat(b'(')?;
        let mut out = Vec::new();
        loop {
            self.ws();
            if self.eat(b')').is_some() {
                return Some(out);
            }
            let digits = self.s[self.i..]
                .iter()
                .take_while(|c| c.is_ascii_digit())
                .count();
            if digits == 0 || digits > 12 {
                return None;
            }
            let n = std::str::from_utf8(&self.s[self.i..self.i + digits])
                .ok()?
                .parse()
                .ok()?;
            out.push(n);
            self.i += digits;
            self.ws();
            if self.eat(b',').is_none() {
                self.ws();
                self.eat(b')')?;
                return Some(out);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned_and_parsable() {
        let mask = Mask::white(5, 3, 2, 1).unwrap();
        let bytes = encode_npy(&mask);
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + header_len) % 64, 0);
        assert_eq!(bytes.len(), 10 + header_len + 5 * 3 * 2 * 4);
        assert_eq!(decode_npy(&bytes).unwrap(), mask);
    }

    #[test]
    fn headers_in_numpy_variants_parse() {
        let h = parse_header("{'descr': '<f8', 'fortran_order': False, 'shape': (4, 3), }    \n")
            .unwrap();
        assert_eq!(
            (h.descr.as_str(), h.fortran_order, h.shape),
            ("<f8", false, vec![4, 3])
        );
        let h =
            parse_header("{\"shape\":(2,2,1),\"fortran_order\":True,\"descr\":\"<f4\"}").unwrap();
        assert_eq!(h.shape, vec![2, 2, 1]);
        assert!(h.fortran_order);
        assert!(parse_header("{'descr': '<f4', 'shape': (2,)}").is_err());
        assert!(parse_header("{'descr': '<f4', 'fortran_order': False, 'shape': (2 2)}").is_err());
        assert!(parse_header("").is_err());
    }
}
