//! The strips' workers: the value moves of a phase in full-width bands (above 256², in blocks
//! of 128 × 256 pixels), each on a private copy of its pixels, drawing partners among its own
//! inner pixels' values (see the module documentation of `mask::anneal::tiling`).

use crate::mask::anneal::metropolis::accepts;
use crate::mask::anneal::steering::Balance;
use crate::mask::anneal::tiling::tiles::{TileBuffer, TileOutcome};
use crate::mask::anneal::value_moves::{CellLists, ValueIndex, MAX_VALUE_CANDIDATES};
use crate::mask::energy::delta::{delta_fused, wrap_offset, LocalTables};
use crate::mask::energy::kernel::ImageKernel;
use crate::mask::energy::planes::{Planes, Rows};
use crate::mask::energy::terms::TermBuffers;
use crate::rng::{derive_seed, Rng};
use crate::simd::prefetch;

/// Stream of the strip offsets of the value moves.
const STRIP_SHIFT_STREAM: u64 = 0x5_7819;
/// Stream of the strips' own draws.
const STRIP_STREAM: u64 = 0x5_7A1E;
/// Streams of a block's pixel draws and partner draws (mixed into its own stream's seed).
const PICK_STREAM: u64 = 0x91C4 << 40;
const DRAW_STREAM: u64 = 0xD4A5 << 40;
/// A strip's worker draws up to this many times among the values of its inner rows before it
/// gives the attempt up (a draw fails when its cell holds none of them: at the default σ_i the
/// inner rows hold 44% (64 rows), 47% (128) or 48% (256) of the values, 24% at 512 (4 strips),
/// about 4–8 of the 16 values of a cell at the default 64 neighbours).
pub(crate) const PARTNER_TRIES: usize = 24;

/// Masks of more than this many pixels (256²) run their value moves in blocks instead of
/// full-width strips (docs/notes/annealer.md, "A million pixels").
pub(crate) const BLOCKS_ABOVE: usize = 65_536;
/// Rows of a block band (before the cap at four kernel reaches).
const BLOCK_ROWS: usize = 128;
/// Columns of a block band: blocks of 128 × 256 = 32 768 pixels, so that a worker's copy of its
/// block and its records of the block's values stay in its core's cache.
const BLOCK_COLS: usize = 256;

/// The strips of the parallel value moves (see the module documentation): full-width bands of
/// rows, or, on masks above [`BLOCKS_ABOVE`] pixels, blocks of row bands × column bands.
#[derive(Clone, Debug)]
pub(crate) struct Strips {
    /// Band boundaries before the shift: 0 = b₀ < b₁ < … < b_n = height.
    bounds: Vec<usize>,
    /// Column-band boundaries before the shift, `None` for full-width strips.
    columns: Option<Vec<usize>>,
    /// Rows (and columns) of a strip read but not written at each of its ends (the kernel's
    /// reach): the gap before its band and the band's own gap.
    pub margin: usize,
}

/// One strip or block of a phase: a band's rows with the gap above them and, for a block, a
/// column band's columns with the gap left of them; its inner rows and columns are
/// `margin..n − margin` (every column for a full-width strip).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Region {
    pub y0: usize,
    pub rows: usize,
    /// First column and columns (0 and the width for a full-width strip).
    pub x0: usize,
    pub cols: usize,
    pub full_width: bool,
    /// The attempts it makes.
    pub attempts: u64,
}

/// Boundaries of `count` bands of `size`.
fn bands(size: usize, count: usize) -> Vec<usize> {
    (0..=count).map(|i| i * size / count).collect()
}

