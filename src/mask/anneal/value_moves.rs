//! Swap partners drawn in value space ("value moves").
//!
//! A local proposal pairs a pixel with a neighbour, whose value is usually far from its own: a
//! large change, mostly rejected once the mask is cold, and a value travels only by such
//! steps, a few pixels at a time. A value move pairs pixel a with the pixel, anywhere in the
//! mask, that holds one of the values nearest to a's: a small change of both neighbourhoods
//! that is often accepted, and that carries a value across the mask in one step. Mixed with
//! local proposals they lower the energy and the low-frequency power far faster than local
//! proposals alone (docs/notes/value-moves.md, "Value moves").
//!
//! The values never change during an anneal (swaps permute them), so they are indexed once: a
//! grid of cells over the value space, each listing the values inside it. A value move draws
//! a point uniformly in the box of side 2/c around a's value (c cells per axis, reflected at
//! the borders of [0, 1)^d for the plain distance, wrapped for the toroidal one) and takes a
//! uniformly drawn value of the cell that point falls in; c is chosen so that the box holds
//! about `neighbours` values. The pixel holding a value is tracked through every swap.

use crate::error::{Error, Result};
use crate::mask::sample_mask::Mask;
use crate::rng::Rng;

/// Largest `neighbours` of [`ValueMoves`].
pub const MAX_VALUE_NEIGHBOURS: usize = 4096;

/// The default `candidates` of [`ValueMoves`]: steered value moves. Three leave less
/// low-frequency power than two at the same energy; four raise the energy
/// (docs/notes/value-moves.md, "Strips share their gaps; three candidates").
pub const DEFAULT_VALUE_CANDIDATES: usize = 3;

/// Up to this many pixels (128×128) [`ValueMoves::neighbours`] is the count of values a partner
/// is drawn from; above, the count grows with the pixels.
pub const NEIGHBOURS_PIXELS: usize = 16_384;

/// Largest `candidates` of [`ValueMoves`].
pub const MAX_VALUE_CANDIDATES: usize = 16;

/// Swap partners drawn in value space, mixed with the [`crate::mask::Proposal`]s: with probability
/// `fraction` an attempt pairs its first pixel with the pixel, anywhere in the mask, holding a
/// value drawn from about the `neighbours` values nearest its own (see
/// the value index below). Small, often accepted changes that carry values across the mask in
/// one step: far faster convergence than local proposals alone (BENCHMARKS.md, "Quality").
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct ValueMoves {
    /// Probability that an attempt is a value move (0 turns them off, 1 leaves no local
    /// proposals).
    pub fraction: f64,
    /// About how many of the nearest values a partner is drawn from (1..=4096) in a mask of up
    /// to 128×128 pixels; a larger mask draws from the same share of the value space, so from
    /// proportionally more values ([`ValueMoves::neighbours_for`]).
    pub neighbours: usize,
    /// Partners drawn per value move (1..=16). With more than one the move is *steered*: it
    /// tries the partner whose swap lowers the mask's low-frequency content most, to first
    /// order (`mask::anneal::steering`); 1 draws one partner.
    pub candidates: usize,
}

impl ValueMoves {
    /// No value moves: every partner comes from the [`crate::mask::Proposal`].
    pub const OFF: ValueMoves = ValueMoves {
        fraction: 0.0,
        neighbours: 64,
        candidates: 1,
    };

    /// How many of the nearest values a partner is drawn from in a mask of `pixels` pixels:
    /// `neighbours` up to 128 × 128 = 16 384 pixels, in proportion to the pixels above. A fixed
    /// count would shrink the box of values drawn from as the mask grows, until a move between
    /// two of its nearly equal values changes little: at 1024² d = 2 the default schedule ended at
    /// E/E_random 0.9666 with 64 values against 0.9648 with 4096
    /// (docs/notes/annealer.md, "A million pixels").
    pub fn neighbours_for(&self, pixels: usize) -> f64 {
        self.neighbours as f64 * (pixels as f64 / NEIGHBOURS_PIXELS as f64).max(1.0)
    }

    /// Whether the moves are steered (on, with more than one candidate partner).
    pub fn steered(&self) -> bool {
        self.fraction > 0.0 && self.candidates > 1
    }

    /// Checks both fields, naming a bad value.
    pub fn validate(&self) -> Result<()> {
        if !(0.0..=1.0).contains(&self.fraction) {
            return Err(Error::invalid(
                "value_fraction",
                self.fraction,
                "must be between 0 and 1",
            ));
        }
        if !(1..=MAX_VALUE_NEIGHBOURS).contains(&self.neighbours) {
            return Err(Error::invalid(
                "value_neighbours",
                self.neighbours,
                format!("must be between 1 and {MAX_VALUE_NEIGHBOURS}"),
            ));
        }
        if !(1..=MAX_VALUE_CANDIDATES).contains(&self.candidates) {
            return Err(Error::invalid(
                "value_candidates",
                self.candidates,
                format!("must be between 1 and {MAX_VALUE_CANDIDATES}"),
            ));
        }
        Ok(())
    }
}

