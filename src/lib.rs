//! # bluenoise
//!
//! Blue-noise dithered sampling (Georgiev & Fajardo 2016): build blue-noise sample masks by
//! simulated annealing, analyse their spectra, and render with them.
//!
//! The core modules ([`mask`], [`spectrum`], [`sampling`], [`render`], [`io`]) are synchronous
//! and step-wise; they never use threads of their own, channels or egui. The `app` module (the
//! egui explorer, feature `gui`) and [`cli`] drive them.
#![warn(missing_docs)]
// `unsafe` appears only in `mask::simd`: the calls of the AVX2 and AVX-512 builds of a hot
// loop, each made only after the CPU check (see that module).
#![deny(unsafe_code)]

pub mod error;
pub mod io;
pub mod mask;
pub mod render;
pub mod rng;
pub mod sampling;
pub mod spectrum;
pub mod stability;
pub mod tooling;

#[cfg(feature = "gui")]
pub mod app;
pub mod cli;

pub use error::{Error, Result};
pub use mask::{EnergyParams, Init, Mask, SampleDistance};
