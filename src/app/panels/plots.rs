//! Plot helpers: egui_plot has linear axes only, so log axes plot log10 of the values, put
//! grid lines at 1, 2, 5 × 10^k (more when the axis spans less than a decade) and label them
//! with the values themselves. Legends are a row of labels above the plot, never over the
//! data.

use eframe::egui::{self, Color32, Ui};
use egui_plot::{GridInput, GridMark, Line, LineStyle, Plot, PlotPoints};

/// log10 of each point's coordinates where asked; points that cannot be shown (≤ 0 on a log
/// axis, or not finite) are dropped.
pub fn log_points(points: &[[f64; 2]], log_x: bool, log_y: bool) -> Vec<[f64; 2]> {
    points
        .iter()
        .filter(|p| (!log_x || p[0] > 0.0) && (!log_y || p[1] > 0.0))
        .map(|p| {
            [
                if log_x { p[0].log10() } else { p[0] },
                if log_y { p[1].log10() } else { p[1] },
            ]
        })
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect()
}

/// Step size of the decade marks (the major lines), in log10 units.
const DECADE: f64 = 1.0;

/// The mantissas that get a mark on a log axis spanning `decades`.
fn mantissas(decades: f64) -> &'static [f64] {
    if decades <= 1.2 {
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    } else if decades <= 5.0 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    }
}

/// Grid marks of a log10 axis over `bounds` (in log10 units): 1, 2, 5 × 10^k, all nine
/// mantissas under about a decade, and evenly spaced values when even those leave fewer than
/// two marks (an axis that spans a few percent).
pub fn log_marks(bounds: (f64, f64)) -> Vec<GridMark> {
    let (lo, hi) = bounds;
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return Vec::new();
    }
    let decades = hi - lo;
    let mut marks = Vec::new();
    // At most 200 decades: egui_plot's bounds are finite, the loop stays short.
    let first = lo.floor().max(hi - 200.0) as i64;
    let ms = mantissas(decades);
    // egui_plot labels and draws a mark by its step size (the distance to the next one), so the
    // minor marks say how far apart they really are.
    let minor = 1.0 / ms.len() as f64;
    for k in first..=hi.ceil() as i64 {
        for &m in ms {
            let value = k as f64 + m.log10();
            if (lo..=hi).contains(&value) {
                // 2 and 5 are labelled: their spacing is that of the 1-2-5 marks.
                let step_size = match m {
                    1.0 => DECADE,
                    2.0 | 5.0 => minor.max(0.3),
                    _ => minor,
                };
                marks.push(GridMark { value, step_size });
            }
        }
    }
    if marks.len() >= 2 {
        return marks;
    }
    // Evenly spaced values: a step of 1, 2 or 5 × 10^k giving 3 to 10 marks.
    let (a, b) = (10f64.powf(lo), 10f64.powf(hi));
    let raw = (b - a) / 4.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let mut v = (a / step).ceil() * step;
    while v <= b && marks.len() < 12 {
        if v > 0.0 {
            marks.push(GridMark {
                value: v.log10(),
                step_size: (v + step).log10() - v.log10(),
            });
        }
        v += step;
    }
    marks
}

/// Tick label of a log10 axis value: every mark that [`log_marks`] made is labelled, except
/// the minor 3, 4, 6, 7, 8, 9 when the axis spans more than 0.8 of a decade (they would crowd).
pub fn log_tick(mark: GridMark, range: &std::ops::RangeInclusive<f64>) -> String {
    let decades = range.end() - range.start();
    let v = 10f64.powf(mark.value);
    let mantissa = v / 10f64.powf(mark.value.floor());
    let near = |m: f64| (mantissa - m).abs() < 1e-6 * m;
    let main = near(1.0) || near(2.0) || near(5.0) || near(10.0);
    if !main && decades > 0.8 {
        return String::new();
    }
    format_value(v)
}

/// A value in few characters: 0.02, 150, 3e-5.
fn format_value(v: f64) -> String {
    if (1e-3..1e4).contains(&v) {
        let digits = (3 - v.log10().floor() as i32).clamp(0, 6) as usize;
        let text = format!("{v:.digits$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            text
        }
    } else {
        format!("{v:.1e}").replace(".0e", "e")
    }
}

/// A plot with optional log axes (labelled 1, 2, 5 × 10^k ticks) and the given height; no
/// legend inside: draw one above with [`legend`].
pub fn plot<'a>(id: &'a str, height: f32, log_x: bool, log_y: bool) -> Plot<'a> {
    let mut p = Plot::new(id).height(height).allow_scroll(false);
    if log_x {
        p = p
            .x_grid_spacer(|input: GridInput| log_marks(input.bounds))
            .x_axis_formatter(log_tick);
    }
    if log_y {
        p = p
            .y_grid_spacer(|input: GridInput| log_marks(input.bounds))
            .y_axis_formatter(log_tick);
    }
    p
}

