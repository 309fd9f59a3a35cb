//! Frame sequences: a scene rendered at k samples per pixel per frame, each frame with its own
//! samples ([`FrameMethod`]), accumulated by a temporal filter ([`Accumulate`]) as a real-time
//! renderer with TAA does, and measured per frame ([`FrameRecord`]).
//!
//! ```
//! use bluenoise::mask::Mask;
//! use bluenoise::render::{Accumulate, FrameMethod, FrameRenderer, SceneId};
//! let scene = SceneId::SoftShadows.scene();
//! let mask = Mask::stratified(8, 8, scene.dim(), 1).unwrap();
//! let mut r = FrameRenderer::new(
//!     &scene, 16, 12, 1, FrameMethod::Golden(mask), Accumulate::ema(0.1).unwrap(), 7,
//! ).unwrap();
//! for _ in 0..4 {
//!     r.render_frame();
//! }
//! assert_eq!(r.frames(), 4);
//! assert_eq!(r.image().width, 16);
//! ```

mod accumulate;
mod measure;
mod method;
mod sequence;
#[cfg(test)]
mod tests;

pub use accumulate::Accumulate;
pub use measure::{flicker, measure_frames, FrameMeter, FrameRecord};
pub use method::{generalised_golden, rd_alpha, FrameMethod};
pub use sequence::{
    check_sequence_frames, FrameRenderer, FrameStats, MAX_FRAME_SPP, MAX_SEQUENCE_FRAMES,
};
