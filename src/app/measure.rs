//! The measurement mode (`BLUENOISE_MEASURE_SECONDS=N`, for BENCHMARKS.md "Explorer"):
//! the explorer opens with the default settings (the preview on) and times two runs of the
//! default description: the first, from the window's start, and a Restart in the open window
//! half a second after the first converged (the preview then accumulates the new mask). The
//! window closes when the second converges (or after N seconds); then the library's
//! `generate` runs the same description in the same process with nothing else running, and
//! the times are printed with their ratios to it.
//!
//! It wraps the explorer rather than living in it, so the explorer holds no measurement state.
//! Besides the times it prints the frames drawn while each run went on, what asked for them
//! (egui's repaint causes) and, on Linux, the CPU time each thread of the process took.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use eframe::egui;

use super::anneal_worker::RunState;
use super::explorer::Explorer;
use super::stats::summary;
use crate::mask::{generate_with_progress, GenerateSpec};

/// Seconds between the first run's end and the Restart.
const SETTLE_SECONDS: f64 = 0.5;

/// What the window saw of one run.
#[derive(Clone, Debug, Default)]
pub struct RunSeen {
    /// Wall seconds from the run's start to its converged snapshot in a frame; `None` if it
    /// did not converge in time.
    pub converged_after: Option<f64>,
    /// The annealer's own seconds (paused time excluded).
    pub anneal_seconds: f64,
    /// Frames drawn while it ran: for the restart the one it began in (whose painting
    /// overlaps the run's start, as a click's would), then every frame up to the one that
    /// saw it converged.
    pub frames: usize,
    /// What asked for those frames ("file:line reason"), with counts.
    pub repaint_causes: BTreeMap<String, usize>,
    /// CPU nanoseconds per thread name while it ran (Linux; empty elsewhere), largest first.
    pub thread_cpu: Vec<(String, u64)>,
}

/// What the window saw.
#[derive(Clone, Debug, Default)]
pub struct Seen {
    /// The run measured.
    pub spec: Option<GenerateSpec>,
    /// The first run, timed from the window's start.
    pub first: RunSeen,
    /// The Restart in the open window, timed from the restart.
    pub restart: RunSeen,
    /// Seconds between frames, over the whole measurement.
    pub frame_intervals: Vec<f64>,
    /// Passes that egui ran again in the same frame (a discarded layout pass).
    pub extra_passes: usize,
}

/// Where the measurement is.
enum Phase {
    /// The first run goes on.
    First,
    /// The first run converged; the restart comes at this instant.
    Settling(Instant),
    /// The restart goes on.
    Restarted,
    /// The restart converged; the window closes.
    Done,
}

/// The explorer, watched while it makes two runs.
pub struct Measured {
    app: Explorer,
    /// When the window (and the first run) started.
    opened: Instant,
    /// When the run being timed started.
    started: Instant,
    phase: Phase,
    limit_seconds: f64,
    last_frame: Option<Instant>,
    seen: Arc<Mutex<Seen>>,
    /// Each thread's CPU time when the run being timed started.
    cpu_at_start: Vec<ThreadCpu>,
}

impl Measured {
    /// Wraps `app` (just created: its run has begun); what it sees goes to `seen`.
    pub fn new(app: Explorer, limit_seconds: f64, seen: Arc<Mutex<Seen>>) -> Self {
        let now = Instant::now();
        Measured {
            app,
            opened: now,
            started: now,
            phase: Phase::First,
            limit_seconds,
            last_frame: None,
            seen,
            cpu_at_start: thread_cpu(),
        }
    }
}

