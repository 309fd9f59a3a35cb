//! Per-frame error figures of a sequence: RMSE and low-pass RMSE of the accumulated image and
//! of the raw frame against the reference, and flicker.

use super::sequence::{check_sequence_frames, FrameRenderer};
use crate::error::Result;
use crate::render::image::LinearImage;
use crate::render::metrics::{measure, ErrorMetrics};

/// The figures of one frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FrameRecord {
    /// The frame's index t (0 for the first).
    pub frame: u64,
    /// The accumulated image against the reference.
    pub accumulated: ErrorMetrics,
    /// The raw frame against the reference.
    pub raw: ErrorMetrics,
    /// RMS change of the accumulated image since the previous frame (none at frame 0).
    pub flicker: Option<f64>,
    /// RMS change of the raw frame since the previous one (none at frame 0).
    pub raw_flicker: Option<f64>,
}

/// RMS over all pixels and channels of `b − a` (linear RGB, in f64): the flicker between two
/// consecutive images. Fails on images of different sizes or non-finite values.
pub fn flicker(a: &LinearImage, b: &LinearImage) -> Result<f64> {
    // The RMSE of b with a as its reference is exactly this RMS, with the same checks.
    crate::render::metrics::rmse(b, a)
}

/// Measures the frames of a sequence one by one against a reference, keeping the previous
/// images for the flicker.
#[derive(Clone, Debug)]
pub struct FrameMeter {
    reference: LinearImage,
    sigma: f64,
    previous: Option<(LinearImage, LinearImage)>,
}

impl FrameMeter {
    /// A meter against `reference` with the low-pass Gaussian of σ = `sigma` pixels (checked
    /// by the first measurement, as [`crate::render::lowpass_rmse`] does).
    pub fn new(reference: LinearImage, sigma: f64) -> Self {
        FrameMeter {
            reference,
            sigma,
            previous: None,
        }
    }

    /// The figures of frame `frame`, whose raw and accumulated images are given.
    pub fn record(
        &mut self,
        frame: u64,
        raw: LinearImage,
        accumulated: LinearImage,
    ) -> Result<FrameRecord> {
        let (flicker_acc, flicker_raw) = match &self.previous {
            Some((pa, pr)) => (Some(flicker(pa, &accumulated)?), Some(flicker(pr, &raw)?)),
            None => (None, None),
        };
        let record = FrameRecord {
            frame,
            accumulated: measure(&accumulated, &self.reference, self.sigma)?,
            raw: measure(&raw, &self.reference, self.sigma)?,
            flicker: flicker_acc,
            raw_flicker: flicker_raw,
        };
        self.previous = Some((accumulated, raw));
        Ok(record)
    }
}

/// Renders `frames` frames (N ≥ 1) of `renderer` from where it is and measures each against
/// `reference` (low-pass σ = `sigma`).
pub fn measure_frames(
    renderer: &mut FrameRenderer,
    frames: usize,
    reference: &LinearImage,
    sigma: f64,
) -> Result<Vec<FrameRecord>> {
    check_sequence_frames(frames)?;
    let mut meter = FrameMeter::new(reference.clone(), sigma);
    (0..frames)
        .map(|_| {
            let stats = renderer.render_frame();
            meter.record(stats.frame, renderer.raw_image(), renderer.image())
        })
        .collect()
}
