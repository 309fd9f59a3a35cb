//! Steering value moves towards a balanced mask: less low-frequency power for the same work.
//!
//! The energy's image kernel reaches a few pixels, so it holds the large-scale balance of the
//! values (the low-frequency power) only weakly, and annealing relaxes it slowly
//! (docs/notes/value-moves.md, "Steered value moves"). A value move a ↔ b changes a's value by
//! δ = s_b − s_a and b's by −δ; with B the mask's values minus ½, low-pass filtered (a wrapped
//! Gaussian of σ = [`BALANCE_SIGMA`] pixels), the swap changes Σ B² by 2c (B_a − B_b)·δ to first
//! order (c the filter's centre weight). A steered value move draws several partners, each as
//! an unsteered one is drawn, and tries the one with the lowest (B_a − B_b)·δ; its ΔE is
//! evaluated exactly and judged by the same Metropolis test, so steering changes which swaps
//! are tried, never how one is judged.
//!
//! B changes slowly (each swap moves it by a filter's weight of a small δ), so it is a snapshot,
//! recomputed every [`REFRESH_PER_PIXEL`] attempts per pixel and read-only in between (the
//! parallel strips share it). `f32` is ample: it only orders candidates.

use crate::mask::energy::planes::Planes;

/// σ of the low-pass filter, in pixels: the width that leaves the least low-frequency power at
/// the same energy (docs/notes/value-moves.md, "Steered value moves").
pub(crate) const BALANCE_SIGMA: f32 = 2.0;

/// B is recomputed every this many attempts per pixel.
pub(crate) const REFRESH_PER_PIXEL: u64 = 1;

/// The low-pass field B of a mask, `dim` values per pixel.
#[derive(Clone, Debug)]
pub(crate) struct Balance {
    width: usize,
    height: usize,
    dim: usize,
    /// Normalised filter taps, offsets −r..=r.
    taps: Vec<f32>,
    /// B, one plane of `width × height` per dimension.
    data: Vec<f32>,
    /// The horizontal pass of one dimension.
    rows: Vec<f32>,
}

impl Balance {
    /// A zero field for a `width` × `height` mask of dimension `dim`.
    pub fn new(width: usize, height: usize, dim: usize) -> Self {
        let r = (3.0 * BALANCE_SIGMA).ceil() as i32;
        let taps: Vec<f32> = (-r..=r)
            .map(|i| (-((i * i) as f32) / (2.0 * BALANCE_SIGMA * BALANCE_SIGMA)).exp())
            .collect();
        let total: f32 = taps.iter().sum();
        Balance {
            width,
            height,
            dim,
            taps: taps.iter().map(|t| t / total).collect(),
            data: vec![0.0; width * height * dim],
            rows: vec![0.0; width * height],
        }
    }

    /// Recomputes B from the current values: each dimension minus ½, filtered along the rows,
    /// then along the columns, both wrapped (each pass one contiguous loop per tap, so it
    /// vectorises).
    pub fn refresh(&mut self, planes: &Planes) {
        self.refresh_rows(planes, false);
    }

    /// [`Balance::refresh`] with its rows shared among the threads of the current rayon pool
    /// (call it inside the annealer's pool): the same field, since every value is computed
    /// by the same sums in the same order.
    pub fn refresh_parallel(&mut self, planes: &Planes) {
        self.refresh_rows(planes, true);
    }

    fn refresh_rows(&mut self, planes: &Planes, parallel: bool) {
        use rayon::prelude::*;
        let (w, h) = (self.width, self.height);
        let n = w * h;
        let r = self.taps.len() / 2;
        let taps = &self.taps;
        for k in 0..self.dim {
            // One padded row buffer per thread, reused across its rows.
            let across = |padded: &mut Vec<f32>, (y, out): (usize, &mut [f32])| {
                padded.clear();
                padded.extend(
                    (0..w + 2 * r).map(|i| planes.get(k, (i + w * (r / w + 1) - r) % w, y) - 0.5),
                );
                out.fill(0.0);
                for (i, &t) in taps.iter().enumerate() {
                    for (o, &v) in out.iter_mut().zip(&padded[i..i + w]) {
                        *o += t * v;
                    }
                }
            };
            let buffer = || Vec::with_capacity(w + 2 * r);
            if parallel {
                let rows = self.rows.par_chunks_mut(w).enumerate();
                rows.for_each_init(buffer, across);
            } else {
                let mut padded = buffer();
                let rows = self.rows.chunks_mut(w).enumerate();
                rows.for_each(|row| across(&mut padded, row));
            }
            let rows = &self.rows;
            let down = |(y, out): (usize, &mut [f32])| {
                out.fill(0.0);
                for (i, &t) in taps.iter().enumerate() {
                    let yy = (y + i + h * (r / h + 1) - r) % h;
                    for (o, &v) in out.iter_mut().zip(&rows[yy * w..(yy + 1) * w]) {
                        *o += t * v;
                    }
                }
            };
            let plane = &mut self.data[k * n..(k + 1) * n];
            if parallel {
                plane.par_chunks_mut(w).enumerate().for_each(down);
            } else {
                plane.chunks_mut(w).enumerate().for_each(down);
            }
        }
    }

