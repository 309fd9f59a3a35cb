//! The [`Volume`] type: a spatiotemporal mask of T frames, each a W×H [`Mask`] of d-dimensional
//! values in [0,1)^d. Frame t is the mask a renderer uses at frame t (mod T); distances wrap in
//! x, y and t, so a volume tiles space and loops in time.

use crate::error::{Error, Result};

use super::sample_mask::{check_shape, Mask};

/// Largest number of frames a volume may have.
pub const MAX_FRAMES: usize = 256;
/// The number of frames a volume has unless asked otherwise.
pub const DEFAULT_FRAMES: usize = 64;

/// Checks a frame count against the limits, naming the bad value.
pub fn check_frames(frames: usize) -> Result<()> {
    if frames == 0 || frames > MAX_FRAMES {
        return Err(Error::invalid(
            "frames",
            frames,
            format!("must be between 1 and {MAX_FRAMES}"),
        ));
    }
    Ok(())
}

/// A spatiotemporal mask: `frames` slices of `width × height` pixels with `dim` values each,
/// stored slice by slice, each slice row-major with the dimensions interleaved
/// (`values[((t * height + y) * width + x) * dim + k]`, the C order of a (T, H, W, d) array).
/// Every value lies in [0, 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Volume {
    width: usize,
    height: usize,
    frames: usize,
    dim: usize,
    values: Vec<f32>,
}

impl Volume {
    /// A volume from raw values in (T, H, W, d) order. Fails if the shape is out of range, the
    /// length does not match, or a value is NaN, infinite or outside [0, 1).
    pub fn new(
        width: usize,
        height: usize,
        frames: usize,
        dim: usize,
        values: Vec<f32>,
    ) -> Result<Self> {
        check_shape(width, height, dim)?;
        check_frames(frames)?;
        let slice = width * height * dim;
        if values.len() != slice * frames {
            return Err(Error::invalid(
                "values",
                format!("{} values", values.len()),
                format!(
                    "a {width}x{height}x{frames} volume with d = {dim} needs {}",
                    slice * frames
                ),
            ));
        }
        if let Some((i, v)) = values
            .iter()
            .enumerate()
            .find(|(_, v)| !(0.0..1.0).contains(*v))
        {
            let (t, rest) = (i / slice, i % slice);
            let (pixel, k) = (rest / dim, rest % dim);
            return Err(Error::invalid(
                "value",
                v,
                format!(
                    "frame {t} pixel ({}, {}) dimension {k} must be a number in [0, 1)",
                    pixel % width,
                    pixel / width
                ),
            ));
        }
        Ok(Volume {
            width,
            height,
            frames,
            dim,
            values,
        })
    }

