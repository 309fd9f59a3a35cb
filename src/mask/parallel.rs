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

use crate::mask::delta::{delta_fused, LocalTables};
use crate::mask::kernel::{ImageKernel, LANES};
use crate::mask::planes::{Planes, Rows};
use crate::mask::terms::TermBuffers;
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
    pool: std::sync::Arc<rayon::ThreadPool>,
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
        Some(Tiling {
            x,
            y,
            halo: reach + radius,
            pool,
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
