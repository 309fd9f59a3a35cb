//! The window layout and the `eframe::App` implementation: `logic` drains the workers,
//! `ui` draws the panels, `save` persists the settings.

use eframe::egui;
use egui::{Color32, RichText, Ui};

use super::explorer::Explorer;
use super::panels::convergence_view::{self, format_count};
use super::panels::{controls, keys_view, mask_view, preview_view, spectrum_view};
use super::settings::Tab;

impl Explorer {
    /// The top bar: run buttons and the figures that change while annealing.
    fn top_bar(&mut self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.label(RichText::new("bluenoise").strong());
            ui.separator();
            controls::run_buttons(self, ui);
            ui.separator();
            if let Some(s) = self.status() {
                ui.label(format!(
                    "{} · {} swaps · {} swaps/s · acceptance {:.2} % · drift {:.0e}",
                    s.state.label(),
                    format_count(s.swaps_tried as f64),
                    format_count(s.swaps_per_second),
                    s.acceptance * 100.0,
                    s.drift
                ));
                ui.separator();
                ui.label(format!(
                    "annealing with σ_i = {}, σ_s = {}",
                    s.params.sigma_image, s.params.sigma_sample
                ));
            } else {
                ui.label("starting…");
            }
        });
    }

    /// Errors (each dismissible), the last notice and the frame time.
    fn status_bar(&mut self, ui: &mut Ui) {
        let mut dismiss = None;
        for (i, e) in self.errors.iter().enumerate() {
            ui.horizontal(|ui| {
                ui.label(RichText::new(format!("Error: {e}")).color(ui.visuals().error_fg_color));
                if ui.small_button("Dismiss").clicked() {
                    dismiss = Some(i);
                }
            });
        }
        if let Some(i) = dismiss {
            self.errors.remove(i);
        }
        ui.horizontal(|ui| {
            if let Some(n) = self.notices.last() {
                ui.label(RichText::new(n).color(Color32::from_rgb(120, 190, 120)));
                ui.separator();
            }
            if let Some(a) = &self.anneal.views.analysis {
                ui.label(format!("analysis {:.1} ms", a.seconds * 1e3));
                ui.separator();
            }
            ui.label(format!(
                "UI {:.2} ms/frame (max {:.1} ms)",
                self.frames.mean_work().as_secs_f64() * 1e3,
                self.frames.max_work().as_secs_f64() * 1e3
            ));
        });
    }

    fn overview(&mut self, ui: &mut Ui) {
        let half_w = (ui.available_width() / 2.0 - 12.0).max(200.0);
        let half_h = (ui.available_height() / 2.0 - 12.0).max(200.0);
        let side = half_w.min(half_h - 60.0).max(120.0);
        egui::Grid::new("overview")
            .num_columns(2)
            .spacing([12.0, 12.0])
            .show(ui, |ui| {
                ui.vertical(|ui| {
                    ui.set_width(half_w);
                    mask_view::source_selector(self, ui);
                    mask_view::mask_compact(self, ui, side - 40.0);
                });
                ui.vertical(|ui| {
                    ui.set_width(half_w);
                    spectrum_view::spectrum_images(self, ui, side * 0.9);
                    spectrum_view::profiles(self, ui, (half_h - side * 0.5 - 80.0).max(90.0) * 0.6);
                });
                ui.end_row();
                ui.vertical(|ui| {
                    ui.set_width(half_w);
                    convergence_view::plots(self, ui, (half_h / 2.0 - 30.0).max(80.0));
                });
                ui.vertical(|ui| {
                    ui.set_width(half_w);
                    preview_view::preview_controls(self, ui);
                    // The controls take three rows, the caption one.
                    preview_view::preview_images(self, ui, (half_h - 150.0).max(120.0));
                });
                ui.end_row();
            });
    }

    /// Draws one tab's content (the window does this in its central panel; snapshot tests
    /// draw a tab alone, without the status bars whose figures depend on timing).
    pub fn show_tab(&mut self, ui: &mut Ui, tab: Tab) {
        match tab {
            Tab::Overview => self.overview(ui),
            Tab::Mask => mask_view::mask_tab(self, ui),
            Tab::Spectrum => spectrum_view::spectrum_tab(self, ui),
            Tab::Convergence => convergence_view::convergence_tab(self, ui),
            Tab::Preview => preview_view::preview_tab(self, ui),
            Tab::Samplers => keys_view::samplers_tab(self, ui),
        }
    }

    /// Draws the settings panel's content.
    pub fn show_controls(&mut self, ui: &mut Ui) {
        controls::side_panel(self, ui);
    }
}

/// While files are dragged over the window: a dimmed window and what dropping will do.
fn drop_hint(ctx: &egui::Context) {
    let hovered: Vec<String> = ctx.input(|i| {
        i.raw
            .hovered_files
            .iter()
            .map(|f| {
                f.path
                    .as_ref()
                    .and_then(|p| p.file_name())
                    .map_or("a file".to_owned(), |n| n.to_string_lossy().into_owned())
            })
            .collect()
    });
    let Some(first) = hovered.first() else {
        return;
    };
    let screen = ctx.content_rect();
    ctx.layer_painter(egui::LayerId::new(
        egui::Order::Foreground,
        egui::Id::unique("drop-shade"),
    ))
    .rect_filled(screen, 0.0, Color32::from_black_alpha(160));
    let more = match hovered.len() {
        1 => String::new(),
        n => format!(" (the first of {n}; the others are ignored)"),
    };
    egui::Area::new(egui::Id::unique("drop-hint"))
        .order(egui::Order::Tooltip)
        .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
        .interactable(false)
        .show(ctx, |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.label(
                    RichText::new(format!("Drop to import {first}{more}"))
                        .heading()
                        .strong(),
                );
                ui.label("a mask as .npy, 16/8-bit PNG or EXR");
            });
        });
}

impl eframe::App for Explorer {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        self.frames.begin();
        self.poll_workers();
        let dropped: Vec<std::path::PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_owned())
                .collect()
        });
        self.import_dropped(&dropped);
    }

    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        egui::Panel::top("top-bar").show(ui, |ui| self.top_bar(ui));
        egui::Panel::bottom("status-bar").show(ui, |ui| self.status_bar(ui));
        egui::Panel::left("controls")
            .default_size(270.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| controls::side_panel(self, ui));
            });
        egui::CentralPanel::default().show(ui, |ui| {
            ui.horizontal(|ui| {
                for tab in Tab::ALL {
                    ui.selectable_value(&mut self.settings.view.tab, tab, tab.label());
                }
            });
            ui.separator();
            self.show_tab(ui, self.settings.view.tab);
        });
        drop_hint(ui.ctx());
        self.frames.end();
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.settings);
    }
}