/// One legend entry: name, colour, dashed or solid.
pub struct Entry {
    /// The line's name.
    pub name: String,
    /// Its colour.
    pub colour: Color32,
    /// Dashed rather than solid.
    pub dashed: bool,
}

impl Entry {
    /// A solid line's entry.
    pub fn solid(name: impl Into<String>, colour: Color32) -> Self {
        Entry {
            name: name.into(),
            colour,
            dashed: false,
        }
    }

    /// A dashed line's entry.
    pub fn dashed(name: impl Into<String>, colour: Color32) -> Self {
        Entry {
            name: name.into(),
            colour,
            dashed: true,
        }
    }

    /// The plot line of these points in this entry's colour and style.
    pub fn line(&self, points: Vec<[f64; 2]>) -> Line<'static> {
        let l = line(self.name.clone(), points).color(self.colour);
        if self.dashed {
            l.style(LineStyle::dashed_dense())
        } else {
            l
        }
    }
}

/// The legend as a row of coloured labels above a plot, so that it never hides data.
pub fn legend<'e>(ui: &mut Ui, entries: impl IntoIterator<Item = &'e Entry>) {
    let font = egui::TextStyle::Body.resolve(ui.style());
    let text = ui.visuals().text_color();
    ui.horizontal_wrapped(|ui| {
        for e in entries {
            let mark = if e.dashed { "- -" } else { "——" };
            // One label per entry, its mark and name one line: the row wraps between entries,
            // never inside one (a nested row would run past the edge instead of wrapping).
            let mut job = egui::text::LayoutJob::default();
            let format = |color| egui::TextFormat {
                font_id: font.clone(),
                color,
                ..Default::default()
            };
            job.append(mark, 0.0, format(e.colour));
            job.append(&e.name, 6.0, format(text));
            ui.add(egui::Label::new(job).extend());
            ui.add_space(6.0);
        }
    });
}

/// The colour of dimension `k` in every plot (the first three match the mask's colour view).
pub fn dim_colour(k: usize) -> Color32 {
    const COLOURS: [Color32; 8] = [
        Color32::from_rgb(235, 90, 80),
        Color32::from_rgb(110, 200, 90),
        Color32::from_rgb(90, 150, 240),
        Color32::from_rgb(230, 190, 60),
        Color32::from_rgb(200, 110, 220),
        Color32::from_rgb(80, 200, 200),
        Color32::from_rgb(240, 140, 60),
        Color32::from_rgb(180, 180, 180),
    ];
    COLOURS[k % COLOURS.len()]
}

/// A named line from points already transformed with [`log_points`].
pub fn line(name: impl Into<String>, points: Vec<[f64; 2]>) -> Line<'static> {
    Line::new(name.into(), PlotPoints::new(points))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_points_drop_unshowable_values() {
        let pts = [
            [1.0, 10.0],
            [0.0, 1.0],
            [10.0, -1.0],
            [100.0, f64::NAN],
            [1000.0, 0.01],
        ];
        let out = log_points(&pts, true, true);
        assert_eq!(out, vec![[0.0, 1.0], [3.0, -2.0]]);
        let lin = log_points(&pts, false, false);
        assert_eq!(lin.len(), 4); // only the NaN goes
    }

    fn labelled(bounds: (f64, f64)) -> Vec<String> {
        let range = bounds.0..=bounds.1;
        log_marks(bounds)
            .into_iter()
            .map(|m| log_tick(m, &range))
            .filter(|t| !t.is_empty())
            .collect()
    }

    #[test]
    fn log_axes_label_several_ticks_at_every_span() {
        // Five decades: the decades and 2, 5 between them.
        let wide = labelled((-3.0, 2.0));
        assert!(wide.contains(&"0.001".to_owned()), "{wide:?}");
        assert!(wide.contains(&"0.02".to_owned()), "{wide:?}");
        assert!(wide.contains(&"50".to_owned()), "{wide:?}");
        // Under a decade (low-frequency power 0.012 to 0.045): 0.02 and 0.03 at least.
        let narrow = labelled((0.012f64.log10(), 0.045f64.log10()));
        assert!(narrow.len() >= 3, "{narrow:?}");
        assert!(narrow.contains(&"0.02".to_owned()), "{narrow:?}");
        // A few percent (0.0102 to 0.0108): evenly spaced values, not a single tick.
        let tiny = labelled((0.0102f64.log10(), 0.0108f64.log10()));
        assert!(tiny.len() >= 3, "{tiny:?}");
        // Many decades: decades only, each labelled.
        assert_eq!(labelled((-9.0, 3.0)).len(), 13);
        assert!(log_marks((1.0, 1.0)).is_empty());
    }

    #[test]
    fn values_read_well() {
        assert_eq!(format_value(0.02), "0.02");
        assert_eq!(format_value(150.0), "150");
        assert_eq!(format_value(3e-5), "3e-5");
        assert_eq!(format_value(0.0125), "0.0125");
    }
}
