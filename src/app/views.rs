//! The plain value types that the explorer's state groups and panels share: a plotted
//! [`Series`], one mask's [`MaskViews`], an [`Imported`] mask and the two masks the views can
//! show ([`Masks`], with the one accessor of the views shown). They hold data only (no
//! worker, no explorer), so every module can use them without importing the explorer.

use eframe::egui;
use std::sync::Arc;

use egui::TextureHandle;

use super::analysis_worker::Analysis;
use super::settings::{Channel, MaskSource};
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

/// The two masks the views can show, each with its views: the annealed one (the current run's
/// latest snapshot) and the imported one.
#[derive(Default)]
pub struct Masks {
    /// The annealed mask's views.
    pub annealed: MaskViews,
    /// The imported mask and its views, once one was imported.
    pub imported: Option<Imported>,
}

impl Masks {
    /// The views of `source`'s mask (`None`: Imported, and nothing was imported).
    pub fn of(&self, source: MaskSource) -> Option<&MaskViews> {
        match source {
            MaskSource::Annealed => Some(&self.annealed),
            MaskSource::Imported => self.imported.as_ref().map(|i| &i.views),
        }
    }

    /// [`Self::of`], to change.
    pub fn of_mut(&mut self, source: MaskSource) -> Option<&mut MaskViews> {
        match source {
            MaskSource::Annealed => Some(&mut self.annealed),
            MaskSource::Imported => self.imported.as_mut().map(|i| &mut i.views),
        }
    }

    /// True when the panels show the imported mask: it is chosen and there is one.
    pub fn shows_imported(&self, source: MaskSource) -> bool {
        source == MaskSource::Imported && self.imported.is_some()
    }

    /// The views the panels show when `source` is chosen: its mask's, or the annealed mask's
    /// while Imported is chosen and nothing was imported (settings saved after an import
    /// open that way; [`Self::of`] then has no mask to export or preview).
    pub fn shown(&self, source: MaskSource) -> &MaskViews {
        self.of(source).unwrap_or(&self.annealed)
    }

    /// [`Self::shown`], to change.
    pub fn shown_mut(&mut self, source: MaskSource) -> &mut MaskViews {
        match (source, &mut self.imported) {
            (MaskSource::Imported, Some(i)) => &mut i.views,
            _ => &mut self.annealed,
        }
    }
}
