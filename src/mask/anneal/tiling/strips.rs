//! The strips' workers: the value moves of a phase in full-width bands, each on a private copy
//! of its rows, drawing partners among its own inner rows' values (see the module
//! documentation of `mask::anneal::tiling`).

use crate::mask::anneal::metropolis::accepts;
use crate::mask::anneal::steering::Balance;
use crate::mask::anneal::tiling::tiles::TileOutcome;
use crate::mask::anneal::value_moves::{CellLists, ValueIndex};
use crate::mask::energy::delta::{delta_fused, wrap_offset, LocalTables};
use crate::mask::energy::kernel::ImageKernel;
use crate::mask::energy::planes::Planes;
use crate::mask::energy::terms::TermBuffers;
use crate::rng::{derive_seed, Rng};

/// Stream of the strip offsets of the value moves.
const STRIP_SHIFT_STREAM: u64 = 0x5_7819;
/// Stream of the strips' own draws.
const STRIP_STREAM: u64 = 0x5_7A1E;
/// A strip's worker draws up to this many times among the values of its inner rows before it
/// gives the attempt up (a draw fails when its cell holds none of them: at the default σ_i the
/// inner rows hold 44% (64 rows), 47% (128) or 48% (256) of the values, 24% at 512 (4 strips),
/// about 4–8 of the 16 values of a cell at the default 64 neighbours).
pub(crate) const PARTNER_TRIES: usize = 24;

/// A strip holds at most about this many pixels: larger masks get more strips, so that a
/// strip's copy of its rows and its records of their values stay in a core's own cache
/// (docs/notes/annealer.md, "A million pixels").
pub(crate) const STRIP_PIXELS: usize = 32_768;
/// Strips on large masks are at least this many rows tall.
const MIN_STRIP_ROWS: usize = 32;

/// The strips of the parallel value moves (see the module documentation).
#[derive(Clone, Debug)]
pub(crate) struct Strips {
    /// Band boundaries before the shift: 0 = b₀ < b₁ < … < b_n = height.
    bounds: Vec<usize>,
    /// Rows of a strip read but not written at each of its ends (the kernel's reach): the gap
    /// above its band and the band's own gap.
    pub margin: usize,
}

