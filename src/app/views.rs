//! The plain value types that the explorer's state groups and panels share: a plotted
//! [`Series`], one mask's [`MaskViews`] and an [`Imported`] mask. They hold data only (no
//! worker, no explorer), so every module can use them without importing the explorer.

use eframe::egui;
use std::sync::Arc;

use egui::TextureHandle;

use super::analysis_worker::Analysis;
use super::settings::Channel;
use crate::mask::{Mask, Volume};

/// Most points kept per history line; older points are thinned by half when it is reached.
const MAX_HISTORY: usize = 4000;

/// A (time, value) series, thinned to stay under `MAX_HISTORY` points.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// The points.
    pub points: Vec<[f64; 2]>,
    /// Moments marked on the plot (x, what happened), e.g. a σ change.
    pub marks: Vec<(f64, String)>,
}

impl Series {
    /// Appends a point if it is finite.
    pub fn push(&mut self, x: f64, y: f64) {
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        if self.points.len() >= MAX_HISTORY {
            let mut i = 0;
            self.points.retain(|_| {
                i += 1;
                i % 2 == 0
            });
        }
        self.points.push([x, y]);
    }
}

/// Textures and figures of one mask (annealed or imported).
#[derive(Default)]
pub struct MaskViews {
    /// The mask.
    pub mask: Option<Arc<Mask>>,
    /// Its image in the chosen channel.
    pub mask_texture: Option<TextureHandle>,
    /// The single layer at the chosen level.
    pub layer_texture: Option<TextureHandle>,
    /// The latest analysis.
    pub analysis: Option<Analysis>,
    /// Spectrum images, one per dimension.
    pub spectrum_textures: Vec<TextureHandle>,
    /// Layer strip images.
    pub strip_textures: Vec<TextureHandle>,
    /// An analysis request is on its way.
    pub analysis_in_flight: bool,
    /// The mask changed since the last request.
    pub analysis_stale: bool,
    /// The layer or mask image must be rebuilt.
    pub images_stale: bool,
    /// Channel, level (bits) and dimension the images were made with.
    pub image_key: Option<(Channel, u32, usize)>,
    /// The volume whose slice [`Self::frame`] is [`Self::mask`], when the mask is a volume's.
    pub volume: Option<Arc<Volume>>,
    /// The frame t of the volume shown.
    pub frame: usize,
    /// The x–t slice image (one row y, every frame) and the (row, channel) it shows.
    pub xt_texture: Option<(TextureHandle, usize, Channel)>,
}

impl MaskViews {
    /// Shows `mask`, or for a volume (`mask` its first slice) the slice of the frame shown
    /// (kept where the new volume has it, else the last).
    pub fn set_mask(&mut self, mask: Arc<Mask>, volume: Option<Arc<Volume>>) {
        match volume {
            Some(v) => {
                let t = self.frame.min(v.frames() - 1);
                self.frame = t;
                self.mask = Some(if t == 0 { mask } else { Arc::new(v.slice(t)) });
                self.volume = Some(v);
            }
            None => {
                self.mask = Some(mask);
                self.volume = None;
                self.frame = 0;
            }
        }
        self.xt_texture = None;
        self.analysis_stale = true;
        self.images_stale = true;
    }

    /// Shows frame `t` of the volume (nothing without one, or at a frame it does not have).
    pub fn show_frame(&mut self, t: usize) {
        let Some(v) = &self.volume else { return };
        if t == self.frame || t >= v.frames() {
            return;
        }
        self.frame = t;
        self.mask = Some(Arc::new(v.slice(t)));
        self.analysis_stale = true;
        self.images_stale = true;
    }
}

/// An imported mask.
pub struct Imported {
    /// Where it came from.
    pub path: std::path::PathBuf,
    /// Its views.
    pub views: MaskViews,
}