impl Strips {
    pub fn new(width: usize, height: usize, reach: usize) -> Option<Self> {
        let reach = reach.max(1);
        let (bounds, columns) = if width * height <= BLOCKS_ABOVE {
            // One strip per 128 rows, 2 to 8, as tuned at 64² to 256².
            (bands(height, (height / 128).clamp(2, 8)), None)
        } else {
            // Bands of 128 rows and 256 columns, each at least four reaches; full width where
            // fewer than two column bands fit.
            let rows = (height / BLOCK_ROWS).min(height / (4 * reach)).max(2);
            let cols = (width / BLOCK_COLS).min(width / (4 * reach));
            (bands(height, rows), (cols >= 2).then(|| bands(width, cols)))
        };
        // At least half of every band's rows (and columns) are inner ones.
        let thinnest = |b: &[usize]| b.windows(2).map(|w| w[1] - w[0]).min().unwrap_or(0);
        let thin_columns = columns.as_deref().is_some_and(|c| thinnest(c) < 2 * reach);
        (thinnest(&bounds) >= 2 * reach && !thin_columns).then_some(Strips {
            bounds,
            columns,
            margin: reach,
        })
    }

    /// The strips of `phase` in order (rows shifted by a random number of rows, block columns
    /// by a random number of columns), `attempts` split in proportion to their inner pixels.
    pub fn plan(&self, phase: u64, width: usize, height: usize, attempts: u64) -> Vec<Region> {
        let mut rng = Rng::new(derive_seed(phase, STRIP_SHIFT_STREAM));
        let m = self.margin;
        // (first, length with the gap before it, inner length) of each band.
        let shifted = |bounds: &[usize], shift: usize, size: usize| -> Vec<(usize, usize, u64)> {
            bounds
                .windows(2)
                .map(|b| {
                    (
                        (b[0] + shift + size - m) % size,
                        b[1] - b[0] + m,
                        (b[1] - b[0] - m) as u64,
                    )
                })
                .collect()
        };
        let row_shift = rng.index(height);
        let row_bands = shifted(&self.bounds, row_shift, height);
        let column_bands = match &self.columns {
            Some(columns) => {
                let column_shift = rng.index(width);
                shifted(columns, column_shift, width)
            }
            None => vec![(0, width, width as u64)],
        };
        let total: u64 = row_bands.iter().map(|r| r.2).sum::<u64>()
            * column_bands.iter().map(|c| c.2).sum::<u64>();
        let share = |upto: u64| (attempts as u128 * upto as u128 / total as u128) as u64;
        let mut before = 0u64;
        let mut out = Vec::with_capacity(row_bands.len() * column_bands.len());
        for &(y0, rows, inner_rows) in &row_bands {
            for &(x0, cols, inner_cols) in &column_bands {
                let inner = inner_rows * inner_cols;
                let count = share(before + inner) - share(before);
                before += inner;
                out.push(Region {
                    y0,
                    rows,
                    x0,
                    cols,
                    full_width: self.columns.is_none(),
                    attempts: count,
                });
            }
        }
        out
    }
}

/// A worker's copy of its strip or block: what the value moves read and change.
trait RegionBuffer: Rows {
    /// The value of dimension `k` at local (x, y).
    fn value(&self, k: usize, x: usize, y: usize) -> f32;
    /// Swaps the values of local pixels `a` and `b`.
    fn swap_local<const D: usize>(&mut self, a: (usize, usize), b: (usize, usize));
}

impl RegionBuffer for Planes {
    #[inline(always)]
    fn value(&self, k: usize, x: usize, y: usize) -> f32 {
        self.get(k, x, y)
    }

    #[inline(always)]
    fn swap_local<const D: usize>(&mut self, a: (usize, usize), b: (usize, usize)) {
        let w = self.width();
        self.swap(a.1 * w + a.0, b.1 * w + b.0);
    }
}

impl RegionBuffer for TileBuffer {
    #[inline(always)]
    fn value(&self, k: usize, x: usize, y: usize) -> f32 {
        self.get(k, x, y)
    }

