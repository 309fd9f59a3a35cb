//! The progressive preview: Blue / White / None toggle, split view, spp and pass time, and
//! error against time once a reference exists.

use eframe::egui;
use egui::{ComboBox, Ui};

use super::super::explorer::Explorer;
use super::super::render_worker::scene_list;
use super::super::settings::OffsetMode;
use super::plots::{line, log_points, plot};

const RESOLUTIONS: [usize; 4] = [128, 256, 384, 512];

/// Scene, resolution, mask refresh and the toggle.
pub fn preview_controls(app: &mut Explorer, ui: &mut Ui) {
    let before = app.settings.preview.clone();
    ui.horizontal_wrapped(|ui| {
        let p = &mut app.settings.preview;
        for mode in OffsetMode::ALL {
            ui.selectable_value(&mut p.mode, mode, mode.label())
                .on_hover_text(format!(
                    "Show the {} offsets' accumulation",
                    mode.label().to_lowercase()
                ));
        }
        ui.checkbox(&mut p.split, "Split blue | white");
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
    let reconfigure =
        p.scene != before.scene || p.resolution != before.resolution || p.max_spp != before.max_spp;
    if p.scene != before.scene {
        app.apply_settings(); // the scene may change d
    }
    if reconfigure {
        app.configure_preview();
    }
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

/// Words about one accumulation.
fn caption(app: &Explorer, mode: OffsetMode) -> String {
    match &app.preview_slots[mode.index()] {
        Some(s) => format!(
            "{} offsets · {} spp · pass {:.1} ms · {:.2} s",
            mode.label(),
            s.spp,
            s.pass_seconds * 1e3,
            s.total_seconds
        ),
        None if mode == OffsetMode::Blue => {
            let d =
                super::super::render_worker::scene_dims(&app.settings.preview.scene).unwrap_or(0);
            match app.selected_mask() {
                Some(m) if m.dim() != d => format!(
                    "Blue needs a mask with d = {d}; this one has d = {}",
                    m.dim()
                ),
                _ => "Blue offsets · waiting for a mask".to_owned(),
            }
        }
        None => format!("{} offsets · starting", mode.label()),
    }
}

fn image(app: &Explorer, ui: &mut Ui, mode: OffsetMode, side: f32) {
    ui.vertical(|ui| {
        if let Some(s) = &app.preview_slots[mode.index()] {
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

/// The image(s), sized to `space` points.
pub fn preview_images(app: &Explorer, ui: &mut Ui, space: f32) {
    if app.settings.preview.split {
        let side = (space / 2.0 - 8.0).max(64.0);
        ui.horizontal_top(|ui| {
            image(app, ui, OffsetMode::Blue, side);
            image(app, ui, OffsetMode::White, side);
        });
    } else {
        image(app, ui, app.settings.preview.mode, space.max(64.0));
    }
}

/// RMSE and low-pass RMSE against render time, a line per mask and metric.
pub fn error_plot(app: &Explorer, ui: &mut Ui, height: f32) {
    if app.preview_errors.iter().all(Vec::is_empty) {
        ui.small("Error against time appears once the scene's reference image exists.");
        return;
    }
    ui.label("Error against render time (log-log)");
    plot("preview-error", height, true, true)
        .x_axis_label("seconds")
        .show(ui, |p| {
            for mode in OffsetMode::ALL {
                let errors = &app.preview_errors[mode.index()];
                if errors.is_empty() {
                    continue;
                }
                let rmse: Vec<[f64; 2]> = errors.iter().map(|e| [e.seconds, e.rmse]).collect();
                let low: Vec<[f64; 2]> =
                    errors.iter().map(|e| [e.seconds, e.lowpass_rmse]).collect();
                p.line(line(
                    format!("{} RMSE", mode.label()),
                    log_points(&rmse, true, true),
                ));
                p.line(line(
                    format!("{} low-pass RMSE", mode.label()),
                    log_points(&low, true, true),
                ));
            }
        });
}

/// The preview tab.
pub fn preview_tab(app: &mut Explorer, ui: &mut Ui) {
    preview_controls(app, ui);
    egui::ScrollArea::vertical().show(ui, |ui| {
        let space = (ui.available_width())
            .min(ui.available_height() - 60.0)
            .clamp(128.0, 768.0);
        preview_images(app, ui, space);
        error_plot(app, ui, 200.0);
    });
}
