//! Deterministic parallel annealing in non-overlapping tiles.
//!
//! The torus is cut into an even number of tiles per axis (each at least R + 1 pixels, R the
//! kernel's radius), coloured like a 2×2 checkerboard. A *phase* works on the tiles of one
//! colour: each tile copies its pixels and a halo of R + r (+ SIMD padding) into a private
//! buffer and makes `area` swap attempts with both pixels inside the tile and its own random
//! stream, derived from (seed, phase, tile). Tiles of one colour are at least R + 1 pixels
//! apart, so no swap in one tile changes a term read by another: the tiles are independent,
//! and their results are applied in tile order. The outcome depends on the seed, never on the
//! number of threads or how they are scheduled. Every four phases the tile grid is shifted by
//! a random offset so that tile borders do not stay in place.
//!
//! Value moves (partners anywhere in the mask) run in *strips*: the torus is cut into a fixed
//! number of full-width horizontal bands (2 up to 256 rows, one per 128 rows beyond), shifted
//! by a random number of rows each phase. The last R rows of each band are a *gap*, read by the
//! bands on both sides and written by none; the other rows are the band's *inner* rows. A
//! strip is a band's rows with the gap above it (the previous band's last R rows): its worker
//! draws a uniformly in the inner rows and b among the holders of values near a's that lie in
//! those rows too (drawn from a value index of the inner rows' values only, sorted by cell at
//! the start of the phase), so every read stays inside the strip (at most R rows from an inner
//! row) and every write is in its inner rows, which are more than R rows from any other
//! strip's inner rows: the strips are independent. (One gap of R rows between the inner rows of
//! neighbouring bands is what independence needs; a margin of R at both ends of every band would
//! freeze twice as many rows.) Each works on a private copy of its rows and keeps its own record
//! of where each of its values is; only its own values move, and they stay in its inner rows, so
//! the set of its values is fixed for the phase and does not depend on the other strips'
//! progress. As for tiles, the outcome depends on the seed and the phase only.

use crate::mask::balance::Balance;
use crate::mask::delta::{delta_fused, wrap_offset, LocalTables};
use crate::mask::kernel::{ImageKernel, LANES};
use crate::mask::planes::{Planes, Rows};
use crate::mask::terms::TermBuffers;
use crate::mask::value_moves::{CellLists, ValueIndex};
use crate::rng::{derive_seed, Rng};

/// Stream of the tile-grid offsets.
const SHIFT_STREAM: u64 = 0x5_41F7;
/// Stream of the strip offsets of the value moves.
const STRIP_SHIFT_STREAM: u64 = 0x5_7819;
/// Stream of the strips' own draws.
const STRIP_STREAM: u64 = 0x5_7A1E;
/// A strip's worker draws up to this many times among the values of its inner rows before it
/// gives the attempt up (a draw fails when its cell holds none of them: at the default σ_i the
/// inner rows hold 44% (64 rows), 47% (128) or 48% (256) of the values, 24% at 512 (4 strips),
/// about 4–8 of the 16 values of a cell at the default 64 neighbours).
pub(crate) const PARTNER_TRIES: usize = 24;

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

/// The strips of the parallel value moves (see the module documentation).
#[derive(Clone, Debug)]
struct Strips {
    /// Band boundaries before the shift: 0 = b₀ < b₁ < … < b_n = height.
    bounds: Vec<usize>,
    /// Rows of a strip read but not written at each of its ends (the kernel's reach): the gap
    /// above its band and the band's own gap.
    margin: usize,
}

impl Strips {
    fn new(height: usize, reach: usize) -> Option<Self> {
        let count = (height / 128).clamp(2, 8);
        let bounds: Vec<usize> = (0..=count).map(|i| i * height / count).collect();
        // At least half of every band's rows are inner rows.
        let thinnest = bounds.windows(2).map(|w| w[1] - w[0]).min().unwrap_or(0);
        (thinnest >= 2 * reach.max(1)).then_some(Strips {
            bounds,
            margin: reach,
        })
    }

    /// The strips of `phase` as (first row, rows, attempts): a band with the gap above it, its
    /// inner rows `margin..rows − margin`; `attempts` split in proportion to the inner rows.
    fn plan(&self, phase: u64, height: usize, attempts: u64) -> Vec<(usize, usize, u64)> {
        let shift = Rng::new(derive_seed(phase, STRIP_SHIFT_STREAM)).index(height);
        let inner: Vec<u64> = self
            .bounds
            .windows(2)
            .map(|w| (w[1] - w[0] - self.margin) as u64)
            .collect();
        let total: u64 = inner.iter().sum();
        let mut before = 0u64;
        self.bounds
            .windows(2)
            .zip(&inner)
            .map(|(w, &rows)| {
                let share = |upto: u64| (attempts as u128 * upto as u128 / total as u128) as u64;
                let count = share(before + rows) - share(before);
                before += rows;
                let first = (w[0] + shift + height - self.margin) % height;
                (first, w[1] - w[0] + self.margin, count)
            })
            .collect()
    }
}

