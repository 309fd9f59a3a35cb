//! Ulichney's void-and-cluster method (1993) for d = 1: the baseline behind the most used public
//! blue-noise textures. Every pixel gets a distinct rank; the value is (rank + 0.5)/N.

use crate::error::{check_positive, Error, Result};
use crate::mask::sample_mask::{check_shape, unit_f32, Mask};
use crate::rng::Rng;

/// Default σ of void-and-cluster's Gaussian filter exp(−r²/(2σ²)), from Ulichney.
pub const DEFAULT_VAC_SIGMA: f64 = 1.5;

/// Largest mask void-and-cluster accepts: it is still O(N²) in its searches (one pass over the
/// N/64 block bests per rank; 512×512 takes seconds).
pub const MAX_VAC_PIXELS: usize = 512 * 512;

/// The filter's offsets and weights, truncated below 1e-6 and covering each torus offset once.
struct Filter {
    offsets: Vec<(i32, i32, f64)>,
}

impl Filter {
    fn new(width: usize, height: usize, sigma: f64) -> Self {
        let radius = (sigma * (2.0 * 1e6f64.ln()).sqrt()).ceil() as usize;
        let axis = |n: usize| -> (i32, i32) {
            if 2 * radius + 1 >= n {
                (-(((n - 1) / 2) as i32), (n / 2) as i32)
            } else {
                (-(radius as i32), radius as i32)
            }
        };
        let ((x0, x1), (y0, y1)) = (axis(width), axis(height));
        let mut offsets = Vec::new();
        for dy in y0..=y1 {
            for dx in x0..=x1 {
                let r2 = (dx * dx + dy * dy) as f64;
                let k = (-r2 / (2.0 * sigma * sigma)).exp();
                if k >= 1e-6 {
                    offsets.push((dx, dy, k));
                }
            }
        }
        Filter { offsets }
    }
}

/// Pixels per block of the search structure: each block keeps its best one and best zero, so
/// a search scans N/BLOCK block bests and a toggle rescans only the blocks it touched. Same
/// masks as a full scan per step (tested), and several times faster from 128×128 on
/// (docs/notes/annealer.md, "Figures from code comments").
const BLOCK: usize = 64;

/// The binary pattern and its filtered "energy" field.
#[derive(Clone)]
struct Pattern {
    width: usize,
    height: usize,
    ones: Vec<bool>,
    field: Vec<f64>,
    /// Per block: the one with the largest field (first on ties), if any.
    best_one: Vec<Option<usize>>,
    /// Per block: the zero with the smallest field (first on ties), if any.
    best_zero: Vec<Option<usize>>,
    /// Blocks touched by the last toggle (scratch).
    touched: Vec<usize>,
}

impl Pattern {
    fn new(width: usize, height: usize) -> Self {
        let n = width * height;
        let blocks = n.div_ceil(BLOCK);
        let mut p = Pattern {
            width,
            height,
            ones: vec![false; n],
            field: vec![0.0; n],
            best_one: vec![None; blocks],
            best_zero: vec![None; blocks],
            touched: Vec::new(),
        };
        for b in 0..blocks {
            p.refresh(b);
        }
        p
    }

    fn toggle(&mut self, p: usize, filter: &Filter) {
        let sign = if self.ones[p] { -1.0 } else { 1.0 };
        self.ones[p] = !self.ones[p];
        let (px, py) = ((p % self.width) as i64, (p / self.width) as i64);
        self.touched.clear();
        self.touched.push(p / BLOCK);
        for &(dx, dy, k) in &filter.offsets {
            let x = (px + dx as i64).rem_euclid(self.width as i64) as usize;
            let y = (py + dy as i64).rem_euclid(self.height as i64) as usize;
            let i = y * self.width + x;
            self.field[i] += sign * k;
            if self.touched.last() != Some(&(i / BLOCK)) {
                self.touched.push(i / BLOCK);
            }
        }
        let mut touched = std::mem::take(&mut self.touched);
        touched.sort_unstable();
        touched.dedup();
        for &b in &touched {
            self.refresh(b);
        }
        self.touched = touched;
    }

    /// Recomputes block `b`'s best one and best zero.
    fn refresh(&mut self, b: usize) {
        let range = b * BLOCK..((b + 1) * BLOCK).min(self.field.len());
        let (mut one, mut zero) = (None::<usize>, None::<usize>);
        for i in range {
            let f = self.field[i];
            if self.ones[i] {
                if one.is_none_or(|j| f > self.field[j]) {
                    one = Some(i);
                }
            } else if zero.is_none_or(|j| f < self.field[j]) {
                zero = Some(i);
            }
        }
        self.best_one[b] = one;
        self.best_zero[b] = zero;
    }

    /// The one with the largest field (first on ties).
    fn tightest_cluster(&self) -> usize {
        best(&self.field, &self.best_one, |a, b| a > b)
    }

    /// The zero with the smallest field (first on ties).
    fn largest_void(&self) -> usize {
        best(&self.field, &self.best_zero, |a, b| a < b)
    }
}

/// The first of the blocks' candidates that no later one beats: blocks are in pixel order and
/// each holds its first best, so this is the first best pixel overall (the result of one scan
/// over all pixels).
fn best(field: &[f64], candidates: &[Option<usize>], better: impl Fn(f64, f64) -> bool) -> usize {
    let mut found: Option<usize> = None;
    for &i in candidates.iter().flatten() {
        if found.is_none_or(|j| better(field[i], field[j])) {
            found = Some(i);
        }
    }
    // Callers only ask when at least one pixel of the wanted kind exists.
    found.unwrap_or(0)
}

