//! ΔE of swapping the values of pixels a and b, in O(neighbourhood), as a sum of differences:
//!
//! ΔE = 2 Σ_{q∉{a,b}} (k(a,q) − k(b,q)) · (g(s_b, s_q) − g(s_a, s_q))
//!
//! (the pair (a, b) itself keeps its term; each unordered pair counts twice). For a partner
//! offset o = b − a within the local radius, the weights w = k(a,·) − k(b,·) over the union of
//! both windows are precomputed once per offset, with w = 0 at a and b, so one pass over the
//! union evaluates the sum. Other pairs take two passes, one over each window.

use crate::mask::energy::kernel::{sample_term_f64, ImageKernel, KernelRow, LANES};
use crate::mask::energy::params::EnergyParams;
use crate::mask::energy::planes::{wrap_row, Planes, Rows};
use crate::mask::energy::terms::{dot_delta_into, lane_sum, row_delta, row_terms2, TermBuffers};
use crate::mask::sample_mask::Mask;

/// The weights of one partner offset over the union of the two windows: the rows' spans of
/// non-zero weights, and their weights packed one row after another (zero-padded at the end to
/// a multiple of [`LANES`]), so that the sample terms run over one packed buffer without
/// per-row padding.
#[derive(Clone, Debug, Default)]
pub(crate) struct OffsetTable {
    /// dy, first dx and exact length (not padded) of each row's span.
    rows: Vec<KernelRow>,
    /// k(a, q) − k(b, q) of the `f32` kernel weights, exact in `f64`, packed.
    weights: Vec<f64>,
}

impl OffsetTable {
    /// The table of `weight(dx, dy)` over `rows` × `columns`: each row's span from its first
    /// to its last non-zero weight, packed one after another, zero-padded at the end to a
    /// multiple of [`LANES`].
    fn packed(
        rows: std::ops::RangeInclusive<i32>,
        columns: std::ops::RangeInclusive<i32>,
        weight: impl Fn(i32, i32) -> f64,
    ) -> Self {
        let mut table = OffsetTable::default();
        let x0 = *columns.start();
        for dy in rows {
            let w: Vec<f64> = columns.clone().map(|dx| weight(dx, dy)).collect();
            let Some(first) = w.iter().position(|&v| v != 0.0) else {
                continue;
            };
            // A non-zero entry exists, so rposition finds one.
            let last = w.iter().rposition(|&v| v != 0.0).unwrap_or(first);
            table.rows.push(KernelRow {
                dy,
                dx_start: x0 + first as i32,
                len: last - first + 1,
            });
            table.weights.extend_from_slice(&w[first..=last]);
        }
        let padded = table.weights.len().div_ceil(LANES) * LANES;
        table.weights.resize(padded, 0.0);
        table
    }
}

/// Precomputed union-window weights for every partner offset within a radius.
#[derive(Clone, Debug)]
pub(crate) struct LocalTables {
    radius: i32,
    /// Indexed by (oy + r)(2r + 1) + (ox + r); `None` where the union of the windows would wrap
    /// round the torus onto itself (small masks), which the two-pass form handles.
    tables: Vec<Option<OffsetTable>>,
    /// One window's own weights k(0, q) (0 at q = 0), packed the same way, for pairs outside
    /// each other's windows (value moves); `None` when the window wraps round the torus.
    window: Option<OffsetTable>,
}

impl LocalTables {
    /// Tables for partner offsets |ox|, |oy| ≤ `radius` (the kernel's margin must be ≥ radius).
    pub fn new(kernel: &ImageKernel, radius: usize) -> Self {
        let r = radius as i32;
        let side = (2 * r + 1) as usize;
        let mut tables = Vec::with_capacity(side * side);
        for oy in -r..=r {
            for ox in -r..=r {
                tables.push(Self::offset_table(kernel, ox, oy));
            }
        }
        LocalTables {
            radius: r,
            tables,
            window: Self::window_table(kernel),
        }
    }

    fn window_table(kernel: &ImageKernel) -> Option<OffsetTable> {
        let (xw, yw) = (kernel.x, kernel.y);
        if 2 * xw.len() > kernel.width() || 2 * yw.len() > kernel.height() {
            return None;
        }
        Some(OffsetTable::packed(
            yw.lo..=yw.hi,
            xw.lo..=xw.hi,
            |dx, dy| kernel.weight(dx, dy) as f64,
        ))
    }

