//! The tiling of the torus: tiles per axis (coloured like a checkerboard, shifted every four
//! phases), the strips of the value moves, and the pool that runs their workers.

use crate::mask::anneal::tiling::strips::{run_strip, Strips, ValuePhaseInput};
use crate::mask::anneal::tiling::tiles::{run_tile, PhaseInput, TileOutcome};
use crate::mask::energy::delta::LocalTables;
use crate::mask::energy::kernel::ImageKernel;
use crate::rng::{derive_seed, Rng};

/// Stream of the tile-grid offsets.
const SHIFT_STREAM: u64 = 0x5_41F7;
/// The tiling of a torus side.
#[derive(Clone, Debug)]
struct Axis {
    size: usize,
    /// Tile boundaries before the shift: 0 = b₀ < b₁ < … < b_n = size.
    bounds: Vec<usize>,
}

impl Axis {
    /// An even number of tiles, each ≥ `min_side`, or `None` when fewer than 2 fit (or the
    /// reads around a tile would wrap onto the tile itself).
    fn new(size: usize, min_side: usize, target_side: usize, reach: usize) -> Option<Self> {
        let mut n = size / target_side.max(min_side);
        n -= n % 2;
        if n < 2 {
            n = size / min_side;
            n -= n % 2;
        }
        if n < 2 {
            return None;
        }
        let bounds: Vec<usize> = (0..=n).map(|i| i * size / n).collect();
        let widest = bounds.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(size);
        if widest + reach > size {
            return None;
        }
        Some(Axis { size, bounds })
    }

    fn count(&self) -> usize {
        self.bounds.len() - 1
    }
}

/// The tiling of the torus and the parallel workers.
#[derive(Clone, Debug)]
pub(crate) struct Tiling {
    x: Axis,
    y: Axis,
    /// Reads reach this far around a tile (kernel radius), plus the partner radius on the
    /// sides the union windows extend to.
    halo: usize,
    /// The strips of the value moves (`None` when the strips would be too thin or the kernel
    /// window wraps round the torus).
    strips: Option<Strips>,
    pool: std::sync::Arc<rayon::ThreadPool>,
}

impl Tiling {
    /// A tiling for `kernel`'s torus and partner radius `radius`, run on `pool`;
    /// `None` when the mask is too small to hold two independent tiles per axis.
    pub fn new(
        kernel: &ImageKernel,
        local: &LocalTables,
        radius: usize,
        pool: std::sync::Arc<rayon::ThreadPool>,
    ) -> Option<Self> {
        let reach = kernel
            .x
            .lo
            .unsigned_abs()
            .max(kernel.x.hi.unsigned_abs())
            .max(kernel.y.lo.unsigned_abs())
            .max(kernel.y.hi.unsigned_abs()) as usize;
        let r = radius as i32;
        // Every partner offset must have its union table (no wrap-around of the window).
        for oy in -r..=r {
            for ox in -r..=r {
                if (ox, oy) != (0, 0) && local.get(ox, oy).is_none() {
                    return None;
                }
            }
        }
        let x = Axis::new(kernel.width(), reach + 1, 16, reach)?;
        let y = Axis::new(kernel.height(), reach + 1, 16, reach)?;
        let strips = local
            .window()
            .and_then(|_| Strips::new(kernel.width(), kernel.height(), reach));
        Some(Tiling {
            x,
            y,
            halo: reach + radius,
            strips,
            pool,
        })
    }

