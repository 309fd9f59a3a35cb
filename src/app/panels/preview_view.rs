//! The progressive preview: a toggle over the registry's samplers (Blue / White / None /
//! Optimised / Heitz 2019 / ZSobol / OpenQMC's / the lattices), split view, where to stop (spp) and
//! one pass at a time, the paper's blue-vs-white figure at 1 and 9 spp, spp and pass time of
//! each image, and error against time once a reference exists.

use eframe::egui;
use egui::{ComboBox, TextureHandle, Ui, Vec2};

use super::super::frames_state::FramesState;
use super::super::key_state::KeyRun;
use super::super::preview_state::PreviewState;
use super::super::preview_worker::{scene_dims, scene_list, KEPT_SPP};
use super::super::settings::{PreviewMode, PreviewSettings};
use super::frames_view::FramesPanel;
use super::pixels::{factor, zoom_control, ExactImage};
use super::plots::{legend, log_points, plot, Entry};
use super::Action;
use crate::sampling::SamplerKind;

const RESOLUTIONS: [usize; 4] = [128, 256, 384, 512];

/// Where the preview can stop, in samples per pixel (9 is the paper's second column).
pub const STOP_SPP: [u32; 9] = [1, 2, 4, 8, 9, 16, 32, 64, 256];

/// The button that shows the paper's figure.
pub const PAPER_FIGURE: &str = "Blue vs white at 1 and 9 spp";

/// The Preview tab and the overview's preview: writes the preview settings (toggle, split
/// view, scene, size, where to stop); reads the preview's images and errors and, for the
/// captions, the keys and the shown mask's d; asks for the preview to follow.
pub struct PreviewPanel<'a> {
    /// The preview's settings.
    pub settings: &'a mut PreviewSettings,
    /// The preview's images, kept images and error curves.
    pub preview: &'a PreviewState,
    /// The Frames mode's images and figures.
    pub frames: &'a FramesState,
    /// The optimised keys (the Optimised caption).
    pub keys: &'a KeyRun,
    /// The d of the mask the views show (the Blue caption when it cannot render).
    pub mask_dim: Option<usize>,
    /// What the panel asks for.
    pub actions: &'a mut Vec<Action>,
}

/// Height of the error plot on the preview tab, in points.
const ERROR_PLOT_HEIGHT: f32 = 220.0;
/// Space between side-by-side images, in points.
const IMAGE_GAP: f32 = 8.0;
/// Height kept under each image for its caption, in points.
const CAPTION_HEIGHT: f32 = 24.0;

/// How a table's sampler goes on past the spp it was made for, for the caption ("" within it):
/// the keys' spp, and the target spp of Heitz's table and of the lattices' N.
fn beyond_table(mode: SamplerKind, spp: u32, keys_spp: u32, heitz_spp: u32) -> String {
    match mode {
        SamplerKind::Optimised if spp > keys_spp => format!(
            " (past its {keys_spp}-sample block each pixel goes on in the aligned group of \
             blocks around it: unbiased, blue only within the block)"
        ),
        SamplerKind::Lattice | SamplerKind::LatticePaper if spp > heitz_spp => format!(
            " (past its {heitz_spp} points each further {heitz_spp} passes shift the lattice by \
             a random vector shared by all pixels: unbiased, blue only within the first)"
        ),
        SamplerKind::Heitz2019 if spp as usize >= crate::sampling::HEITZ_SAMPLES => format!(
            " (stopped: the table holds {} samples a pixel)",
            crate::sampling::HEITZ_SAMPLES
        ),
        SamplerKind::Heitz2019 if spp > heitz_spp => {
            format!(" (the table is blue for its first {heitz_spp} samples; unbiased past them)")
        }
        _ => String::new(),
    }
}

/// The accessible name of an accumulation's image (tests find it by this).
pub fn image_name(mode: SamplerKind) -> String {
    format!("{} image", mode.label())
}

