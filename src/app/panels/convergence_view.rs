//! Energy and low-frequency power against annealing time (log axes), with the run's rates.

use eframe::egui;
use egui::Ui;

use super::super::anneal_view::AnnealView;
use super::plots::{dim_colour, log_points, plot, Entry};

/// The Convergence tab and the overview's plots: reads the run's snapshot and its energy and
/// low-frequency histories.
pub struct ConvergencePanel<'a> {
    /// The run being annealed.
    pub anneal: &'a AnnealView,
}

impl ConvergencePanel<'_> {
    /// The tab: the run's figures beside the two plots.
    pub fn ui(&mut self, ui: &mut Ui) {
        ui.horizontal_top(|ui| {
            ui.vertical(|ui| self.run_figures(ui));
            ui.vertical(|ui| self.plots(ui, (ui.available_height() / 2.0 - 40.0).max(120.0)));
        });
    }

    /// Swaps/s, acceptance, drift and temperature in words.
    fn run_figures(&self, ui: &mut Ui) {
        let Some(s) = &self.anneal.status else {
            ui.label("Starting…");
            return;
        };
        egui::Grid::new("run-figures")
            .num_columns(2)
            .show(ui, |ui| {
                let rows = [
                    ("State", s.state.label().to_owned()),
                    ("Swaps tried", format_count(s.swaps_tried as f64)),
                    ("Swaps / s", format_count(s.swaps_per_second)),
                    ("Acceptance", format!("{:.3} %", s.acceptance * 100.0)),
                    ("Energy", format!("{:.6e}", s.energy)),
                    (
                        "E / E(start)",
                        format!(
                            "{:.5}",
                            if s.start_energy > 0.0 {
                                s.energy / s.start_energy
                            } else {
                                f64::NAN
                            }
                        ),
                    ),
                    ("Energy drift", format!("{:.1e}", s.drift)),
                    ("Temperature", format!("{:.3e}", s.temperature)),
                    ("Annealing time", format!("{:.2} s", s.anneal_seconds)),
                ];
                for (k, v) in rows {
                    ui.label(k);
                    ui.monospace(v);
                    ui.end_row();
                }
            });
    }

    /// The two convergence plots.
    pub fn plots(&self, ui: &mut Ui, height: f32) {
        let energy = Entry::solid("E / E(start)", dim_colour(2));
        ui.label("Energy / start energy against annealing time (log-log)");
        plot("energy", height, true, true)
            .x_axis_label("seconds")
            .show(ui, |p| {
                p.line(energy.line(log_points(&self.anneal.energy_history.points, true, true)));
            });
        let lf = Entry::solid("low-frequency power", dim_colour(3));
        ui.label("Low-frequency power against annealing time (white noise = 1; log-log)");
        plot("lf-power", height, true, true)
            .x_axis_label("seconds")
            .show(ui, |p| {
                p.line(lf.line(log_points(&self.anneal.lf_history.points, true, true)));
            });
    }
}

/// 1234567 → "1.23 M".
pub fn format_count(v: f64) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    if v >= 1e9 {
        format!("{:.2} G", v / 1e9)
    } else if v >= 1e6 {
        format!("{:.2} M", v / 1e6)
    } else if v >= 1e3 {
        format!("{:.1} k", v / 1e3)
    } else {
        format!("{v:.0}")
    }
}

#[cfg(test)]
mod tests {
    use super::format_count;

    #[test]
    fn counts_read_well() {
        assert_eq!(format_count(999.0), "999");
        assert_eq!(format_count(1500.0), "1.5 k");
        assert_eq!(format_count(2_340_000.0), "2.34 M");
        assert_eq!(format_count(f64::NAN), "–");
    }
}
