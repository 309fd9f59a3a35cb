//! Annealing spatiotemporal masks ([`crate::mask::Volume`]): T frames, each a blue 2-D mask,
//! every pixel's sequence over the frames blue as well (or adapted to a temporal filter).
//!
//! Two energies ([`VolumeEnergy`]): the paper's carried to volumes (`paper`: the 2-D energy in
//! every frame plus a temporal term over each pixel's frames, `temporal`), and the
//! filter-adapted one of Donnelly et al. 2024 (`filtered`: the squared response to a spatial and
//! a temporal filter, `filters`). Swaps stay within a frame, so every frame keeps its start's
//! histogram (stratified by default). A one-frame volume of the paper's energy is the 2-D mask
//! of the same settings, made by the 2-D annealer.

mod annealer;
mod filtered;
mod filters;
mod paper;
mod spec;
mod temporal;

#[cfg(test)]
mod tests;

/// Versions the swaps the volume annealer makes for a given seed and spec (recorded in volume
/// sidecars beside [`crate::mask::ANNEALER_REVISION`], which makes one-frame volumes); bump it
/// whenever a change alters them. 1: the first volumes (24 December 2026); 2: visits of 4
/// attempts per pixel, a step of one phase, the temporal ΔE in SIMD lanes (25 December).
pub const VOLUME_ANNEALER_REVISION: u32 = 2;

pub use annealer::{
    generate_volume, generate_volume_with_progress, GeneratedVolume, VolumeAnnealer, VolumeStats,
};
pub use filters::{
    Combine, Filter, AUTOCORRELATION_TOLERANCE, MAX_BINOMIAL_ORDER, MAX_FILTER_WIDTH,
};
pub use spec::{VolumeEnergy, VolumeSpec, VolumeStart, DEFAULT_SIGMA_TIME};
pub use temporal::{check_sigma_time, MAX_SIGMA_TIME};
