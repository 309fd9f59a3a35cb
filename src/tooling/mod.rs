//! Benchmark and sweep tooling behind `bluenoise bench`, `bluenoise analyze` and `bluenoise
//! stability`: the convergence rule, the numerical-stability sweep and its markdown table, and
//! the reference implementations and switches the benchmarks and tests compare against. Not
//! part of the library's API for renderers, and free to change with the benchmarks.

pub mod converge;
pub mod research;
pub mod stability;
