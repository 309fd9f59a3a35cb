//! The progressive preview: Blue / White / None / Optimised / Heitz 2019 toggle, split view, where to stop (spp) and
//! one pass at a time, the paper's blue-vs-white figure at 1 and 9 spp, spp and pass time of
//! each image, and error against time once a reference exists.

use eframe::egui;
use egui::{ComboBox, Ui};

use super::super::explorer::Explorer;
use super::super::render_worker::{scene_list, KEPT_SPP};
use super::super::settings::OffsetMode;
use super::plots::{legend, log_points, plot, Entry};

const RESOLUTIONS: [usize; 4] = [128, 256, 384, 512];

/// Where the preview can stop, in samples per pixel (9 is the paper's second column).
pub const STOP_SPP: [u32; 9] = [1, 2, 4, 8, 9, 16, 32, 64, 256];

/// The button that shows the paper's figure.
pub const PAPER_FIGURE: &str = "Blue vs white at 1 and 9 spp";

/// Scene, resolution, mask refresh and the toggle.
pub fn preview_controls(app: &mut Explorer, ui: &mut Ui) {
    let before = app.settings.preview.clone();
    ui.horizontal_wrapped(|ui| {
        let p = &mut app.settings.preview;
        for mode in OffsetMode::ALL {
            ui.selectable_value(&mut p.mode, mode, mode.label())
                .on_hover_text(format!("Show the image made with {}", mode.description()));
        }
        ui.checkbox(&mut p.split, "Split view")
            .on_hover_text("The shown accumulation and another side by side, at the same spp");
        ComboBox::from_label("against")
            .selected_text(p.compare.label())
            .show_ui(ui, |ui| {
                for mode in OffsetMode::ALL {
                    ui.selectable_value(&mut p.compare, mode, mode.label());
                }
            });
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
        ui.checkbox(&mut p.auto_refresh, "Follow the annealer");
    });
    let p = &app.settings.preview;
    let reconfigure = p.scene != before.scene || p.resolution != before.resolution;
    if p.scene != before.scene {
        app.apply_settings(); // the scene may change d
    }
    if reconfigure {
        app.configure_preview();
    }
    stop_controls(app, ui);
    ui.horizontal(|ui| {
        let mut render = app.settings.preview.render;
        if ui.checkbox(&mut render, "Render passes").changed() {
            app.set_preview_rendering(render);
        }
        if ui
            .button("Use current mask")
            .on_hover_text("Restart the blue accumulation with the mask shown now")
            .clicked()
        {
            app.refresh_preview_mask();
        }
    });
}

/// Where to stop, one pass at a time, and the paper's figure.
pub fn stop_controls(app: &mut Explorer, ui: &mut Ui) {
    let mut stop = app.settings.preview.max_spp;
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
            app.step_preview();
        }
        let mut paper = app.settings.preview.paper_figure;
        if ui
            .toggle_value(&mut paper, PAPER_FIGURE)
            .on_hover_text(
                "The paper's comparison: blue-noise and white-noise offsets side by side at \
                 1 and at 9 samples per pixel",
            )
            .changed()
        {
            app.settings.preview.paper_figure = paper;
            if paper {
                // Both rows need 9 passes, rendering.
                if stop.is_some_and(|s| s < 9) {
                    stop = Some(9);
                }
                if !app.settings.preview.render {
                    app.set_preview_rendering(true);
                }
            }
        }
    });
    if stop != app.settings.preview.max_spp {
        app.set_preview_stop(stop);
    }
}

/// Words about one accumulation.
fn caption(app: &Explorer, mode: OffsetMode) -> String {
    let name = match mode {
        OffsetMode::Blue | OffsetMode::White | OffsetMode::None => {
            format!("{} offsets", mode.label())
        }
        OffsetMode::Optimised if app.keys.keys.is_some() && app.keys.keys_progressive => {
            format!("Progressive keys (≤ {} spp)", app.keys_target_spp())
        }
        OffsetMode::Optimised => format!("Optimised keys ({} spp)", app.keys_target_spp()),
        OffsetMode::Heitz2019 => {
            format!("Heitz 2019 ({} spp table)", app.settings.preview.target_spp)
        }
    };
    if let Some(s) = &app.preview.slots[mode.index()] {
        return format!(
            "{name} · {} spp · pass {:.1} ms · {:.2} s",
            s.spp,
            s.pass_seconds * 1e3,
            s.total_seconds
        );
    }
    let d = super::super::render_worker::scene_dims(&app.settings.preview.scene).unwrap_or(0);
    match mode {
        OffsetMode::Blue => match app.selected_mask() {
            Some(m) if m.dim() != d => format!(
                "Blue needs a mask with d = {d}; this one has d = {}",
                m.dim()
            ),
            _ => "Blue offsets · waiting for a mask".to_owned(),
        },
        OffsetMode::Optimised => match (&app.keys.keys, app.keys.running()) {
            (_, true) => "Optimised keys · optimising (Samplers tab)".to_owned(),
            (Some(k), false) if k.dim() != d => format!(
                "Optimised keys have d = {}; the scene needs d = {d}: optimise again",
                k.dim()
            ),
            _ => "Optimised keys · none yet: \"Optimise keys\" on the Samplers tab".to_owned(),
        },
        OffsetMode::Heitz2019 if d > crate::sampling::HEITZ_DIMS => format!(
            "Heitz 2019's tables have {} dimensions; the scene needs {d}",
            crate::sampling::HEITZ_DIMS
        ),
        _ => format!("{name} · starting"),
    }
}

