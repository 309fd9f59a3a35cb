//! Internals the benchmarks, tests and research examples reach into: the plain scalar ΔE (the
//! reference every fast path is tested against), the value-space curve of the ordered start,
//! the exact sample term, and the cap on the hot loops' instruction set. Only with the
//! `research` feature.

pub use crate::mask::energy::delta::swap_delta_scalar;
pub use crate::mask::energy::kernel::sample_term_f64;
pub use crate::mask::starts::curve_key;
pub use crate::simd::{set_simd_max, simd_level, simd_supported, SimdLevel};