    /// A volume from its slices, frame 0 first. Fails if there are none, too many, or they
    /// differ in shape (naming the first slice that does).
    pub fn from_slices(slices: &[Mask]) -> Result<Self> {
        let first = slices.first().ok_or_else(|| {
            Error::invalid("frames", 0, format!("must be between 1 and {MAX_FRAMES}"))
        })?;
        check_frames(slices.len())?;
        let (w, h, d) = (first.width(), first.height(), first.dim());
        let mut values = Vec::with_capacity(w * h * d * slices.len());
        for (t, s) in slices.iter().enumerate() {
            if (s.width(), s.height(), s.dim()) != (w, h, d) {
                return Err(Error::invalid(
                    "slice",
                    t,
                    format!(
                        "is {}x{} with d = {}, slice 0 is {w}x{h} with d = {d}",
                        s.width(),
                        s.height(),
                        s.dim()
                    ),
                ));
            }
            values.extend_from_slice(s.values());
        }
        Ok(Volume {
            width: w,
            height: h,
            frames: slices.len(),
            dim: d,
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

    /// Number of frames T.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Sample dimension d.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Pixels per slice (width × height).
    pub fn slice_pixels(&self) -> usize {
        self.width * self.height
    }

    /// All values in (T, H, W, d) order.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The values of slice `t` (row-major, dimensions interleaved, as [`Mask::values`]).
    pub fn slice_values(&self, t: usize) -> &[f32] {
        let n = self.slice_pixels() * self.dim;
        &self.values[t * n..(t + 1) * n]
    }

    /// Slice `t` as a mask of its own.
    pub fn slice(&self, t: usize) -> Mask {
        // The slice holds exactly width × height × dim checked values: the invariant of `self`.
        Mask::new(
            self.width,
            self.height,
            self.dim,
            self.slice_values(t).to_vec(),
        )
        .expect("a volume's slice is a valid mask")
    }

    /// Every slice as a mask, frame 0 first.
    pub fn slices(&self) -> Vec<Mask> {
        (0..self.frames).map(|t| self.slice(t)).collect()
    }

    /// The values of pixel (x, y) at frame t, wrapped in x, y and t (so a volume tiles any
    /// image and loops over any number of frames).
    #[inline]
    pub fn at_wrapped(&self, x: i64, y: i64, t: i64) -> &[f32] {
        let xw = x.rem_euclid(self.width as i64) as usize;
        let yw = y.rem_euclid(self.height as i64) as usize;
        let tw = t.rem_euclid(self.frames as i64) as usize;
        let i = (tw * self.height + yw) * self.width + xw;
        &self.values[i * self.dim..(i + 1) * self.dim]
    }

    /// Swaps the values of pixels `a` and `b` (`y * width + x`) within slice `t`: a permutation
    /// of that slice, so every slice keeps its histogram.
    #[inline]
    pub fn swap_in_slice(&mut self, t: usize, a: usize, b: usize) {
        if a == b {
            return;
        }
        let d = self.dim;
        let base = t * self.slice_pixels();
        for k in 0..d {
            self.values.swap((base + a) * d + k, (base + b) * d + k);
        }
    }

    /// Consumes the volume and returns its values.
    pub fn into_values(self) -> Vec<f32> {
        self.values
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(n: usize) -> Vec<f32> {
        (0..n).map(|i| ((i * 37) % n) as f32 / n as f32).collect()
    }

    #[test]
    fn layout_is_t_h_w_d() {
        let v = Volume::new(3, 2, 4, 2, ramp(3 * 2 * 4 * 2)).unwrap();
        for t in 0..4 {
            for y in 0..2 {
                for x in 0..3 {
                    let i = ((t * 2 + y) * 3 + x) * 2;
                    assert_eq!(
                        v.at_wrapped(x as i64, y as i64, t as i64),
                        &v.values()[i..i + 2]
                    );
                    assert_eq!(
                        v.at_wrapped(x as i64 - 3, y as i64 + 2, t as i64 + 4),
                        &v.values()[i..i + 2]
                    );
                    assert_eq!(
                        v.slice(t).at_wrapped(x as i64, y as i64),
                        &v.values()[i..i + 2]
                    );
                }
            }
        }
        assert_eq!(Volume::from_slices(&v.slices()).unwrap(), v);
    }

    #[test]
    fn a_swap_keeps_every_slices_histogram() {
        let mut v = Volume::new(4, 4, 3, 1, ramp(48)).unwrap();
        let before = v.clone();
        v.swap_in_slice(1, 2, 13);
        for t in [0, 2] {
            assert_eq!(v.slice_values(t), before.slice_values(t));
        }
        let (mut a, mut b) = (v.slice_values(1).to_vec(), before.slice_values(1).to_vec());
        assert_ne!(a, b);
        a.sort_by(f32::total_cmp);
        b.sort_by(f32::total_cmp);
        assert_eq!(a, b);
    }

    #[test]
    fn bad_shapes_are_refused_by_name() {
        let e = Volume::new(2, 2, 0, 1, vec![]).unwrap_err().to_string();
        assert!(e.contains("frames = 0"), "{e}");
        let e = Volume::new(2, 2, 257, 1, vec![0.5; 4 * 257])
            .unwrap_err()
            .to_string();
        assert!(e.contains("frames = 257"), "{e}");
        let e = Volume::new(2, 1, 2, 1, vec![0.5, 0.5, 0.5, f32::NAN])
            .unwrap_err()
            .to_string();
        assert!(e.contains("frame 1 pixel (1, 0)"), "{e}");
        let a = Mask::new(2, 2, 1, vec![0.1; 4]).unwrap();
        let b = Mask::new(2, 1, 1, vec![0.1; 2]).unwrap();
        let e = Volume::from_slices(&[a, b]).unwrap_err().to_string();
        assert!(e.contains("slice = 1"), "{e}");
        assert!(Volume::from_slices(&[]).is_err());
    }
}
