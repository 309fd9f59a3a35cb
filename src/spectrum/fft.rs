//! The 2D discrete Fourier transform behind every spectrum: rustfft plans made once per size,
//! buffers reused, and two real channels packed into one complex transform.

use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

/// Forward 2D DFT of a fixed size, `F(kx, ky) = Σ_{x,y} f(x, y) e^{−2πi (kx x / W + ky y / H)}`,
/// reduced to power |F|²/N in the DC-centred layout.
pub(crate) struct Fft2d {
    width: usize,
    height: usize,
    rows: Arc<dyn Fft<f64>>,
    columns: Arc<dyn Fft<f64>>,
    /// Row-major working buffer (W × H).
    buffer: Vec<Complex<f64>>,
    /// Transposed buffer (H × W): row `x` holds column `x`.
    transposed: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl Fft2d {
    /// Plans the row and column transforms for a `width × height` grid.
    pub(crate) fn new(planner: &mut FftPlanner<f64>, width: usize, height: usize) -> Self {
        let rows = planner.plan_fft_forward(width);
        let columns = planner.plan_fft_forward(height);
        let scratch_len = rows
            .get_inplace_scratch_len()
            .max(columns.get_inplace_scratch_len());
        let n = width * height;
        Fft2d {
            width,
            height,
            rows,
            columns,
            buffer: vec![Complex::default(); n],
            transposed: vec![Complex::default(); n],
            scratch: vec![Complex::default(); scratch_len],
        }
    }

    /// Transforms `re + i·im` (row-major, each `W × H` long) and leaves the result, transposed,
    /// in `self.transposed`: `transposed[kx * H + ky] = F(kx, ky)`.
    fn transform(&mut self, re: &[f64], im: Option<&[f64]>) {
        let (w, h) = (self.width, self.height);
        match im {
            Some(im) => {
                for ((c, &r), &i) in self.buffer.iter_mut().zip(re).zip(im) {
                    *c = Complex::new(r, i);
                }
            }
            None => {
                for (c, &r) in self.buffer.iter_mut().zip(re) {
                    *c = Complex::new(r, 0.0);
                }
            }
        }
        // rustfft transforms every consecutive chunk of its length in one call.
        self.rows
            .process_with_scratch(&mut self.buffer, &mut self.scratch);
        for y in 0..h {
            let row = &self.buffer[y * w..(y + 1) * w];
            for (x, &c) in row.iter().enumerate() {
                self.transposed[x * h + y] = c;
            }
        }
        self.columns
            .process_with_scratch(&mut self.transposed, &mut self.scratch);
    }

    /// |F|²/N of one real signal, written DC-centred (`out[oy * W + ox]` is frequency
    /// `(ox − ⌊W/2⌋, oy − ⌊H/2⌋)`, see [`super::PowerSpectrum`]).
    pub(crate) fn power_real(&mut self, signal: &[f64], out: &mut [f64]) {
        self.transform(signal, None);
        let (w, h) = (self.width, self.height);
        let scale = 1.0 / (w * h) as f64;
        for kx in 0..w {
            let ox = shift(kx, w);
            let column = &self.transposed[kx * h..(kx + 1) * h];
            for (ky, z) in column.iter().enumerate() {
                out[shift(ky, h) * w + ox] = z.norm_sqr() * scale;
            }
        }
    }

    /// |A|²/N and |B|²/N of two real signals `a`, `b`, DC-centred as in
    /// [`Fft2d::power_real`], from one complex transform of `z = a + i·b`:
    /// `A(k) = (Z(k) + conj Z(−k)) / 2`, `B(k) = (Z(k) − conj Z(−k)) / 2i`. Both signals should
    /// have similar magnitudes (the analyser scales each to unit variance), so that rounding in
    /// one does not leak into the other.
    pub(crate) fn power_pair(
        &mut self,
        a: &[f64],
        b: &[f64],
        out_a: &mut [f64],
        out_b: &mut [f64],
    ) {
        self.transform(a, Some(b));
        let (w, h) = (self.width, self.height);
        // |(z ± zc)/2|² / N
        let scale = 0.25 / (w * h) as f64;
        for kx in 0..w {
            let ox = shift(kx, w);
            let nx = negate(kx, w);
            let column = &self.transposed[kx * h..(kx + 1) * h];
            let mirror = &self.transposed[nx * h..(nx + 1) * h];
            for (ky, &z) in column.iter().enumerate() {
                let oy = shift(ky, h);
                let zc = mirror[negate(ky, h)].conj();
                // z + zc = 2A(k); z − zc = 2i·B(k), and |i·B| = |B|.
                out_a[oy * w + ox] = (z + zc).norm_sqr() * scale;
                out_b[oy * w + ox] = (z - zc).norm_sqr() * scale;
            }
        }
    }
}

/// The centred position of natural index `k` on an axis of length `n`: (k + ⌊n/2⌋) mod n,
/// without a division in the inner loop.
#[inline]
fn shift(k: usize, n: usize) -> usize {
    let s = k + n / 2;
    if s < n {
        s
    } else {
        s - n
    }
}

/// The index of frequency −k on an axis of length `n`: (n − k) mod n.
#[inline]
fn negate(k: usize, n: usize) -> usize {
    if k == 0 {
        0
    } else {
        n - k
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// The DFT straight from its definition, O(N²).
    fn naive_power(signal: &[f64], w: usize, h: usize) -> Vec<f64> {
        let mut out = vec![0.0; w * h];
        for ky in 0..h {
            for kx in 0..w {
                let mut acc = Complex::new(0.0, 0.0);
                for y in 0..h {
                    for x in 0..w {
                        let phase = -2.0
                            * std::f64::consts::PI
                            * ((kx * x) as f64 / w as f64 + (ky * y) as f64 / h as f64);
                        acc += Complex::from_polar(signal[y * w + x], phase);
                    }
                }
                // Same layout and scale as the fast path: centred, divided by N.
                let (ox, oy) = ((kx + w / 2) % w, (ky + h / 2) % h);
                out[oy * w + ox] = acc.norm_sqr() / (w * h) as f64;
            }
        }
        out
    }

    fn random(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = Rng::new(seed);
        (0..n).map(|_| rng.next_f64() - 0.5).collect()
    }

    /// Agreement to 1e-9 relative to the largest power: double-precision FFT rounding is
    /// O(ε log N) ≈ 1e-15 of the total, so 1e-9 leaves a wide margin while catching any wrong
    /// index, sign or conjugate.
    fn assert_close(fast: &[f64], naive: &[f64], what: &str) {
        let scale = naive.iter().cloned().fold(1e-300, f64::max);
        for (i, (f, n)) in fast.iter().zip(naive).enumerate() {
            assert!(
                (f - n).abs() <= 1e-9 * scale,
                "{what}: bin {i}: fft {f} naive {n}"
            );
        }
    }

    #[test]
    fn fft_matches_the_naive_dft_on_8x8() {
        let mut planner = FftPlanner::new();
        let mut fft = Fft2d::new(&mut planner, 8, 8);
        let signal = random(64, 7);
        let mut out = vec![0.0; 64];
        fft.power_real(&signal, &mut out);
        assert_close(&out, &naive_power(&signal, 8, 8), "8x8");
    }

    #[test]
    fn packed_pair_matches_two_naive_dfts_on_odd_and_non_square_sizes() {
        let mut planner = FftPlanner::new();
        for &(w, h) in &[(8, 8), (5, 3), (7, 4), (1, 9), (6, 1), (1, 1)] {
            let mut fft = Fft2d::new(&mut planner, w, h);
            let a = random(w * h, 11 + w as u64);
            let b = random(w * h, 97 + h as u64);
            let (mut pa, mut pb) = (vec![0.0; w * h], vec![0.0; w * h]);
            fft.power_pair(&a, &b, &mut pa, &mut pb);
            assert_close(&pa, &naive_power(&a, w, h), &format!("{w}x{h} a"));
            assert_close(&pb, &naive_power(&b, w, h), &format!("{w}x{h} b"));
            let mut single = vec![0.0; w * h];
            fft.power_real(&b, &mut single);
            assert_close(&single, &naive_power(&b, w, h), &format!("{w}x{h} single"));
        }
    }
}