/// What one tile did in a phase.
#[derive(Debug, Default)]
pub(crate) struct TileOutcome {
    /// Sum of the accepted ΔE's.
    pub delta: f64,
    /// Accepted swaps (global pixel indices), in order.
    pub swaps: Vec<(usize, usize)>,
    /// Attempts made.
    pub attempts: u64,
}

/// A value-move phase's shared inputs.
pub(crate) struct ValuePhaseInput<'a> {
    pub planes: &'a Planes,
    pub kernel: &'a ImageKernel,
    pub local: &'a LocalTables,
    pub values: &'a ValueIndex,
    pub inv_s2: f32,
    pub temperature: f64,
    pub seed: u64,
    pub phase: u64,
    /// Value-move attempts of the phase, over all strips.
    pub attempts: u64,
    /// Partners drawn per attempt, and the low-pass field that rates them (steered moves;
    /// `None` draws one partner, see `mask::balance`).
    pub steering: Option<(usize, &'a Balance)>,
}

/// A phase's shared inputs.
pub(crate) struct PhaseInput<'a> {
    pub planes: &'a Planes,
    pub local: &'a LocalTables,
    pub radius: usize,
    pub inv_s2: f32,
    pub temperature: f64,
    pub seed: u64,
    pub phase: u64,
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
            .and_then(|_| Strips::new(kernel.height(), reach));
        Some(Tiling {
            x,
            y,
            halo: reach + radius,
            strips,
            pool,
        })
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
        let plan = strips.plan(input.phase, input.planes.height(), input.attempts);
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

/// A tile's private copy of its pixels and halo: `dim` planes of `rows × stride`, local
/// (column, row) (0, 0) at global (x0 − halo, y0 − halo), no wrapping inside.
struct TileBuffer {
    rows: usize,
    stride: usize,
    data: Vec<f32>,
}

impl Rows for TileBuffer {
    #[inline(always)]
    fn wrap_row(&self, cy: usize, dy: i32) -> usize {
        (cy as i32 + dy) as usize
    }

    #[inline(always)]
    fn row_at(&self, k: usize, y: usize) -> &[f32] {
        let start = (k * self.rows + y) * self.stride;
        &self.data[start..start + self.stride]
    }

    #[inline(always)]
    fn column(&self, cx: usize, dx: i32) -> usize {
        (cx as i32 + dx) as usize
    }
}

crate::mask::simd::with_simd! {
    /// One tile's attempts (see the module documentation).
    fn run_tile = run_tile_body(
        input: &PhaseInput<'_>,
        tile: (usize, usize, usize, usize),
        index: u64,
        halo: usize,
    ) -> TileOutcome
}

#[inline(always)]
fn run_tile_body<const D: usize, const TOR: bool>(
    input: &PhaseInput<'_>,
    (x0, y0, tw, th): (usize, usize, usize, usize),
    index: u64,
    halo: usize,
) -> TileOutcome {
    let planes = input.planes;
    let (w, h) = (planes.width(), planes.height());
    let rows = th + 2 * halo;
    let stride = tw + 2 * halo + LANES;
    let mut buf = TileBuffer {
        rows,
        stride,
        data: vec![0.0; D * rows * stride],
    };
    let gx = |lx: usize| (x0 + w * (halo / w + 1) + lx - halo) % w;
    let gy = |ly: usize| (y0 + h * (halo / h + 1) + ly - halo) % h;
    let columns: Vec<usize> = (0..stride).map(gx).collect();
    for k in 0..D {
        for ly in 0..rows {
            let y = gy(ly);
            let dst = &mut buf.data[(k * rows + ly) * stride..(k * rows + ly + 1) * stride];
            for (d, &x) in dst.iter_mut().zip(&columns) {
                *d = planes.get(k, x, y);
            }
        }
    }
    let mut rng = Rng::new(derive_seed(input.seed, (input.phase << 24) ^ index));
    let r = input.radius as i64;
    let side = 2 * input.radius + 1;
    let mut out = TileOutcome::default();
    let mut terms = TermBuffers::default();
    let attempts = (tw * th) as u64;
    for _ in 0..attempts {
        // a inside the tile; b = a + o inside the tile too (o redrawn until it is).
        let (ax, ay) = (rng.index(tw), rng.index(th));
        let (bx, by, ox, oy) = loop {
            let k = rng.index(side * side);
            let ox = (k % side) as i64 - r;
            let oy = (k / side) as i64 - r;
            let (bx, by) = (ax as i64 + ox, ay as i64 + oy);
            if (ox, oy) != (0, 0) && (0..tw as i64).contains(&bx) && (0..th as i64).contains(&by) {
                break (bx as usize, by as usize, ox as i32, oy as i32);
            }
        };
        let (la, lb) = ((ax + halo, ay + halo), (bx + halo, by + halo));
        let sa: [f32; D] = std::array::from_fn(|k| buf.row_at(k, la.1)[la.0]);
        let sb: [f32; D] = std::array::from_fn(|k| buf.row_at(k, lb.1)[lb.0]);
        // Invariant: Tiling::new checked that every offset within the radius has its table.
        let Some(table) = input.local.get(ox, oy) else {
            continue;
        };
        let d = delta_fused::<D, TOR, _>(&buf, table, la, &sa, &sb, input.inv_s2, &mut terms);
        if crate::mask::anneal::accepts(&mut rng, d, input.temperature) {
            for k in 0..D {
                let ia = (k * rows + la.1) * stride + la.0;
                let ib = (k * rows + lb.1) * stride + lb.0;
                buf.data.swap(ia, ib);
            }
            out.delta += d;
            let ga = gy(la.1) * w + gx(la.0);
            let gb = gy(lb.1) * w + gx(lb.0);
            out.swaps.push((ga, gb));
        }
    }
    out.attempts = attempts;
    out
}