impl PreviewPanel<'_> {
    /// The tab: the images sized so that they and the error plot fit without scrolling
    /// (the scroll area only matters in windows too small for the smallest images).
    pub fn ui(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            let view = &mut self.settings.view;
            ui.label("Preview:");
            ui.selectable_value(view, PreviewMode::Progressive, "Progressive")
                .on_hover_text("One still image, one sample per pixel more every pass");
            ui.selectable_value(view, PreviewMode::Frames, "Frames")
                .on_hover_text(
                    "Frame sequences as a real-time renderer makes them: k spp per frame, \
                 accumulated by a temporal filter, two methods side by side",
                );
        });
        if self.settings.view == PreviewMode::Frames {
            ui.horizontal_wrapped(|ui| self.scene_controls(ui));
            FramesPanel {
                settings: self.settings,
                frames: self.frames,
                actions: self.actions,
            }
            .ui(ui);
            return;
        }
        self.controls(ui);
        let images = self.images();
        egui::ScrollArea::vertical().show(ui, |ui| {
            // The space the images and their captions may take: the rest goes to the error
            // plot and its legend.
            let height = (ui.available_height() - ERROR_PLOT_HEIGHT - 90.0).max(120.0);
            images.ui(ui, egui::vec2(ui.available_width(), height));
            images.error_plot(ui, ERROR_PLOT_HEIGHT);
        });
    }

    /// What draws the images and the error plot (reading only).
    pub fn images(&self) -> PreviewImages<'_> {
        PreviewImages {
            settings: self.settings,
            preview: self.preview,
            keys: self.keys,
            mask_dim: self.mask_dim,
        }
    }

    /// Scene, resolution, mask refresh and the toggle.
    pub fn controls(&mut self, ui: &mut Ui) {
        // The toggle on rows of its own (twelve samplers wrap), then the rest: a unit placed
        // after the last toggle would overflow the column instead of wrapping.
        ui.horizontal_wrapped(|ui| {
            let p = &mut *self.settings;
            for mode in explorer_kinds() {
                ui.selectable_value(&mut p.mode, mode, mode.label())
                    .on_hover_text(format!("Show the image made with {}", mode.description()));
            }
        });
        ui.horizontal_wrapped(|ui| {
            let p = &mut *self.settings;
            // One unit, so that "against" never wraps away from its dropdown.
            ui.horizontal(|ui| {
                ui.checkbox(&mut p.split, "Split view").on_hover_text(
                    "The shown accumulation and another side by side, at the same spp",
                );
                ComboBox::from_label("against")
                    .selected_text(p.compare.label())
                    .show_ui(ui, |ui| {
                        for mode in explorer_kinds() {
                            ui.selectable_value(&mut p.compare, mode, mode.label());
                        }
                    });
            });
            self.scene_controls(ui);
            ui.checkbox(&mut self.settings.auto_refresh, "Follow the annealer");
        });
        stop_controls(self.settings, self.actions, ui);
        ui.horizontal(|ui| {
            let mut render = self.settings.render;
            if ui.checkbox(&mut render, "Render passes").changed() {
                self.actions.push(Action::SetPreviewRendering(render));
            }
            if ui
                .button("Use current mask")
                .on_hover_text("Restart the blue accumulation with the mask shown now")
                .clicked()
            {
                self.actions.push(Action::RefreshPreviewMask);
            }
        });
    }

    /// Zoom, scene and size (shared by the progressive preview and the Frames mode); a new
    /// scene or size starts the preview again.
    fn scene_controls(&mut self, ui: &mut Ui) {
        let before = (self.settings.scene.clone(), self.settings.resolution);
        let p = &mut *self.settings;
        zoom_control(ui, "preview-zoom", &mut p.zoom);
        ComboBox::from_label("Scene")
            .selected_text(p.scene.clone())
            .show_ui(ui, |ui| {
                for (name, d) in scene_list() {
                    ui.selectable_value(&mut p.scene, name.clone(), format!("{name} (d = {d})"));
                }
            });
        ComboBox::from_label("Size")
            .selected_text(format!("{0}×{0}", p.resolution))
            .show_ui(ui, |ui| {
                for r in RESOLUTIONS {
                    ui.selectable_value(&mut p.resolution, r, format!("{r}×{r}"));
                }
            });
        let p = &*self.settings;
        if p.scene != before.0 {
            self.actions.push(Action::ApplySettings); // the scene may change d
        }
        if (p.scene.clone(), p.resolution) != before {
            self.actions.push(Action::ConfigurePreview);
        }
    }
}

