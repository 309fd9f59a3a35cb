//! Power spectra (log colour scale, DC in the centre), radial profile and anisotropy.

use eframe::egui;
use egui::Ui;
use egui_plot::HLine;

use super::super::images::{LOG_POWER_MAX, LOG_POWER_MIN};
use super::super::settings::{ImageZoom, ViewSettings};
use super::super::views::MaskViews;
use super::mask_view::draw_exact;
use super::plots::{dim_colour, legend, log_points, plot, Entry};

/// The Spectrum tab (below its [`super::mask_view::SourceSelector`]) and the overview's
/// spectra: reads the shown mask's analysis and spectrum images; for a volume, writes the
/// row of its x–t slice and that slice's texture.
pub struct SpectrumPanel<'a> {
    /// The views of the mask shown.
    pub views: &'a mut MaskViews,
    /// How the views look (the channel, the x–t slice's row).
    pub view: &'a mut ViewSettings,
}

impl SpectrumPanel<'_> {
    /// The tab: spectra and the profile plots, and for a volume its temporal spectrum and an
    /// x–t slice, scrolling.
    pub fn ui(&mut self, ui: &mut Ui) {
        egui::ScrollArea::vertical().show(ui, |ui| {
            self.images(ui, 256.0);
            self.profiles(ui, 220.0);
            if self.views.volume.is_some() {
                ui.separator();
                self.temporal(ui, 200.0);
                self.xt_slice(ui);
            }
        });
    }

    /// The temporal power spectrum of every dimension (averaged over the pixels, white
    /// noise = 1), with its low-frequency power.
    pub fn temporal(&self, ui: &mut Ui, height: f32) {
        let Some(a) = &self.views.analysis else {
            return;
        };
        if a.temporal.is_empty() {
            ui.label("Computing the temporal spectrum…");
            return;
        }
        ui.label("Temporal power spectrum (averaged over the pixels; white noise = 1)");
        let entries: Vec<Entry> = (0..a.temporal.len())
            .map(|k| {
                Entry::solid(
                    format!(
                        "dim {k} (low-frequency power {:.3})",
                        a.temporal[k].low_frequency_power
                    ),
                    dim_colour(k),
                )
            })
            .chain(std::iter::once(Entry::solid(
                "white noise",
                egui::Color32::GRAY,
            )))
            .collect();
        legend(ui, &entries);
        plot("temporal", height, false, true)
            .x_axis_label("frequency (cycles / frame)")
            // Short: the plot may be shorter than a long vertical label (the caption says more).
            .y_axis_label("power")
            .show(ui, |p| {
                p.hline(HLine::new("white noise", 0.0).color(egui::Color32::GRAY));
                for (t, entry) in a.temporal.iter().zip(&entries) {
                    let points: Vec<[f64; 2]> = t
                        .frequency
                        .iter()
                        .zip(&t.power)
                        .map(|(&f, &p)| [f, p])
                        .collect();
                    p.line(entry.line(log_points(&points, false, true)));
                }
            });
    }

    /// One row y of the volume over every frame (x across, t down), pixel for pixel.
    pub fn xt_slice(&mut self, ui: &mut Ui) {
        let Some(volume) = self.views.volume.clone() else {
            return;
        };
        let last = volume.height() - 1;
        let v = &mut *self.view;
        v.xt_row = v.xt_row.min(last);
        ui.horizontal(|ui| {
            ui.label("x–t slice (x across, frame t down) at");
            ui.add(egui::Slider::new(&mut v.xt_row, 0..=last).text("Row y"));
        });
        let (row, channel) = (v.xt_row, v.channel);
        let fresh = self
            .views
            .xt_texture
            .as_ref()
            .is_some_and(|(_, r, c)| (*r, *c) == (row, channel));
        if !fresh {
            let d = volume.dim();
            let values: Vec<f32> = (0..volume.frames())
                .flat_map(|t| {
                    let volume = &volume;
                    (0..volume.width()).flat_map(move |x| {
                        volume.at_wrapped(x as i64, row as i64, t as i64).to_vec()
                    })
                })
                .collect();
            // The row's values are a valid W × T mask of the volume's d.
            let Ok(slice) = crate::mask::Mask::new(volume.width(), volume.frames(), d, values)
            else {
                return;
            };
            let image = super::super::images::mask_image(&slice, channel);
            match &mut self.views.xt_texture {
                Some((t, r, c)) => {
                    t.set(image, egui::TextureOptions::NEAREST);
                    (*r, *c) = (row, channel);
                }
                None => {
                    let t = ui
                        .ctx()
                        .load_texture("xt-slice", image, egui::TextureOptions::NEAREST);
                    self.views.xt_texture = Some((t, row, channel));
                }
            }
        }
        if let Some((t, _, _)) = &self.views.xt_texture {
            let space = egui::vec2(ui.available_width().max(160.0), 320.0);
            draw_exact(ui, t, "x–t slice", ImageZoom::Fit, false, space);
        }
    }

    /// One spectrum image per dimension with its low-frequency power.
    pub fn images(&self, ui: &mut Ui, space: f32) {
        let views = &*self.views;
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
            .y_axis_label("dB")
            .show(ui, |p| {
                for (dim, entry) in a.dims.iter().zip(&entries) {
                    p.line(entry.line(log_points(&dim.anisotropy, false, false)));
                }
            });
    }
}
