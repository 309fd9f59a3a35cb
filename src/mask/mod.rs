//! Blue-noise sample masks: the [`Mask`] type, the paper's energy and its incremental change,
//! the simulated annealer, and the void-and-cluster baseline.

mod grid;
mod params;

pub use grid::{check_shape, unit_f32, Init, Mask, BELOW_ONE, MAX_DIM, MAX_SIDE};
pub use params::{
    EnergyParams, SampleDistance, DEFAULT_SIGMA_IMAGE, DEFAULT_SIGMA_SAMPLE, MAX_SIGMA, MIN_SIGMA,
};
