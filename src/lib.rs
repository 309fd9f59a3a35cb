//! # bluenoise
//!
//! Blue-noise dithered sampling (Georgiev & Fajardo 2016): build blue-noise sample masks by
//! simulated annealing, analyse their spectra, and render with them.
//!
//! A renderer that gives every pixel the same d-dimensional sample pattern, toroidally shifted
//! by a per-pixel offset, turns its error into blue noise when the offsets come from a mask
//! whose neighbouring pixels hold values far apart. Make one with [`mask::generate`], write
//! it with [`io::write_mask`] (or read one with [`io::read_mask`]) and look a pixel's offset up
//! with [`Mask::at_wrapped`]:
//!
//! ```
//! use bluenoise::mask::{generate, GenerateSpec};
//! use bluenoise::sampling::{wrap_add, Pattern};
//!
//! // A 16×16 mask of 2-D offsets (small, so the example runs fast; 64² or 128² for real use).
//! let spec = GenerateSpec {
//!     width: 16,
//!     height: 16,
//!     dim: 2,
//!     seed: 7,
//!     ..GenerateSpec::default()
//! };
//! let mask = generate(&spec)?;
//! assert_eq!((mask.width(), mask.height(), mask.dim()), (16, 16, 2));
//!
//! // The pattern every pixel shares, shifted by pixel (100, 37)'s offset (the mask tiles).
//! let pattern = Pattern::new(4, 2, 1)?;
//! let offset = mask.at_wrapped(100, 37);
//! let sample: Vec<f32> = pattern
//!     .point(0)
//!     .iter()
//!     .zip(offset)
//!     .map(|(&p, &o)| wrap_add(p, o))
//!     .collect();
//! assert!(sample.iter().all(|v| (0.0..1.0).contains(v)));
//! # Ok::<(), bluenoise::Error>(())
//! ```
//!
//! Where to start: [`mask::generate`] (a 2-D mask from a [`mask::GenerateSpec`]) or
//! [`mask::generate_volume`] (a spatiotemporal volume from a [`mask::VolumeSpec`]);
//! [`sampling::SamplerKind`], the one list of samplers (the paper's offsets and the per-pixel
//! samplers), each built into a [`sampling::Sampler`]; [`render::Renderer`] (a still image,
//! pass by pass) and [`render::FrameRenderer`] (frames accumulated by a temporal filter).
//!
//! Conventions: mask values lie in [0, 1)^d, stored row-major with the dimensions interleaved;
//! image distances wrap on the torus, so masks tile; every random choice comes from an explicit
//! seed, and a seed gives the same mask on every machine and for any thread count ≥ 2.
//!
//! The core modules ([`mask`], [`spectrum`], [`sampling`], [`render`], [`io`]) are synchronous
//! and step-wise; they never use threads of their own, channels or egui. The `app` module (the
//! egui explorer, feature `gui`) and the command line (`cli`, the binary's, hidden from these
//! docs) drive them; [`tooling`] holds the benchmark and
//! sweep tooling behind `bluenoise bench` and `bluenoise stability`.
#![warn(missing_docs)]
// `unsafe` appears in two places, each allowed where it stands with a SAFETY comment:
// `simd` (the calls of the AVX2 and AVX-512 builds of a hot loop, each made only
// after the CPU check) and, in the explorer, `app::worker::lower_this_threads_priority` (one
// `sched_setscheduler` call on Linux).
#![deny(unsafe_code)]

pub mod error;
pub mod io;
pub mod mask;
pub(crate) mod metropolis;
pub mod render;
pub mod rng;
pub mod sampling;
pub(crate) mod simd;
pub mod spectrum;
pub mod tooling;

#[cfg(feature = "gui")]
pub mod app;
#[doc(hidden)]
pub mod cli;

pub use error::{Error, Result};
pub use mask::{EnergyParams, Init, Mask, SampleDistance};