    /// The single-window table (see [`LocalTables`]'s `window`).
    #[inline]
    pub fn window(&self) -> Option<&OffsetTable> {
        self.window.as_ref()
    }

    fn offset_table(kernel: &ImageKernel, ox: i32, oy: i32) -> Option<OffsetTable> {
        let (xw, yw) = (kernel.x, kernel.y);
        let fits = xw.len() + ox.unsigned_abs() as usize <= kernel.width()
            && yw.len() + oy.unsigned_abs() as usize <= kernel.height();
        if (ox == 0 && oy == 0) || !fits {
            return None;
        }
        let (x0, x1) = (xw.lo.min(xw.lo + ox), xw.hi.max(xw.hi + ox));
        let rows = yw.lo.min(yw.lo + oy)..=yw.hi.max(yw.hi + oy);
        Some(OffsetTable::packed(rows, x0..=x1, |dx, dy| {
            if (dx == 0 && dy == 0) || (dx == ox && dy == oy) {
                0.0
            } else {
                kernel.weight(dx, dy) as f64 - kernel.weight(dx - ox, dy - oy) as f64
            }
        }))
    }

    /// The table for partner offset (ox, oy), if it is within the radius and does not wrap.
    #[inline]
    pub fn get(&self, ox: i32, oy: i32) -> Option<&OffsetTable> {
        let r = self.radius;
        if ox.abs() > r || oy.abs() > r {
            return None;
        }
        let side = 2 * r + 1;
        self.tables[((oy + r) * side + ox + r) as usize].as_ref()
    }
}

/// The minimum-image offset from a to b along an axis of length `n`, in −⌊(n−1)/2⌋..=⌊n/2⌋.
#[inline]
pub(crate) fn wrap_offset(a: usize, b: usize, n: usize) -> i32 {
    // a, b < n, so b − a is in (−n, n): one conditional add wraps it (no division).
    let mut d = b as i64 - a as i64;
    if d < 0 {
        d += n as i64;
    }
    if d > (n / 2) as i64 {
        (d - n as i64) as i32
    } else {
        d as i32
    }
}

/// ΔE of the swap a ↔ b through the union table of their offset; `(ax, ay)` is a's position
/// in `rows`' coordinates.
#[inline(always)]
pub(crate) fn delta_fused<const D: usize, const TOR: bool, R: Rows>(
    rows: &R,
    table: &OffsetTable,
    (ax, ay): (usize, usize),
    sa: &[f32; D],
    sb: &[f32; D],
    inv_s2: f32,
    buf: &mut TermBuffers,
) -> f64 {
    let n = table.weights.len();
    // Each packed row has LANES spare values: spans are copied in whole chunks of LANES (fixed
    // size copies, no call to memmove), the next span overwriting the excess.
    let m = n + LANES;
    buf.reserve_packed(m, D);
    let TermBuffers { a, b, packed } = buf;
    // Gather the union window's values, row span after row span, into one packed buffer per
    // dimension; the tail (zero weights) holds finite values.
    let mut at = 0;
    for row in &table.rows {
        let x0 = rows.column(ax, row.dx_start);
        let y = rows.wrap_row(ay, row.dy);
        let chunks = row.len.div_ceil(LANES);
        for k in 0..D {
            // The source row is padded so that whole chunks past the span stay inside it (the
            // same reads as a span padded to LANES).
            let src = &rows.row_at(k, y)[x0..x0 + chunks * LANES];
            let dst = &mut packed[k * m + at..k * m + at + chunks * LANES];
            for (d, s) in dst.chunks_exact_mut(LANES).zip(src.chunks_exact(LANES)) {
                let s: &[f32; LANES] = s.try_into().unwrap_or(&[0.0; LANES]);
                d.copy_from_slice(s);
            }
        }
        at += row.len;
    }
    for k in 0..D {
        packed[k * m + at..k * m + n].fill(0.0);
    }
    let q: [&[f32]; D] = std::array::from_fn(|k| &packed[k * m..k * m + n]);
    let (ga, gb) = (&mut a[..n], &mut b[..n]);
    row_terms2::<D, TOR>(&q, sa, sb, inv_s2, ga, gb);
    let mut acc = [0.0f64; LANES];
    dot_delta_into(&mut acc, &table.weights, ga, gb);
    2.0 * lane_sum(acc)
}