impl Strips {
    pub fn new(width: usize, height: usize, reach: usize) -> Option<Self> {
        // One strip per 128 rows (2 to 8), as tuned at 64² to 256²; more on masks above 256²,
        // of about STRIP_PIXELS pixels each, but of at least 32 rows (thinner strips freeze more
        // rows and hold fewer values: more low-frequency power) and four kernel reaches.
        let thin = (height / MIN_STRIP_ROWS).min(height / (4 * reach.max(1)));
        let count = (height / 128)
            .clamp(2, 8)
            .max((width * height / STRIP_PIXELS).min(thin));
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
    pub fn plan(&self, phase: u64, height: usize, attempts: u64) -> Vec<(usize, usize, u64)> {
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
    /// `None` draws one partner, see `mask::anneal::steering`).
    pub steering: Option<(usize, &'a Balance)>,
}

crate::simd::with_simd! {
    /// One strip's value moves (see the module documentation).
    pub(crate) fn run_strip = run_strip_body(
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
    let seed = derive_seed(input.seed, STRIP_STREAM);
    let mut rng = Rng::new(derive_seed(seed, (input.phase << 24) ^ index));
    // Inner rows, in the strip's coordinates.
    let inner = margin..rows - margin;
    let global = |x: usize, ly: usize| ((y0 + ly) % h) * w + x;
    let (candidates, balance) = match input.steering {
        Some((candidates, balance)) => (candidates.max(1), Some(balance)),
        None => (1, None),
    };
    // The values of the inner rows, by cell: they stay in the inner rows through the phase
    // (both pixels of every swap are inner rows), so partners are drawn among them. Each
    // value's cell comes from the value itself, read row after row from the strip.
    let value_of =
        |x: usize, ly: usize| -> [f32; D] { std::array::from_fn(|k| strip.get(k, x, ly)) };
    let cells: Vec<u32> = inner
        .clone()
        .flat_map(|ly| (0..w).map(move |x| (x, ly)))
        .map(|(x, ly)| input.values.cell_of_value(&value_of(x, ly)))
        .collect();
    // `slot_at`: the place in `own` of the value at each inner pixel (row after row from the
    // first inner row), kept through the swaps. Per place in `own`, one record: the value,
    // where it is and the low-pass field there (kept through the swaps), so that a candidate
    // partner is one read after its draw.
    let (mut own, mut slot_at) = (CellLists::default(), Vec::new());
    input.values.sort_cells(&cells, &mut own, &mut slot_at);
    drop(cells);
    let inner_pixel = |x: usize, ly: usize| (ly - inner.start) * w + x;
    let mut slots = vec![Slot::<D>::default(); own.len()];
    for (i, &j) in slot_at.iter().enumerate() {
        let (x, ly) = (i % w, inner.start + i / w);
        let field = balance.map_or([0.0; D], |b| b.at::<D>(global(x, ly)));
        slots[j as usize] = Slot {
            x: x as u16,
            y: ly as u16,
            value: value_of(x, ly),
            field,
        };
    }
    let mut out = TileOutcome::default();
    let mut terms = TermBuffers::default();
    for _ in 0..attempts {
        let (ax, ay) = (rng.index(w), inner.start + rng.index(inner.len()));
        let ia = inner_pixel(ax, ay);
        let ja = slot_at[ia] as usize;
        let (sa, fa) = (slots[ja].value, slots[ja].field);
        // Up to `candidates` partners, each as one unsteered partner is drawn; the steered
        // move keeps the best rated.
        let (mut partner, mut best) = (None, f32::INFINITY);
        for _ in 0..candidates {
            // (A loop rather than `find_map`, which was not inlined.)
            let mut drawn = None;
            for _ in 0..PARTNER_TRIES {
                if let Some(j) = input.values.draw_slot(&mut rng, &sa, &own) {
                    drawn = Some(j);
                    break;
                }
            }
            // An own value is in an inner row (both pixels of every swap are).
            let Some(j) = drawn.filter(|&j| slots[j].xy() != (ax, ay)) else {
                continue;
            };
            if balance.is_none() {
                partner = Some(j);
                break;
            }
            let score = Balance::rate::<D>(&fa, &slots[j].field, &sa, &slots[j].value);
            if partner.is_none() || score < best {
                (partner, best) = (Some(j), score);
            }
        }
        let Some(jb) = partner else {
            continue;
        };
        let (bx, by) = slots[jb].xy();
        debug_assert!(inner.contains(&by));
        let sb = slots[jb].value;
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
        if accepts(&mut rng, d, input.temperature) {
            strip.swap(ay * w + ax, by * w + bx);
            let ib = inner_pixel(bx, by);
            // The values stay in their records; where they are, and the field there, swap.
            let (a, b) = (slots[ja], slots[jb]);
            slots[ja] = Slot {
                value: a.value,
                ..b
            };
            slots[jb] = Slot {
                value: b.value,
                ..a
            };
            slot_at.swap(ia, ib);
            out.delta += d;
            out.swaps.push((global(ax, ay), global(bx, by)));
        }
    }
    out.attempts = attempts;
    out
}

/// A strip's record of one of its values: the value, where it is in the strip and the
/// low-pass field of the steered moves there (zero for unsteered ones).
#[derive(Clone, Copy, Debug)]
struct Slot<const D: usize> {
    x: u16,
    y: u16,
    value: [f32; D],
    field: [f32; D],
}

impl<const D: usize> Default for Slot<D> {
    fn default() -> Self {
        Slot {
            x: 0,
            y: 0,
            value: [0.0; D],
            field: [0.0; D],
        }
    }
}

impl<const D: usize> Slot<D> {
    #[inline(always)]
    fn xy(self) -> (usize, usize) {
        (self.x as usize, self.y as usize)
    }
}