/// Where to stop, one pass at a time, and the paper's figure (the Preview and Samplers tabs).
pub fn stop_controls(settings: &mut PreviewSettings, actions: &mut Vec<Action>, ui: &mut Ui) {
    let mut stop = settings.max_spp;
    ui.horizontal_wrapped(|ui| {
        ui.label("Stop at");
        for n in STOP_SPP {
            ui.selectable_value(&mut stop, Some(n), format!("{n} spp"));
        }
        ui.selectable_value(&mut stop, None, "Run on")
            .on_hover_text("Keep adding passes");
        if ui
            .button("Step one pass")
            .on_hover_text("Pause the passes and add one sample per pixel to every image")
            .clicked()
        {
            actions.push(Action::StepPreview);
        }
        let mut paper = settings.paper_figure;
        if ui
            .toggle_value(&mut paper, PAPER_FIGURE)
            .on_hover_text(
                "The paper's comparison: blue-noise and white-noise offsets side by side at \
                 1 and at 9 samples per pixel",
            )
            .changed()
        {
            settings.paper_figure = paper;
            if paper {
                // Both rows need 9 passes, rendering.
                if stop.is_some_and(|s| s < 9) {
                    stop = Some(9);
                }
                if !settings.render {
                    actions.push(Action::SetPreviewRendering(true));
                }
            }
        }
    });
    if stop != settings.max_spp {
        actions.push(Action::SetPreviewStop(stop));
    }
}

/// The preview's images, their captions and the error plot: reads the preview settings, the
/// preview's images and errors, the keys and the shown mask's d.
#[derive(Clone, Copy)]
pub struct PreviewImages<'a> {
    /// The preview's settings.
    pub settings: &'a PreviewSettings,
    /// The preview's images, kept images and error curves.
    pub preview: &'a PreviewState,
    /// The optimised keys (the Optimised caption).
    pub keys: &'a KeyRun,
    /// The d of the mask the views show (the Blue caption when it cannot render).
    pub mask_dim: Option<usize>,
}

