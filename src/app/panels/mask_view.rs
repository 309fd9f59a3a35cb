//! The mask (colour or one dimension, zoom, 2×2 tiling) and its thresholded layers, and the
//! Annealed / Imported selector every mask view shares.

use eframe::egui;
use egui::{Slider, TextureHandle, TextureOptions, Ui};

use super::super::images;
use super::super::settings::{Channel, ImageZoom, MaskSource, ViewSettings};
use super::super::views::MaskViews;
use super::pixels::{factor, zoom_control, ExactImage};
use super::Action;

/// Frames a second while a volume's frames play.
const PLAY_FPS: u32 = 8;

/// Annealed / Imported, shared by every view: writes which mask the views show and asks for
/// the preview to take it.
pub struct SourceSelector<'a> {
    /// The mask the views show.
    pub source: &'a mut MaskSource,
    /// The imported mask's file name, if one was imported.
    pub imported: Option<String>,
    /// What the selector asks for.
    pub actions: &'a mut Vec<Action>,
}

impl SourceSelector<'_> {
    /// Draws the selector.
    pub fn ui(&mut self, ui: &mut Ui) {
        let before = *self.source;
        ui.horizontal(|ui| {
            ui.label("Mask:");
            ui.selectable_value(self.source, MaskSource::Annealed, "Annealed");
            ui.add_enabled_ui(self.imported.is_some(), |ui| {
                let label = self
                    .imported
                    .as_deref()
                    .map_or("Imported (none)".to_owned(), |n| format!("Imported: {n}"));
                ui.selectable_value(self.source, MaskSource::Imported, label);
            });
        });
        if *self.source != before {
            self.actions.push(Action::RefreshPreviewMask);
        }
    }
}

/// The Mask tab (below its [`SourceSelector`]) and the overview's compact mask: writes the
/// view settings (channel, zoom, tiling, layer level and dimension) and the shown mask's
/// textures, which it rebuilds when they are stale.
pub struct MaskPanel<'a> {
    /// How the views look.
    pub view: &'a mut ViewSettings,
    /// The views of the mask shown.
    pub views: &'a mut MaskViews,
    /// The d of the run, whose views are offered before its first mask arrives (so that the
    /// controls do not change when it does).
    pub dim_hint: usize,
}