pub fn image(app: &Explorer, ui: &mut Ui, mode: OffsetMode, side: f32) {
    ui.vertical(|ui| {
        if let Some(s) = &app.preview.slots[mode.index()] {
            ui.add(
                egui::Image::new((s.texture.id(), egui::vec2(side, side)))
                    .fit_to_exact_size(egui::vec2(side, side)),
            );
        } else {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(side, side), egui::Sense::hover());
            ui.painter()
                .rect_filled(rect, 0.0, ui.visuals().extreme_bg_color);
        }
        ui.label(caption(app, mode));
    });
}

/// Blue and white at each of [`KEPT_SPP`]: the paper's figure, sized to `space` points.
fn paper_figure(app: &Explorer, ui: &mut Ui, space: f32) {
    let side = (space / 2.0 - 10.0).max(48.0);
    egui::Grid::new("paper-figure")
        .num_columns(2)
        .spacing([8.0, 4.0])
        .show(ui, |ui| {
            for spp in KEPT_SPP {
                for mode in [OffsetMode::Blue, OffsetMode::White] {
                    ui.vertical(|ui| {
                        match app.preview_kept(mode, spp) {
                            Some(t) => {
                                ui.add(
                                    egui::Image::new((t.id(), egui::vec2(side, side)))
                                        .fit_to_exact_size(egui::vec2(side, side)),
                                );
                            }
                            None => {
                                let (rect, _) = ui.allocate_exact_size(
                                    egui::vec2(side, side),
                                    egui::Sense::hover(),
                                );
                                ui.painter()
                                    .rect_filled(rect, 0.0, ui.visuals().extreme_bg_color);
                            }
                        }
                        ui.label(format!("{} offsets at {spp} spp", mode.label()));
                    });
                }
                ui.end_row();
            }
        });
}

/// The image(s), sized to `space` points.
pub fn preview_images(app: &Explorer, ui: &mut Ui, space: f32) {
    if app.settings.preview.paper_figure {
        paper_figure(app, ui, space);
    } else if app.settings.preview.split {
        let side = (space / 2.0 - 8.0).max(64.0);
        ui.horizontal_top(|ui| {
            image(app, ui, app.settings.preview.mode, side);
            image(app, ui, app.settings.preview.compare, side);
        });
    } else {
        image(app, ui, app.settings.preview.mode, space.max(64.0));
    }
}

/// The colour of a mode's lines in the error plot.
pub fn mode_colour(mode: OffsetMode) -> egui::Color32 {
    match mode {
        OffsetMode::Blue => egui::Color32::from_rgb(90, 150, 240),
        OffsetMode::White => egui::Color32::from_rgb(225, 225, 225),
        OffsetMode::None => egui::Color32::from_rgb(230, 160, 60),
        OffsetMode::Optimised => egui::Color32::from_rgb(110, 200, 90),
        OffsetMode::Heitz2019 => egui::Color32::from_rgb(200, 110, 220),
    }
}

/// RMSE (solid) and low-pass RMSE (dashed) against render time, per offset mode; the legend
/// below the plot.
pub fn error_plot(app: &Explorer, ui: &mut Ui, height: f32) {
    if app.preview_errors().iter().all(Vec::is_empty) {
        ui.small("Error against time appears once the scene's reference image exists.");
        return;
    }
    ui.label("Error against render time (log-log)");
    let modes: Vec<OffsetMode> = OffsetMode::ALL
        .into_iter()
        .filter(|m| !app.preview_errors()[m.index()].is_empty())
        .collect();
    let entries: Vec<(OffsetMode, Entry, Entry)> = modes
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
        .x_axis_label("seconds")
        .show(ui, |p| {
            for (mode, rmse_entry, low_entry) in &entries {
                let errors = &app.preview_errors()[mode.index()];
                let rmse: Vec<[f64; 2]> = errors.iter().map(|e| [e.seconds, e.rmse]).collect();
                let low: Vec<[f64; 2]> =
                    errors.iter().map(|e| [e.seconds, e.lowpass_rmse]).collect();
                p.line(rmse_entry.line(log_points(&rmse, true, true)));
                p.line(low_entry.line(log_points(&low, true, true)));
            }
        });
    legend(ui, entries.iter().flat_map(|(_, rmse, low)| [rmse, low]));
}

/// Height of the error plot on the preview tab, in points.
const ERROR_PLOT_HEIGHT: f32 = 220.0;

/// The preview tab: the images sized so that they and the error plot fit without scrolling
/// (the scroll area only matters in windows too small for the smallest images).
pub fn preview_tab(app: &mut Explorer, ui: &mut Ui) {
    preview_controls(app, ui);
    egui::ScrollArea::vertical().show(ui, |ui| {
        // Height the images may take: the rest goes to captions, the plot and its legend.
        let captions = if app.settings.preview.paper_figure {
            2.0
        } else {
            1.0
        } * 24.0;
        let image_height = ui.available_height() - ERROR_PLOT_HEIGHT - 90.0 - captions;
        // `space` is the images' total width: split shows two squares side by side, the
        // paper's figure two rows of two.
        let per_height = if app.settings.preview.split && !app.settings.preview.paper_figure {
            2.0
        } else {
            1.0
        };
        let space = ui
            .available_width()
            .min(image_height * per_height)
            .clamp(128.0, 768.0);
        preview_images(app, ui, space);
        error_plot(app, ui, ERROR_PLOT_HEIGHT);
    });
}
