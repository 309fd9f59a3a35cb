//! The [`Mask`] type: W×H pixels, each holding a d-dimensional sample value in [0,1)^d.

use crate::error::{Error, Result};
use crate::rng::Rng;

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

/// How a starting mask is drawn from a seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Init {
    /// Independent uniform values: the paper's starting point.
    White,
    /// A stratified point set, randomly assigned to pixels: every 1-D marginal is exactly
    /// uniform (N strata, one value each), so annealing (which only permutes values) ends with
    /// a perfectly uniform histogram. This is the default for that reason.
    #[default]
    Stratified,
    /// The stratified values sorted along a space-filling curve of the value space and
    /// assigned in void-and-cluster rank order (see `mask::ordered`): blue before any swap.
    /// Void-and-cluster's searches are O(N²), so at most `MAX_VAC_PIXELS` pixels.
    Ordered,
}

impl std::fmt::Display for Init {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Init::White => "white",
            Init::Stratified => "stratified",
            Init::Ordered => "ordered",
        })
    }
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

    /// A starting mask drawn from `seed` as `init` says.
    pub fn from_init(
        init: Init,
        width: usize,
        height: usize,
        dim: usize,
        seed: u64,
    ) -> Result<Self> {
        match init {
            Init::White => Self::white(width, height, dim, seed),
            Init::Stratified => Self::stratified(width, height, dim, seed),
            Init::Ordered => crate::mask::ordered::ordered(width, height, dim, seed),
        }
    }

    /// Independent uniform values (white noise).
    pub fn white(width: usize, height: usize, dim: usize, seed: u64) -> Result<Self> {
        check_shape(width, height, dim)?;
        let mut rng = Rng::new(seed);
        let values = (0..width * height * dim).map(|_| rng.next_f32()).collect();
        Ok(Mask {
            width,
            height,
            dim,
            values,
        })
    }

    /// A stratified point set shuffled over the pixels.
    ///
    /// d = 1: the exact ranks (i + 0.5)/N. d ≥ 2: dimensions are taken in pairs, each pair a
    /// multi-jittered set (Chiu, Shirley & Wang 1994; centred, so each axis holds the exact
    /// ranks (i + 0.5)/N and the pair is also stratified on an a×b grid, a·b = N); an odd last
    /// dimension holds shuffled exact ranks. Each pair uses its own random shuffles.
    pub fn stratified(width: usize, height: usize, dim: usize, seed: u64) -> Result<Self> {
        check_shape(width, height, dim)?;
        let n = width * height;
        let mut rng = Rng::new(seed);
        let mut values = vec![0.0f32; n * dim];
        let mut k = 0;
        while k < dim {
            if k + 1 < dim {
                let (xs, ys) = multi_jittered(n, &mut rng);
                for i in 0..n {
                    values[i * dim + k] = xs[i];
                    values[i * dim + k + 1] = ys[i];
                }
                k += 2;
            } else {
                let mut ranks: Vec<f32> = (0..n)
                    .map(|i| unit_f32((i as f64 + 0.5) / n as f64))
                    .collect();
                rng.shuffle(&mut ranks);
                for i in 0..n {
                    values[i * dim + k] = ranks[i];
                }
                k += 1;
            }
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

/// The grid a × b (a ≤ b, a · b = n, a the largest divisor of n up to √n) of a stratified pair
/// of dimensions: the masks' multi-jittered pairs and the render patterns' pairs share it.
pub fn grid_shape(n: usize) -> (usize, usize) {
    let mut a = (n as f64).sqrt() as usize;
    while a > 1 && !n.is_multiple_of(a) {
        a -= 1;
    }
    let a = a.max(1);
    (a, n / a)
}

/// A centred multi-jittered set of `n` points, with the grid a×b chosen as close to square as
/// `n`'s divisors allow. Returns the x and y coordinates, already shuffled over the indices.
fn multi_jittered(n: usize, rng: &mut Rng) -> (Vec<f32>, Vec<f32>) {
    // a columns, b rows, a * b = n, a the largest divisor ≤ sqrt(n).
    let (a, b) = grid_shape(n);
    let mut x = vec![0usize; n];
    let mut y = vec![0usize; n];
    // Canonical arrangement on integer ranks: point (i, j) has x-rank i*b + j, y-rank j*a + i.
    for j in 0..b {
        for i in 0..a {
            x[j * a + i] = i * b + j;
            y[j * a + i] = j * a + i;
        }
    }
    // Shuffle the fine x offsets within each column and the fine y offsets within each row
    // (Kensler's formulation): keeps both the N-strata and the a×b cells.
    for j in 0..b {
        for i in 0..a {
            let k = j + rng.index(b - j);
            let (p, q) = (j * a + i, k * a + i);
            // swap the within-column part (j) of the x-rank between rows j and k
            let (xp, xq) = (x[p], x[q]);
            x[p] = (xp / b) * b + (xq % b);
            x[q] = (xq / b) * b + (xp % b);
        }
    }
    for i in 0..a {
        for j in 0..b {
            let k = i + rng.index(a - i);
            let (p, q) = (j * a + i, j * a + k);
            let (yp, yq) = (y[p], y[q]);
            y[p] = (yp / a) * a + (yq % a);
            y[q] = (yq / a) * a + (yp % a);
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    rng.shuffle(&mut order);
    let to_unit = |r: usize| unit_f32((r as f64 + 0.5) / n as f64);
    let xs = order.iter().map(|&o| to_unit(x[o])).collect();
    let ys = order.iter().map(|&o| to_unit(y[o])).collect();
    (xs, ys)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted_ranks(mask: &Mask, k: usize) -> Vec<usize> {
        let n = mask.pixel_count();
        let mut r: Vec<usize> = mask
            .channel(k)
            .iter()
            .map(|&v| (v as f64 * n as f64).floor() as usize)
            .collect();
        r.sort_unstable();
        r
    }

    #[test]
    fn stratified_marginals_hold_every_rank_once() {
        for &(w, h, d) in &[(8, 8, 1), (5, 3, 2), (16, 12, 3), (7, 1, 4), (1, 1, 2)] {
            let m = Mask::stratified(w, h, d, 42).unwrap();
            let expected: Vec<usize> = (0..w * h).collect();
            for k in 0..d {
                assert_eq!(sorted_ranks(&m, k), expected, "{w}x{h} d={d} dim {k}");
            }
        }
    }

    #[test]
    fn stratified_pairs_fill_every_grid_cell() {
        // 12 = 3 x 4: each of the 3x4 cells of [0,1)^2 holds exactly one point.
        let m = Mask::stratified(4, 3, 2, 9).unwrap();
        let mut cells = vec![0; 12];
        for i in 0..12 {
            let p = m.pixel(i);
            let cx = (p[0] * 3.0) as usize;
            let cy = (p[1] * 4.0) as usize;
            cells[cy * 3 + cx] += 1;
        }
        assert!(cells.iter().all(|&c| c == 1), "{cells:?}");
    }

    #[test]
    fn swap_keeps_the_values_and_the_seed_decides_the_mask() {
        let mut m = Mask::white(6, 5, 3, 1).unwrap();
        let before = m.clone();
        m.swap_pixels(2, 17);
        assert_eq!(m.pixel(2), before.pixel(17));
        assert_eq!(m.pixel(17), before.pixel(2));
        let mut a: Vec<f32> = m.values().to_vec();
        let mut b: Vec<f32> = before.values().to_vec();
        a.sort_by(f32::total_cmp);
        b.sort_by(f32::total_cmp);
        assert_eq!(a, b);
        assert_eq!(Mask::white(6, 5, 3, 1).unwrap(), before);
        assert_ne!(Mask::white(6, 5, 3, 2).unwrap(), before);
    }

    #[test]
    fn bad_shapes_and_values_are_rejected_by_name() {
        let e = Mask::white(0, 4, 1, 0).unwrap_err().to_string();
        assert!(e.contains("width = 0"), "{e}");
        let e = Mask::white(4, 4, 9, 0).unwrap_err().to_string();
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