impl Default for ValueMoves {
    fn default() -> Self {
        ValueMoves {
            fraction: 0.7,
            neighbours: 64,
            candidates: DEFAULT_VALUE_CANDIDATES,
        }
    }
}

/// The value grid has at most this many cells per value.
const MAX_CELLS_PER_VALUE: f64 = 2.0;

/// The values of a mask in a grid of value space, and which pixel holds each.
#[derive(Clone, Debug)]
pub(crate) struct ValueIndex {
    dim: usize,
    /// Cells per axis.
    cells: usize,
    toroidal: bool,
    /// The cell of each value id (value ids are the pixels of the mask the index was built
    /// from).
    cell_of: Vec<u32>,
    /// Every value id, sorted by cell.
    all: CellLists,
    /// Which pixel holds each value id, through every swap (while `tracked`).
    holders: Holders,
    /// Whether [`ValueIndex::swap`] keeps `holders` (not needed where every value move runs in
    /// strips, which keep their own record).
    tracked: bool,
}

impl ValueIndex {
    /// The index of `mask`'s values, with boxes of about `neighbours` values (e.g.
    /// [`ValueMoves::neighbours_for`] the mask's pixels).
    pub fn new(mask: &Mask, neighbours: f64, toroidal: bool) -> Self {
        let (n, dim) = (mask.pixel_count(), mask.dim());
        // A box of side 2/c holds (2/c)^d · n values on average.
        let ideal = 2.0 * (n as f64 / neighbours.max(1.0)).powf(1.0 / dim as f64);
        let mut cells = ideal.floor().max(1.0) as usize;
        while cells > 1 && (cells as f64).powi(dim as i32) > MAX_CELLS_PER_VALUE * n as f64 {
            cells -= 1;
        }
        let cell_of: Vec<u32> = (0..n)
            .map(|p| cell_index(mask.pixel(p), cells) as u32)
            .collect();
        let mut index = ValueIndex {
            dim,
            cells,
            toroidal,
            cell_of,
            all: CellLists::default(),
            holders: Holders {
                pixel_of: (0..n as u32).collect(),
                value_at: (0..n as u32).collect(),
            },
            tracked: true,
        };
        let mut all = CellLists::default();
        index.subset(0..n as u32, &mut all, None);
        index.all = all;
        index
    }

    /// A partner for the pixel whose value is `s`: the pixel holding a value drawn near `s`
    /// (possibly the pixel itself). `None` when the drawn cell is empty.
    #[inline]
    pub fn propose(&self, rng: &mut Rng, s: &[f32]) -> Option<usize> {
        debug_assert!(self.tracked, "an untracked index knows no holders");
        Some(self.holders.pixel(self.draw(rng, s)?))
    }

    /// The id of a value drawn near `s` (see the module documentation); `None` when the drawn
    /// cell is empty. Which pixel holds it is up to the caller's record of the swaps
    /// (the index keeps its own, for [`ValueIndex::propose`]).
    #[inline]
    pub fn draw(&self, rng: &mut Rng, s: &[f32]) -> Option<u32> {
        self.draw_in(rng, s, &self.all)
    }

    /// As [`ValueIndex::draw`], among the values of `subset` only.
    #[inline(always)]
    pub fn draw_in(&self, rng: &mut Rng, s: &[f32], subset: &CellLists) -> Option<u32> {
        self.draw_slot(rng, s, subset).map(|j| subset.id(j))
    }

    /// As [`ValueIndex::draw_in`], the drawn value's place in `subset` (see
    /// [`CellLists::id`]) instead of its id: the same draws.
    #[inline(always)]
    pub fn draw_slot(&self, rng: &mut Rng, s: &[f32], subset: &CellLists) -> Option<usize> {
        let c = self.cells as f64;
        let mut cell = 0usize;
        for k in (0..self.dim).rev() {
            let u = s[k] as f64 + (2.0 * rng.next_f64() - 1.0) / c;
            let u = if self.toroidal {
                u.rem_euclid(1.0)
            } else if u < 0.0 {
                -u
            } else if u >= 1.0 {
                2.0 - u
            } else {
                u
            };
            cell = cell * self.cells + axis_cell(u, self.cells);
        }
        let (lo, hi) = (subset.start[cell] as usize, subset.start[cell + 1] as usize);
        if lo == hi {
            return None;
        }
        Some(lo + rng.index(hi - lo))
    }

