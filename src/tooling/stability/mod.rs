//! The numerical-stability sweep: the energy evaluators and the annealer run over extreme
//! parameters (σ_i from 0.05 to 1000, σ_s from 1e-4 to 1000, d = 1..8, masks from 1×1 to
//! 512×512, plain and toroidal sample distances), each case checked for finite, non-negative
//! energies, the fast energy's error bound, the running energy's drift over many swaps, the
//! permutation invariant and the calibrated temperature, or else a specific rejection.
//!
//! [`Plan::full`] is what `bluenoise stability` runs and docs/stability.md records;
//! [`Plan::quick`] is the smaller form the tests run.

mod case;
mod plan;
mod table;

pub use case::{run_case, Case, CaseResult, Outcome, DRIFT_LIMIT};
pub use plan::Plan;
pub use table::{markdown_table, splice_generated, summary, Summary, BEGIN_MARK, END_MARK};
