//! Plot helpers: egui_plot has linear axes only, so log axes plot log10 of the values and
//! label the ticks with the values themselves.

use egui_plot::{GridMark, Legend, Line, Plot, PlotPoints};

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

/// Tick label of a log10 axis value.
pub fn log_tick(mark: GridMark) -> String {
    let v = 10f64.powf(mark.value);
    if mark.value.fract().abs() > 1e-9 && mark.step_size < 1.0 - 1e-9 {
        return String::new(); // only label decades when zoomed out to several of them
    }
    if (1e-3..1e4).contains(&v) {
        format!("{}", (v * 1e4).round() / 1e4)
    } else {
        format!("{v:.0e}")
    }
}

/// A plot with optional log axes, a legend and the given height.
pub fn plot<'a>(id: &'a str, height: f32, log_x: bool, log_y: bool) -> Plot<'a> {
    let mut p = Plot::new(id)
        .height(height)
        .legend(Legend::default())
        .allow_scroll(false);
    if log_x {
        p = p.x_axis_formatter(|m, _| log_tick(m));
    }
    if log_y {
        p = p.y_axis_formatter(|m, _| log_tick(m));
    }
    p
}

/// The colour of dimension `k` in every plot (the first three match the mask's colour view).
pub fn dim_colour(k: usize) -> eframe::egui::Color32 {
    use eframe::egui::Color32;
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
}
