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
//! by a random number of rows each phase. On masks above 256² the bands are also cut across, into
//! column bands of 256 (blocks of 128 × 256 pixels, shifted by a random number of columns too),
//! so that a worker's copy of its block stays in its core's cache; what follows for rows holds
//! for a block's columns as well. The last R rows of each band are a *gap*, read by the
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

mod layout;
mod strips;
mod tiles;

pub(crate) use layout::Tiling;
pub(crate) use strips::ValuePhaseInput;
pub(crate) use tiles::PhaseInput;
