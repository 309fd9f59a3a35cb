//! Blue-noise sample masks: the [`Mask`] type, the paper's energy and its incremental change,
//! the simulated annealer, and the void-and-cluster baseline.

mod anneal;
mod balance;
mod config;
pub mod converge;
mod delta;
mod energy;
mod generate;
mod grid;
mod kernel;
mod ordered;
mod parallel;
mod params;
mod planes;
mod simd;
mod terms;
mod value_moves;
mod void_cluster;

pub use anneal::{Annealer, ANNEALER_REVISION};
pub use config::{
    AnnealConfig, Budget, Proposal, Schedule, StepStats, ValueMoves, DEFAULT_LOCAL_RADIUS,
    DEFAULT_VALUE_CANDIDATES, MAX_LOCAL_RADIUS, MAX_THREADS, MAX_VALUE_CANDIDATES,
    MAX_VALUE_NEIGHBOURS,
};
pub use delta::swap_delta_scalar;
pub use energy::{energy_exact, energy_fast, EnergyEstimate, FastEnergy};
pub use generate::{generate, generate_with_progress, GenerateSpec, Generated, Method};
pub use grid::{check_shape, grid_shape, unit_f32, Init, Mask, BELOW_ONE, MAX_DIM, MAX_SIDE};
pub use kernel::{
    sample_term_f64, ImageKernel, DEFAULT_ANNEAL_TOLERANCE, DEFAULT_TOLERANCE, MAX_KERNEL_WORK,
};
pub use ordered::curve_key;
pub use params::{
    EnergyParams, SampleDistance, DEFAULT_SIGMA_IMAGE, DEFAULT_SIGMA_SAMPLE, MAX_SIGMA, MIN_SIGMA,
};
pub use simd::{set_simd_max, simd_level, simd_supported, SimdLevel};
pub use void_cluster::{void_and_cluster, DEFAULT_VAC_SIGMA, MAX_VAC_PIXELS};
