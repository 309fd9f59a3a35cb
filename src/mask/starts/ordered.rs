//! The ordered start: the stratified values sorted along a space-filling curve of the value
//! space, assigned to the pixels in void-and-cluster rank order.
//!
//! Void-and-cluster ranks the pixels so that every set of consecutive ranks is spread evenly
//! over the image (the classic 1-D blue-noise mask). Values sorted along a Hilbert curve (d = 2)
//! or a Morton curve (d ≥ 3) are close in value space when their positions in the order are
//! close, so pixels holding close values are far apart: the structure the energy rewards, before
//! any swap. At 64×64 (docs/notes/schedule.md, "Ordered start"): at d = 1 this start
//! alone lies below every annealed mask and greedy swaps barely move it; at d = 2 it is a better
//! start for annealing. The values are the stratified start's, so the histogram is the same.

use crate::error::{Error, Result};
use crate::mask::sample_mask::Mask;
use crate::mask::starts::{void_and_cluster, DEFAULT_VAC_SIGMA, MAX_VAC_PIXELS};

/// Bits per coordinate of the curve keys.
const KEY_BITS: u32 = 16;

/// The ordered start of a `width × height` mask of dimension `dim` from `seed`.
pub(crate) fn ordered(width: usize, height: usize, dim: usize, seed: u64) -> Result<Mask> {
    if width.saturating_mul(height) > MAX_VAC_PIXELS {
        return Err(Error::invalid(
            "init",
            "ordered",
            format!(
                "the ordered start needs void-and-cluster ranks, made for at most \
                 {MAX_VAC_PIXELS} pixels ({width}x{height} asked); use the stratified start"
            ),
        ));
    }
    let ranks = void_and_cluster(width, height, DEFAULT_VAC_SIGMA, seed)?;
    let values = Mask::stratified(width, height, dim, seed)?;
    let n = width * height;
    let mut pixels: Vec<usize> = (0..n).collect();
    pixels.sort_by(|&a, &b| {
        ranks.pixel(a)[0]
            .total_cmp(&ranks.pixel(b)[0])
            .then(a.cmp(&b))
    });
    let mut sorted: Vec<(u128, usize)> = (0..n).map(|i| (curve_key(values.pixel(i)), i)).collect();
    sorted.sort_unstable();
    let mut out = vec![0.0f32; n * dim];
    for (&p, &(_, i)) in pixels.iter().zip(&sorted) {
        out[p * dim..(p + 1) * dim].copy_from_slice(values.pixel(i));
    }
    Mask::new(width, height, dim, out)
}

/// The position of `v` along the value space's curve that orders the ordered start: the value
/// itself for d = 1, the Hilbert index for d = 2, the Morton (bit-interleaved) index for
/// d ≥ 3, each coordinate quantised to 16 bits.
pub fn curve_key(v: &[f32]) -> u128 {
    let side = 1u32 << KEY_BITS;
    let q = |x: f32| ((x as f64 * side as f64) as u32).min(side - 1);
    match v.len() {
        1 => q(v[0]) as u128,
        2 => hilbert(side, q(v[0]), q(v[1])) as u128,
        _ => {
            // At most 8 dimensions × 16 bits = 128 bits.
            let mut key = 0u128;
            for bit in (0..KEY_BITS).rev() {
                for &x in v {
                    key = (key << 1) | ((q(x) >> bit) & 1) as u128;
                }
            }
            key
        }
    }
}

/// The index of (x, y) along the Hilbert curve filling a `side × side` grid (side a power of 2).
fn hilbert(side: u32, mut x: u32, mut y: u32) -> u64 {
    let mut d = 0u64;
    let mut s = side / 2;
    while s > 0 {
        let rx = (x & s) > 0;
        let ry = (y & s) > 0;
        d += (s as u64) * (s as u64) * ((3 * rx as u64) ^ ry as u64);
        if !ry {
            if rx {
                x = side - 1 - x;
                y = side - 1 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        s /= 2;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hilbert_visits_every_cell_once_through_neighbours() {
        let side = 8u32;
        let mut cells = vec![(0u32, 0u32); 64];
        for x in 0..side {
            for y in 0..side {
                cells[hilbert(side, x, y) as usize] = (x, y);
            }
        }
        let mut seen = std::collections::HashSet::new();
        for w in cells.windows(2) {
            let (a, b) = (w[0], w[1]);
            assert_eq!(a.0.abs_diff(b.0) + a.1.abs_diff(b.1), 1, "{a:?} -> {b:?}");
            seen.insert(a);
        }
        seen.insert(cells[63]);
        assert_eq!(seen.len(), 64);
    }

    #[test]
    fn masks_too_large_for_void_and_cluster_are_rejected_by_name() {
        let e = ordered(600, 600, 2, 1).unwrap_err().to_string();
        assert!(e.contains("init") && e.contains("600x600"), "{e}");
    }

    #[test]
    fn ordered_start_keeps_the_stratified_values_and_beats_them_on_energy() {
        for dim in [1, 2, 3] {
            let o = ordered(32, 32, dim, 4).unwrap();
            let s = Mask::stratified(32, 32, dim, 4).unwrap();
            let sorted = |m: &Mask| {
                let mut v: Vec<Vec<u32>> = (0..m.pixel_count())
                    .map(|i| m.pixel(i).iter().map(|x| x.to_bits()).collect())
                    .collect();
                v.sort();
                v
            };
            assert_eq!(sorted(&o), sorted(&s), "d = {dim}: same values");
            // A random arrangement scores E_random; the ordered one must be clearly lower (the
            // spread between random arrangements is ~0.1% at this size, the gap ~3%).
            let p = crate::mask::EnergyParams::default();
            let eo = crate::mask::energy_fast(&o, &p).unwrap().value;
            let es = crate::mask::energy_fast(&s, &p).unwrap().value;
            assert!(eo < 0.99 * es, "d = {dim}: ordered {eo} vs shuffled {es}");
        }
    }
}