    /// Sorts the value ids `ids` by cell into `out` (a counting sort, in the order of `ids`
    /// within a cell, reusing `out`'s buffers), for [`ValueIndex::draw_in`]; the index's own
    /// lists are this sort of every id. With `places`, also writes there the place in `out` of
    /// each id, in the order of `ids` (see [`CellLists::id`]).
    pub fn subset(
        &self,
        ids: impl Iterator<Item = u32> + Clone,
        out: &mut CellLists,
        places: Option<&mut Vec<u32>>,
    ) {
        let cells: Vec<u32> = ids.clone().map(|id| self.cell_of[id as usize]).collect();
        let mut own = Vec::new();
        let places = places.unwrap_or(&mut own);
        self.sort_cells(&cells, out, places);
        out.members.clear();
        out.members.resize(cells.len(), 0);
        for (id, &j) in ids.zip(places.iter()) {
            out.members[j as usize] = id;
        }
    }

    /// The cell of value `s` (the cell [`ValueIndex::subset`] files the value under).
    #[inline(always)]
    pub fn cell_of_value(&self, s: &[f32]) -> u32 {
        cell_index(s, self.cells) as u32
    }

    /// The counting sort of [`ValueIndex::subset`] from the values' cells (`cells[i]`, e.g. by
    /// [`ValueIndex::cell_of_value`]) instead of their ids: `out`'s cell boundaries, without
    /// the ids (a caller that keeps its own record per place, as a strip does), and the place
    /// of value i in `places[i]`. The same places as `subset` of the same values in the same
    /// order.
    pub fn sort_cells(&self, cells: &[u32], out: &mut CellLists, places: &mut Vec<u32>) {
        let total = self.cells.pow(self.dim as u32);
        out.start.clear();
        out.start.resize(total + 1, 0);
        out.members.clear();
        for &c in cells {
            out.start[c as usize + 1] += 1;
        }
        for i in 0..total {
            out.start[i + 1] += out.start[i];
        }
        let mut fill = out.start[..total].to_vec();
        places.clear();
        places.extend(cells.iter().map(|&c| {
            let j = fill[c as usize];
            fill[c as usize] += 1;
            j
        }));
    }

    /// Records that pixels `a` and `b` swapped their values.
    #[inline]
    pub fn swap(&mut self, a: usize, b: usize) {
        if self.tracked {
            self.holders.swap(a, b);
        }
    }

    /// The index without its record of which pixel holds each value, for runs whose value
    /// moves all run in strips (each strip keeps its own record): swaps are then not recorded,
    /// and [`ValueIndex::propose`] must not be called.
    pub fn untracked(mut self) -> Self {
        self.tracked = false;
        self
    }
}

/// Some of an index's values sorted by cell (see [`ValueIndex::subset`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct CellLists {
    /// Values of cell i: `members[start[i]..start[i + 1]]`.
    start: Vec<u32>,
    members: Vec<u32>,
}

impl CellLists {
    /// How many values the subset holds.
    pub fn len(&self) -> usize {
        self.start.last().map_or(0, |&n| n as usize)
    }

    /// The value id at place `slot` (0..len).
    #[inline(always)]
    pub fn id(&self, slot: usize) -> u32 {
        self.members[slot]
    }
}

/// A record of which pixel holds each value id, kept through swaps.
#[derive(Clone, Debug)]
pub(crate) struct Holders {
    pixel_of: Vec<u32>,
    value_at: Vec<u32>,
}

impl Holders {
    /// The pixel holding value id `id`.
    #[inline(always)]
    pub fn pixel(&self, id: u32) -> usize {
        self.pixel_of[id as usize] as usize
    }

    /// The value id pixel `p` holds.
    #[cfg(test)]
    pub fn value_at(&self, p: usize) -> u32 {
        self.value_at[p]
    }

    /// Records that pixels `a` and `b` swapped their values.
    #[inline]
    pub fn swap(&mut self, a: usize, b: usize) {
        let (ia, ib) = (self.value_at[a], self.value_at[b]);
        self.value_at.swap(a, b);
        self.pixel_of[ia as usize] = b as u32;
        self.pixel_of[ib as usize] = a as u32;
    }
}

/// The cell of value `v` in a grid of `cells` per axis (last axis slowest).
fn cell_index(v: &[f32], cells: usize) -> usize {
    v.iter()
        .rev()
        .fold(0, |cell, &x| cell * cells + axis_cell(x as f64, cells))
}

