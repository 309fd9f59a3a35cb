//! The mask (colour or one dimension, zoom, 2×2 tiling) and its thresholded layers.

use eframe::egui;
use egui::{Rect, Slider, TextureHandle, TextureOptions, Ui};

use super::super::explorer::{Explorer, MaskViews};
use super::super::images;
use super::super::settings::{Channel, MaskSource};

/// Annealed / Imported selector, shared by every view.
pub fn source_selector(app: &mut Explorer, ui: &mut Ui) {
    let before = app.settings.view.source;
    ui.horizontal(|ui| {
        ui.label("Mask:");
        ui.selectable_value(
            &mut app.settings.view.source,
            MaskSource::Annealed,
            "Annealed",
        );
        let name = app
            .imported
            .as_ref()
            .and_then(|i| i.path.file_name())
            .map(|n| n.to_string_lossy().into_owned());
        ui.add_enabled_ui(name.is_some(), |ui| {
            let label = name
                .as_deref()
                .map_or("Imported (none)".to_owned(), |n| format!("Imported: {n}"));
            ui.selectable_value(&mut app.settings.view.source, MaskSource::Imported, label);
        });
    });
    if app.settings.view.source != before {
        app.refresh_preview_mask();
    }
}

/// The views of the selected mask.
pub fn selected_views(app: &mut Explorer) -> &mut MaskViews {
    match (app.settings.view.source, &mut app.imported) {
        (MaskSource::Imported, Some(i)) => &mut i.views,
        _ => &mut app.anneal.views,
    }
}

/// Rebuilds the mask and layer textures of the selected mask when they are stale.
fn refresh_images(app: &mut Explorer, ui: &Ui) {
    let (channel, level, dim) = (
        app.settings.view.channel,
        app.settings.view.level,
        app.settings.view.spectrum_dim,
    );
    let wanted = (channel, level.to_bits(), dim);
    let views = selected_views(app);
    let Some(mask) = views.mask.clone() else {
        return;
    };
    if !views.images_stale && views.image_key == Some(wanted) {
        return;
    }
    views.images_stale = false;
    views.image_key = Some(wanted);
    let set = |slot: &mut Option<TextureHandle>, name: &str, image| match slot {
        Some(t) => t.set(image, TextureOptions::NEAREST_REPEAT),
        None => {
            *slot = Some(
                ui.ctx()
                    .load_texture(name, image, TextureOptions::NEAREST_REPEAT),
            )
        }
    };
    set(
        &mut views.mask_texture,
        "mask",
        images::mask_image(&mask, channel),
    );
    set(
        &mut views.layer_texture,
        "layer",
        images::layer_image(&mask, dim, level),
    );
}

/// Draws a mask-sized texture at `zoom`, tiled 2×2 if asked.
pub fn draw_tiled(ui: &mut Ui, texture: &TextureHandle, zoom: f32, tiled: bool) {
    let reps = if tiled { 2.0 } else { 1.0 };
    let size = texture.size_vec2() * zoom * reps;
    ui.add(
        egui::Image::new((texture.id(), size))
            .uv(Rect::from_min_max(
                egui::pos2(0.0, 0.0),
                egui::pos2(reps, reps),
            ))
            .fit_to_exact_size(size),
    );
}

/// The zoom that makes a `side`-pixel mask fit `space` points.
pub fn fit_zoom(side: f32, space: f32) -> f32 {
    (space / side.max(1.0)).clamp(0.25, 16.0)
}

/// Channel, zoom and tiling controls.
fn view_controls(app: &mut Explorer, ui: &mut Ui, d: usize) {
    let v = &mut app.settings.view;
    ui.horizontal_wrapped(|ui| {
        ui.label("Show:");
        if d <= 3 {
            ui.selectable_value(
                &mut v.channel,
                Channel::Colour,
                if d == 1 { "Grey" } else { "Colour" },
            );
        } else if v.channel == Channel::Colour {
            v.channel = Channel::Dim(0);
        }
        for k in 0..d {
            ui.selectable_value(&mut v.channel, Channel::Dim(k), format!("dim {k}"));
        }
        ui.add(
            Slider::new(&mut v.zoom, 0.5..=16.0)
                .logarithmic(true)
                .text("Zoom"),
        );
        ui.checkbox(&mut v.tiled, "Tile 2×2");
    });
    if let Channel::Dim(k) = v.channel {
        if k >= d {
            v.channel = Channel::Dim(0);
        }
    }
}

/// The mask tab: mask, single layer and the layer strip.
pub fn mask_tab(app: &mut Explorer, ui: &mut Ui) {
    source_selector(app, ui);
    let d = selected_views(app).mask.as_ref().map_or(1, |m| m.dim());
    view_controls(app, ui, d);
    refresh_images(app, ui);
    let (zoom, tiled) = (app.settings.view.zoom, app.settings.view.tiled);
    egui::ScrollArea::both().show(ui, |ui| {
        if let Some(t) = &selected_views(app).mask_texture {
            draw_tiled(ui, t, zoom, tiled);
        } else {
            ui.label("Waiting for the first mask…");
        }
        ui.separator();
        layers(app, ui);
    });
}

/// The single layer at the chosen level and the strip of fixed levels.
pub fn layers(app: &mut Explorer, ui: &mut Ui) {
    ui.heading("Thresholded layers");
    let d = selected_views(app).mask.as_ref().map_or(1, |m| m.dim());
    let v = &mut app.settings.view;
    ui.horizontal(|ui| {
        ui.add(Slider::new(&mut v.level, 0.01..=0.99).text("Level"));
        if d > 1 {
            ui.label("of");
            for k in 0..d {
                ui.selectable_value(&mut v.spectrum_dim, k, format!("dim {k}"));
            }
        }
    });
    v.spectrum_dim = v.spectrum_dim.min(d - 1);
    let views = selected_views(app);
    let side = views
        .mask
        .as_ref()
        .map_or(64, |m| m.width().max(m.height())) as f32;
    let zoom = fit_zoom(side, 160.0);
    if let Some(t) = &views.layer_texture {
        draw_tiled(ui, t, zoom, false);
    }
    let Some(analysis) = &views.analysis else {
        return;
    };
    ui.label(format!(
        "Strip (dim {} < t; LF = low-frequency power):",
        analysis.layer_dim
    ));
    ui.horizontal_wrapped(|ui| {
        for ((t, _, lf), texture) in analysis.layers.iter().zip(&views.strip_textures) {
            ui.vertical(|ui| {
                draw_tiled(ui, texture, fit_zoom(side, 96.0), false);
                ui.small(format!("t = {t} · LF {lf:.3}"));
            });
        }
    });
}

/// A compact mask view for the overview.
pub fn mask_compact(app: &mut Explorer, ui: &mut Ui, space: f32) {
    let d = selected_views(app).mask.as_ref().map_or(1, |m| m.dim());
    view_controls(app, ui, d);
    refresh_images(app, ui);
    let tiled = app.settings.view.tiled;
    let views = selected_views(app);
    if let Some(t) = &views.mask_texture {
        let side = t.size_vec2().max_elem() * if tiled { 2.0 } else { 1.0 };
        draw_tiled(ui, t, fit_zoom(side, space), tiled);
    } else {
        ui.label("Waiting for the first mask…");
    }
}