/// A d = 1 void-and-cluster mask of `width × height` with filter σ = `sigma`, its initial
/// random pattern (10% of the pixels) drawn from `seed`.
pub fn void_and_cluster(width: usize, height: usize, sigma: f64, seed: u64) -> Result<Mask> {
    check_shape(width, height, 1)?;
    check_positive("sigma", sigma)?;
    if sigma > 1e3 {
        return Err(Error::invalid("sigma", sigma, "must be at most 1000"));
    }
    let n = width * height;
    if n > MAX_VAC_PIXELS {
        return Err(Error::invalid(
            "width x height",
            format!("{width}x{height}"),
            format!("void-and-cluster is O(N^2) in its searches; at most {MAX_VAC_PIXELS} pixels"),
        ));
    }
    let filter = Filter::new(width, height, sigma);
    let mut pattern = Pattern::new(width, height);
    let mut order: Vec<usize> = (0..n).collect();
    Rng::new(seed).shuffle(&mut order);
    let initial = (n / 10).max(1);
    for &p in &order[..initial] {
        pattern.toggle(p, &filter);
    }
    // Relax: move the tightest cluster into the largest void until they coincide.
    for _ in 0..n {
        let c = pattern.tightest_cluster();
        pattern.toggle(c, &filter);
        let v = pattern.largest_void();
        pattern.toggle(v, &filter);
        if v == c {
            break;
        }
    }
    let mut rank = vec![0usize; n];
    // Phase 1: remove the tightest clusters of the initial pattern, ranks counting down.
    let mut shrinking = pattern.clone();
    for r in (0..initial).rev() {
        let c = shrinking.tightest_cluster();
        shrinking.toggle(c, &filter);
        rank[c] = r;
    }
    // Phases 2 and 3: fill the largest voids, ranks counting up. (Ulichney's phase 3 picks
    // the tightest cluster of zeros; with one filter the zeros' field is the total minus the
    // ones' field, so that is the same pixel as the largest void.)
    for r in initial..n {
        let v = pattern.largest_void();
        pattern.toggle(v, &filter);
        rank[v] = r;
    }
    let values = rank
        .iter()
        .map(|&r| unit_f32((r as f64 + 0.5) / n as f64))
        .collect();
    Mask::new(width, height, 1, values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_search_finds_what_a_full_scan_finds() {
        let (w, h) = (37, 23);
        let filter = Filter::new(w, h, DEFAULT_VAC_SIGMA);
        let mut p = Pattern::new(w, h);
        let mut rng = Rng::new(4);
        let scan = |p: &Pattern, want: bool, better: &dyn Fn(f64, f64) -> bool| {
            let mut found: Option<usize> = None;
            for i in 0..p.field.len() {
                if p.ones[i] == want && found.is_none_or(|j| better(p.field[i], p.field[j])) {
                    found = Some(i);
                }
            }
            found
        };
        for step in 0..600 {
            p.toggle(rng.index(w * h), &filter);
            if let Some(c) = scan(&p, true, &|a, b| a > b) {
                assert_eq!(p.tightest_cluster(), c, "step {step}");
            }
            if let Some(v) = scan(&p, false, &|a, b| a < b) {
                assert_eq!(p.largest_void(), v, "step {step}");
            }
        }
    }

    #[test]
    fn every_rank_appears_once_and_the_seed_decides() {
        let m = void_and_cluster(16, 12, DEFAULT_VAC_SIGMA, 3).unwrap();
        let mut ranks: Vec<usize> = m
            .values()
            .iter()
            .map(|&v| (v as f64 * 192.0) as usize)
            .collect();
        ranks.sort_unstable();
        assert_eq!(ranks, (0..192).collect::<Vec<_>>());
        assert_eq!(m, void_and_cluster(16, 12, DEFAULT_VAC_SIGMA, 3).unwrap());
        assert_ne!(m, void_and_cluster(16, 12, DEFAULT_VAC_SIGMA, 4).unwrap());
    }

    #[test]
    fn the_darkest_tenth_is_spread_out() {
        // The 10% lowest values of a void-and-cluster mask are a well-spaced point set: no two
        // of them are neighbours (for iid placement ~ 1 - (0.9)^8 = 57% of points would have one).
        let (w, h) = (32, 32);
        let m = void_and_cluster(w, h, DEFAULT_VAC_SIGMA, 1).unwrap();
        let dark: Vec<bool> = m.values().iter().map(|&v| v < 0.1).collect();
        for y in 0..h {
            for x in 0..w {
                if !dark[y * w + x] {
                    continue;
                }
                for (dx, dy) in [(1, 0), (0, 1), (1, 1), (w - 1, 1)] {
                    let q = ((y + dy) % h) * w + (x + dx) % w;
                    assert!(!dark[q], "neighbours at ({x},{y}) and +({dx},{dy})");
                }
            }
        }
    }

    #[test]
    fn bad_input_is_rejected_by_name() {
        assert!(void_and_cluster(8, 8, 0.0, 1)
            .unwrap_err()
            .to_string()
            .contains("sigma"));
        assert!(void_and_cluster(0, 8, 1.5, 1)
            .unwrap_err()
            .to_string()
            .contains("width"));
        assert!(void_and_cluster(1024, 1024, 1.5, 1).is_err());
    }
}