crate::mask::simd::with_simd! {
    /// One strip's value moves (see the module documentation).
    fn run_strip = run_strip_body(
        input: &ValuePhaseInput<'_>,
        strip: (usize, usize, u64),
        index: u64,
        margin: usize,
    ) -> TileOutcome
}

#[inline(always)]
fn run_strip_body<const D: usize, const TOR: bool>(
    input: &ValuePhaseInput<'_>,
    (y0, rows, attempts): (usize, usize, u64),
    index: u64,
    margin: usize,
) -> TileOutcome {
    let (w, h) = (input.planes.width(), input.planes.height());
    let mut strip = input.planes.strip(y0, rows);
    let holders = input.values.holders();
    let seed = derive_seed(input.seed, STRIP_STREAM);
    let mut rng = Rng::new(derive_seed(seed, (input.phase << 24) ^ index));
    // Inner rows, in the strip's coordinates.
    let inner = margin..rows - margin;
    let global = |x: usize, ly: usize| ((y0 + ly) % h) * w + x;
    // The values of the inner rows, by cell: they stay in the inner rows through the phase
    // (both pixels of every swap are inner rows), so partners are drawn among them.
    let ids: Vec<u32> = inner
        .clone()
        .flat_map(|ly| (0..w).map(move |x| global(x, ly)))
        .map(|p| holders.value_at(p))
        .collect();
    // `slot_at`: the place in `own` of the value at each inner pixel (row after row from the
    // first inner row), kept through the swaps. Per place in `own`: where that value is (kept
    // through the swaps) and the value itself, so that a candidate partner is one read after
    // its draw.
    let (mut own, mut slot_at) = (CellLists::default(), Vec::new());
    input
        .values
        .subset(ids.iter().copied(), &mut own, Some(&mut slot_at));
    let inner_pixel = |x: usize, ly: usize| (ly - inner.start) * w + x;
    let mut at = vec![Place::default(); own.len()];
    let mut value = vec![[0.0f32; D]; own.len()];
    for (i, &j) in slot_at.iter().enumerate() {
        let (x, ly) = (i % w, inner.start + i / w);
        at[j as usize] = Place::new(global(x, ly), x, ly);
        value[j as usize] = std::array::from_fn(|k| strip.get(k, x, ly));
    }
    let mut out = TileOutcome::default();
    let mut terms = TermBuffers::default();
    let (candidates, balance) = match input.steering {
        Some((candidates, balance)) => (candidates.max(1), Some(balance)),
        None => (1, None),
    };
    for _ in 0..attempts {
        let (ax, ay) = (rng.index(w), inner.start + rng.index(inner.len()));
        let sa: [f32; D] = std::array::from_fn(|k| strip.get(k, ax, ay));
        let ga = global(ax, ay);
        // Up to `candidates` partners, each as one unsteered partner is drawn; the steered
        // move keeps the best rated.
        let (mut partner, mut best) = (None, f32::INFINITY);
        for _ in 0..candidates {
            let drawn =
                (0..PARTNER_TRIES).find_map(|_| input.values.draw_slot(&mut rng, &sa, &own));
            // An own value is in an inner row (both pixels of every swap are).
            let Some(j) = drawn.filter(|&j| at[j].xy() != (ax, ay)) else {
                continue;
            };
            let Some(balance) = balance else {
                partner = Some(j);
                break;
            };
            let score = balance.score::<D>(ga, at[j].pixel as usize, &sa, &value[j]);
            if partner.is_none() || score < best {
                (partner, best) = (Some(j), score);
            }
        }
        let Some(jb) = partner else {
            continue;
        };
        let (bx, by) = at[jb].xy();
        debug_assert!(inner.contains(&by));
        let sb = value[jb];
        // Both rows are inner rows of one band, which span less than half the torus: the row
        // offset needs no wrapping.
        let (ox, oy) = (wrap_offset(ax, bx, w), by as i32 - ay as i32);
        let d = if let Some(table) = input.local.get(ox, oy) {
            delta_fused::<D, TOR, _>(&strip, table, (ax, ay), &sa, &sb, input.inv_s2, &mut terms)
        } else if let (Some(window), 0.0) = (input.local.window(), input.kernel.weight(ox, oy)) {
            delta_fused::<D, TOR, _>(&strip, window, (ax, ay), &sa, &sb, input.inv_s2, &mut terms)
                + delta_fused::<D, TOR, _>(
                    &strip,
                    window,
                    (bx, by),
                    &sb,
                    &sa,
                    input.inv_s2,
                    &mut terms,
                )
        } else {
            // Within each other's window but beyond the partner radius (a few offsets at the
            // window's edge): rare for a value move, and given up here.
            continue;
        };
        if crate::mask::anneal::accepts(&mut rng, d, input.temperature) {
            strip.swap(ay * w + ax, by * w + bx);
            let gb = at[jb].pixel as usize;
            let (ia, ib) = (inner_pixel(ax, ay), inner_pixel(bx, by));
            let ja = slot_at[ia] as usize;
            (at[ja], at[jb]) = (at[jb], at[ja]);
            slot_at.swap(ia, ib);
            out.delta += d;
            out.swaps.push((ga, gb));
        }
    }
    out.attempts = attempts;
    out
}

