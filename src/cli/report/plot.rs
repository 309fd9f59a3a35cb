//! Log-log line plots drawn straight into an `RgbImage`: axes, decade ticks with labels,
//! minor ticks, a line (solid or dashed) with markers per series, and a legend.

use image::{Rgb, RgbImage};

use super::font::{draw_text, text_width, GLYPH_H};

/// One line of a plot.
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Line colour.
    pub color: Rgb<u8>,
    /// Dashed rather than solid.
    pub dashed: bool,
    /// (x, y) points; those not finite and positive are skipped (no log).
    pub points: Vec<(f64, f64)>,
}

const W: u32 = 820;
const H: u32 = 560;
const LEFT: i64 = 90;
const RIGHT: i64 = 20;
const TOP: i64 = 44;
const BOTTOM: i64 = 64;
const SCALE: u32 = 2;
const INK: Rgb<u8> = Rgb([30, 30, 30]);
const GRID: Rgb<u8> = Rgb([225, 225, 225]);

/// Decade range [10^lo, 10^hi] covering the values (one decade around a single value).
fn decades(values: impl Iterator<Item = f64>) -> (i32, i32) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        lo = lo.min(v.log10());
        hi = hi.max(v.log10());
    }
    if !lo.is_finite() {
        return (0, 1);
    }
    let (lo, hi) = (lo.floor() as i32, hi.ceil() as i32);
    if hi <= lo {
        (lo, lo + 1)
    } else {
        (lo, hi)
    }
}

fn decade_label(e: i32) -> String {
    match e {
        -2 => "0.01".into(),
        -1 => "0.1".into(),
        0 => "1".into(),
        1 => "10".into(),
        2 => "100".into(),
        _ => format!("1e{e}"),
    }
}

fn put(img: &mut RgbImage, x: i64, y: i64, c: Rgb<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, c);
    }
}

/// A line 2 px wide; with `dash`, only every other run of 8 px along the line is drawn.
fn line(img: &mut RgbImage, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: Rgb<u8>, dash: bool) {
    let steps = (x1 - x0).abs().max((y1 - y0).abs()).ceil().max(1.0) as i64;
    for i in 0..=steps {
        if dash && (i / 8) % 2 == 1 {
            continue;
        }
        let t = i as f64 / steps as f64;
        let (x, y) = (
            (x0 + t * (x1 - x0)).round() as i64,
            (y0 + t * (y1 - y0)).round() as i64,
        );
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            put(img, x + dx, y + dy, c);
        }
    }
}

