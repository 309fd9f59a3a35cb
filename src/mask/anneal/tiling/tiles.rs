//! The tiles' workers: each copies its tile and halo into a private buffer and makes its swap
//! attempts there (see the module documentation of `mask::anneal::tiling`).

use crate::mask::anneal::metropolis::accepts;
use crate::mask::energy::delta::{delta_fused, LocalTables};
use crate::mask::energy::kernel::LANES;
use crate::mask::energy::planes::{Planes, Rows};
use crate::mask::energy::terms::TermBuffers;
use crate::rng::{derive_seed, Rng};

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

/// A worker's private copy of a rectangle of the torus (a tile and its halo, or a block of the
/// value moves): `dim` planes of `rows × stride`, local (column, row) (0, 0) at global
/// (x0, y0), no wrapping inside; each row holds `cols` pixels and LANES more (real, wrapped
/// values) so that whole chunks past a window's span stay inside it.
pub(crate) struct TileBuffer {
    rows: usize,
    stride: usize,
    data: Vec<f32>,
}

impl TileBuffer {
    /// The copy of `cols × rows` pixels of `planes` from global (x0, y0) on, wrapped.
    pub fn copy<const D: usize>(
        planes: &Planes,
        (x0, y0): (usize, usize),
        (cols, rows): (usize, usize),
    ) -> Self {
        let (w, h) = (planes.width(), planes.height());
        let stride = cols + LANES;
        let mut data = vec![0.0; D * rows * stride];
        let columns: Vec<usize> = (0..stride).map(|lx| (x0 + lx) % w).collect();
        for k in 0..D {
            for ly in 0..rows {
                let y = (y0 + ly) % h;
                let dst = &mut data[(k * rows + ly) * stride..(k * rows + ly + 1) * stride];
                for (d, &x) in dst.iter_mut().zip(&columns) {
                    *d = planes.get(k, x, y);
                }
            }
        }
        TileBuffer { rows, stride, data }
    }

    /// The value of dimension `k` at local (x, y).
    #[inline(always)]
    pub fn get(&self, k: usize, x: usize, y: usize) -> f32 {
        self.data[(k * self.rows + y) * self.stride + x]
    }

    /// Swaps the values of local pixels `a` and `b`.
    #[inline(always)]
    pub fn swap<const D: usize>(&mut self, a: (usize, usize), b: (usize, usize)) {
        for k in 0..D {
            let ia = (k * self.rows + a.1) * self.stride + a.0;
            let ib = (k * self.rows + b.1) * self.stride + b.0;
            self.data.swap(ia, ib);
        }
    }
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

crate::simd::with_simd! {
    /// One tile's attempts (see the module documentation).
    pub(crate) fn run_tile = run_tile_body(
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
    let (rows, cols) = (th + 2 * halo, tw + 2 * halo);
    // Local (0, 0) is global (x0 − halo, y0 − halo), wrapped.
    let (sx, sy) = (
        (x0 + w * (halo / w + 1) - halo) % w,
        (y0 + h * (halo / h + 1) - halo) % h,
    );
    let mut buf = TileBuffer::copy::<D>(planes, (sx, sy), (cols, rows));
    let gx = |lx: usize| (sx + lx) % w;
    let gy = |ly: usize| (sy + ly) % h;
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
        let sa: [f32; D] = std::array::from_fn(|k| buf.get(k, la.0, la.1));
        let sb: [f32; D] = std::array::from_fn(|k| buf.get(k, lb.0, lb.1));
        // Invariant: Tiling::new checked that every offset within the radius has its table.
        let Some(table) = input.local.get(ox, oy) else {
            continue;
        };
        let d = delta_fused::<D, TOR, _>(&buf, table, la, &sa, &sb, input.inv_s2, &mut terms);
        if accepts(&mut rng, d, input.temperature) {
            buf.swap::<D>(la, lb);
            out.delta += d;
            let ga = gy(la.1) * w + gx(la.0);
            let gb = gy(lb.1) * w + gx(lb.0);
            out.swaps.push((ga, gb));
        }
    }
    out.attempts = attempts;
    out
}