    #[inline(always)]
    fn swap_local<const D: usize>(&mut self, a: (usize, usize), b: (usize, usize)) {
        self.swap::<D>(a, b);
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
    /// One strip's (or block's) value moves (see the module documentation).
    pub(crate) fn run_strip = run_strip_body(
        input: &ValuePhaseInput<'_>,
        region: Region,
        index: u64,
        margin: usize,
    ) -> TileOutcome
}

#[inline(always)]
fn run_strip_body<const D: usize, const TOR: bool>(
    input: &ValuePhaseInput<'_>,
    region: Region,
    index: u64,
    margin: usize,
) -> TileOutcome {
    if region.full_width {
        let strip = input.planes.strip(region.y0, region.rows);
        run_region::<D, TOR, _>(input, strip, region, index, margin)
    } else {
        let (origin, size) = ((region.x0, region.y0), (region.cols, region.rows));
        let block = TileBuffer::copy::<D>(input.planes, origin, size);
        run_region::<D, TOR, _>(input, block, region, index, margin)
    }
}

#[inline(always)]
fn run_region<const D: usize, const TOR: bool, B: RegionBuffer>(
    input: &ValuePhaseInput<'_>,
    mut strip: B,
    region: Region,
    index: u64,
    margin: usize,
) -> TileOutcome {
    let Region {
        y0,
        rows,
        x0,
        cols,
        full_width,
        attempts,
    } = region;
    let w = input.planes.width();
    let seed = derive_seed(input.seed, STRIP_STREAM);
    let mut rng = Rng::new(derive_seed(seed, (input.phase << 24) ^ index));
    // Inner rows and columns, in the strip's coordinates.
    let inner = margin..rows - margin;
    let columns = if full_width {
        0..w
    } else {
        margin..cols - margin
    };
    let (candidates, balance) = match input.steering {
        Some((candidates, balance)) => (candidates.max(1), Some(balance)),
        None => (1, None),
    };
    // The values of the inner rows, by cell: they stay in the inner rows through the phase
    // (both pixels of every swap are inner rows), so partners are drawn among them. Each
    // value's cell comes from the value itself, read row after row from the strip.
    let value_of =
        |x: usize, ly: usize| -> [f32; D] { std::array::from_fn(|k| strip.value(k, x, ly)) };
    let cells: Vec<u32> = inner
        .clone()
        .flat_map(|ly| columns.clone().map(move |x| (x, ly)))
        .map(|(x, ly)| input.values.cell_of_value(&value_of(x, ly)))
        .collect();
    // `slot_at`: the place in `own` of the value at each inner pixel (row after row from the
    // first inner row), kept through the swaps. Per place in `own`, one record: the value,
    // where it is and the low-pass field there (kept through the swaps), so that a candidate
    // partner is one read after its draw.
    let (mut own, mut slot_at) = (CellLists::default(), Vec::new());
    input.values.sort_cells(&cells, &mut own, &mut slot_at);
    drop(cells);
    let ctx = Moves {
        input,
        own: &own,
        balance,
        candidates,
        inner: inner.clone(),
        columns: columns.clone(),
        full_width,
        origin: (x0, y0),
    };
    let cw = columns.len();
    let mut slots = vec![Slot::<D>::default(); own.len()];
    for (i, &j) in slot_at.iter().enumerate() {
        let (x, ly) = (columns.start + i % cw, inner.start + i / cw);
        let field = balance.map_or([0.0; D], |b| b.at::<D>(ctx.global((x, ly))));
        slots[j as usize] = Slot {
            x: x as u16,
            y: ly as u16,
            value: value_of(x, ly),
            field,
        };
    }
    let mut out = TileOutcome::default();
    let mut terms = TermBuffers::default();
    let mut drawn = Partners::default();
    if full_width {
        // Strips (masks up to 256²) fit their cores' caches: one stream, every step in turn.
        for _ in 0..attempts {
            let a = ctx.draw_pixel(&mut rng);
            let ja = slot_at[ctx.place(a)] as usize;
            ctx.draw_partners(&mut rng, &slots[ja].value, &mut drawn);
            let parts = (&mut strip, &mut slots[..], &mut slot_at[..]);
            ctx.attempt::<D, TOR, B>(&mut rng, parts, a, ja, &drawn, &mut terms, &mut out);
        }
    } else {
        // A block's records and copy outgrow the first cache levels, and each step of an
        // attempt reads where the step before points: pixel a's place, its record, the
        // partners' records. So the attempts are pipelined with prefetches while this
        // attempt's ΔE runs: three attempts ahead the pixel is drawn (from a stream of its own)
        // and its place fetched; two ahead its record; one ahead the partners are drawn (from
        // another stream) and their records fetched. A swap in between can move another value
        // to a pixel ahead; its partners are then drawn again. (Fetching the copy's rows around
        // a as well measured within the noise: the ΔE's own reads of them overlap.)
        let stream = (input.phase << 24) ^ index;
        let mut pick = Rng::new(derive_seed(seed, stream ^ PICK_STREAM));
        let mut draws = Rng::new(derive_seed(seed, stream ^ DRAW_STREAM));
        let first = ctx.draw_ahead(&mut pick, &slot_at);
        let second = ctx.draw_ahead(&mut pick, &slot_at);
        let mut two = ctx.draw_ahead(&mut pick, &slot_at);
        let mut cur = ctx.record(&slots, &slot_at, first);
        let mut one = ctx.record(&slots, &slot_at, second);
        ctx.draw_partners(&mut draws, &slots[cur.1].value, &mut drawn);
        let mut one_drawn = Partners::default();
        for _ in 0..attempts {
            let three = ctx.draw_ahead(&mut pick, &slot_at);
            let two_ahead = ctx.record(&slots, &slot_at, two);
            ctx.draw_partners(&mut draws, &slots[one.1].value, &mut one_drawn);
            for &j in one_drawn.as_slice() {
                prefetch(&slots[j]);
            }
            let ja = slot_at[ctx.place(cur.0)] as usize;
            if ja != cur.1 {
                ctx.draw_partners(&mut draws, &slots[ja].value, &mut drawn);
            }
            let parts = (&mut strip, &mut slots[..], &mut slot_at[..]);
            ctx.attempt::<D, TOR, B>(&mut rng, parts, cur.0, ja, &drawn, &mut terms, &mut out);
            (cur, drawn) = (one, one_drawn);
            (one, two) = (two_ahead, three);
        }
    }
    out.attempts = attempts;
    out
}

/// What a region's attempts share: the phase's inputs, the region's inner pixels and the
/// records of its values by cell.
struct Moves<'a, 'i> {
    input: &'a ValuePhaseInput<'i>,
    own: &'a CellLists,
    balance: Option<&'a Balance>,
    candidates: usize,
    inner: std::ops::Range<usize>,
    columns: std::ops::Range<usize>,
    full_width: bool,
    /// The region's first column and row in the mask.
    origin: (usize, usize),
}

impl Moves<'_, '_> {
    /// The place of inner pixel (x, y) in `slot_at` (row after row from the first inner row).
    #[inline(always)]
    fn place(&self, (x, y): (usize, usize)) -> usize {
        (y - self.inner.start) * self.columns.len() + (x - self.columns.start)
    }

