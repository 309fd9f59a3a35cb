//! The Samplers tab: a target spp and "Optimise keys" run the key optimiser on its thread (then
//! the annealer of the rank-1 lattice's mask on its error, for the same spec) with live
//! views (E / E_random and the errors' low-frequency power against time, the mean power
//! spectrum of the pixels' errors on the test integrands and its radial average), beside the
//! optimised keys and Heitz et al. 2019's table rendering the preview scene at the same spp.

use eframe::egui;
use egui::{ComboBox, Ui};

use super::super::key_state::KeyRun;
use super::super::preview_state::PreviewState;
use super::super::settings::{PreviewSettings, TARGET_SPP};
use super::convergence_view::format_count;
use super::pixels::factor;
use super::plots::{dim_colour, legend, log_points, plot, Entry};
use super::preview_view::{mode_colour, stop_controls, PreviewImages};
use super::Action;
use crate::sampling::SamplerKind;

/// The button that starts the key optimiser (a table of the size and schedule chosen beside
/// it, for the preview scene's d and the target spp), and after it the lattice's mask.
pub const OPTIMISE_KEYS: &str = "Optimise keys";

/// The Samplers tab: writes the key table's settings (target spp, size, schedule,
/// progressive) and where the preview stops; reads the key optimiser's progress and
/// histories, and the preview's Optimised and Heitz 2019 images and errors; asks for keys.
pub struct SamplersPanel<'a> {
    /// The preview's settings (the key table's are among them).
    pub settings: &'a mut PreviewSettings,
    /// The preview's images and error curves.
    pub preview: &'a PreviewState,
    /// The key optimiser's run and its table.
    pub keys: &'a KeyRun,
    /// The d of the mask the views show (the images' captions).
    pub mask_dim: Option<usize>,
    /// What the panel asks for.
    pub actions: &'a mut Vec<Action>,
}