/// ΔE of the swap a ↔ b in two passes: Σ over a's window minus Σ over b's window of the kernel
/// weight times (g(s_b, s_q) − g(s_a, s_q)), leaving out q = b and q = a respectively. Works for
/// any pair, including windows that cover the whole torus. `scratch` holds a row's weights when
/// one must be zeroed.
#[allow(clippy::too_many_arguments)]
pub(crate) fn delta_two_pass<const D: usize, const TOR: bool>(
    planes: &Planes,
    kernel: &ImageKernel,
    a: (usize, usize),
    b: (usize, usize),
    sa: &[f32; D],
    sb: &[f32; D],
    inv_s2: f32,
    scratch: &mut Vec<f32>,
    buf: &mut TermBuffers,
) -> f64 {
    let around_a = window_pass::<D, TOR>(planes, kernel, a, b, sa, sb, inv_s2, scratch, buf);
    let around_b = window_pass::<D, TOR>(planes, kernel, b, a, sa, sb, inv_s2, scratch, buf);
    2.0 * (around_a - around_b)
}

/// Σ_{q ∈ window(centre), q ≠ skip} k(centre, q) · (g(s_b, s_q) − g(s_a, s_q)).
#[allow(clippy::too_many_arguments)]
fn window_pass<const D: usize, const TOR: bool>(
    planes: &Planes,
    kernel: &ImageKernel,
    (cx, cy): (usize, usize),
    (sx, sy): (usize, usize),
    sa: &[f32; D],
    sb: &[f32; D],
    inv_s2: f32,
    scratch: &mut Vec<f32>,
    buf: &mut TermBuffers,
) -> f64 {
    let (w, h) = (kernel.width(), kernel.height());
    let mut total = 0.0f64;
    for row in &kernel.rows {
        let yr = wrap_row(cy, row.dy, h);
        let x0 = (planes.pad_left as i32 + cx as i32 + row.dx_start) as usize;
        let rows: [&[f32]; D] = std::array::from_fn(|k| &planes.row(k, yr)[x0..x0 + row.len]);
        let mut weights = kernel.row(row.dy, row.dx_start, row.len);
        if yr == sy {
            // Zero every lane that holds pixel `skip` (only one of them has a non-zero weight:
            // the window holds each torus offset once).
            scratch.clear();
            scratch.extend_from_slice(weights);
            // Padded index s holds pixel x = (s − pad_left) mod w; add a multiple of w first.
            let lift = w * (planes.pad_left / w + 1) - planes.pad_left;
            for (j, v) in scratch.iter_mut().enumerate() {
                if (x0 + j + lift) % w == sx {
                    *v = 0.0;
                }
            }
            weights = scratch.as_slice();
        }
        total += row_delta::<D, TOR, f32>(&rows, weights, sa, sb, inv_s2, buf);
    }
    total
}

