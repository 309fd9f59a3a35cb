//! Blue-noise sample masks: the [`Mask`] type and its starting masks, the paper's energy and
//! its incremental change, the simulated annealer, and [`generate`], one call from a
//! description to a finished mask.
//!
//! The modules form layers, each using only those below it: `sample_mask` (the type), `starts`
//! (white, stratified, void-and-cluster, ordered), `energy` (parameters, kernel, planes, terms,
//! ΔE, the full energy, SIMD dispatch), `anneal` (configuration, Metropolis rule and schedule,
//! proposals, value index, steering, the sequential and tiled annealers), then `generate`.

mod anneal;
pub(crate) mod energy;
mod generate;
pub(crate) mod rd;
mod sample_mask;
pub(crate) mod starts;
mod volume;
mod volume_anneal;

#[cfg(test)]
mod golden;

pub use anneal::{
    AnnealConfig, Annealer, Budget, Proposal, Schedule, StepStats, ValueMoves, ANNEALER_REVISION,
    DEFAULT_LOCAL_RADIUS, DEFAULT_VALUE_CANDIDATES, MAX_LOCAL_RADIUS, MAX_THREADS,
    MAX_VALUE_CANDIDATES, MAX_VALUE_NEIGHBOURS,
};
pub use energy::kernel::{
    ImageKernel, DEFAULT_ANNEAL_TOLERANCE, DEFAULT_TOLERANCE, MAX_KERNEL_WORK,
};
pub use energy::params::{
    EnergyParams, SampleDistance, DEFAULT_SIGMA_IMAGE, DEFAULT_SIGMA_SAMPLE, MAX_SIGMA, MIN_SIGMA,
};
pub use energy::total::{energy_exact, energy_fast, EnergyEstimate, FastEnergy};
pub use generate::{generate, generate_with_progress, GenerateSpec, Generated, Generation, Method};
pub(crate) use rd::rd_point;
pub use rd::{generalised_golden, rd_alpha, wrap_add};
pub(crate) use sample_mask::{check_shape, unit_f32};
pub use sample_mask::{Mask, BELOW_ONE, MAX_DIM, MAX_SIDE};
pub use starts::{grid_shape, void_and_cluster, Init, DEFAULT_VAC_SIGMA, MAX_VAC_PIXELS};
pub use volume::{check_frames, Volume, DEFAULT_FRAMES, MAX_FRAMES};
pub use volume_anneal::{
    check_sigma_time, generate_volume, generate_volume_with_progress, Combine, Filter,
    GeneratedVolume, VolumeAnnealer, VolumeEnergy, VolumeSpec, VolumeStart, VolumeStats,
    AUTOCORRELATION_TOLERANCE, DEFAULT_SIGMA_TIME, MAX_BINOMIAL_ORDER, MAX_FILTER_WIDTH,
    MAX_SIGMA_TIME, VOLUME_ANNEALER_REVISION,
};
