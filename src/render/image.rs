//! Linear HDR images and their tonemapping to 8-bit sRGB.

use crate::error::{Error, Result};

/// A linear-light RGB image, row-major, channels interleaved (`data[(y * width + x) * 3 + c]`).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// RGB values, finite.
    pub data: Vec<f32>,
}

impl LinearImage {
    /// A black image.
    pub fn black(width: usize, height: usize) -> Self {
        LinearImage {
            width,
            height,
            data: vec![0.0; width * height * 3],
        }
    }

    /// Checks that `other` has the same size, naming both.
    pub fn check_same_size(&self, other: &LinearImage) -> Result<()> {
        if (self.width, self.height) != (other.width, other.height)
            || self.data.len() != other.data.len()
        {
            return Err(Error::invalid(
                "image size",
                format!("{}x{}", other.width, other.height),
                format!("must match the reference's {}x{}", self.width, self.height),
            ));
        }
        Ok(())
    }

    /// Luminance (Rec. 709 weights) per pixel.
    pub fn luminance(&self) -> Vec<f32> {
        self.data
            .chunks_exact(3)
            .map(|p| 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2])
            .collect()
    }

    /// Tonemapped to 8-bit sRGB: scaled by `exposure`, clamped to [0, 1] (so very bright
    /// values such as a tiny light's clip to white and non-finite values become black), then
    /// encoded with the sRGB transfer curve.
    pub fn to_srgb(&self, exposure: f32) -> image::RgbImage {
        let bytes = self
            .data
            .iter()
            .map(|&v| encode_srgb(v * exposure))
            .collect();
        // The buffer has exactly width × height × 3 bytes by construction.
        image::RgbImage::from_raw(self.width as u32, self.height as u32, bytes)
            .expect("buffer length is width * height * 3")
    }
}

/// The sRGB transfer curve applied to a linear value, clamped, as a byte.
#[inline]
pub fn encode_srgb(linear: f32) -> u8 {
    let v = if linear.is_finite() {
        linear.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_curve_endpoints_and_clamping() {
        assert_eq!(encode_srgb(0.0), 0);
        assert_eq!(encode_srgb(1.0), 255);
        assert_eq!(encode_srgb(1e30), 255);
        assert_eq!(encode_srgb(f32::NAN), 0);
        assert_eq!(encode_srgb(-1.0), 0);
        // Mid-grey 0.2140 linear is 127.5 / 255 in sRGB.
        assert!((encode_srgb(0.214) as i32 - 127).abs() <= 1);
    }

    #[test]
    fn size_mismatch_is_named() {
        let a = LinearImage::black(4, 4);
        let b = LinearImage::black(4, 3);
        let e = a.check_same_size(&b).unwrap_err().to_string();
        assert!(e.contains("4x3") && e.contains("4x4"), "{e}");
        assert_eq!(a.to_srgb(1.0).dimensions(), (4, 4));
    }
}