/// The same ΔE written plainly: scalar `f64` loops over both windows of the same truncated
/// kernel (its `f64` weights), with the standard library's `exp` and `powf` and wrapped
/// indexing. The baseline that
/// the benchmarks compare the fast ΔE with, and a reference for the tests.
pub fn swap_delta_scalar(
    mask: &Mask,
    kernel: &ImageKernel,
    params: &EnergyParams,
    a: usize,
    b: usize,
) -> f64 {
    if a == b {
        return 0.0;
    }
    let (w, h) = (mask.width() as i64, mask.height() as i64);
    let (sa, sb) = (mask.pixel(a), mask.pixel(b));
    let mut total = 0.0f64;
    for (centre, skip, sign) in [(a, b, 1.0), (b, a, -1.0)] {
        let (cx, cy) = ((centre as i64) % w, (centre as i64) / w);
        for dy in kernel.y.lo..=kernel.y.hi {
            for dx in kernel.x.lo..=kernel.x.hi {
                if kernel.weight(dx, dy) == 0.0 {
                    continue;
                }
                let k = kernel.weight_f64(dx, dy);
                let qx = (cx + dx as i64).rem_euclid(w);
                let qy = (cy + dy as i64).rem_euclid(h);
                let q = (qy * w + qx) as usize;
                if q == skip {
                    continue;
                }
                let sq = mask.pixel(q);
                let gb = sample_term_f64(sb, sq, params.sigma_sample, params.sample_distance);
                let ga = sample_term_f64(sa, sq, params.sigma_sample, params.sample_distance);
                total += sign * k * (gb - ga);
            }
        }
    }
    2.0 * total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::energy::total::{planes_energy, planes_padding};

    fn check_all_paths<const D: usize>(w: usize, h: usize, tol: f64, radius: usize) {
        let params = EnergyParams::default();
        let kernel = ImageKernel::with_margin(w, h, params.sigma_image, tol, radius).unwrap();
        let local = LocalTables::new(&kernel, radius);
        let mask = Mask::white(w, h, D, 11).unwrap();
        let (l, r) = planes_padding(&kernel, radius);
        let planes = Planes::new(&mask, l, r);
        let inv_s2 = 1.0f32;
        let mut rng = crate::rng::Rng::new(2);
        let mut scratch = Vec::new();
        let mut buf = TermBuffers::default();
        let e0 = planes_energy(&planes, &kernel, &params, D);
        for _ in 0..40 {
            let a = rng.index(w * h);
            let b = rng.index(w * h);
            if a == b {
                continue;
            }
            let (pa, pb) = ((a % w, a / w), (b % w, b / w));
            let sa: [f32; D] = std::array::from_fn(|k| mask.pixel(a)[k]);
            let sb: [f32; D] = std::array::from_fn(|k| mask.pixel(b)[k]);
            let two = delta_two_pass::<D, false>(
                &planes,
                &kernel,
                pa,
                pb,
                &sa,
                &sb,
                inv_s2,
                &mut scratch,
                &mut buf,
            );
            let scalar = swap_delta_scalar(&mask, &kernel, &params, a, b);
            // Both evaluate the same sum; f32 terms differ by < 1e-6 relative each, over
            // ≤ 2 windows of terms |k·(g_b − g_a)| ≤ k.
            let scale = 1e-6 * kernel.kept_sum() * 2.0 * 2.0;
            assert!(
                (two - scalar).abs() < scale,
                "{w}x{h}: two-pass {two} vs scalar {scalar}"
            );
            let (ox, oy) = (wrap_offset(pa.0, pb.0, w), wrap_offset(pa.1, pb.1, h));
            if let Some(t) = local.get(ox, oy) {
                let fused = delta_fused::<D, false, _>(&planes, t, pa, &sa, &sb, inv_s2, &mut buf);
                assert!(
                    (fused - scalar).abs() < scale,
                    "{w}x{h}: fused {fused} vs scalar {scalar}"
                );
            }
            // And ΔE is the change of the full (truncated) energy.
            let mut swapped = mask.clone();
            swapped.swap_pixels(a, b);
            let e1 = planes_energy(&Planes::new(&swapped, l, r), &kernel, &params, D);
            assert!(
                ((e1 - e0) - scalar).abs() < 2e-6 * e0,
                "{w}x{h}: {} vs {scalar}",
                e1 - e0
            );
        }
    }

    #[test]
    fn fused_two_pass_and_scalar_deltas_agree_and_match_the_energy_change() {
        check_all_paths::<1>(32, 32, 1e-4, 3);
        check_all_paths::<2>(24, 17, 1e-4, 3);
        check_all_paths::<3>(6, 5, 1e-12, 2);
        check_all_paths::<2>(1, 9, 1e-6, 3);
        check_all_paths::<4>(16, 16, 1e-6, 4);
    }

    #[test]
    fn wrap_offset_is_the_minimum_image() {
        assert_eq!(wrap_offset(0, 7, 8), -1);
        assert_eq!(wrap_offset(7, 0, 8), 1);
        assert_eq!(wrap_offset(0, 4, 8), 4);
        assert_eq!(wrap_offset(4, 0, 8), 4);
        assert_eq!(wrap_offset(2, 2, 5), 0);
        assert_eq!(wrap_offset(0, 3, 5), -2);
        // Every pair on small tori: the offset is b − a modulo n, in −⌊(n−1)/2⌋..=⌊n/2⌋.
        for n in 1..=9usize {
            for a in 0..n {
                for b in 0..n {
                    let o = wrap_offset(a, b, n);
                    assert!(
                        -(((n - 1) / 2) as i32) <= o && o <= (n / 2) as i32,
                        "{a} {b} {n}"
                    );
                    assert_eq!((a as i32 + o).rem_euclid(n as i32), b as i32, "{a} {b} {n}");
                }
            }
        }
    }
}
