//! Benchmark and sweep tooling behind `bluenoise bench`, `bluenoise analyze` and `bluenoise
//! stability`: the convergence rule, the numerical-stability sweep and its markdown table, and
//! the reference implementations and switches the benchmarks and tests compare against. Not
//! part of the library's API for renderers, and free to change with the benchmarks.
//!
//! `research`'s internals exist only with the `research` feature (off by default): the
//! crate's own tests, benchmarks and research examples turn it on (Cargo.toml's
//! dev-dependency on the crate itself); a renderer using the library never sees them.

pub mod converge;
#[cfg(feature = "research")]
pub mod research;
pub mod stability;
