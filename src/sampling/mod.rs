//! Sample patterns shared by all pixels and the per-pixel toroidal shifts (Cranley-Patterson
//! rotation) that decorrelate them: blue (a tiled mask), white (iid) or none.
//!
//! Pixel (x, y) at pass k uses sample `wrap_add(pattern_b[k mod N], offset(x, y))`, where
//! pattern_b is the [`Pattern`] of block b = ⌊k / N⌋, drawn afresh for every block from the
//! render seed. See [`crate::render::Renderer`] for why this progressive order keeps blue-noise
//! offsets valuable at every pass.

mod offsets;
mod pattern;

pub use offsets::Offsets;
pub use pattern::{grid_shape, wrap_add, Pattern, MAX_PATTERN_SIZE};