impl SamplersPanel<'_> {
    /// The tab.
    pub fn ui(&mut self, ui: &mut Ui) {
        self.key_controls(ui);
        stop_controls(self.settings, self.actions, ui);
        ui.separator();
        let height = ui.available_height();
        let width = ui.available_width();
        let images = PreviewImages {
            settings: self.settings,
            preview: self.preview,
            keys: self.keys,
            mask_dim: self.mask_dim,
        };
        ui.horizontal_top(|ui| {
            let side = ((width * 0.55) / 2.0 - 12.0)
                .min(height - 80.0)
                .clamp(96.0, 420.0);
            let cell = egui::vec2(side, side);
            let r = self.settings.resolution;
            let z = factor(ui, self.settings.zoom, [r, r], cell);
            ui.vertical(|ui| {
                ui.label("The preview scene at the same spp (Preview tab: scene and size)");
                ui.horizontal_top(|ui| {
                    images.image(ui, SamplerKind::Optimised, z, cell);
                    images.image(ui, SamplerKind::Heitz2019, z, cell);
                });
                let table_spp = self.settings.target_spp;
                error_ratio(self.preview, table_spp, self.settings.max_spp, ui);
            });
            ui.vertical(|ui| {
                let plot_height = ((height - 120.0) / 3.0).clamp(90.0, 220.0);
                key_plots(self.keys, ui, plot_height);
                key_spectrum(self.keys, ui, plot_height);
            });
        });
    }

    /// Target spp, the button and the run's figures.
    fn key_controls(&mut self, ui: &mut Ui) {
        let keys = self.keys;
        ui.horizontal_wrapped(|ui| {
            let mut target = self.settings.target_spp;
            ComboBox::from_label("Target")
                .selected_text(format!("{target} spp"))
                .show_ui(ui, |ui| {
                    for n in TARGET_SPP {
                        ui.selectable_value(&mut target, n, format!("{n} spp"));
                    }
                });
            if target != self.settings.target_spp {
                self.actions.push(Action::SetTargetSpp(target));
            }
            let p = &mut *self.settings;
            ComboBox::from_label("Table")
                .selected_text(format!("{0}×{0}", p.key_size))
                .show_ui(ui, |ui| {
                    for n in [32, 64, 128, 256] {
                        ui.selectable_value(&mut p.key_size, n, format!("{n}×{n}"));
                    }
                });
            ui.add(
                egui::DragValue::new(&mut p.key_attempts)
                    .range(1.0..=4096.0)
                    .speed(4.0)
                    .suffix(" attempts/px"),
            )
            .on_hover_text(
                "Length of the schedule (the default 256 is what BENCHMARKS.md measured)",
            );
            ui.checkbox(&mut p.key_progressive, "Progressive")
                .on_hover_text(
                    "Optimise every power-of-two spp up to the target at once: one table whose \
                 errors stay blue at every spp on the way (a little less blue at each)",
                );
            let running = keys.running();
            if ui
            .add_enabled(!running, egui::Button::new(OPTIMISE_KEYS))
            .on_hover_text(
                "Anneal a 128×128 table of Owen-scrambled Sobol keys so that the pixels' errors \
                 on random test integrands form blue noise at the target spp; then, for the same \
                 table, the mask that shifts a rank-1 lattice of the target spp points (the \
                 preview's Lattice)",
            )
            .clicked()
        {
            self.actions.push(Action::OptimiseKeys);
        }
        });
        if let Some(e) = &keys.error {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
        let Some(p) = &keys.progress else {
            ui.label(if keys.running() {
                "Starting the key optimiser…"
            } else {
                "No optimised keys yet. Heitz 2019's table renders meanwhile."
            });
            return;
        };
        ui.add(egui::ProgressBar::new(p.stats.progress as f32).show_percentage());
        let state = if p.keys.is_none() {
            "optimising"
        } else if keys.lattice_running() {
            "finished; annealing the lattice's mask"
        } else {
            "finished"
        };
        egui::Grid::new("key-figures")
            .num_columns(2)
            .show(ui, |ui| {
                let rows = [
                    ("State", state.to_owned()),
                    (
                        "Table",
                        format!(
                            "{}×{}, d = {}, {} spp, {} test integrands",
                            p.spec.width, p.spec.height, p.spec.dim, p.spec.spp, p.spec.integrands
                        ),
                    ),
                    ("Swaps tried", format_count(p.stats.attempts as f64)),
                    ("Acceptance", format!("{:.2} %", p.stats.acceptance * 100.0)),
                    ("E / E_random", format!("{:.4}", p.stats.energy_ratio)),
                    (
                        "Error low-frequency power",
                        p.spectrum
                            .as_ref()
                            .map(|s| format!("{:.4}", s.low_frequency))
                            .unwrap_or_else(|| "–".to_owned()),
                    ),
                    ("Energy drift", format!("{:.1e}", p.stats.drift)),
                    ("Time", format!("{:.2} s", p.stats.seconds)),
                ];
                for (k, v) in rows {
                    ui.label(k);
                    ui.label(v);
                    ui.end_row();
                }
            });
        lattice_figures(keys, ui);
    }
}

/// The run's second phase: the lattice's mask annealed on its error, once the keys are done.
fn lattice_figures(keys: &KeyRun, ui: &mut Ui) {
    let Some(p) = &keys.lattice_progress else {
        if keys.lattice_running() {
            ui.label("Lattice's mask: starting");
        }
        return;
    };
    let a = &p.spec.anneal;
    let state = if p.mask.is_some() {
        "finished"
    } else {
        "annealing on its error"
    };
    ui.horizontal_wrapped(|ui| {
        ui.label(format!(
            "Lattice's mask ({}×{}, d = {}, N = {} points): {state} · E / E_random {:.4} · \
             {:.2} s",
            a.width, a.height, a.dim, a.spp, p.stats.energy_ratio, p.stats.seconds
        ));
        ui.add(egui::ProgressBar::new(p.stats.progress as f32).show_percentage());
    });
}

/// E / E_random and the errors' low-frequency power against time.
fn key_plots(keys: &KeyRun, ui: &mut Ui, height: f32) {
    let energy = Entry::solid("E / E_random", dim_colour(2));
    let lf = Entry::solid("errors' low-frequency power", dim_colour(3));
    ui.label("Energy of the keys against optimisation time (white noise = 1; log-log)");
    legend(ui, [&energy, &lf]);
    plot("key-energy", height, true, true)
        .x_axis_label("optimisation seconds")
        .y_axis_label("ratio to white")
        .show(ui, |p| {
            p.line(energy.line(log_points(&keys.energy_history.points, true, true)));
            p.line(lf.line(log_points(&keys.lf_history.points, true, true)));
        });
}