impl MaskPanel<'_> {
    /// The tab: mask, single layer and the layer strip.
    pub fn ui(&mut self, ui: &mut Ui) {
        let d = self.dim();
        self.view_controls(ui, d);
        self.frame_controls(ui);
        self.refresh_images(ui);
        let (zoom, tiled) = (self.view.mask_zoom, self.view.tiled);
        egui::ScrollArea::both().show(ui, |ui| {
            if let Some(t) = &self.views.mask_texture {
                let space = ui.available_size().max(egui::vec2(160.0, 160.0));
                draw_exact(ui, t, "mask", zoom, tiled, space);
            } else {
                ui.label("Waiting for the first mask…");
            }
            ui.separator();
            self.layers(ui);
        });
    }

    /// A compact mask view for the overview, sized to `space` points.
    pub fn compact(&mut self, ui: &mut Ui, space: f32) {
        let d = self.dim();
        self.view_controls(ui, d);
        self.frame_controls(ui);
        self.refresh_images(ui);
        let tiled = self.view.tiled;
        if let Some(t) = &self.views.mask_texture {
            draw_exact(
                ui,
                t,
                "mask",
                ImageZoom::Fit,
                tiled,
                egui::vec2(space, space),
            );
        } else {
            ui.label("Waiting for the first mask…");
        }
    }

    /// For a volume: the frame shown (a slider) and a toggle that plays the frames at
    /// [`PLAY_FPS`]; nothing for a mask.
    fn frame_controls(&mut self, ui: &mut Ui) {
        let Some(frames) = self.views.volume.as_ref().map(|v| v.frames()) else {
            return;
        };
        let mut t = self.views.frame;
        ui.horizontal(|ui| {
            ui.add(Slider::new(&mut t, 0..=frames - 1).text("Frame"))
                .on_hover_text("The slice t of the volume that every view shows");
            ui.toggle_value(&mut self.view.play_frames, "Play frames")
                .on_hover_text(format!(
                    "Show the frames one after another, {PLAY_FPS} a second"
                ));
            ui.label(format!("of {frames}"));
        });
        if self.view.play_frames {
            let period = 1.0 / PLAY_FPS as f64;
            let now = ui.input(|i| i.time);
            t = ((now / period) as usize) % frames;
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_secs_f64(period));
        }
        self.views.show_frame(t);
    }

    /// The shown mask's d ([`MaskPanel::dim_hint`] before there is one).
    fn dim(&self) -> usize {
        self.views
            .mask
            .as_ref()
            .map_or(self.dim_hint.max(1), |m| m.dim())
    }

    /// Rebuilds the mask and layer textures when they are stale.
    fn refresh_images(&mut self, ui: &Ui) {
        let (channel, level, dim) = (self.view.channel, self.view.level, self.view.spectrum_dim);
        let wanted = (channel, level.to_bits(), dim);
        let views = &mut *self.views;
        let Some(mask) = views.mask.clone() else {
            return;
        };
        if !views.images_stale && views.image_key == Some(wanted) {
            return;
        }
        views.images_stale = false;
        views.image_key = Some(wanted);
        let set = |slot: &mut Option<TextureHandle>, name: &str, image| match slot {
            Some(t) => t.set(image, TextureOptions::NEAREST_REPEAT),
            None => {
                *slot = Some(
                    ui.ctx()
                        .load_texture(name, image, TextureOptions::NEAREST_REPEAT),
                )
            }
        };
        set(
            &mut views.mask_texture,
            "mask",
            images::mask_image(&mask, channel),
        );
        set(
            &mut views.layer_texture,
            "layer",
            images::layer_image(&mask, dim, level),
        );
    }

    /// Channel, zoom and tiling controls.
    fn view_controls(&mut self, ui: &mut Ui, d: usize) {
        let v = &mut *self.view;
        ui.horizontal_wrapped(|ui| {
            ui.label("Show:");
            if d <= 3 {
                ui.selectable_value(
                    &mut v.channel,
                    Channel::Colour,
                    if d == 1 { "Grey" } else { "Colour" },
                );
            } else if v.channel == Channel::Colour {
                v.channel = Channel::Dim(0);
            }
            for k in 0..d {
                ui.selectable_value(&mut v.channel, Channel::Dim(k), format!("dim {k}"));
            }
            zoom_control(ui, "mask-zoom", &mut v.mask_zoom);
            ui.checkbox(&mut v.tiled, "Tile 2×2");
        });
        if let Channel::Dim(k) = v.channel {
            if k >= d {
                v.channel = Channel::Dim(0);
            }
        }
    }

    /// The single layer at the chosen level and the strip of fixed levels.
    fn layers(&mut self, ui: &mut Ui) {
        ui.heading("Thresholded layers");
        let d = self.dim();
        let v = &mut *self.view;
        ui.horizontal(|ui| {
            ui.add(Slider::new(&mut v.level, 0.01..=0.99).text("Level"));
            if d > 1 {
                ui.label("of");
                for k in 0..d {
                    ui.selectable_value(&mut v.spectrum_dim, k, format!("dim {k}"));
                }
            }
        });
        v.spectrum_dim = v.spectrum_dim.min(d - 1);
        let views = &*self.views;
        if let Some(t) = &views.layer_texture {
            let space = egui::vec2(ui.available_width().max(160.0), 320.0);
            draw_exact(ui, t, "layer", ImageZoom::Fit, false, space);
        }
        let Some(analysis) = &views.analysis else {
            return;
        };
        ui.label(format!(
            "Strip (dim {} < t; LF = low-frequency power):",
            analysis.layer_dim
        ));
        // At 1×: a strip of thumbnails that wraps rather than shrinking the layers.
        ui.horizontal_wrapped(|ui| {
            for (i, ((t, _, lf), texture)) in analysis
                .layers
                .iter()
                .zip(&views.strip_textures)
                .enumerate()
            {
                ui.vertical(|ui| {
                    let name = format!("layer strip {i}");
                    draw_exact(
                        ui,
                        texture,
                        &name,
                        ImageZoom::Times(1),
                        false,
                        egui::Vec2::INFINITY,
                    );
                    ui.small(format!("t = {t} · LF {lf:.3}"));
                });
            }
        });
    }
}

/// Draws a mask-sized texture pixel for pixel at `zoom` in `space` points, tiled 2×2 if asked
/// (both copies at the same whole zoom).
pub fn draw_exact(
    ui: &mut Ui,
    texture: &TextureHandle,
    name: &str,
    zoom: ImageZoom,
    tiled: bool,
    space: egui::Vec2,
) {
    let image = ExactImage {
        texture: texture.id(),
        texels: texture.size(),
        repeat: if tiled { 2 } else { 1 },
        name,
    };
    let z = factor(ui, zoom, image.shown_texels(), space);
    image.show(ui, z, space);
}
