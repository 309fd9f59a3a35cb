//! The preview's Frames mode: k samples per pixel per frame, the temporal filter (EMA with
//! its α, mean, the raw frame), play / pause / one frame / start again / where to stop, two
//! methods side by side at the same frame (white, static mask, golden-shifted mask, volume,
//! the registry's per-pixel samplers), and RMSE, low-pass RMSE and flicker against frame.

use eframe::egui;
use egui::{ComboBox, Ui, Vec2};

use super::super::frames_state::FramesState;
use super::super::frames_worker::FrameFigures;
use super::super::settings::{FrameChoice, FrameFilter, PreviewMode, PreviewSettings};
use super::pixels::{factor, ExactImage};
use super::plots::{legend, log_points, plot, Entry};
use super::preview_view::PAPER_FIGURE;
use super::Action;

/// Where the frames can stop.
pub const STOP_FRAMES: [u64; 7] = [8, 16, 32, 64, 128, 256, 1024];
/// Frame rates offered (`None`: as fast as they render).
const FRAME_RATES: [Option<u32>; 5] = [Some(5), Some(10), Some(30), Some(60), None];
/// Space between the two images, in points.
const IMAGE_GAP: f32 = 8.0;
/// Height kept under each image for its caption, in points.
const CAPTION_HEIGHT: f32 = 40.0;
/// Height of each plot, in points.
const PLOT_HEIGHT: f32 = 170.0;
/// The two sides' names.
const SIDES: [&str; 2] = ["Left", "Right"];
/// The two sides' colours in the plots.
const COLOURS: [egui::Color32; 2] = [
    egui::Color32::from_rgb(90, 150, 240),
    egui::Color32::from_rgb(240, 160, 60),
];

/// The accessible name of a side's image (tests find it by this).
pub fn frames_image_name(side: usize) -> String {
    format!("{} frames image", SIDES[side].to_lowercase())
}

/// The Frames mode: writes the preview's settings (its Frames part, the mode, the paper
/// figure); reads the frames' images, problems and figures; asks for a frame or a restart.
pub struct FramesPanel<'a> {
    /// The preview's settings.
    pub settings: &'a mut PreviewSettings,
    /// The frames' images and figures.
    pub frames: &'a FramesState,
    /// What the panel asks for.
    pub actions: &'a mut Vec<Action>,
}

fn rate_label(fps: Option<u32>) -> String {
    match fps {
        Some(n) => format!("{n} fps"),
        None => "Unpaced".to_owned(),
    }
}

