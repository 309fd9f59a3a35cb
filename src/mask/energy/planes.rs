//! The annealer's working layout of a mask: one plane per dimension, each row padded on both
//! sides with wrapped copies of its own pixels, so that any window row is one contiguous slice
//! (no modulo in the inner loops, which then vectorise).

use crate::mask::sample_mask::Mask;

/// Row y + dy on a torus of height h.
#[inline(always)]
pub(crate) fn wrap_row(y: usize, dy: i32, h: usize) -> usize {
    (y as i32 + dy).rem_euclid(h as i32) as usize
}

/// Where the inner loops read rows: the whole mask's [`Planes`] or a tile's private buffer.
pub(crate) trait Rows {
    /// The index of the row `dy` rows from row `cy` (|dy| < the height).
    fn wrap_row(&self, cy: usize, dy: i32) -> usize;
    /// The (padded) row `y` of dimension `k`.
    fn row_at(&self, k: usize, y: usize) -> &[f32];
    /// The index within a row of the pixel `dx` columns from column `cx`.
    fn column(&self, cx: usize, dx: i32) -> usize;
}

impl Rows for Planes {
    #[inline(always)]
    fn wrap_row(&self, cy: usize, dy: i32) -> usize {
        let v = cy as i32 + dy;
        let h = self.height as i32;
        (if v < 0 {
            v + h
        } else if v >= h {
            v - h
        } else {
            v
        }) as usize
    }

    #[inline(always)]
    fn row_at(&self, k: usize, y: usize) -> &[f32] {
        self.row(k, y)
    }

    #[inline(always)]
    fn column(&self, cx: usize, dx: i32) -> usize {
        (self.pad_left as i32 + cx as i32 + dx) as usize
    }
}

/// Dimension planes with toroidally padded rows.
#[derive(Clone, Debug)]
pub(crate) struct Planes {
    width: usize,
    height: usize,
    dim: usize,
    /// Padding on the left of each row; pixel x is stored at `pad_left + x` (and its copies at
    /// `pad_left + x ± k·width`).
    pub pad_left: usize,
    /// Length of a padded row.
    pub stride: usize,
    data: Vec<f32>,
}

impl Planes {
    /// The planes of `mask` with rows padded by `pad_left` and `pad_right` wrapped pixels.
    pub fn new(mask: &Mask, pad_left: usize, pad_right: usize) -> Self {
        let (width, height, dim) = (mask.width(), mask.height(), mask.dim());
        let stride = pad_left + width + pad_right;
        let mut data = vec![0.0f32; stride * height * dim];
        for k in 0..dim {
            for y in 0..height {
                let row = &mut data[(k * height + y) * stride..(k * height + y + 1) * stride];
                for (s, v) in row.iter_mut().enumerate() {
                    let x = (s as i64 - pad_left as i64).rem_euclid(width as i64) as usize;
                    *v = mask.pixel(y * width + x)[k];
                }
            }
        }
        Planes {
            width,
            height,
            dim,
            pad_left,
            stride,
            data,
        }
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// The padded row `y` of dimension `k`.
    #[inline(always)]
    pub fn row(&self, k: usize, y: usize) -> &[f32] {
        let start = (k * self.height + y) * self.stride;
        &self.data[start..start + self.stride]
    }

    /// A copy of the `rows` rows from row `y0` on (wrapping round the torus), padded the same
    /// way: a worker's private view of a strip of the mask. Its own rows do not wrap, so reads
    /// must stay inside them.
    pub fn strip(&self, y0: usize, rows: usize) -> Planes {
        let mut data = Vec::with_capacity(self.stride * rows * self.dim);
        for k in 0..self.dim {
            for i in 0..rows {
                data.extend_from_slice(self.row(k, (y0 + i) % self.height));
            }
        }
        Planes {
            width: self.width,
            height: rows,
            dim: self.dim,
            pad_left: self.pad_left,
            stride: self.stride,
            data,
        }
    }

    /// The value of dimension `k` at pixel (x, y).
    #[inline(always)]
    pub fn get(&self, k: usize, x: usize, y: usize) -> f32 {
        self.data[(k * self.height + y) * self.stride + self.pad_left + x]
    }

    /// Writes `value` to dimension `k` of pixel (x, y) and all its padded copies.
    fn set(&mut self, k: usize, x: usize, y: usize, value: f32) {
        let base = (k * self.height + y) * self.stride;
        // Copies sit at pad_left + x + j·width for every j that lands inside the row.
        let first = (self.pad_left + x) % self.width;
        let mut s = first;
        while s < self.stride {
            self.data[base + s] = value;
            s += self.width;
        }
    }

    /// Swaps the values of pixels `a` and `b` (indices y·width + x), copies included.
    pub fn swap(&mut self, a: usize, b: usize) {
        let (ax, ay) = (a % self.width, a / self.width);
        let (bx, by) = (b % self.width, b / self.width);
        for k in 0..self.dim {
            let va = self.get(k, ax, ay);
            let vb = self.get(k, bx, by);
            self.set(k, ax, ay, vb);
            self.set(k, bx, by, va);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_strip_holds_the_wrapped_rows_and_takes_its_own_swaps() {
        let mask = Mask::white(6, 5, 2, 8).unwrap();
        let planes = Planes::new(&mask, 3, 4);
        // Rows 3, 4, 0 of the mask.
        let mut strip = planes.strip(3, 3);
        assert_eq!(strip.height(), 3);
        for (i, y) in [3, 4, 0].into_iter().enumerate() {
            for k in 0..2 {
                assert_eq!(strip.row(k, i), planes.row(k, y));
            }
        }
        // Local (5, row 2) is the mask's pixel 5 = (5, 0), local (1, row 0) its pixel
        // 19 = (1, 3); swaps keep the padded copies (x = 5 is also stored at 3 + 5 − 6).
        strip.swap(2 * 6 + 5, 1);
        assert_eq!(strip.get(0, 5, 2), mask.pixel(19)[0]);
        assert_eq!(strip.get(1, 1, 0), mask.pixel(5)[1]);
        assert_eq!(strip.row(0, 2)[3 + 5 - 6], mask.pixel(19)[0]);
    }

    #[test]
    fn padded_rows_hold_the_wrapped_pixels_before_and_after_swaps() {
        let mut mask = Mask::white(5, 3, 2, 4).unwrap();
        let mut planes = Planes::new(&mask, 7, 12);
        for (a, b) in [(0, 14), (4, 5), (7, 7), (2, 11)] {
            mask.swap_pixels(a, b);
            planes.swap(a, b);
        }
        for k in 0..2 {
            for y in 0..3 {
                let row = planes.row(k, y);
                for (s, &v) in row.iter().enumerate() {
                    let x = (s as i64 - 7).rem_euclid(5) as usize;
                    assert_eq!(v, mask.pixel(y * 5 + x)[k], "k={k} y={y} s={s}");
                }
            }
        }
    }
}
