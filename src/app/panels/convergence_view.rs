//! Energy and low-frequency power against annealing time (log axes), with the run's rates.

use eframe::egui;
use egui::Ui;

use super::super::anneal_state::AnnealState;
use super::super::anneal_worker::{AnnealSnapshot, RunState};
use super::plots::{dim_colour, log_points, plot, Entry};

/// The Convergence tab and the overview's plots: reads the run's snapshot and its energy and
/// low-frequency histories.
pub struct ConvergencePanel<'a> {
    /// The run being annealed.
    pub anneal: &'a AnnealState,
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
                    ("Rate", rate_words(s)),
                    ("Acceptance", format!("{:.3} %", s.acceptance * 100.0)),
                    (
                        "Energy",
                        match s.exact_energy {
                            Some(e) => format!("{e:.6e} (as the sidecar and the CLI)"),
                            None => "computed when the run stops".to_owned(),
                        },
                    ),
                    (
                        "Energy while annealing",
                        format!("{:.6e} (kernel cut at the annealing tolerance)", s.energy),
                    ),
                    ("E / E(start)", format!("{:.5}", ratio_to_start(s))),
                    ("Energy drift", format!("{:.1e}", s.drift)),
                    ("Temperature", temperature_words(s)),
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
        ui.label(
            "Energy / start energy against annealing time (log-log; a σ change re-bases it on \
             the start mask's energy under the new σ, marked by a line)",
        );
        let history = &self.anneal.energy_history;
        plot("energy", height, true, true)
            .x_axis_label("annealing seconds")
            .y_axis_label("E / E(start)")
            .show(ui, |p| {
                p.line(energy.line(log_points(&history.points, true, true)));
                for (x, what) in history.marks.iter().filter(|m| m.0 > 0.0) {
                    p.vline(
                        egui_plot::VLine::new(what.clone(), x.log10())
                            .color(dim_colour(7))
                            .style(egui_plot::LineStyle::dashed_loose()),
                    );
                }
            });
        let lf = Entry::solid("low-frequency power", dim_colour(3));
        ui.label("Low-frequency power against annealing time (white noise = 1; log-log)");
        plot("lf-power", height, true, true)
            .x_axis_label("annealing seconds")
            .y_axis_label("low-frequency power")
            .show(ui, |p| {
                p.line(lf.line(log_points(&self.anneal.lf_history.points, true, true)));
            });
    }
}

/// The energy over the start mask's, both as the annealer measures them (NaN before a start
/// energy exists).
pub fn ratio_to_start(s: &AnnealSnapshot) -> f64 {
    if s.start_energy > 0.0 {
        s.energy / s.start_energy
    } else {
        f64::NAN
    }
}

/// Swaps per second with the span it was measured over.
pub fn rate_words(s: &AnnealSnapshot) -> String {
    let rate = format_count(s.swaps_per_second);
    if s.state == RunState::Running {
        format!("{rate} swaps/s (last {:.2} s)", s.rate_seconds)
    } else {
        format!("{rate} swaps/s (whole run: swaps / annealing time)")
    }
}

/// The temperature in words: what it means for an average uphill swap, and where it stands
/// against the start.
pub fn temperature_words(s: &AnnealSnapshot) -> String {
    if s.temperature <= 0.0 || !s.temperature.is_finite() {
        return "0: greedy, only downhill swaps".to_owned();
    }
    match s.start_acceptance.filter(|_| s.start_temperature > 0.0) {
        Some(p0) => {
            let ratio = s.temperature / s.start_temperature;
            // T₀ accepts an average uphill swap with p₀ = exp(−ΔE/T₀): at T it is p₀^(T₀/T).
            let p = p0.powf(1.0 / ratio);
            format!(
                "{:.2e} of the start; an average uphill swap passes with p = {}",
                ratio,
                format_probability(p)
            )
        }
        None => format!("{:.3e}", s.temperature),
    }
}

/// 0.02 → "0.02", 3e-12 → "3e-12", below 1e-300 → "< 1e-300".
fn format_probability(p: f64) -> String {
    if p < 1e-300 {
        "< 1e-300".to_owned()
    } else if p >= 1e-3 {
        format!("{p:.3}")
    } else {
        format!("{p:.1e}")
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
