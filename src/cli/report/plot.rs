//! Log-log line plots drawn with plotters into an `RgbImage`: decade axes with a light grid and
//! labels, a line (solid or dashed) with markers per series, and a legend, in the embedded font
//! (see `font`).

use image::{Rgb, RgbImage};
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::font::{ensure_font, FAMILY};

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

/// The points of `series` a log-log plot can show, sorted by x.
fn plottable(series: &Series) -> Vec<(f64, f64)> {
    let mut points: Vec<(f64, f64)> = series
        .points
        .iter()
        .copied()
        .filter(|&(x, y)| x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0)
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points
}

/// Draws a log-log plot of `series`.
pub fn log_log_plot(title: &str, x_label: &str, y_label: &str, series: &[Series]) -> RgbImage {
    ensure_font();
    let points: Vec<Vec<(f64, f64)>> = series.iter().map(plottable).collect();
    let (xl, xh) = decades(points.iter().flatten().map(|p| p.0));
    let (yl, yh) = decades(points.iter().flatten().map(|p| p.1));
    let x_range = 10f64.powi(xl)..10f64.powi(xh);
    let y_range = 10f64.powi(yl)..10f64.powi(yh);
    let mut img = RgbImage::from_pixel(W, H, Rgb([255, 255, 255]));
    // Drawing into a memory buffer fails only on a font error, and the font is embedded: an
    // error here is a bug, and the image drawn so far is returned.
    let drawn = draw(
        &mut img,
        title,
        (x_label, y_label),
        (x_range, y_range),
        series,
        &points,
    );
    debug_assert!(drawn.is_ok(), "{drawn:?}");
    img
}

/// The axes, the lines with their markers, and the legend.
fn draw(
    img: &mut RgbImage,
    title: &str,
    (x_label, y_label): (&str, &str),
    (x_range, y_range): (std::ops::Range<f64>, std::ops::Range<f64>),
    series: &[Series],
    points: &[Vec<(f64, f64)>],
) -> Result<(), String> {
    let root = BitMapBackend::with_buffer(img, (W, H)).into_drawing_area();
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x_range.log_scale(), y_range.log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(|e| e.to_string())?;
    for (s, points) in series.iter().zip(points) {
        let color = RGBColor(s.color[0], s.color[1], s.color[2]);
        let line = color.stroke_width(2);
        if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(points.clone(), 8, 6, line))
                .map_err(|e| e.to_string())?
                .label(s.label.as_str())
                .legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 28, y)], 8, 6, line)
                });
        } else {
            chart
                .draw_series(LineSeries::new(points.clone(), line))
                .map_err(|e| e.to_string())?
                .label(s.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], line));
        }
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 3, color.filled())))
            .map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FAMILY, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(200, 200, 200))
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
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
        assert_eq!(plottable(&s), vec![(0.01, 0.1), (0.1, 0.03)]);
        let img = log_log_plot("error", "seconds", "rmse", &[s]);
        assert_eq!(img.dimensions(), (W, H));
        assert!(img.pixels().filter(|p| **p == red).count() > 100);
        // Text is drawn: dark pixels beyond the axes' own lines.
        assert!(
            img.pixels()
                .filter(|p| p.0[0] < 100 && p.0[2] < 100 && p.0[1] < 100)
                .count()
                > 500
        );
    }
}
