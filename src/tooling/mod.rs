//! Benchmark tooling behind `bluenoise bench` and `bluenoise analyze`: not part of the
//! library's API for renderers, and free to change with the benchmarks.

pub mod converge;