    /// Pixel (x, y) of the region in the mask's pixel order.
    #[inline(always)]
    fn global(&self, (x, y): (usize, usize)) -> usize {
        let (w, h) = (self.input.planes.width(), self.input.planes.height());
        ((self.origin.1 + y) % h) * w + (self.origin.0 + x) % w
    }

    /// Pixel a with its value's record `slot_at[a]`, the record fetched.
    #[inline(always)]
    fn record<const D: usize>(
        &self,
        slots: &[Slot<D>],
        slot_at: &[u32],
        a: (usize, usize),
    ) -> ((usize, usize), usize) {
        let ja = slot_at[self.place(a)] as usize;
        prefetch(&slots[ja]);
        (a, ja)
    }

    /// A uniform inner pixel.
    #[inline(always)]
    fn draw_pixel(&self, rng: &mut Rng) -> (usize, usize) {
        let x = self.columns.start + rng.index(self.columns.len());
        (x, self.inner.start + rng.index(self.inner.len()))
    }

    /// A uniform inner pixel drawn for a later attempt, its place in `slot_at` fetched.
    #[inline(always)]
    fn draw_ahead(&self, rng: &mut Rng, slot_at: &[u32]) -> (usize, usize) {
        let a = self.draw_pixel(rng);
        prefetch(&slot_at[self.place(a)]);
        a
    }