impl FramesPanel<'_> {
    /// The controls, the two images and the plots.
    pub fn ui(&mut self, ui: &mut Ui) {
        self.controls(ui);
        egui::ScrollArea::vertical().show(ui, |ui| {
            // The plots sit side by side under the images, their legends below them.
            let height = (ui.available_height() - PLOT_HEIGHT - 110.0).max(120.0);
            self.images(ui, egui::vec2(ui.available_width(), height));
            ui.horizontal_top(|ui| {
                let width = (ui.available_width() - IMAGE_GAP) / 2.0;
                ui.vertical(|ui| {
                    ui.set_width(width);
                    self.error_plot(ui);
                });
                ui.vertical(|ui| {
                    ui.set_width(width);
                    self.flicker_plot(ui);
                });
            });
        });
    }

    fn controls(&mut self, ui: &mut Ui) {
        let f = &mut self.settings.frames;
        ui.horizontal_wrapped(|ui| {
            for (side, choice) in [(0, &mut f.left), (1, &mut f.right)] {
                ComboBox::from_label(SIDES[side])
                    .selected_text(choice.label())
                    .show_ui(ui, |ui| {
                        for c in FrameChoice::all() {
                            ui.selectable_value(choice, c, c.label());
                        }
                    });
            }
            let mut spp = f.spp.clamp(1, 64);
            if ui
                .add(egui::Slider::new(&mut spp, 1..=64).text("spp per frame"))
                .on_hover_text("Samples per pixel in each frame (k)")
                .changed()
            {
                f.spp = spp;
            }
        });
        ui.horizontal_wrapped(|ui| {
            ui.label("Filter");
            for filter in FrameFilter::ALL {
                ui.selectable_value(&mut f.filter, filter, filter.label());
            }
            ui.add_enabled(
                f.filter == FrameFilter::Ema,
                egui::Slider::new(&mut f.alpha, 0.01..=1.0)
                    .logarithmic(true)
                    .text("α"),
            )
            .on_hover_text("The EMA's weight on the new frame");
            ComboBox::from_label("Frame rate")
                .selected_text(rate_label(f.fps))
                .show_ui(ui, |ui| {
                    for r in FRAME_RATES {
                        ui.selectable_value(&mut f.fps, r, rate_label(r));
                    }
                });
        });
        ui.horizontal_wrapped(|ui| {
            let f = &mut self.settings.frames;
            ui.toggle_value(&mut f.playing, "Play")
                .on_hover_text("Render frame after frame (again: pause)");
            if ui
                .button("Step one frame")
                .on_hover_text("Pause and render one more frame of both sides")
                .clicked()
            {
                self.actions.push(Action::StepFrames);
            }
            if ui
                .button("Restart frames")
                .on_hover_text("Start both sequences again at frame 0")
                .clicked()
            {
                self.actions.push(Action::RestartFrames);
            }
            ui.label("Stop at");
            for n in STOP_FRAMES {
                ui.selectable_value(&mut f.stop, Some(n), format!("{n} frames"));
            }
            ui.selectable_value(&mut f.stop, None, "No stop")
                .on_hover_text("Keep rendering frames");
            if ui
                .button(PAPER_FIGURE)
                .on_hover_text("Back to the progressive preview and the paper's still figure")
                .clicked()
            {
                let p = &mut *self.settings;
                p.view = PreviewMode::Progressive;
                p.paper_figure = true;
                if p.max_spp.is_some_and(|s| s < 9) {
                    self.actions.push(Action::SetPreviewStop(Some(9)));
                }
                if !p.render {
                    self.actions.push(Action::SetPreviewRendering(true));
                }
            }
        });
    }

    /// Words under a side's image.
    fn caption(&self, side: usize) -> String {
        let f = &self.settings.frames;
        let choice = [f.left, f.right][side];
        let filter = match f.filter {
            FrameFilter::Ema => format!("EMA α = {:.3}", f.alpha),
            other => other.label().to_owned(),
        };
        match (&self.frames.slots[side], &self.frames.problems[side]) {
            (Some(s), _) => format!(
                "{} · frame {} · {} spp per frame · {filter} · {:.1} ms a frame",
                choice.label(),
                s.frame,
                f.spp,
                s.frame_seconds * 1e3
            ),
            (None, Some(why)) => format!("{} {why}", choice.label()),
            (None, None) => format!("{} · starting", choice.label()),
        }
    }

    /// Both sides at the same whole zoom in `space` points (captions included).
    fn images(&self, ui: &mut Ui, space: Vec2) {
        let r = self.settings.resolution;
        let cell = egui::vec2((space.x - IMAGE_GAP) / 2.0, space.y - CAPTION_HEIGHT)
            .max(egui::vec2(32.0, 32.0));
        let z = factor(ui, self.settings.zoom, [r, r], cell);
        ui.horizontal_top(|ui| {
            for side in 0..2 {
                ui.vertical(|ui| {
                    ui.set_max_width(cell.x);
                    let name = frames_image_name(side);
                    match &self.frames.slots[side] {
                        Some(s) => {
                            ExactImage {
                                texture: s.texture.id(),
                                texels: s.texture.size(),
                                repeat: 1,
                                name: &name,
                            }
                            .show(ui, z, cell);
                        }
                        None => {
                            let ppp = ui.ctx().pixels_per_point();
                            let size = (egui::vec2(r as f32, r as f32) * z as f32 / ppp)
                                .min(cell.max(egui::vec2(16.0, 16.0)));
                            let (rect, _) = ui.allocate_exact_size(size, egui::Sense::hover());
                            ui.painter()
                                .rect_filled(rect, 0.0, ui.visuals().extreme_bg_color);
                        }
                    }
                    ui.add(egui::Label::new(self.caption(side)).wrap());
                });
                if side == 0 {
                    ui.add_space(IMAGE_GAP);
                }
            }
        });
    }

    fn side_label(&self, side: usize) -> String {
        let f = &self.settings.frames;
        format!("{} ({})", SIDES[side], [f.left, f.right][side].label())
    }

    /// RMSE (solid) and low-pass RMSE (dashed) of each side's accumulated image against frame.
    fn error_plot(&self, ui: &mut Ui) {
        let figures = &self.frames.figures;
        if figures.iter().all(|f| f.iter().all(|r| r.rmse.is_none())) {
            ui.small("Error against frame appears once the scene's reference image exists.");
            return;
        }
        ui.label("Error of the shown image against frame (log-log)");
        let entries: Vec<(usize, Entry, Entry)> = (0..2)
            .map(|side| {
                let name = self.side_label(side);
                (
                    side,
                    Entry::solid(format!("{name} RMSE"), COLOURS[side]),
                    Entry::dashed(format!("{name} low-pass RMSE"), COLOURS[side]),
                )
            })
            .collect();
        let series = |side: usize, pick: fn(&FrameFigures) -> Option<f64>| -> Vec<[f64; 2]> {
            figures[side]
                .iter()
                .filter_map(|r| pick(r).map(|y| [r.frame as f64, y]))
                .collect()
        };
        plot("frames-error", PLOT_HEIGHT, true, true)
            .x_axis_label("frame")
            .y_axis_label("error")
            .show(ui, |p| {
                for (side, rmse, low) in &entries {
                    p.line(rmse.line(log_points(&series(*side, |r| r.rmse), true, true)));
                    p.line(low.line(log_points(&series(*side, |r| r.lowpass_rmse), true, true)));
                }
            });
        legend(ui, entries.iter().flat_map(|(_, a, b)| [a, b]));
    }

    /// The RMS change of each side's shown image from one frame to the next.
    fn flicker_plot(&self, ui: &mut Ui) {
        let figures = &self.frames.figures;
        if figures
            .iter()
            .all(|f| f.iter().all(|r| r.flicker.is_none()))
        {
            ui.small("Flicker against frame appears from the second frame on.");
            return;
        }
        ui.label("Flicker (RMS change since the previous frame, log-log)");
        let entries: Vec<Entry> = (0..2)
            .map(|side| Entry::solid(format!("{} flicker", self.side_label(side)), COLOURS[side]))
            .collect();
        plot("frames-flicker", PLOT_HEIGHT, true, true)
            .x_axis_label("frame")
            .y_axis_label("flicker")
            .show(ui, |p| {
                for (side, entry) in entries.iter().enumerate() {
                    let points: Vec<[f64; 2]> = figures[side]
                        .iter()
                        .filter_map(|r| r.flicker.map(|y| [r.frame as f64, y]))
                        .collect();
                    p.line(entry.line(log_points(&points, true, true)));
                }
            });
        legend(ui, entries.iter());
    }
}