    /// (B_a − B_b)·(s_b − s_a) for pixels `a` and `b` (indices y·width + x) holding `sa` and
    /// `sb`: the swap's first-order change of Σ B², up to a positive factor.
    #[inline(always)]
    pub fn score<const D: usize>(&self, a: usize, b: usize, sa: &[f32; D], sb: &[f32; D]) -> f32 {
        Self::rate(&self.at(a), &self.at(b), sa, sb)
    }

    /// B at pixel `p`, one entry per dimension.
    #[inline(always)]
    pub fn at<const D: usize>(&self, p: usize) -> [f32; D] {
        let n = self.width * self.height;
        std::array::from_fn(|k| self.data[k * n + p])
    }

    /// [`Balance::score`] from B at both pixels (`ba`, `bb`, e.g. kept beside the values by a
    /// strip): the same arithmetic.
    #[inline(always)]
    pub fn rate<const D: usize>(ba: &[f32; D], bb: &[f32; D], sa: &[f32; D], sb: &[f32; D]) -> f32 {
        (0..D).map(|k| (ba[k] - bb[k]) * (sb[k] - sa[k])).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::sample_mask::Mask;
    use crate::rng::Rng;

    fn planes(mask: &Mask) -> Planes {
        Planes::new(mask, 8, 8)
    }

    #[test]
    fn the_field_is_the_wrapped_low_pass_of_the_values() {
        let mask = Mask::white(20, 12, 2, 3).unwrap();
        let mut b = Balance::new(20, 12, 2);
        b.refresh(&planes(&mask));
        // Direct 2-D sum of the separable filter at a few pixels, wrapped.
        let r = (b.taps.len() / 2) as i64;
        for &(x, y) in &[(0usize, 0usize), (19, 11), (7, 5)] {
            for k in 0..2 {
                let mut direct = 0.0f64;
                for (i, ti) in b.taps.iter().enumerate() {
                    for (j, tj) in b.taps.iter().enumerate() {
                        let xx = (x as i64 + j as i64 - r).rem_euclid(20) as usize;
                        let yy = (y as i64 + i as i64 - r).rem_euclid(12) as usize;
                        direct += (*ti as f64)
                            * (*tj as f64)
                            * (mask.pixel(yy * 20 + xx)[k] as f64 - 0.5);
                    }
                }
                let got = b.data[k * 240 + y * 20 + x] as f64;
                assert!(
                    (got - direct).abs() < 1e-5,
                    "({x}, {y}) dim {k}: {got} vs {direct}"
                );
            }
        }
        // A constant ½ mask is balanced: B = 0.
        let flat = Mask::new(20, 12, 2, vec![0.5; 20 * 12 * 2]).unwrap();
        b.refresh(&planes(&flat));
        assert!(b.data.iter().all(|&v| v.abs() < 1e-6));
    }

    #[test]
    fn the_score_predicts_the_change_of_the_low_frequency_content() {
        // Swaps of two near values (as value moves make): the sign of the score against the
        // exact change of Σ B² after the swap.
        let (w, h) = (32, 32);
        let base = Mask::white(w, h, 2, 8).unwrap().into_values();
        let total = |b: &Balance| {
            b.data
                .iter()
                .map(|v| (*v as f64) * (*v as f64))
                .sum::<f64>()
        };
        let mut rng = Rng::new(4);
        let (mut agree, mut count) = (0, 0);
        for _ in 0..300 {
            let (pa, pb) = (rng.index(w * h), rng.index(w * h));
            if pa == pb {
                continue;
            }
            let mut values = base.clone();
            for k in 0..2 {
                let near = values[pa * 2 + k] + 0.06 * (rng.next_f32() - 0.5);
                values[pb * 2 + k] = near.clamp(0.0, 0.999);
            }
            let mask = Mask::new(w, h, 2, values).unwrap();
            let mut before = Balance::new(w, h, 2);
            before.refresh(&planes(&mask));
            let sa: [f32; 2] = [mask.pixel(pa)[0], mask.pixel(pa)[1]];
            let sb: [f32; 2] = [mask.pixel(pb)[0], mask.pixel(pb)[1]];
            let score = before.score::<2>(pa, pb, &sa, &sb);
            let mut swapped = mask.clone();
            swapped.swap_pixels(pa, pb);
            let mut after = Balance::new(w, h, 2);
            after.refresh(&planes(&swapped));
            let change = total(&after) - total(&before);
            if change.abs() > 1e-9 {
                count += 1;
                agree += usize::from((score < 0.0) == (change < 0.0));
            }
        }
        // Measured 88% (the rest: pairs whose first-order term is small against the others);
        // chance would give half, a sign or index error far less.
        assert!(count > 250 && agree * 10 >= count * 8, "{agree} of {count}");
    }
}