/// Where a strip's value is: its pixel on the torus and its column and row in the strip.
#[derive(Clone, Copy, Debug, Default)]
struct Place {
    pixel: u32,
    x: u16,
    y: u16,
}

impl Place {
    fn new(pixel: usize, x: usize, y: usize) -> Self {
        // Sides are at most MAX_SIDE = 4096 (`grid::check_shape`).
        Place {
            pixel: pixel as u32,
            x: x as u16,
            y: y as u16,
        }
    }

    #[inline(always)]
    fn xy(self) -> (usize, usize) {
        (self.x as usize, self.y as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::energy::{planes_energy, planes_padding};
    use crate::mask::grid::Mask;
    use crate::mask::params::EnergyParams;
    use std::sync::Arc;

    #[test]
    fn strip_value_moves_stay_in_inner_rows_and_sum_to_the_energy_change() {
        // Unsteered (1 candidate) and steered (3) moves.
        for candidates in [1, 3] {
            strip_value_moves_of(candidates);
        }
    }

    fn strip_value_moves_of(candidates: usize) {
        let (w, h) = (64, 48);
        let params = EnergyParams::default();
        let mask = Mask::white(w, h, 2, 4).unwrap();
        let kernel = ImageKernel::with_margin(w, h, params.sigma_image, 1e-2, 3).unwrap();
        let local = LocalTables::new(&kernel, 3);
        let (left, right) = planes_padding(&kernel, 3);
        let mut planes = Planes::new(&mask, left, right);
        let values = ValueIndex::new(&mask, 64, false);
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
            attempts: 4000,
            steering: (candidates > 1).then_some((candidates, &balance)),
        };
        let outcomes = two.run_value_phase::<2, false>(&input);
        // The same swaps on one thread.
        let again = one.run_value_phase::<2, false>(&input);
        let swaps = |o: &[TileOutcome]| o.iter().map(|t| t.swaps.clone()).collect::<Vec<_>>();
        assert_eq!(swaps(&outcomes), swaps(&again));
        let strips = two.strips.as_ref().unwrap();
        let plan = strips.plan(7, h, 4000);
        assert_eq!(outcomes.len(), 2);
        assert_eq!(outcomes.iter().map(|o| o.attempts).sum::<u64>(), 4000);
        let margin = strips.margin;
        let (mut delta, mut count) = (0.0, 0);
        for (outcome, &(y0, rows, _)) in outcomes.iter().zip(&plan) {
            for &(a, b) in &outcome.swaps {
                for p in [a, b] {
                    let row = (p / w + h - y0) % h;
                    assert!((margin..rows - margin).contains(&row), "{p} in {y0}+{rows}");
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
