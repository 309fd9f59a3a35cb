//! The [`Mask`] type: W×H pixels, each holding a d-dimensional sample value in [0,1)^d.

use crate::error::{Error, Result};

/// Largest sample dimension a mask may have.
pub const MAX_DIM: usize = 8;
/// Largest width or height of a mask, in pixels.
pub const MAX_SIDE: usize = 4096;

/// The largest `f32` below 1.0: values are clamped to it so that [0,1) holds after rounding.
pub const BELOW_ONE: f32 = 1.0 - f32::EPSILON / 2.0;

/// Converts an `f64` in [0,1] to an `f32` strictly below 1 (rounding could otherwise give 1.0).
#[inline]
pub fn unit_f32(x: f64) -> f32 {
    (x as f32).clamp(0.0, BELOW_ONE)
}

/// A blue-noise sample mask: `width × height` pixels, `dim` values per pixel, stored row-major
/// with the dimensions interleaved (`values[(y * width + x) * dim + k]`). Every value lies in
/// [0, 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Mask {
    width: usize,
    height: usize,
    dim: usize,
    values: Vec<f32>,
}

/// Checks a mask shape against the limits, naming the bad value.
pub fn check_shape(width: usize, height: usize, dim: usize) -> Result<()> {
    if width == 0 || width > MAX_SIDE {
        return Err(Error::invalid(
            "width",
            width,
            format!("must be between 1 and {MAX_SIDE}"),
        ));
    }
    if height == 0 || height > MAX_SIDE {
        return Err(Error::invalid(
            "height",
            height,
            format!("must be between 1 and {MAX_SIDE}"),
        ));
    }
    if dim == 0 || dim > MAX_DIM {
        return Err(Error::invalid(
            "dim",
            dim,
            format!("must be between 1 and {MAX_DIM}"),
        ));
    }
    Ok(())
}

impl Mask {
    /// A mask from raw values (row-major, dimensions interleaved). Fails if the shape is out of
    /// range, the length does not match, or a value is NaN, infinite or outside [0, 1).
    pub fn new(width: usize, height: usize, dim: usize, values: Vec<f32>) -> Result<Self> {
        check_shape(width, height, dim)?;
        let expected = width * height * dim;
        if values.len() != expected {
            return Err(Error::invalid(
                "values",
                format!("{} values", values.len()),
                format!("a {width}x{height} mask with d = {dim} needs {expected}"),
            ));
        }
        if let Some((i, v)) = values
            .iter()
            .enumerate()
            .find(|(_, v)| !(0.0..1.0).contains(*v))
        {
            let (pixel, k) = (i / dim, i % dim);
            return Err(Error::invalid(
                "value",
                v,
                format!(
                    "pixel ({}, {}) dimension {k} must be a number in [0, 1)",
                    pixel % width,
                    pixel / width
                ),
            ));
        }
        Ok(Mask {
            width,
            height,
            dim,
            values,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Sample dimension d.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of pixels (width × height).
    pub fn pixel_count(&self) -> usize {
        self.width * self.height
    }

    /// All values, row-major with dimensions interleaved.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The values of pixel index `i` (`i = y * width + x`).
    #[inline]
    pub fn pixel(&self, i: usize) -> &[f32] {
        &self.values[i * self.dim..(i + 1) * self.dim]
    }

    /// The values of pixel (x, y), wrapped on the torus (so a mask tiles any image).
    #[inline]
    pub fn at_wrapped(&self, x: i64, y: i64) -> &[f32] {
        let xw = x.rem_euclid(self.width as i64) as usize;
        let yw = y.rem_euclid(self.height as i64) as usize;
        self.pixel(yw * self.width + xw)
    }

    /// Swaps the values of pixels `a` and `b`: a permutation, so the histogram is kept.
    #[inline]
    pub fn swap_pixels(&mut self, a: usize, b: usize) {
        if a == b {
            return;
        }
        let d = self.dim;
        for k in 0..d {
            self.values.swap(a * d + k, b * d + k);
        }
    }

    /// Dimension `k` of every pixel, row-major.
    pub fn channel(&self, k: usize) -> Vec<f32> {
        self.values
            .iter()
            .skip(k)
            .step_by(self.dim)
            .copied()
            .collect()
    }

    /// Consumes the mask and returns its values.
    pub fn into_values(self) -> Vec<f32> {
        self.values
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swap_keeps_the_values() {
        let values: Vec<f32> = (0..90).map(|i| ((i * 37) % 90) as f32 / 90.0).collect();
        let mut m = Mask::new(6, 5, 3, values).unwrap();
        let before = m.clone();
        m.swap_pixels(2, 17);
        assert_eq!(m.pixel(2), before.pixel(17));
        assert_eq!(m.pixel(17), before.pixel(2));
        let mut a: Vec<f32> = m.values().to_vec();
        let mut b: Vec<f32> = before.values().to_vec();
        a.sort_by(f32::total_cmp);
        b.sort_by(f32::total_cmp);
        assert_eq!(a, b);
        m.swap_pixels(17, 2);
        assert_eq!(m, before);
    }

    #[test]
    fn bad_shapes_and_values_are_rejected_by_name() {
        let e = Mask::new(0, 4, 1, vec![]).unwrap_err().to_string();
        assert!(e.contains("width = 0"), "{e}");
        let e = Mask::new(4, 4, 9, vec![0.5; 144]).unwrap_err().to_string();
        assert!(e.contains("dim = 9"), "{e}");
        let e = Mask::new(2, 1, 1, vec![0.5, f32::NAN])
            .unwrap_err()
            .to_string();
        assert!(e.contains("NaN") && e.contains("pixel (1, 0)"), "{e}");
        let e = Mask::new(2, 1, 1, vec![0.5, 1.0]).unwrap_err().to_string();
        assert!(e.contains("[0, 1)"), "{e}");
        assert!(Mask::new(2, 1, 1, vec![0.5]).is_err());
    }

    #[test]
    fn unit_f32_never_reaches_one() {
        assert!(unit_f32(1.0) < 1.0);
        assert!(unit_f32((16_777_216.0 - 0.5) / 16_777_216.0) < 1.0);
        assert_eq!(unit_f32(-0.0), 0.0);
    }
}
