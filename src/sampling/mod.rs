//! Per-pixel samplers of the renderer.
//!
//! - The paper's ([`Offsets`]): sample patterns shared by all pixels and per-pixel toroidal
//!   shifts (Cranley-Patterson rotation) that decorrelate them: blue (a tiled mask), white
//!   (iid) or none. Pixel (x, y) at pass k uses sample `wrap_add(pattern_b[k mod N],
//!   offset(x, y))`, where pattern_b is the [`Pattern`] of block b = ⌊k / N⌋, drawn afresh for
//!   every block from the render seed. See [`crate::render::Renderer`] for why this
//!   progressive order keeps blue-noise offsets valuable at every pass.
//! - Per-pixel Owen-scrambled Sobol sequences ([`SobolKeys`], [`sobol`]) whose per-pixel keys
//!   the [`KeyOptimiser`] arranges so that the errors the pixels make on test integrands
//!   ([`TestIntegrands`]) are blue noise at a target spp.
//! - A rank-1 lattice ([`lattice`]) shifted per pixel by the paper's mask or by a mask whose
//!   values are arranged on the lattice's errors ([`ErrorMaskOptimiser`], after Belcour &
//!   Heitz 2021).
//! - Heitz et al. 2019's published tables ([`Heitz2019`]), as a comparison.
//! - Ahmed & Wonka 2020's Morton-ordered Sobol ([`ZSobol`], pbrt-v4's default) and OpenQMC's
//!   production samplers ([`OpenQmc`]), the bar a studio renderer sets.
//!
//! [`SamplerKind`] is the one list of samplers (names, labels, limits, how to build each);
//! [`Sampler`] is a built one and [`PixelSamples`] its per-pixel, per-pass values.

mod error_anneal;
mod error_mask;
mod error_volume;
mod heitz;
mod integrands;
mod key_spec;
mod keys;
pub mod lattice;
mod offsets;
mod optimise;
mod oqmc;
mod pattern;
mod registry;
pub mod sobol;
mod stream;
mod zsobol;

pub use error_anneal::KeyStats;
pub use error_mask::{ErrorMaskOptimiser, ErrorMaskSpec, ERROR_MASK_VERSION};
pub(crate) use error_volume::{frame_shifts, lattice_volume};
pub use error_volume::{
    time_lattice, volume_stats, ErrorVolumeOptimiser, ErrorVolumeSpec, DEFAULT_VOLUME_INTEGRANDS,
    ERROR_VOLUME_VERSION, MAX_ERROR_VOLUME_SPP,
};
pub use heitz::{Heitz2019, HEITZ_DIMS, HEITZ_SAMPLES, HEITZ_TILE};
pub use integrands::TestIntegrands;
pub use key_spec::KeySpec;
pub use keys::{SobolKeys, MAX_KEY_SPP};
pub use offsets::Offsets;
pub use optimise::{KeyOptimiser, KEY_OPTIMISER_VERSION};
pub use oqmc::{OpenQmc, OpenQmcVariant, OPENQMC_TILE};
pub use pattern::{grid_shape, wrap_add, Pattern, PatternKind, MAX_PATTERN_SIZE};
pub use registry::{Sampler, SamplerFamily, SamplerInputs, SamplerKind, SamplerNeeds, SppRule};
pub use stream::PixelSamples;
pub use zsobol::ZSobol;