    /// Runs `f` on the tiling's pool (for work that shares rows among its threads).
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        self.pool.install(f)
    }

    /// Whether value moves can run in parallel strips.
    pub fn has_strips(&self) -> bool {
        self.strips.is_some()
    }

    /// Runs one phase of value moves in strips on the pool (none when there are no strips); the
    /// outcomes are in strip order.
    pub fn run_value_phase<const D: usize, const TOR: bool>(
        &self,
        input: &ValuePhaseInput<'_>,
    ) -> Vec<TileOutcome> {
        use rayon::prelude::*;
        let Some(strips) = self.strips.as_ref() else {
            return Vec::new();
        };
        let (w, h) = (input.planes.width(), input.planes.height());
        let plan = strips.plan(input.phase, w, h, input.attempts);
        let margin = strips.margin;
        self.pool.install(|| {
            plan.par_iter()
                .enumerate()
                .map(|(i, &strip)| run_strip::<D, TOR>(input, strip, i as u64, margin))
                .collect()
        })
    }

    /// The tiles of `phase`'s colour as (x0, y0, width, height), x0/y0 already shifted.
    fn tiles(&self, phase: u64) -> Vec<(usize, usize, usize, usize)> {
        let colour = phase % 4;
        let (cx, cy) = ((colour % 2) as usize, (colour / 2) as usize);
        let (sx, sy) = self.shift(phase / 4);
        let mut out = Vec::new();
        for ty in (cy..self.y.count()).step_by(2) {
            for tx in (cx..self.x.count()).step_by(2) {
                let (x0, x1) = (self.x.bounds[tx], self.x.bounds[tx + 1]);
                let (y0, y1) = (self.y.bounds[ty], self.y.bounds[ty + 1]);
                out.push((
                    (x0 + sx) % self.x.size,
                    (y0 + sy) % self.y.size,
                    x1 - x0,
                    y1 - y0,
                ));
            }
        }
        out
    }

    fn shift(&self, epoch: u64) -> (usize, usize) {
        let mut rng = Rng::new(derive_seed(epoch, SHIFT_STREAM));
        (rng.index(self.x.size), rng.index(self.y.size))
    }

    /// Runs one phase on the pool; the outcomes are in tile order.
    pub fn run_phase<const D: usize, const TOR: bool>(
        &self,
        input: &PhaseInput<'_>,
    ) -> Vec<TileOutcome> {
        use rayon::prelude::*;
        let tiles = self.tiles(input.phase);
        let halo = self.halo;
        self.pool.install(|| {
            tiles
                .par_iter()
                .enumerate()
                .map(|(i, &tile)| run_tile::<D, TOR>(input, tile, i as u64, halo))
                .collect()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::anneal::steering::Balance;
    use crate::mask::anneal::tiling::strips::Region;
    use crate::mask::anneal::value_moves::ValueIndex;
    use crate::mask::energy::params::EnergyParams;
    use crate::mask::energy::planes::Planes;
    use crate::mask::energy::total::{planes_energy, planes_padding};
    use crate::mask::sample_mask::Mask;
    use std::sync::Arc;

    #[test]
    fn strip_value_moves_stay_in_inner_rows_and_sum_to_the_energy_change() {
        // Unsteered (1 candidate) and steered (3) moves, on 2 strips of 24 rows, and on a mask
        // of more than 256² pixels: blocks, 2 row bands × 4 column bands.
        for candidates in [1, 3] {
            strip_value_moves_of(candidates, 64, 48, 2, 4000);
            strip_value_moves_of(candidates, 1024, 80, 8, 4000);
        }
    }

    #[test]
    fn pipelined_block_moves_sum_to_the_energy_change_when_swaps_reach_the_pixels_ahead() {
        // 32 blocks of 8 inner rows and 252 inner columns, 6000 attempts each: a swap now and then
        // moves the value of a pixel drawn for the next attempts, whose partners are then
        // drawn again.
        strip_value_moves_of(3, 4096, 24, 32, 192_000);
    }

    #[test]
    fn masks_above_256_squared_get_blocks_of_128_by_256_pixels() {
        let shape = |w, h, reach| {
            Strips::new(w, h, reach).map(|s| {
                let plan = s.plan(0, w, h, 0);
                (plan.len(), plan[0].full_width)
            })
        };
        // Up to 256² full-width strips, one per 128 rows, at least 2.
        assert_eq!(shape(128, 128, 4), Some((2, true)));
        assert_eq!(shape(256, 256, 4), Some((2, true)));
        assert_eq!(shape(1024, 64, 4), Some((2, true)));
        // Larger masks: bands of 128 rows and 256 columns, each at least 4 reaches.
        assert_eq!(shape(512, 512, 4), Some((4 * 2, false)));
        assert_eq!(shape(1024, 1024, 4), Some((8 * 4, false)));
        assert_eq!(shape(2048, 2048, 4), Some((16 * 8, false)));
        assert_eq!(shape(1024, 1024, 64), Some((4 * 4, false)));
        // Too narrow for two column bands: full-width strips of 128 rows.
        assert_eq!(shape(300, 4096, 4), Some((32, true)));
        // A band thinner than 2 reaches gets no strips at all.
        assert_eq!(shape(64, 16, 5), None);
        for (w, h) in [
            (64, 48),
            (1024, 1024),
            (2048, 2048),
            (4096, 100),
            (300, 4096),
        ] {
            let strips = Strips::new(w, h, 4).unwrap();
            let plan = strips.plan(3, w, h, 1_000_003);
            // The attempts add up; every region covers its band and the gap before it, and
            // the regions' inner pixels tile the torus once each, gaps apart.
            assert_eq!(plan.iter().map(|r| r.attempts).sum::<u64>(), 1_000_003);
            let mut covered = vec![0u8; w * h];
            for r in &plan {
                let columns = if r.full_width { 0..w } else { 4..r.cols - 4 };
                for ly in 4..r.rows - 4 {
                    for x in columns.clone() {
                        covered[((r.y0 + ly) % h) * w + (r.x0 + x) % w] += 1;
                    }
                }
            }
            assert!(
                covered.iter().all(|&c| c <= 1),
                "{w}x{h}: overlapping inner pixels"
            );
            // Uncovered: each row band's gap of 4 full rows, and in the other rows each column
            // band's gap of 4 columns.
            let uncovered = covered.iter().filter(|&&c| c == 0).count();
            let distinct = |f: fn(&Region) -> usize| {
                let set: std::collections::HashSet<usize> = plan.iter().map(f).collect();
                set.len()
            };
            let row_bands = distinct(|r| r.y0);
            let column_bands = if plan[0].full_width {
                0
            } else {
                distinct(|r| r.x0)
            };
            let gaps = row_bands * 4 * w + (h - row_bands * 4) * column_bands * 4;
            assert_eq!(uncovered, gaps, "{w}x{h}");
        }
    }

    fn strip_value_moves_of(
        candidates: usize,
        w: usize,
        h: usize,
        strip_count: usize,
        attempts: u64,
    ) {
        let params = EnergyParams::default();
        let mask = Mask::white(w, h, 2, 4).unwrap();
        let kernel = ImageKernel::with_margin(w, h, params.sigma_image, 1e-2, 3).unwrap();
        let local = LocalTables::new(&kernel, 3);
        let (left, right) = planes_padding(&kernel, 3);
        let mut planes = Planes::new(&mask, left, right);
        let values = ValueIndex::new(&mask, 64.0, false);
        let tiling = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            Tiling::new(&kernel, &local, 3, Arc::new(pool)).unwrap()
        };
        let (two, one) = (tiling(2), tiling(1));
        assert!(two.has_strips());
        let e0 = planes_energy(&planes, &kernel, &params, 2);
        let mut balance = Balance::new(w, h, 2);
        balance.refresh(&planes);
        let input = ValuePhaseInput {
            planes: &planes,
            kernel: &kernel,
            local: &local,
            values: &values,
            inv_s2: 1.0,
            temperature: 0.0,
            seed: 3,
            phase: 7,
            attempts,
            steering: (candidates > 1).then_some((candidates, &balance)),
        };
        let outcomes = two.run_value_phase::<2, false>(&input);
        // The same swaps on one thread.
        let again = one.run_value_phase::<2, false>(&input);
        let swaps = |o: &[TileOutcome]| o.iter().map(|t| t.swaps.clone()).collect::<Vec<_>>();
        assert_eq!(swaps(&outcomes), swaps(&again));
        let strips = two.strips.as_ref().unwrap();
        let plan = strips.plan(7, w, h, attempts);
        assert_eq!(outcomes.len(), strip_count);
        assert_eq!(outcomes.iter().map(|o| o.attempts).sum::<u64>(), attempts);
        let margin = strips.margin;
        let (mut delta, mut count) = (0.0, 0);
        for (outcome, r) in outcomes.iter().zip(&plan) {
            for &(a, b) in &outcome.swaps {
                for p in [a, b] {
                    let row = (p / w + h - r.y0) % h;
                    assert!((margin..r.rows - margin).contains(&row), "{p} in {r:?}");
                    let column = (p % w + w - r.x0) % w;
                    if !r.full_width {
                        assert!((margin..r.cols - margin).contains(&column), "{p} in {r:?}");
                    }
                }
                planes.swap(a, b);
            }
            delta += outcome.delta;
            count += outcome.swaps.len();
        }
        // Greedy from white noise: many swaps, each lowering the energy; their ΔE's add up to
        // the change of a full evaluation (f64 sums of the same f32 terms).
        assert!(count > 500, "{candidates} candidates: {count} swaps");
        let e1 = planes_energy(&planes, &kernel, &params, 2);
        assert!(delta < 0.0);
        assert!(
            (e1 - e0 - delta).abs() <= 1e-9 * e0,
            "{e0} → {e1}, Σ ΔE {delta}"
        );
    }
}
