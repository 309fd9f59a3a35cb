//! Checking imported values and the integer quantisation used by PNG.
//!
//! **Quantisation.** A value v ∈ [0, 1) is stored in b bits as the code
//! `c = min(⌊v · 2^b⌋, 2^b − 1)` and read back as the centre of that code's interval,
//! `(c + 0.5) / 2^b`. The nearest centre to v is the centre of the interval holding v, so this
//! is round-to-nearest and the error is at most ½ LSB = 2^−(b+1). It matches the reference
//! 16-bit PNGs' convention ("map a 16-bit value v to (v + 0.5) / 65536").
//!
//! 8 bits hold 256 codes, so a mask with more than 256 pixels (anything beyond 16×16) cannot
//! keep every pixel's rank distinct in 8 bits: ties appear and the exact ordering that
//! thresholding relies on is lost. 16 bits keep distinct ranks up to 256×256 pixels; use .npy
//! or EXR (exact float32) beyond that.

use crate::mask::{unit_f32, Mask};

/// The b-bit code of a value in [0, 1) (values outside are clamped into range).
#[inline]
pub fn quantise(v: f32, bits: u32) -> u16 {
    let levels = (1u32 << bits) as f64;
    let code = (v as f64 * levels).floor();
    code.clamp(0.0, levels - 1.0) as u16
}

/// The value a b-bit code stands for: the centre of its interval, `(code + 0.5) / 2^b`.
#[inline]
pub fn dequantise(code: u16, bits: u32) -> f32 {
    // Exact in f32: code + 0.5 needs at most 17 significant bits.
    ((code as f64 + 0.5) / (1u32 << bits) as f64) as f32
}

/// Builds a mask from imported values (row-major, d interleaved), checking each is a finite
/// number in [0, 1]. Values of exactly 1.0 (allowed in [0,1] files) become the largest f32
/// below 1 ([`crate::mask::BELOW_ONE`]); −0.0 becomes 0. The error names the first bad value
/// and where it is.
pub(crate) fn to_mask(w: usize, h: usize, d: usize, values: &[f64]) -> Result<Mask, String> {
    let mut out = Vec::with_capacity(values.len());
    for (i, &v) in values.iter().enumerate() {
        if !(0.0..=1.0).contains(&v) {
            let (pixel, k) = (i / d, i % d);
            let what = if v.is_nan() {
                "NaN".to_string()
            } else {
                format!("value {v}")
            };
            return Err(format!(
                "{what} at pixel (x {}, y {}) dimension {k} is not a number in [0, 1]",
                pixel % w,
                pixel / w
            ));
        }
        let f = unit_f32(v);
        out.push(if f == 0.0 { 0.0 } else { f }); // −0.0 → 0.0
    }
    Mask::new(w, h, d, out).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::BELOW_ONE;

    #[test]
    fn quantisation_is_round_to_nearest_centre() {
        for bits in [8, 16] {
            let lsb = 1.0 / (1u32 << bits) as f64;
            for i in 0..10_000 {
                let v = unit_f32(i as f64 / 10_000.0);
                let back = dequantise(quantise(v, bits), bits) as f64;
                assert!(
                    (back - v as f64).abs() <= 0.5 * lsb,
                    "{bits} bits: {v} -> {back}"
                );
            }
            assert_eq!(quantise(BELOW_ONE, bits) as u32, (1 << bits) - 1);
            assert_eq!(quantise(0.0, bits), 0);
            assert_eq!(dequantise(0, bits) as f64, 0.5 * lsb);
        }
    }

    #[test]
    fn imported_values_are_checked_and_one_maps_below_one() {
        let m = to_mask(2, 1, 1, &[1.0, -0.0]).unwrap();
        assert_eq!(m.values()[0], BELOW_ONE);
        assert!(m.values()[1] == 0.0 && m.values()[1].is_sign_positive());
        let e = to_mask(2, 2, 1, &[0.0, 0.5, 0.1, f64::NAN]).unwrap_err();
        assert!(e.contains("NaN") && e.contains("x 1, y 1"), "{e}");
        let e = to_mask(1, 1, 2, &[0.5, 1.5]).unwrap_err();
        assert!(e.contains("1.5") && e.contains("dimension 1"), "{e}");
        assert!(to_mask(1, 1, 1, &[-1e-9]).is_err());
    }
}
