//! The measurement mode (`BLUENOISE_MEASURE_SECONDS=N`, for BENCHMARKS.md "Explorer"):
//! the explorer opens with the default settings (the preview on), the window closes when the
//! run converges (or after N seconds), then the library's `generate` runs the same description
//! in the same process with nothing else running, and both times are printed with their ratio.
//!
//! It wraps the explorer rather than living in it, so the explorer holds no measurement state.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use eframe::egui;

use super::anneal_worker::RunState;
use super::explorer::Explorer;
use super::stats::summary;
use crate::mask::{generate_with_progress, GenerateSpec};

/// What the window saw.
#[derive(Clone, Debug, Default)]
pub struct Seen {
    /// The run measured.
    pub spec: Option<GenerateSpec>,
    /// Wall seconds from the window's start to the converged snapshot; `None` if it did not
    /// converge in time.
    pub converged_after: Option<f64>,
    /// The annealer's own seconds (paused time excluded).
    pub anneal_seconds: f64,
    /// Seconds between frames.
    pub frame_intervals: Vec<f64>,
}

/// The explorer, watched until its run converges.
pub struct Measured {
    app: Explorer,
    started: Instant,
    limit_seconds: f64,
    last_frame: Option<Instant>,
    seen: Arc<Mutex<Seen>>,
}

impl Measured {
    /// Wraps `app` (just created: its run has begun); what it sees goes to `seen`.
    pub fn new(app: Explorer, limit_seconds: f64, seen: Arc<Mutex<Seen>>) -> Self {
        Measured {
            app,
            started: Instant::now(),
            limit_seconds,
            last_frame: None,
            seen,
        }
    }
}

impl eframe::App for Measured {
    fn logic(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
        self.app.logic(ctx, frame);
        let now = Instant::now();
        let Ok(mut seen) = self.seen.lock() else {
            return;
        };
        if let Some(last) = self.last_frame.replace(now) {
            seen.frame_intervals.push((now - last).as_secs_f64());
        }
        seen.spec = self.app.current_spec().copied();
        let status = self.app.status();
        let converged = status.is_some_and(|s| s.state == RunState::Converged);
        if let Some(s) = status {
            seen.anneal_seconds = s.anneal_seconds;
        }
        if converged && seen.converged_after.is_none() {
            seen.converged_after = Some(self.started.elapsed().as_secs_f64());
        }
        if converged || self.started.elapsed().as_secs_f64() >= self.limit_seconds {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        } else {
            // Without input the window repaints when a worker asks (at most 10 times a
            // second); the timeout is noticed within a second.
            ctx.request_repaint_after(std::time::Duration::from_secs(1));
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.app.ui(ui, frame);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.app.save(storage);
    }
}

/// After the window closed: runs the library's generate on the same description and returns
/// the report (both times and their ratio).
pub fn report(seen: &Seen, limit_seconds: f64) -> anyhow::Result<String> {
    let spec = seen
        .spec
        .ok_or_else(|| anyhow::anyhow!("the explorer started no run"))?;
    let cli = generate_with_progress(&spec, |_| {})?;
    let frames = summary(&seen.frame_intervals).map_or("no frames".to_owned(), |(m, p, x)| {
        format!(
            "{} frames, interval mean {:.0} ms, p95 {:.0} ms, max {:.0} ms",
            seen.frame_intervals.len() + 1,
            m * 1e3,
            p * 1e3,
            x * 1e3
        )
    });
    let explorer = match seen.converged_after {
        Some(t) => format!(
            "{t:.3} s (the annealer's own {:.3} s of it)",
            seen.anneal_seconds
        ),
        None => format!("did not converge in {limit_seconds} s"),
    };
    let ratio = seen
        .converged_after
        .map_or("-".to_owned(), |t| format!("{:.2}", t / cli.seconds));
    Ok(format!(
        "run: {}x{} d = {}, seed {}, {} threads, {} swap attempts per pixel\n\
         explorer (preview on), start to converged: {explorer}\n\
         library generate, same description: {:.3} s\n\
         ratio explorer / generate: {ratio}\n\
         window: {frames}",
        spec.width,
        spec.height,
        spec.dim,
        spec.seed,
        spec.threads,
        spec.schedule.swaps_per_pixel(),
        cli.seconds,
    ))
}
