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
        if accepts(&mut rng, d, input.temperature) {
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