impl PreviewImages<'_> {
    /// Words about one accumulation.
    fn caption(&self, mode: SamplerKind) -> String {
        let keys = self.keys;
        let keys_spp = keys.target_spp(self.settings.target_spp);
        let name = match mode {
            SamplerKind::Blue | SamplerKind::White | SamplerKind::None => {
                format!("{} offsets", mode.label())
            }
            SamplerKind::Optimised if keys.keys.is_some() && keys.keys_progressive => {
                format!("Progressive keys (≤ {keys_spp} spp)")
            }
            SamplerKind::Optimised => format!("Optimised keys ({keys_spp} spp)"),
            SamplerKind::Heitz2019 => {
                format!("Heitz 2019 ({} spp table)", self.settings.target_spp)
            }
            other if other.per_spp() => {
                format!("{} ({} spp)", other.label(), self.settings.target_spp)
            }
            other => other.label().to_owned(),
        };
        if let Some(s) = &self.preview.slots[mode.index()] {
            let past = beyond_table(mode, s.spp, keys_spp as u32, self.settings.target_spp);
            return format!(
                "{name} · {} spp{past} · pass {:.1} ms · {:.2} s",
                s.spp,
                s.pass_seconds * 1e3,
                s.total_seconds
            );
        }
        let d = scene_dims(&self.settings.scene).unwrap_or(0);
        match mode {
            SamplerKind::Blue => match self.mask_dim {
                Some(m) if m != d => {
                    format!("Blue needs a mask with d = {d}; this one has d = {m}")
                }
                _ => "Blue offsets · waiting for a mask".to_owned(),
            },
            SamplerKind::Optimised => match (&keys.keys, keys.keys_running()) {
                (_, true) => "Optimised keys · optimising (Samplers tab)".to_owned(),
                (Some(k), false) if k.dim() != d => format!(
                    "Optimised keys have d = {}; the scene needs d = {d}: optimise again",
                    k.dim()
                ),
                _ => "Optimised keys · none yet: \"Optimise keys\" on the Samplers tab".to_owned(),
            },
            SamplerKind::Lattice => self.lattice_caption(&name, d),
            SamplerKind::LatticePaper => match (other_check(mode, d, self.settings), self.mask_dim)
            {
                (Err(why), _) => format!("{name} cannot render this scene: {why}"),
                (Ok(()), Some(m)) if m != d => {
                    format!("{name} needs a mask with d = {d}; this one has d = {m}")
                }
                _ => format!("{name} · waiting for a mask"),
            },
            // The registry's limits say why a sampler cannot serve the scene.
            other => match other_check(other, d, self.settings) {
                Err(why) => format!("{name} cannot render this scene: {why}"),
                Ok(()) => format!("{name} · starting"),
            },
        }
    }

    /// Why the Lattice accumulation has no image: the registry's limits, or what its mask (the
    /// Samplers tab's "Optimise keys" anneals it after the keys) lacks.
    fn lattice_caption(&self, name: &str, d: usize) -> String {
        let keys = self.keys;
        let target = self.settings.target_spp as usize;
        if let Err(why) = other_check(SamplerKind::Lattice, d, self.settings) {
            return format!("{name} cannot render this scene: {why}");
        }
        match &keys.lattice_mask {
            _ if keys.keys_running() => {
                format!("{name} · its mask is annealed after the keys (Samplers tab)")
            }
            _ if keys.lattice_running() => format!("{name} · annealing its mask (Samplers tab)"),
            Some(m) if m.mask.dim() != d => format!(
                "{name}: its mask has d = {}; the scene needs d = {d}: \"Optimise keys\" again",
                m.mask.dim()
            ),
            Some(m) if m.spp != target => format!(
                "{name}: its mask was annealed for {} spp; the target is {target} spp: \
                 \"Optimise keys\" again",
                m.spp
            ),
            Some(_) => format!("{name} · starting"),
            None => format!(
                "{name} · no mask yet: \"Optimise keys\" on the Samplers tab anneals one after \
                 the keys"
            ),
        }
    }

    /// A render pixel for pixel at `factor` screen pixels per pixel, cropped to `cell` (it
    /// pans where larger), or an empty square of that size while there is none.
    fn exact(&self, ui: &mut Ui, texture: Option<&TextureHandle>, name: &str, z: u32, cell: Vec2) {
        let texels = [self.settings.resolution, self.settings.resolution];
        match texture {
            Some(t) => {
                ExactImage {
                    texture: t.id(),
                    texels: t.size(),
                    repeat: 1,
                    name,
                }
                .show(ui, z, cell);
            }
            None => {
                let ppp = ui.ctx().pixels_per_point();
                let size = (egui::vec2(texels[0] as f32, texels[1] as f32) * z as f32 / ppp)
                    .min(cell.max(egui::vec2(16.0, 16.0)));
                let (rect, _) = ui.allocate_exact_size(size, egui::Sense::hover());
                ui.painter()
                    .rect_filled(rect, 0.0, ui.visuals().extreme_bg_color);
            }
        }
    }

    /// One accumulation's latest image at `z` in `cell`, with its caption.
    pub fn image(&self, ui: &mut Ui, mode: SamplerKind, z: u32, cell: Vec2) {
        ui.vertical(|ui| {
            let texture = self.preview.slots[mode.index()]
                .as_ref()
                .map(|s| &s.texture);
            self.exact(ui, texture, &image_name(mode), z, cell);
            ui.add(egui::Label::new(self.caption(mode)).wrap());
        });
    }

    /// Blue and white at each of [`KEPT_SPP`]: the paper's figure, every image at `z`.
    fn paper_figure(&self, ui: &mut Ui, z: u32, cell: Vec2) {
        let stop = self.settings.max_spp;
        for spp in KEPT_SPP {
            ui.horizontal_top(|ui| {
                for mode in [SamplerKind::Blue, SamplerKind::White] {
                    ui.vertical(|ui| {
                        let name = format!("{} at {spp} spp", mode.label());
                        self.exact(ui, self.preview.kept(mode, spp), &name, z, cell);
                        ui.label(match stop {
                            Some(s) if s < spp => format!(
                                "{} offsets at {spp} spp: not rendered, the preview stops at \
                                 {s} spp",
                                mode.label()
                            ),
                            _ => format!("{} offsets at {spp} spp", mode.label()),
                        });
                    });
                    ui.add_space(IMAGE_GAP);
                }
            });
        }
    }

    /// The image(s) in `space` points (captions included), every one at the same whole zoom.
    pub fn ui(&self, ui: &mut Ui, space: Vec2) {
        let p = self.settings;
        let texels = [p.resolution, p.resolution];
        let (columns, rows) = match (p.paper_figure, p.split) {
            (true, _) => (2.0, KEPT_SPP.len() as f32),
            (false, true) => (2.0, 1.0),
            (false, false) => (1.0, 1.0),
        };
        let cell = egui::vec2(
            (space.x - IMAGE_GAP * (columns - 1.0)) / columns,
            space.y / rows - CAPTION_HEIGHT,
        )
        .max(egui::vec2(32.0, 32.0));
        let z = factor(ui, p.zoom, texels, cell);
        if p.paper_figure {
            self.paper_figure(ui, z, cell);
        } else if p.split {
            if p.mode == p.compare {
                ui.small(
                    "Both sides show the same accumulation: choose another after \"against\".",
                );
            }
            ui.horizontal_top(|ui| {
                self.image(ui, p.mode, z, cell);
                ui.add_space(IMAGE_GAP);
                self.image(ui, p.compare, z, cell);
            });
        } else {
            self.image(ui, p.mode, z, cell);
        }
    }

    /// RMSE (solid) and low-pass RMSE (dashed) against render time, per offset mode; the
    /// legend below the plot.
    pub fn error_plot(&self, ui: &mut Ui, height: f32) {
        let all = &self.preview.errors;
        if all.iter().all(Vec::is_empty) {
            ui.small(if self.preview.reference_ready {
                "Error against time appears after the next passes."
            } else {
                "Error against time appears once the scene's reference image exists."
            });
            return;
        }
        ui.label("Error against render time (log-log)");
        let modes: Vec<SamplerKind> = explorer_kinds()
            .filter(|m| !all[m.index()].is_empty())
            .collect();
        let entries: Vec<(SamplerKind, Entry, Entry)> = modes
            .iter()
            .map(|&m| {
                let c = mode_colour(m);
                (
                    m,
                    Entry::solid(format!("{} RMSE", m.label()), c),
                    Entry::dashed(format!("{} low-pass RMSE", m.label()), c),
                )
            })
            .collect();
        plot("preview-error", height, true, true)
            .x_axis_label("render seconds")
            .y_axis_label("error")
            .show(ui, |p| {
                for (mode, rmse_entry, low_entry) in &entries {
                    let errors = &all[mode.index()];
                    let rmse: Vec<[f64; 2]> = errors.iter().map(|e| [e.seconds, e.rmse]).collect();
                    let low: Vec<[f64; 2]> =
                        errors.iter().map(|e| [e.seconds, e.lowpass_rmse]).collect();
                    p.line(rmse_entry.line(log_points(&rmse, true, true)));
                    p.line(low_entry.line(log_points(&low, true, true)));
                }
            });
        legend(ui, entries.iter().flat_map(|(_, rmse, low)| [rmse, low]));
    }
}