impl eframe::App for Measured {
    fn logic(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
        self.app.logic(ctx, frame);
        let now = Instant::now();
        let Ok(mut guard) = self.seen.lock() else {
            return;
        };
        let seen = &mut *guard;
        let new_frame = ctx.current_pass_index() == 0;
        if !new_frame {
            seen.extra_passes += 1;
        } else if let Some(last) = self.last_frame.replace(now) {
            seen.frame_intervals.push((now - last).as_secs_f64());
        }
        seen.spec = self.app.current_spec().copied();
        let converged = self
            .app
            .status()
            .is_some_and(|s| s.state == RunState::Converged);
        let anneal_seconds = self.app.status().map(|s| s.anneal_seconds);
        let run = match self.phase {
            Phase::First => Some(&mut seen.first),
            Phase::Restarted => Some(&mut seen.restart),
            Phase::Settling(_) | Phase::Done => None,
        };
        if let Some(run) = run {
            if new_frame {
                run.frames += 1;
                for cause in ctx.repaint_causes() {
                    let key = format!("{}:{} {}", cause.file, cause.line, cause.reason);
                    *run.repaint_causes.entry(key).or_default() += 1;
                }
            }
            if let Some(seconds) = anneal_seconds {
                run.anneal_seconds = seconds;
            }
            if converged {
                run.converged_after = Some(self.started.elapsed().as_secs_f64());
                run.thread_cpu = cpu_since(&self.cpu_at_start, &thread_cpu());
                self.phase = match self.phase {
                    Phase::First => Phase::Settling(now + Duration::from_secs_f64(SETTLE_SECONDS)),
                    _ => Phase::Done,
                };
            }
        }
        if let Phase::Settling(at) = self.phase {
            if now >= at {
                // In a frame, as a click on Restart would: that frame is then painted while
                // the run starts.
                self.phase = Phase::Restarted;
                self.cpu_at_start = thread_cpu();
                self.started = Instant::now();
                self.app.restart();
                seen.restart.frames += 1;
            } else {
                ctx.request_repaint_after(at - now);
            }
        }
        if matches!(self.phase, Phase::Done)
            || self.opened.elapsed().as_secs_f64() >= self.limit_seconds
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        } else {
            // Without input the window repaints when a worker asks; the timeout is noticed
            // within a second.
            ctx.request_repaint_after(Duration::from_secs(1));
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.app.ui(ui, frame);
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        self.app.clear_color(visuals)
    }

    /// A measurement saves nothing: the settings stored are the user's, not its defaults.
    fn save(&mut self, _storage: &mut dyn eframe::Storage) {}
}

/// One run's lines of the report.
fn run_report(name: &str, run: &RunSeen, generate_seconds: f64, limit_seconds: f64) -> String {
    let time = match run.converged_after {
        Some(t) => format!(
            "{t:.3} s (the annealer's own {:.3} s), ratio to generate {:.2}",
            run.anneal_seconds,
            t / generate_seconds
        ),
        None => format!("did not converge in {limit_seconds} s"),
    };
    let causes: Vec<String> = run
        .repaint_causes
        .iter()
        .map(|(cause, n)| format!("    {n} × {cause}"))
        .collect();
    let total_ns: u64 = run.thread_cpu.iter().map(|(_, ns)| ns).sum();
    let bound = match (run.converged_after, total_ns) {
        (Some(t), 1..) => {
            let cores = cores();
            let bound = total_ns as f64 * 1e-9 / cores;
            format!(
                "\n  the process's CPU while it ran / {cores} cores: {bound:.3} s (no schedule of \
                 the same work could end sooner); the run took {:.2}× that",
                t / bound
            )
        }
        _ => String::new(),
    };
    let cpu: Vec<String> = run
        .thread_cpu
        .iter()
        .filter(|(_, ns)| *ns >= 500_000)
        .map(|(name, ns)| format!("{name} {:.0}", *ns as f64 * 1e-6))
        .collect();
    format!(
        "{name}: {time}\n  {} frames; what asked for them:\n{}\n  CPU ms per thread: {}{bound}",
        run.frames,
        causes.join("\n"),
        if cpu.is_empty() {
            "not measured".to_owned()
        } else {
            cpu.join(", ")
        },
    )
}

/// After the window closed: runs the library's generate on the same description and returns
/// the report (the times and their ratios to it).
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
    Ok(format!(
        "run: {}x{} d = {}, seed {}, {} threads, {} swap attempts per pixel (preview on)\n\
         library generate, same description: {:.3} s\n\
         {}\n{}\n\
         window: {frames}, {} passes run again",
        spec.width,
        spec.height,
        spec.dim,
        spec.seed,
        spec.threads,
        spec.schedule.swaps_per_pixel(),
        cli.seconds,
        run_report(
            "first run, from the window's start",
            &seen.first,
            cli.seconds,
            limit_seconds
        ),
        run_report(
            "restart in the open window",
            &seen.restart,
            cli.seconds,
            limit_seconds
        ),
        seen.extra_passes,
    ))
}

/// The cores this process may run on.
fn cores() -> f64 {
    std::thread::available_parallelism().map_or(1.0, |n| n.get() as f64)
}

/// `BLUENOISE_MEASURE_SECONDS`: the longest the measurement may keep the window open.
pub fn parse_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 && s <= 86_400.0 => Ok(s),
        _ => Err("should be a number of seconds above 0 and at most 86400, e.g. 60".into()),
    }
}

/// The explorer window's inner size when it opens, in points.
pub const DEFAULT_WINDOW: [f32; 2] = [1400.0, 900.0];
/// The smallest inner size the explorer window can be given, in points.
pub const SMALLEST_WINDOW: [f32; 2] = [800.0, 560.0];
/// The largest width or height `BLUENOISE_MEASURE_WINDOW` accepts, in points.
const LARGEST_WINDOW_SIDE: f32 = 16384.0;