/// Draws a log-log plot of `series`.
pub fn log_log_plot(title: &str, x_label: &str, y_label: &str, series: &[Series]) -> RgbImage {
    let mut img = RgbImage::from_pixel(W, H, Rgb([255, 255, 255]));
    let valid = |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0;
    let pts = || {
        series
            .iter()
            .flat_map(|s| s.points.iter().copied().filter(valid))
    };
    let (xl, xh) = decades(pts().map(|p| p.0));
    let (yl, yh) = decades(pts().map(|p| p.1));
    let (px0, px1) = (LEFT as f64, (W as i64 - RIGHT) as f64);
    let (py0, py1) = ((H as i64 - BOTTOM) as f64, TOP as f64);
    let to_px = |x: f64, y: f64| {
        let fx = (x.log10() - xl as f64) / (xh - xl) as f64;
        let fy = (y.log10() - yl as f64) / (yh - yl) as f64;
        (px0 + fx * (px1 - px0), py0 + fy * (py1 - py0))
    };
    // Grid, ticks and labels.
    for e in xl..=xh {
        for m in 1..10 {
            let v = 10f64.powi(e) * m as f64;
            if e == xh && m > 1 {
                break;
            }
            let (x, _) = to_px(v, 1.0);
            let x = x.round() as i64;
            if m == 1 {
                for y in py1 as i64..=py0 as i64 {
                    put(&mut img, x, y, GRID);
                }
                let label = decade_label(e);
                let w = text_width(&label, SCALE) as i64;
                draw_text(&mut img, x - w / 2, py0 as i64 + 8, &label, SCALE, INK);
            }
            let len = if m == 1 { 7 } else { 4 };
            for y in 0..len {
                put(&mut img, x, py0 as i64 - y, INK);
            }
        }
    }
    for e in yl..=yh {
        for m in 1..10 {
            if e == yh && m > 1 {
                break;
            }
            let (_, y) = to_px(1.0, 10f64.powi(e) * m as f64);
            let y = y.round() as i64;
            if m == 1 {
                for x in px0 as i64..=px1 as i64 {
                    put(&mut img, x, y, GRID);
                }
                let label = decade_label(e);
                let w = text_width(&label, SCALE) as i64;
                draw_text(
                    &mut img,
                    px0 as i64 - 10 - w,
                    y - (GLYPH_H * SCALE / 2) as i64,
                    &label,
                    SCALE,
                    INK,
                );
            }
            let len = if m == 1 { 7 } else { 4 };
            for x in 0..len {
                put(&mut img, px0 as i64 + x, y, INK);
            }
        }
    }
    // Axes.
    line(&mut img, (px0, py0), (px1, py0), INK, false);
    line(&mut img, (px0, py0), (px0, py1), INK, false);
    let tw = text_width(title, SCALE) as i64;
    draw_text(&mut img, (W as i64 - tw) / 2, 12, title, SCALE, INK);
    let xw = text_width(x_label, SCALE) as i64;
    draw_text(
        &mut img,
        (px0 as i64 + px1 as i64 - xw) / 2,
        H as i64 - 28,
        x_label,
        SCALE,
        INK,
    );
    draw_text(&mut img, 8, TOP - 30, y_label, SCALE, INK);
    // Lines and markers.
    for s in series {
        let mut p: Vec<(f64, f64)> = s.points.iter().copied().filter(valid).collect();
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        let px: Vec<(f64, f64)> = p.iter().map(|&(x, y)| to_px(x, y)).collect();
        for pair in px.windows(2) {
            line(&mut img, pair[0], pair[1], s.color, s.dashed);
        }
        for &(x, y) in &px {
            for dy in -3..=3 {
                for dx in -3..=3 {
                    put(
                        &mut img,
                        x.round() as i64 + dx,
                        y.round() as i64 + dy,
                        s.color,
                    );
                }
            }
        }
    }
    // Legend, top right inside the axes.
    let lw = series
        .iter()
        .map(|s| text_width(&s.label, SCALE))
        .max()
        .unwrap_or(0) as i64
        + 44;
    let (lx, ly) = (px1 as i64 - lw - 8, py1 as i64 + 8);
    for (i, s) in series.iter().enumerate() {
        let y = ly + i as i64 * 18;
        line(
            &mut img,
            (lx as f64, y as f64 + 4.0),
            (lx as f64 + 30.0, y as f64 + 4.0),
            s.color,
            s.dashed,
        );
        draw_text(&mut img, lx + 38, y, &s.label, SCALE, INK);
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decades_cover_the_data() {
        assert_eq!(decades([0.003, 0.2].into_iter()), (-3, 0));
        assert_eq!(decades([10.0].into_iter()), (1, 2));
        assert_eq!(decades(std::iter::empty()), (0, 1));
    }

    #[test]
    fn series_colours_appear_and_bad_points_are_skipped() {
        let red = Rgb([200, 0, 0]);
        let s = Series {
            label: "blue rmse".into(),
            color: red,
            dashed: true,
            points: vec![(0.01, 0.1), (0.1, 0.03), (1.0, f64::NAN), (0.0, 1.0)],
        };
        let img = log_log_plot("error", "seconds", "rmse", &[s]);
        assert_eq!(img.dimensions(), (W, H));
        assert!(img.pixels().filter(|p| **p == red).count() > 100);
    }
}
