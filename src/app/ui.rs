//! The window layout and the `eframe::App` implementation: `logic` drains the workers,
//! `ui` draws the panels (each built from the state it borrows, see [`super::panels`]) and
//! carries out what they ask, `save` persists the settings.

use eframe::egui;
use egui::{Color32, RichText, Ui};

use super::explorer::Explorer;
use super::panels::bars::{StatusBar, TopBar};
use super::panels::controls::SidePanel;
use super::panels::convergence_view::ConvergencePanel;
use super::panels::mask_view::{MaskPanel, SourceSelector};
use super::panels::preview_view::PreviewPanel;
use super::panels::samplers_view::SamplersPanel;
use super::panels::spectrum_view::SpectrumPanel;
use super::panels::Action;
use super::settings::Tab;

/// The panels, each built from the fields of the explorer it borrows.
impl Explorer {
    fn top_bar<'a>(&'a self, actions: &'a mut Vec<Action>) -> TopBar<'a> {
        TopBar {
            status: self.anneal.status.as_ref(),
            params: self.anneal.spec.map(|s| s.params),
            actions,
        }
    }

    fn status_bar(&mut self) -> StatusBar<'_> {
        StatusBar {
            messages: &mut self.messages,
            analysis_seconds: self.masks.annealed.analysis.as_ref().map(|a| a.seconds),
            frames: &self.frames,
        }
    }

    fn side_panel<'a>(&'a mut self, actions: &'a mut Vec<Action>) -> SidePanel<'a> {
        let dim = self.run_dim();
        SidePanel {
            run: &mut self.settings.run,
            export: &mut self.settings.export,
            import: &mut self.settings.import,
            dim,
            actions,
        }
    }

    fn source_selector<'a>(&'a mut self, actions: &'a mut Vec<Action>) -> SourceSelector<'a> {
        let imported = self
            .masks
            .imported
            .as_ref()
            .and_then(|i| i.path.file_name())
            .map(|n| n.to_string_lossy().into_owned());
        SourceSelector {
            source: &mut self.settings.view.source,
            imported,
            actions,
        }
    }

    fn mask_panel(&mut self) -> MaskPanel<'_> {
        let dim_hint = self.run_dim();
        let views = self.masks.shown_mut(self.settings.view.source);
        MaskPanel {
            view: &mut self.settings.view,
            views,
            dim_hint,
        }
    }

    fn spectrum_panel(&mut self) -> SpectrumPanel<'_> {
        let views = self.masks.shown_mut(self.settings.view.source);
        SpectrumPanel {
            views,
            view: &mut self.settings.view,
        }
    }

    fn convergence_panel(&self) -> ConvergencePanel<'_> {
        ConvergencePanel {
            anneal: &self.anneal,
        }
    }

    fn preview_panel<'a>(&'a mut self, actions: &'a mut Vec<Action>) -> PreviewPanel<'a> {
        let mask_dim = self.selected_mask().map(|m| m.dim());
        PreviewPanel {
            settings: &mut self.settings.preview,
            preview: &self.preview,
            frames: &self.sequences,
            keys: &self.keys,
            mask_dim,
            actions,
        }
    }

    fn samplers_panel<'a>(&'a mut self, actions: &'a mut Vec<Action>) -> SamplersPanel<'a> {
        let mask_dim = self.selected_mask().map(|m| m.dim());
        SamplersPanel {
            settings: &mut self.settings.preview,
            preview: &self.preview,
            keys: &self.keys,
            mask_dim,
            actions,
        }
    }

    /// Carries out what the panels asked for, in order, and repaints so that the panels show
    /// the outcome.
    fn apply(&mut self, actions: Vec<Action>) {
        if actions.is_empty() {
            return;
        }
        for action in actions {
            match action {
                Action::Restart => self.restart(),
                Action::Pause => self.pause(),
                Action::Resume => self.resume(),
                Action::ApplySettings => self.apply_settings(),
                Action::ConfigurePreview => self.configure_preview(),
                Action::RefreshPreviewMask => self.refresh_preview_mask(),
                Action::SetPreviewRendering(render) => self.set_preview_rendering(render),
                Action::SetPreviewStop(stop) => self.set_preview_stop(stop),
                Action::StepPreview => self.step_preview(),
                Action::SetTargetSpp(spp) => self.set_target_spp(spp),
                Action::StepFrames => self.step_frames(),
                Action::RestartFrames => self.restart_frames(),
                Action::OptimiseKeys => self.optimise_keys(),
                Action::Export(path) => self.export_and_report(&path),
                Action::Import(path) => {
                    self.import_and_report(&path);
                }
                Action::OpenDialog(kind) => self.open_dialog(kind),
            }
        }
        self.ctx.request_repaint();
    }

    fn overview(&mut self, ui: &mut Ui) {
        let half_w = (ui.available_width() / 2.0 - 12.0).max(200.0);
        let half_h = (ui.available_height() / 2.0 - 12.0).max(200.0);
        let side = half_w.min(half_h - 60.0).max(120.0);
        let mut actions = Vec::new();
        // Two rows of two cells. Not an `egui::Grid`: it stores its row heights and asks for
        // two more frames whenever they change, as they do while the views fill in.
        const GAP: f32 = 12.0;
        ui.horizontal_top(|ui| {
            ui.vertical(|ui| {
                ui.set_width(half_w);
                self.source_selector(&mut actions).ui(ui);
                self.mask_panel().compact(ui, side - 40.0);
            });
            ui.add_space(GAP);
            ui.vertical(|ui| {
                ui.set_width(half_w);
                let spectrum = self.spectrum_panel();
                spectrum.images(ui, side * 0.9);
                spectrum.profiles(ui, (half_h - side * 0.5 - 80.0).max(90.0) * 0.6);
            });
        });
        ui.add_space(GAP);
        ui.horizontal_top(|ui| {
            ui.vertical(|ui| {
                ui.set_width(half_w);
                self.convergence_panel()
                    .plots(ui, (half_h / 2.0 - 30.0).max(80.0));
            });
            ui.add_space(GAP);
            ui.vertical(|ui| {
                ui.set_width(half_w);
                let mut preview = self.preview_panel(&mut actions);
                preview.controls(ui);
                // The controls take three rows, the caption one.
                preview
                    .images()
                    .ui(ui, egui::vec2(half_w, (half_h - 130.0).max(120.0)));
            });
        });
        self.apply(actions);
    }

    /// Draws one tab's content (the window does this in its central panel; snapshot tests
    /// draw a tab alone, without the status bars whose figures depend on timing).
    pub fn show_tab(&mut self, ui: &mut Ui, tab: Tab) {
        let mut actions = Vec::new();
        match tab {
            Tab::Overview => self.overview(ui),
            Tab::Mask => {
                self.source_selector(&mut actions).ui(ui);
                self.mask_panel().ui(ui);
            }
            Tab::Spectrum => {
                self.source_selector(&mut actions).ui(ui);
                self.spectrum_panel().ui(ui);
            }
            Tab::Convergence => self.convergence_panel().ui(ui),
            Tab::Preview => self.preview_panel(&mut actions).ui(ui),
            Tab::Samplers => self.samplers_panel(&mut actions).ui(ui),
        }
        self.apply(actions);
    }

    /// Draws the settings panel's content.
    pub fn show_controls(&mut self, ui: &mut Ui) {
        let mut actions = Vec::new();
        self.side_panel(&mut actions).ui(ui);
        self.apply(actions);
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
                ui.label(
                    "a mask as .npy, 16/8-bit PNG or EXR, or a volume as .npy (T, H, W, d) \
                     or one of its PNG slices (name_0.png …)",
                );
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

    /// The panels' own colour, opaque: in a window, the clear paints the panels' background
    /// ([`Explorer::adapt_to_renderer`]).
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_opaque().to_normalized_gamma_f32()
    }

    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        let clear_paints_panels = self.clear_paints_panels();
        let panel_frame = |frame: egui::Frame| {
            if clear_paints_panels {
                frame.fill(Color32::TRANSPARENT)
            } else {
                frame
            }
        };
        let side_frame = panel_frame(egui::Frame::side_top_panel(ui.style()));
        let central_frame = panel_frame(egui::Frame::central_panel(ui.style()));
        let mut actions = Vec::new();
        egui::Panel::top("top-bar")
            .frame(side_frame)
            .show(ui, |ui| self.top_bar(&mut actions).ui(ui));
        self.apply(actions);
        egui::Panel::bottom("status-bar")
            .frame(side_frame)
            .show(ui, |ui| self.status_bar().ui(ui));
        egui::Panel::left("controls")
            .frame(side_frame)
            .default_size(270.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.show_controls(ui));
            });
        egui::CentralPanel::default()
            .frame(central_frame)
            .show(ui, |ui| {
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
