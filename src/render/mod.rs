//! Scenes that declare the sample dimensions they consume, a progressive CPU renderer, reference
//! images and error metrics.
//!
//! ```
//! use bluenoise::render::{Renderer, SceneId};
//! use bluenoise::sampling::Offsets;
//! let scene = SceneId::SoftShadows.scene();
//! let mut r = Renderer::new(&scene, 32, 24, Offsets::White { seed: 1 }, 7).unwrap();
//! let stats = r.add_pass();
//! assert_eq!(stats.passes, 1);
//! assert_eq!(r.image_srgb().dimensions(), (32, 24));
//! ```

mod frames;
mod geometry;
mod image;
mod integrator;
mod masks;
mod metrics;
mod oracle;
mod reference;
mod renderer;
mod scene;
mod scene_json;
mod scenes;

pub use frames::{
    check_sequence_frames, flicker, generalised_golden, measure_frames, rd_alpha, Accumulate,
    FrameMeter, FrameMethod, FrameRecord, FrameRenderer, FrameStats, MAX_FRAME_SPP,
    MAX_SEQUENCE_FRAMES,
};
pub use geometry::{concentric_disk, cosine_hemisphere, tangent_basis, Ray, Shape};
pub use image::{encode_srgb, LinearImage};
pub use masks::{blue_mask, blue_mask_path, blue_mask_spec, DEFAULT_MASK_SIDE};
pub use metrics::{
    blur_wrapped, error_spectrum, lowpass_rmse, measure, rmse, ErrorMetrics, RadialSpectrum,
    DEFAULT_LOWPASS_SIGMA, MAX_LOWPASS_SIGMA,
};
pub use oracle::{oracle_keys, oracle_volume, OracleSpec, VolumeOracleSpec, VOLUME_ORACLE_FRAMES};
pub use reference::{
    reference_key, reference_renderer, render_reference, ReferenceCache, ReferenceHeader,
    DEFAULT_REFERENCE_SPP, REFERENCE_FORMAT,
};
pub use renderer::{PassStats, Renderer, DEFAULT_PATTERN_SIZE};
pub use scene::{
    Camera, Checker, DimensionLayout, RectLight, SampleDimension, Scene, Shading, Surface,
    ThinLens, MAX_RADIANCE,
};
pub use scenes::{scenes, SceneId};