/// `BLUENOISE_MEASURE_WINDOW`: the window's inner size in points, `WIDTHxHEIGHT`, each from
/// [`SMALLEST_WINDOW`]'s to 16384.
pub fn parse_window_size(text: &str) -> Result<[f32; 2], String> {
    let [least_w, least_h] = SMALLEST_WINDOW;
    let why = || {
        format!(
            "should be WIDTHxHEIGHT in points, each {least_w}..={LARGEST_WINDOW_SIDE} wide and \
             {least_h}..={LARGEST_WINDOW_SIDE} high, e.g. {least_w}x{least_h}"
        )
    };
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(why)?;
    let w: u32 = w.trim().parse().map_err(|_| why())?;
    let h: u32 = h.trim().parse().map_err(|_| why())?;
    let size = [w as f32, h as f32];
    if !(least_w..=LARGEST_WINDOW_SIDE).contains(&size[0])
        || !(least_h..=LARGEST_WINDOW_SIDE).contains(&size[1])
    {
        return Err(why());
    }
    Ok(size)
}

/// One thread's CPU time: id, name, nanoseconds.
type ThreadCpu = (u32, String, u64);

/// The CPU time of every thread of this process so far (Linux: /proc/self/task/*/schedstat).
#[cfg(target_os = "linux")]
fn thread_cpu() -> Vec<ThreadCpu> {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return Vec::new();
    };
    tasks
        .flatten()
        .filter_map(|task| {
            let id = task.file_name().to_str()?.parse().ok()?;
            let name = std::fs::read_to_string(task.path().join("comm")).ok()?;
            let stat = std::fs::read_to_string(task.path().join("schedstat")).ok()?;
            let ns = stat.split_whitespace().next()?.parse().ok()?;
            Some((id, name.trim().to_owned(), ns))
        })
        .collect()
}

/// Not measured elsewhere.
#[cfg(not(target_os = "linux"))]
fn thread_cpu() -> Vec<ThreadCpu> {
    Vec::new()
}

/// CPU time per thread name between two readings (threads started since count from 0),
/// largest first.
fn cpu_since(before: &[ThreadCpu], after: &[ThreadCpu]) -> Vec<(String, u64)> {
    let mut by_name = std::collections::BTreeMap::<String, u64>::new();
    for (id, name, ns) in after {
        let start = before
            .iter()
            .find(|(i, n, _)| i == id && n == name)
            .map_or(0, |b| b.2);
        *by_name.entry(name.clone()).or_default() += ns.saturating_sub(start);
    }
    let mut v: Vec<(String, u64)> = by_name.into_iter().collect();
    v.sort_by_key(|t| std::cmp::Reverse(t.1));
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_measurements_settings_parse_or_say_what_they_should_be() {
        assert_eq!(parse_window_size("800x560"), Ok([800.0, 560.0]));
        assert_eq!(parse_window_size("1920X1080"), Ok([1920.0, 1080.0]));
        for bad in [
            "",
            "800",
            "800x",
            "x560",
            "799x560",
            "800x559",
            "800x560x3",
            "-800x560",
            "axb",
        ] {
            let why = parse_window_size(bad).expect_err(bad);
            assert!(why.contains("WIDTHxHEIGHT"), "{bad}: {why}");
        }
        assert_eq!(parse_seconds("60"), Ok(60.0));
        assert_eq!(parse_seconds("0.5"), Ok(0.5));
        for bad in ["", "0", "-1", "NaN", "inf", "1e9", "sixty"] {
            assert!(parse_seconds(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_runs_report_gives_the_least_time_its_cpu_allows() {
        let run = RunSeen {
            converged_after: Some(1.5),
            thread_cpu: vec![
                ("annealer".into(), 1_500_000_000),
                ("ui".into(), 500_000_000),
            ],
            ..RunSeen::default()
        };
        let report = run_report("run", &run, 1.0, 60.0);
        let bound = 2.0 / cores();
        assert!(
            report.contains(&format!("{bound:.3} s (no schedule"))
                && report.contains(&format!("the run took {:.2}× that", 1.5 / bound)),
            "{report}"
        );
        let unmeasured = RunSeen {
            converged_after: Some(1.5),
            ..RunSeen::default()
        };
        let report = run_report("run", &unmeasured, 1.0, 60.0);
        assert!(
            !report.contains("no schedule"),
            "no CPU read, no bound: {report}"
        );
    }
}
