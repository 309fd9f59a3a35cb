//! The paper's energy and its change under a swap: energy parameters, the truncated image
//! kernel, the padded planes the hot loops read, the vectorisable sample terms, ΔE, the full
//! energy, and the run-time choice of instruction set.

pub(crate) mod delta;
pub(crate) mod dispatch;
pub(crate) mod kernel;
pub(crate) mod params;
pub(crate) mod planes;
pub(crate) mod terms;
pub(crate) mod total;