/// The mean error spectrum and its radial average.
fn key_spectrum(keys: &KeyRun, ui: &mut Ui, side: f32) {
    ui.label(
        keys.progress
            .as_ref()
            .and_then(|p| p.spectrum.as_ref())
            .map(|s| s.caption())
            .unwrap_or_else(|| "Power spectrum of the pixels' errors".to_owned()),
    );
    match &keys.spectrum_texture {
        Some(t) => {
            ui.add(
                egui::Image::new((t.id(), egui::vec2(side, side)))
                    .fit_to_exact_size(egui::vec2(side, side)),
            );
        }
        None => {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(side, side), egui::Sense::hover());
            ui.painter()
                .rect_filled(rect, 0.0, ui.visuals().extreme_bg_color);
        }
    }
    let Some(s) = keys.progress.as_ref().and_then(|p| p.spectrum.as_ref()) else {
        return;
    };
    let radial = Entry::solid("radial average", dim_colour(2));
    let points: Vec<[f64; 2]> = s
        .profile
        .frequency
        .iter()
        .zip(&s.profile.power)
        .map(|(&f, &p)| [f, p])
        .collect();
    plot("key-radial", side * 0.6, false, true)
        .x_axis_label("cycles / pixel")
        .y_axis_label("power (white = 1)")
        .show(ui, |p| {
            p.line(radial.line(log_points(&points, false, true)))
        });
}

/// The optimised keys' errors against Heitz's at the spp both tables were made for (not at
/// wherever the preview stands), with three significant digits and what the ratio says.
fn error_ratio(preview: &PreviewState, table_spp: u32, stop: Option<u32>, ui: &mut Ui) {
    let at = |m: SamplerKind| {
        preview.errors[m.index()]
            .iter()
            .rev()
            .find(|e| e.spp == table_spp)
            .copied()
    };
    let (Some(o), Some(h)) = (at(SamplerKind::Optimised), at(SamplerKind::Heitz2019)) else {
        ui.small(match stop {
            Some(s) if s < table_spp => format!(
                "The tables are compared at their {table_spp} spp: the preview stops at {s} \
                 spp (Stop at)."
            ),
            _ if !preview.reference_ready => {
                "Errors appear once the scene's reference image exists.".to_owned()
            }
            _ => format!("The tables are compared once both reach their {table_spp} spp."),
        });
        return;
    };
    if h.lowpass_rmse <= 0.0 || h.rmse <= 0.0 {
        return;
    }
    ui.horizontal_wrapped(|ui| {
        ui.label(format!("At the tables' {table_spp} spp: low-pass RMSE"));
        ui.colored_label(
            mode_colour(SamplerKind::Optimised),
            format!("{:.3e}", o.lowpass_rmse),
        );
        ui.label("(optimised) against");
        ui.colored_label(
            mode_colour(SamplerKind::Heitz2019),
            format!("{:.3e}", h.lowpass_rmse),
        );
        ui.label(format!(
            "(Heitz 2019): {} of Heitz's low-pass error (below 1: bluer), RMSE {}",
            three_digits(o.lowpass_rmse / h.lowpass_rmse),
            three_digits(o.rmse / h.rmse)
        ));
    });
}

/// A ratio with three significant digits: 0.981×, 1.02×, 12.3×.
pub fn three_digits(x: f64) -> String {
    if !x.is_finite() || x <= 0.0 {
        return "–".to_owned();
    }
    let decimals = (2 - x.log10().floor() as i32).clamp(0, 6) as usize;
    format!("{x:.decimals$}×")
}

#[cfg(test)]
mod tests {
    use super::three_digits;

    #[test]
    fn ratios_have_three_significant_digits() {
        assert_eq!(three_digits(0.98123), "0.981×");
        assert_eq!(three_digits(1.0234), "1.02×");
        assert_eq!(three_digits(12.34), "12.3×");
        assert_eq!(three_digits(0.0401), "0.0401×");
        assert_eq!(three_digits(f64::NAN), "–");
    }
}
