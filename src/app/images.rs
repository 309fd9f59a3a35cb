//! Turning masks, layers and spectra into `egui::ColorImage`s.

use eframe::egui;
use egui::{Color32, ColorImage};

use super::settings::Channel;
use crate::mask::Mask;

/// Bytes of a value in [0, 1).
fn byte(v: f32) -> u8 {
    (v * 256.0).clamp(0.0, 255.0) as u8
}

/// The mask as an image: one dimension as grey, or d ≤ 3 as colour (dimension k → red,
/// green, blue; missing channels are 0). Colour on a mask with d > 3 shows the first three.
pub fn mask_image(mask: &Mask, channel: Channel) -> ColorImage {
    let d = mask.dim();
    let size = [mask.width(), mask.height()];
    let pixels = (0..mask.pixel_count())
        .map(|i| {
            let p = mask.pixel(i);
            match channel {
                Channel::Dim(k) => {
                    let g = byte(p[k.min(d - 1)]);
                    Color32::from_gray(g)
                }
                Channel::Colour if d == 1 => Color32::from_gray(byte(p[0])),
                Channel::Colour => {
                    Color32::from_rgb(byte(p[0]), byte(p[1]), if d > 2 { byte(p[2]) } else { 0 })
                }
            }
        })
        .collect();
    ColorImage::new(size, pixels)
}

/// The binary layer `value_k < level` (white where true).
pub fn layer_image(mask: &Mask, dim: usize, level: f32) -> ColorImage {
    let d = mask.dim();
    let k = dim.min(d - 1);
    let size = [mask.width(), mask.height()];
    let pixels = (0..mask.pixel_count())
        .map(|i| {
            if mask.pixel(i)[k] < level {
                Color32::WHITE
            } else {
                Color32::BLACK
            }
        })
        .collect();
    ColorImage::new(size, pixels)
}

/// Lower end of the spectrum colour scale (log10 of power; white noise is 0).
pub const LOG_POWER_MIN: f64 = -2.0;
/// Upper end of the spectrum colour scale.
pub const LOG_POWER_MAX: f64 = 1.0;

/// A perceptually ordered dark-to-bright colour ramp (black → purple → orange → yellow).
pub fn heat(t: f64) -> Color32 {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [0.0, 0.0, 0.02]),
        (0.3, [0.34, 0.06, 0.43]),
        (0.55, [0.73, 0.21, 0.33]),
        (0.8, [0.98, 0.55, 0.04]),
        (1.0, [0.99, 0.99, 0.75]),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let i = STOPS
        .iter()
        .rposition(|(s, _)| *s <= t)
        .unwrap_or(0)
        .min(STOPS.len() - 2);
    let (s0, c0) = STOPS[i];
    let (s1, c1) = STOPS[i + 1];
    let f = (t - s0) / (s1 - s0);
    let c = |k: usize| ((c0[k] + (c1[k] - c0[k]) * f) * 255.0).round() as u8;
    Color32::from_rgb(c(0), c(1), c(2))
}

/// A DC-centred power spectrum (white noise averages 1) on a log colour scale from
/// [`LOG_POWER_MIN`] to [`LOG_POWER_MAX`].
pub fn spectrum_image(power: &[f64], width: usize, height: usize) -> ColorImage {
    let pixels = power
        .iter()
        .map(|&p| {
            let l = if p > 0.0 { p.log10() } else { LOG_POWER_MIN };
            heat((l - LOG_POWER_MIN) / (LOG_POWER_MAX - LOG_POWER_MIN))
        })
        .collect();
    ColorImage::new([width, height], pixels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layer_counts_match_the_level() {
        // A stratified d = 1 mask holds the exact ranks, so `v < t` holds for t·N pixels.
        let mask = Mask::stratified(8, 8, 1, 1).unwrap();
        let img = layer_image(&mask, 0, 0.25);
        let white = img.pixels.iter().filter(|&&c| c == Color32::WHITE).count();
        assert_eq!(white, 16);
    }

    #[test]
    fn heat_ramp_is_ordered_and_total() {
        let lum = |c: Color32| c.r() as u32 + c.g() as u32 + c.b() as u32;
        assert!(lum(heat(0.0)) < lum(heat(0.5)));
        assert!(lum(heat(0.5)) < lum(heat(1.0)));
        assert_eq!(heat(f64::NAN), heat(0.0));
        assert_eq!(heat(7.0), heat(1.0));
    }

    #[test]
    fn colour_uses_one_channel_per_dimension() {
        let mask = Mask::new(1, 1, 2, vec![0.5, 0.25]).unwrap();
        let img = mask_image(&mask, Channel::Colour);
        assert_eq!(img.pixels[0], Color32::from_rgb(128, 64, 0));
        let img = mask_image(&mask, Channel::Dim(1));
        assert_eq!(img.pixels[0], Color32::from_gray(64));
    }
}
