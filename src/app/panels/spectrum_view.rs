//! Power spectra (log colour scale, DC in the centre), radial profile and anisotropy.

use eframe::egui;
use egui::Ui;
use egui_plot::HLine;

use super::super::explorer::MaskViews;
use super::super::images::{LOG_POWER_MAX, LOG_POWER_MIN};
use super::super::settings::ImageZoom;
use super::mask_view::draw_exact;
use super::plots::{dim_colour, legend, log_points, plot, Entry};

/// The Spectrum tab (below its [`super::mask_view::SourceSelector`]) and the overview's
/// spectra: reads the shown mask's analysis and spectrum images.
pub struct SpectrumPanel<'a> {
    /// The views of the mask shown.
    pub views: &'a MaskViews,
}

impl SpectrumPanel<'_> {
    /// The tab: spectra and the profile plots, scrolling.
    pub fn ui(&mut self, ui: &mut Ui) {
        egui::ScrollArea::vertical().show(ui, |ui| {
            self.images(ui, 256.0);
            self.profiles(ui, 220.0);
        });
    }

    /// One spectrum image per dimension with its low-frequency power.
    pub fn images(&self, ui: &mut Ui, space: f32) {
        let views = self.views;
        let Some(a) = &views.analysis else {
            ui.label("Computing spectra…");
            return;
        };
        ui.horizontal_wrapped(|ui| {
            for (k, (dim, texture)) in a.dims.iter().zip(&views.spectrum_textures).enumerate() {
                ui.vertical(|ui| {
                    let each = space / a.dims.len().clamp(1, 2) as f32;
                    let name = format!("spectrum dim {k}");
                    draw_exact(
                        ui,
                        texture,
                        &name,
                        ImageZoom::Fit,
                        false,
                        egui::vec2(each, each),
                    );
                    match dim.label {
                        Some(label) => ui.small(format!("dim {k}: {label}")),
                        None => ui.small(format!(
                            "dim {k}: low-frequency power {:.4}",
                            dim.low_frequency_power
                        )),
                    };
                });
            }
        });
        ui.small(format!(
            "log10 power from {LOG_POWER_MIN} to {LOG_POWER_MAX} (white noise = 0)"
        ));
    }

    /// Radial profile (log power) and anisotropy plots.
    pub fn profiles(&self, ui: &mut Ui, height: f32) {
        let Some(a) = &self.views.analysis else {
            return;
        };
        ui.label("Radial average (power; white noise = 1)");
        let entries: Vec<Entry> = (0..a.dims.len())
            .map(|k| Entry::solid(format!("dim {k}"), dim_colour(k)))
            .chain(std::iter::once(Entry::solid(
                "white noise",
                egui::Color32::GRAY,
            )))
            .collect();
        legend(ui, &entries);
        plot("radial", height, false, true)
            .x_axis_label("frequency (cycles / pixel)")
            .y_axis_label("power (white = 1)")
            .show(ui, |p| {
                p.hline(HLine::new("white noise", 0.0).color(egui::Color32::GRAY));
                for (dim, entry) in a.dims.iter().zip(&entries) {
                    p.line(entry.line(log_points(&dim.radial, false, true)));
                }
            });
        ui.label("Anisotropy (dB)");
        plot("anisotropy", height * 0.6, false, false)
            .x_axis_label("frequency (cycles / pixel)")
            .y_axis_label("anisotropy (dB)")
            .show(ui, |p| {
                for (dim, entry) in a.dims.iter().zip(&entries) {
                    p.line(entry.line(log_points(&dim.anisotropy, false, false)));
                }
            });
    }
}
