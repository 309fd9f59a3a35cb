//! PNG masks, 8 or 16 bits per channel, quantised as [`super::values`] describes.
//!
//! Channels: d = 1 grey, d = 2 grey + alpha (the second value in alpha), d = 3 RGB, d = 4 RGBA.
//! Two values are stored as grey + alpha rather than RGB with an empty blue channel because
//! then the channel count alone says d (1, 2, 3, 4 channels ↔ d = 1, 2, 3, 4) with no guessing
//! on import, the file is a third smaller, and it is the layout of the most used public 2-D
//! blue-noise textures (MomentsInGraphics' 16-bit LA PNGs, also in the reference masks). One
//! caveat: image editors that premultiply alpha may alter the grey channel where alpha is
//! low, so edit such files as data, not as pictures.

use std::io::Cursor;

use image::codecs::png::{PngDecoder, PngEncoder};
use image::{ColorType, ExtendedColorType, ImageDecoder, ImageEncoder, Limits};

use super::values::{dequantise, quantise};
use crate::mask::{Mask, MAX_SIDE};

/// The PNG bytes of `mask` at 8 or 16 bits per channel (d ≤ 4); the error says why not.
pub(crate) fn encode_png(mask: &Mask, bits: u32) -> Result<Vec<u8>, String> {
    let d = mask.dim();
    let colour = match (d, bits) {
        (1, 8) => ExtendedColorType::L8,
        (2, 8) => ExtendedColorType::La8,
        (3, 8) => ExtendedColorType::Rgb8,
        (4, 8) => ExtendedColorType::Rgba8,
        (1, 16) => ExtendedColorType::L16,
        (2, 16) => ExtendedColorType::La16,
        (3, 16) => ExtendedColorType::Rgb16,
        (4, 16) => ExtendedColorType::Rgba16,
        (_, 8 | 16) => {
            return Err(format!(
                "PNG holds at most 4 channels; this mask has d = {d}"
            ))
        }
        _ => return Err(format!("PNG bit depth {bits} is not supported (8 or 16)")),
    };
    let mut raw = Vec::with_capacity(mask.values().len() * (bits as usize / 8));
    for &v in mask.values() {
        let code = quantise(v, bits);
        if bits == 8 {
            raw.push(code as u8);
        } else {
            // The encoder takes 16-bit samples in native byte order.
            raw.extend_from_slice(&code.to_ne_bytes());
        }
    }
    let mut out = Vec::new();
    // Sides are at most MAX_SIDE = 4096, so they fit u32.
    let (w, h) = (mask.width() as u32, mask.height() as u32);
    PngEncoder::new(&mut out)
        .write_image(&raw, w, h, colour)
        .map_err(|e| format!("PNG encoding failed: {e}"))?;
    Ok(out)
}

/// Parses PNG bytes (grey, grey + alpha, RGB or RGBA; 8 or 16 bits; palettes and lower bit
/// depths are expanded to 8 bits) into a mask with d = the channel count.
pub(crate) fn decode_png(bytes: &[u8]) -> Result<Mask, String> {
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_SIDE as u32);
    limits.max_image_height = Some(MAX_SIDE as u32);
    // A 4096² RGBA 16-bit image is 128 MiB; allow the decoder's buffers on top.
    limits.max_alloc = Some(512 << 20);
    let decoder = PngDecoder::with_limits(Cursor::new(bytes), limits)
        .map_err(|e| format!("not a readable PNG: {e}"))?;
    let (w, h) = decoder.dimensions();
    let (w, h) = (w as usize, h as usize);
    if w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE {
        return Err(format!(
            "PNG of {w}x{h} pixels: each side must be 1 to {MAX_SIDE}"
        ));
    }
    let colour = decoder.color_type();
    let (d, bits) = match colour {
        ColorType::L8 => (1, 8),
        ColorType::La8 => (2, 8),
        ColorType::Rgb8 => (3, 8),
        ColorType::Rgba8 => (4, 8),
        ColorType::L16 => (1, 16),
        ColorType::La16 => (2, 16),
        ColorType::Rgb16 => (3, 16),
        ColorType::Rgba16 => (4, 16),
        other => return Err(format!("PNG colour type {other:?} is not supported")),
    };
    let total = decoder.total_bytes();
    if total != (w * h * d * bits / 8) as u64 {
        return Err(format!(
            "PNG reports {total} bytes of pixels for {w}x{h}x{d}"
        ));
    }
    let mut raw = vec![0u8; total as usize];
    decoder
        .read_image(&mut raw)
        .map_err(|e| format!("corrupt or truncated PNG: {e}"))?;
    let values: Vec<f32> = if bits == 8 {
        raw.iter().map(|&c| dequantise(c as u16, 8)).collect()
    } else {
        raw.chunks_exact(2)
            .map(|c| dequantise(u16::from_ne_bytes([c[0], c[1]]), 16))
            .collect()
    };
    // Code centres are always in (0, 1), so this cannot fail on range; it checks the shape.
    Mask::new(w, h, d, values).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_channel_count_and_depth_round_trips_within_half_an_lsb() {
        for bits in [8u32, 16] {
            for d in 1..=4 {
                let mask = Mask::white(7, 5, d, d as u64).unwrap();
                let back = decode_png(&encode_png(&mask, bits).unwrap()).unwrap();
                assert_eq!((back.width(), back.height(), back.dim()), (7, 5, d));
                let half_lsb = 0.5 / (1u32 << bits) as f64;
                for (a, b) in mask.values().iter().zip(back.values()) {
                    assert!(
                        (*a as f64 - *b as f64).abs() <= half_lsb,
                        "{bits} bits d={d}"
                    );
                }
            }
        }
    }

    #[test]
    fn too_many_channels_and_odd_depths_are_refused() {
        let mask = Mask::white(2, 2, 5, 1).unwrap();
        assert!(encode_png(&mask, 16).unwrap_err().contains("d = 5"));
        let mask = Mask::white(2, 2, 1, 1).unwrap();
        assert!(encode_png(&mask, 12).unwrap_err().contains("12"));
        assert!(decode_png(b"\x89PNG\r\n\x1a\n").is_err());
    }
}
