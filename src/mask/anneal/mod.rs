//! Simulated annealing of a mask: the configuration, the Metropolis rule and schedule, the
//! proposals (local swaps, value moves and their index, steering), the sequential annealer and
//! the tiled one (parallel tiles for local swaps, strips for value moves).

mod annealer;
pub(crate) mod config;
pub(crate) mod metropolis;
pub(crate) mod model;
pub(crate) mod proposals;
mod sequential;
mod state;
pub(crate) mod steering;
mod tiled;
mod tiling;
pub(crate) mod value_moves;

pub use annealer::{Annealer, ANNEALER_REVISION};
pub use config::{
    AnnealConfig, Budget, Proposal, Schedule, StepStats, DEFAULT_LOCAL_RADIUS, MAX_LOCAL_RADIUS,
    MAX_THREADS,
};
pub use value_moves::{
    ValueMoves, DEFAULT_VALUE_CANDIDATES, MAX_VALUE_CANDIDATES, MAX_VALUE_NEIGHBOURS,
};
