//! The top bar (run buttons and the figures that change while annealing) and the status bar
//! (errors, the last notice, analysis and frame times).

use eframe::egui;
use egui::text::LayoutJob;
use egui::{Align, Color32, FontSelection, RichText, Ui};

use super::super::anneal_worker::{AnnealSnapshot, RunState};
use super::super::messages::Messages;
use super::super::stats::FrameStats;
use super::convergence_view::{format_count, rate_words};
use super::Action;
use crate::mask::EnergyParams;

/// The top bar: reads the run's latest snapshot and its σ's; its buttons ask for Start, Pause,
/// Resume and Restart.
pub struct TopBar<'a> {
    /// The current run's latest snapshot (`None` before the first).
    pub status: Option<&'a AnnealSnapshot>,
    /// The σ's of the current run (`None` before one was started).
    pub params: Option<EnergyParams>,
    /// What the buttons ask for.
    pub actions: &'a mut Vec<Action>,
}

impl TopBar<'_> {
    /// Draws the bar.
    pub fn ui(&mut self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.label(RichText::new("bluenoise").strong());
            ui.separator();
            self.run_buttons(ui);
            ui.separator();
            match self.status {
                Some(s) => ui.label(format!(
                    "{} · {} swaps · {} · acceptance {:.2} % · drift {:.0e}",
                    s.state.label(),
                    format_count(s.swaps_tried as f64),
                    rate_words(s),
                    s.acceptance * 100.0,
                    s.drift
                )),
                None => ui.label("starting…"),
            };
            // The same widgets whether or not the run has sent its first snapshot: a widget
            // that appears makes egui paint two more frames (its style needs its state).
            ui.separator();
            let frames = self
                .status
                .and_then(|s| s.volume.as_ref())
                .map(|v| v.frames());
            if let Some(t) = frames {
                ui.label(format!("annealing a volume of T = {t} frames"));
            } else if let Some(p) = self.status.map(|s| s.params).or(self.params) {
                ui.label(format!(
                    "annealing with σ_i = {}, σ_s = {}",
                    p.sigma_image, p.sigma_sample
                ));
            }
        });
    }

    /// Start / Pause / Resume / Restart.
    fn run_buttons(&mut self, ui: &mut Ui) {
        match self.status.map(|s| s.state) {
            Some(RunState::Running) => {
                if ui
                    .button("Pause")
                    .on_hover_text("Stop annealing; the mask is kept")
                    .clicked()
                {
                    self.actions.push(Action::Pause);
                }
            }
            Some(RunState::Paused) => {
                if ui.button("Resume").clicked() {
                    self.actions.push(Action::Resume);
                }
            }
            Some(RunState::Converged | RunState::Done) => {
                // The run has ended: the button says that it begins another.
                if ui
                    .button("New run")
                    .on_hover_text(
                        "The run has ended; begin a new one from the starting mask (the mask \
                         shown now is replaced)",
                    )
                    .clicked()
                {
                    self.actions.push(Action::Restart);
                }
            }
            _ => {
                if ui
                    .button("Start")
                    .on_hover_text("Begin a run from the starting mask")
                    .clicked()
                {
                    self.actions.push(Action::Restart);
                }
            }
        }
        if ui
            .button("Restart")
            .on_hover_text("Begin again from the starting mask")
            .clicked()
        {
            self.actions.push(Action::Restart);
        }
    }
}

/// The status bar: every error (each dismissible, which removes it), the last notice, the
/// latest analysis time and the UI's own work per frame.
pub struct StatusBar<'a> {
    /// The messages: every error (a dismissed one is removed) and the newest notice.
    pub messages: &'a mut Messages,
    /// Seconds of the annealed mask's latest analysis.
    pub analysis_seconds: Option<f64>,
    /// The frame times.
    pub frames: &'a FrameStats,
}

impl StatusBar<'_> {
    /// Draws the bar.
    pub fn ui(&mut self, ui: &mut Ui) {
        let mut dismiss = None;
        for (i, e) in self.messages.errors().iter().enumerate() {
            ui.horizontal(|ui| {
                ui.label(RichText::new(format!("Error: {e}")).color(ui.visuals().error_fg_color));
                if ui.small_button("Dismiss").clicked() {
                    dismiss = Some(i);
                }
            });
        }
        if let Some(i) = dismiss {
            self.messages.dismiss_error(i);
        }
        let notice = self.messages.notices().pop();
        ui.horizontal(|ui| {
            // The notice and the analysis time share one label, so that the bar keeps its
            // widgets when they appear (a new separator makes egui paint two more frames).
            let mut text = LayoutJob::default();
            let style = ui.style().clone();
            let mut append = |part: RichText| {
                part.append_to(&mut text, &style, FontSelection::Default, Align::Center);
            };
            if let Some(n) = &notice {
                append(RichText::new(n).color(Color32::from_rgb(120, 190, 120)));
            }
            if let Some(seconds) = self.analysis_seconds {
                if notice.is_some() {
                    append(RichText::new("  ·  "));
                }
                append(RichText::new(format!("analysis {:.1} ms", seconds * 1e3)));
            }
            ui.label(text);
            ui.separator();
            ui.label(format!(
                "UI {:.2} ms/frame (max {:.1} ms)",
                self.frames.mean_work().as_secs_f64() * 1e3,
                self.frames.max_work().as_secs_f64() * 1e3
            ));
        });
    }
}