    /// Up to `candidates` partners' records for value `sa`, each drawn as one unsteered partner
    /// is (a loop rather than `find_map`, which was not inlined).
    #[inline(always)]
    fn draw_partners<const D: usize>(&self, rng: &mut Rng, sa: &[f32; D], out: &mut Partners) {
        out.len = 0;
        for _ in 0..self.candidates {
            for _ in 0..PARTNER_TRIES {
                if let Some(j) = self.input.values.draw_slot(rng, sa, self.own) {
                    out.records[out.len] = j;
                    out.len += 1;
                    break;
                }
            }
        }
    }

    /// One attempt for pixel a (its value's record `ja`) and the partners' records `drawn`:
    /// the best rated partner (the first, unsteered), its ΔE and the Metropolis step, the swap
    /// applied to the copy and the records.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn attempt<const D: usize, const TOR: bool, B: RegionBuffer>(
        &self,
        rng: &mut Rng,
        (strip, slots, slot_at): (&mut B, &mut [Slot<D>], &mut [u32]),
        (ax, ay): (usize, usize),
        ja: usize,
        drawn: &Partners,
        terms: &mut TermBuffers,
        out: &mut TileOutcome,
    ) {
        let input = self.input;
        let (sa, fa) = (slots[ja].value, slots[ja].field);
        let (mut partner, mut best) = (None, f32::INFINITY);
        for &j in drawn.as_slice() {
            // An own value is in an inner row (both pixels of every swap are).
            if slots[j].xy() == (ax, ay) {
                continue;
            }
            if self.balance.is_none() {
                partner = Some(j);
                break;
            }
            let score = Balance::rate::<D>(&fa, &slots[j].field, &sa, &slots[j].value);
            if partner.is_none() || score < best {
                (partner, best) = (Some(j), score);
            }
        }
        let Some(jb) = partner else {
            return;
        };
        let (bx, by) = slots[jb].xy();
        debug_assert!(self.inner.contains(&by));
        let sb = slots[jb].value;
        // Both rows are inner rows of one band, which span less than half the torus: the row
        // offset needs no wrapping; nor does the column offset within a block.
        let ox = if self.full_width {
            wrap_offset(ax, bx, input.planes.width())
        } else {
            bx as i32 - ax as i32
        };
        let oy = by as i32 - ay as i32;
        let strip_ref: &B = strip;
        let d = if let Some(table) = input.local.get(ox, oy) {
            delta_fused::<D, TOR, _>(strip_ref, table, (ax, ay), &sa, &sb, input.inv_s2, terms)
        } else if let (Some(window), 0.0) = (input.local.window(), input.kernel.weight(ox, oy)) {
            delta_fused::<D, TOR, _>(strip_ref, window, (ax, ay), &sa, &sb, input.inv_s2, terms)
                + delta_fused::<D, TOR, _>(
                    strip_ref,
                    window,
                    (bx, by),
                    &sb,
                    &sa,
                    input.inv_s2,
                    terms,
                )
        } else {
            // Within each other's window but beyond the partner radius (a few offsets at the
            // window's edge): rare for a value move, and given up here.
            return;
        };
        if accepts(rng, d, input.temperature) {
            strip.swap_local::<D>((ax, ay), (bx, by));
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
            slot_at.swap(self.place((ax, ay)), self.place((bx, by)));
            out.delta += d;
            out.swaps
                .push((self.global((ax, ay)), self.global((bx, by))));
        }
    }
}

/// Up to [`MAX_VALUE_CANDIDATES`] partners' records of one attempt.
#[derive(Clone, Copy, Debug, Default)]
struct Partners {
    records: [usize; MAX_VALUE_CANDIDATES],
    len: usize,
}

impl Partners {
    #[inline(always)]
    fn as_slice(&self) -> &[usize] {
        &self.records[..self.len]
    }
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