/// The cell along one axis of a coordinate in [0, 1).
#[inline]
fn axis_cell(u: f64, cells: usize) -> usize {
    ((u * cells as f64) as usize).min(cells - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partners_hold_near_values_and_follow_the_swaps() {
        let mut mask = Mask::stratified(64, 64, 2, 3).unwrap();
        let mut index = ValueIndex::new(&mask, 32.0, false);
        let mut rng = Rng::new(9);
        // Scramble, keeping the index in step.
        for _ in 0..5000 {
            let (a, b) = (rng.index(4096), rng.index(4096));
            mask.swap_pixels(a, b);
            index.swap(a, b);
        }
        // The box's half side is 1/c = about √(32/4096)/2 ≈ 0.044 (c = 22 here): every partner's
        // value lies within one box half side plus one cell (the drawn point's cell) of a's
        // per coordinate, and the partners of one value are many different pixels.
        let c = index.cells as f32;
        assert_eq!(index.cells, 22);
        let mut partners = std::collections::HashSet::new();
        let a = 1234;
        for _ in 0..2000 {
            let Some(b) = index.propose(&mut rng, mask.pixel(a)) else {
                continue;
            };
            for k in 0..2 {
                let d = (mask.pixel(a)[k] - mask.pixel(b)[k]).abs();
                assert!(d <= 2.0 / c + 1e-6, "coordinate {k}: {d}");
            }
            partners.insert(b);
        }
        // About (2/c)² · 4096 ≈ 34 values are reachable; nearly all should be drawn.
        assert!(partners.len() >= 20, "{}", partners.len());
        // Swaps keep value_at and pixel_of inverse.
        for p in 0..4096 {
            let holders = &index.holders;
            assert_eq!(holders.pixel_of[holders.value_at[p] as usize] as usize, p);
        }
    }

    #[test]
    fn larger_masks_draw_from_the_same_share_of_the_value_space() {
        let moves = ValueMoves::default();
        assert_eq!(moves.neighbours_for(64 * 64), 64.0);
        assert_eq!(moves.neighbours_for(128 * 128), 64.0);
        assert_eq!(moves.neighbours_for(1024 * 1024), 4096.0);
        // The grid's cells per axis then stay those of 128×128 (d = 2: 2·√(n/k) = 32).
        for side in [128, 256, 512] {
            let mask = Mask::stratified(side, side, 2, 1).unwrap();
            let index = ValueIndex::new(&mask, moves.neighbours_for(side * side), false);
            assert_eq!(index.cells, 32, "{side}²");
        }
    }

    #[test]
    fn every_cell_lists_exactly_its_values() {
        let mask = Mask::stratified(16, 16, 3, 5).unwrap();
        let index = ValueIndex::new(&mask, 8.0, true);
        assert_eq!(index.all.members.len(), 256);
        let total = index.cells.pow(3);
        assert!(total as f64 <= MAX_CELLS_PER_VALUE * 256.0);
        for cell in 0..total {
            let (lo, hi) = (index.all.start[cell], index.all.start[cell + 1]);
            for &id in &index.all.members[lo as usize..hi as usize] {
                assert_eq!(cell_index(mask.pixel(id as usize), index.cells), cell);
            }
        }
    }

    #[test]
    fn draws_in_a_subset_return_only_its_values_near_the_point() {
        let mask = Mask::stratified(64, 64, 2, 4).unwrap();
        let index = ValueIndex::new(&mask, 64.0, false);
        // The values of the pixels in rows 10..30, as a strip's inner rows.
        let ids: Vec<u32> = (10 * 64..30 * 64)
            .map(|p| index.holders.value_at(p))
            .collect();
        let (mut subset, mut places) = (CellLists::default(), Vec::new());
        index.subset(ids.iter().copied(), &mut subset, Some(&mut places));
        assert_eq!(subset.len(), ids.len());
        // Each id's place holds that id.
        assert_eq!(places.len(), ids.len());
        for (&id, &j) in ids.iter().zip(&places) {
            assert_eq!(subset.id(j as usize), id);
        }
        let inside: std::collections::HashSet<u32> = ids.iter().copied().collect();
        let mut rng = Rng::new(4);
        let c = index.cells as f32;
        let (mut hits, mut empty) = (std::collections::HashSet::new(), 0);
        let a = mask.pixel(77).to_vec();
        for _ in 0..4000 {
            let Some(id) = index.draw_in(&mut rng, &a, &subset) else {
                empty += 1;
                continue;
            };
            assert!(inside.contains(&id), "{id} is not in the subset");
            for (k, (&x, &y)) in a.iter().zip(mask.pixel(id as usize)).enumerate() {
                let d = (x - y).abs();
                assert!(d <= 2.0 / c + 1e-6, "coordinate {k}: {d}");
            }
            hits.insert(id);
        }
        // A box holds about 64 values, 20/64 of them in the subset: about 20 distinct ones.
        assert!(hits.len() >= 10, "{}", hits.len());
        assert!(empty < 400, "{empty} draws found an empty cell");
        // Sorting again into the same buffers gives the same lists.
        let before = subset.members.clone();
        index.subset(ids.iter().copied(), &mut subset, None);
        assert_eq!(before, subset.members);
    }
}