/// The registry's limits for `mode` on a scene of `d` at the target spp.
fn other_check(
    mode: SamplerKind,
    d: usize,
    settings: &PreviewSettings,
) -> crate::error::Result<()> {
    mode.check(d.max(1), settings.target_spp as usize)
}

/// The samplers the explorer shows, in toggle order (the registry's).
pub fn explorer_kinds() -> impl Iterator<Item = SamplerKind> {
    SamplerKind::ALL.into_iter().filter(|k| k.in_explorer())
}

/// Colours of the samplers that have none of their own, by registry index.
const PALETTE: [egui::Color32; 6] = [
    egui::Color32::from_rgb(240, 90, 90),
    egui::Color32::from_rgb(170, 140, 110),
    egui::Color32::from_rgb(60, 200, 200),
    egui::Color32::from_rgb(240, 220, 80),
    egui::Color32::from_rgb(250, 140, 190),
    egui::Color32::from_rgb(150, 150, 150),
];

/// The colour of a sampler's lines in the error plot: the first five and the lattice with the
/// paper's mask keep theirs, the others take one of [`PALETTE`] by their place in the registry.
pub fn mode_colour(mode: SamplerKind) -> egui::Color32 {
    match mode {
        SamplerKind::Blue => egui::Color32::from_rgb(90, 150, 240),
        SamplerKind::White => egui::Color32::from_rgb(225, 225, 225),
        SamplerKind::None => egui::Color32::from_rgb(230, 160, 60),
        SamplerKind::Optimised => egui::Color32::from_rgb(110, 200, 90),
        SamplerKind::Heitz2019 => egui::Color32::from_rgb(200, 110, 220),
        // Its place in the registry would give it ZSobol's colour.
        SamplerKind::LatticePaper => egui::Color32::from_rgb(120, 120, 255),
        other => PALETTE[other.index() % PALETTE.len()],
    }
}
