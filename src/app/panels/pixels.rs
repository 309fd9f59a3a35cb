//! Images drawn pixel for pixel: every texel of a render, mask or layer covers a whole number
//! of screen pixels (1×, 2×, ...), so a nearest-filtered texture neither drops nor repeats any
//! of the noise it shows. Where even 1× does not fit, the image is cropped to the space and
//! pans (a scroll area), never scaled down.

use eframe::egui;
use egui::{ComboBox, Rect, TextureId, Ui, Vec2};

use super::super::settings::ImageZoom;

/// An image to draw exactly.
pub struct ExactImage<'a> {
    /// The texture.
    pub texture: TextureId,
    /// Its size in texels (width, height).
    pub texels: [usize; 2],
    /// Copies of it in x and y (2 for the 2×2 tiling of a mask), drawn by repeating the UV.
    pub repeat: usize,
    /// The accessible name, so that tests can find the image and read its drawn size.
    pub name: &'a str,
}

impl ExactImage<'_> {
    /// Its size in texels, with the tiling.
    pub fn shown_texels(&self) -> [usize; 2] {
        [self.texels[0] * self.repeat, self.texels[1] * self.repeat]
    }

    /// Draws it at `factor` screen pixels per texel, cropped to `space` points (panning by
    /// scrolling where it is larger). Returns the drawn image's rectangle.
    pub fn show(&self, ui: &mut Ui, factor: u32, space: Vec2) -> Rect {
        let ppp = ui.ctx().pixels_per_point();
        let [w, h] = self.shown_texels();
        let size = egui::vec2(w as f32, h as f32) * factor as f32 / ppp;
        let reps = self.repeat as f32;
        let image = egui::Image::new((self.texture, size))
            .uv(Rect::from_min_max(
                egui::pos2(0.0, 0.0),
                egui::pos2(reps, reps),
            ))
            .fit_to_exact_size(size)
            .alt_text(self.name);
        if size.x <= space.x + 0.5 && size.y <= space.y + 0.5 {
            return ui.add(image).rect;
        }
        let mut rect = Rect::NOTHING;
        egui::ScrollArea::both()
            .id_salt(("exact-image", self.name))
            .max_width(space.x.max(16.0))
            .max_height(space.y.max(16.0))
            .auto_shrink([true, true])
            .show(ui, |ui| rect = ui.add(image).rect);
        rect
    }
}

/// The whole zoom `zoom` gives for images of `texels` in `space` points on this screen.
pub fn factor(ui: &Ui, zoom: ImageZoom, texels: [usize; 2], space: Vec2) -> u32 {
    let ppp = ui.ctx().pixels_per_point();
    zoom.factor(texels, [space.x * ppp, space.y * ppp])
}

/// The zoom control: Fit and the whole zooms.
pub fn zoom_control(ui: &mut Ui, id: &str, zoom: &mut ImageZoom) {
    ComboBox::new(id, "Zoom")
        .selected_text(zoom.label())
        .show_ui(ui, |ui| {
            for z in ImageZoom::CHOICES {
                ui.selectable_value(zoom, z, z.label());
            }
        })
        .response
        .on_hover_text(
            "Screen pixels per image pixel: whole numbers only, so the noise is shown pixel \
             for pixel (Fit: the largest that fits)",
        );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_is_the_largest_whole_zoom_that_fits_and_never_below_one() {
        assert_eq!(ImageZoom::Fit.factor([256, 256], [600.0, 560.0]), 2);
        assert_eq!(ImageZoom::Fit.factor([256, 256], [511.9, 900.0]), 1);
        assert_eq!(ImageZoom::Fit.factor([256, 256], [145.0, 145.0]), 1);
        assert_eq!(ImageZoom::Fit.factor([128, 64], [400.0, 400.0]), 3);
        assert_eq!(ImageZoom::Times(4).factor([256, 256], [10.0, 10.0]), 4);
        assert_eq!(ImageZoom::Fit.factor([0, 0], [f32::NAN, 1.0]), 1);
    }
}
