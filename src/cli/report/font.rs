//! Text for the report's images, drawn by plotters in a real font embedded in the binary
//! (Ubuntu Light, under the Ubuntu Font Licence in `assets/fonts/`), so that no system fonts
//! are needed.

use image::{Rgb, RgbImage};
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

/// The embedded font's bytes.
const FONT: &[u8] = include_bytes!("../../../assets/fonts/Ubuntu-Light.ttf");

/// The family name the embedded font is registered under.
pub const FAMILY: &str = "sans-serif";

/// Font size in pixels per unit of `scale` (a scale of 2 draws 14-pixel text).
const SIZE_PER_SCALE: f64 = 7.0;

/// Registers the embedded font with plotters (once per process).
pub fn ensure_font() {
    static REGISTERED: std::sync::Once = std::sync::Once::new();
    REGISTERED.call_once(|| {
        // Invariant: the embedded font is a valid TrueType file (the tests draw with it).
        register_font(FAMILY, FontStyle::Normal, FONT)
            .unwrap_or_else(|_| unreachable!("the embedded font parses"));
    });
}

/// The font at `scale`.
fn font(scale: u32) -> FontDesc<'static> {
    ensure_font();
    (FAMILY, SIZE_PER_SCALE * scale as f64).into_font()
}

/// Width in image pixels of `text` drawn at `scale`.
pub fn text_width(text: &str, scale: u32) -> u32 {
    font(scale).box_size(text).map(|(w, _)| w).unwrap_or(0)
}

/// Draws `text` with its top-left corner at (x, y) at `scale`; what falls outside the image is
/// clipped.
pub fn draw_text(img: &mut RgbImage, x: i64, y: i64, text: &str, scale: u32, color: Rgb<u8>) {
    let (w, h) = img.dimensions();
    let style = font(scale).color(&RGBColor(color[0], color[1], color[2]));
    let root = BitMapBackend::with_buffer(img, (w, h)).into_drawing_area();
    // Drawing into a memory buffer only fails on a font error, and the font is embedded.
    let _ = root.draw_text(text, &style, (x as i32, y as i32));
    let _ = root.present();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_drawn_inside_its_box() {
        let mut img = RgbImage::new(80, 24);
        draw_text(&mut img, 1, 1, "rmse 1", 2, Rgb([255, 255, 255]));
        let w = text_width("rmse 1", 2);
        assert!((20..80).contains(&w), "{w}");
        let mut inked = 0;
        for (x, y, p) in img.enumerate_pixels() {
            if p.0[0] > 0 {
                inked += 1;
                assert!(x <= 2 + w && y < 20, "({x}, {y})");
            }
        }
        assert!(inked > 20, "{inked}");
    }
}
