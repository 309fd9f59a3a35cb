//! Frame-time bookkeeping: how long the UI's own work takes each frame and how far apart
//! frames are, over a sliding window (shown in the status bar), and the summary the
//! measurement mode prints (`BLUENOISE_MEASURE_SECONDS`, see `app::measure`).

use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Frames kept in the window.
const WINDOW: usize = 240;

/// Frame statistics over the last [`WINDOW`] frames, plus totals since the start.
#[derive(Debug)]
pub struct FrameStats {
    work: VecDeque<f64>,
    intervals: VecDeque<f64>,
    last_start: Option<Instant>,
    current: Option<Instant>,
}

impl Default for FrameStats {
    fn default() -> Self {
        FrameStats {
            work: VecDeque::with_capacity(WINDOW),
            intervals: VecDeque::with_capacity(WINDOW),
            last_start: None,
            current: None,
        }
    }
}

fn push(q: &mut VecDeque<f64>, v: f64) {
    if q.len() == WINDOW {
        q.pop_front();
    }
    q.push_back(v);
}

/// Mean, 95th percentile and maximum of some durations (seconds).
pub fn summary(values: &[f64]) -> Option<(f64, f64, f64)> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let p95 = v[((v.len() - 1) as f64 * 0.95).round() as usize];
    Some((mean, p95, v[v.len() - 1]))
}

impl FrameStats {
    /// Marks the start of a frame's work.
    pub fn begin(&mut self) {
        let now = Instant::now();
        if let Some(prev) = self.last_start {
            let dt = (now - prev).as_secs_f64();
            push(&mut self.intervals, dt);
        }
        self.last_start = Some(now);
        self.current = Some(now);
    }

    /// Marks the end of a frame's work.
    pub fn end(&mut self) {
        if let Some(start) = self.current.take() {
            let dt = start.elapsed().as_secs_f64();
            push(&mut self.work, dt);
        }
    }

    /// Mean UI work per frame over the window.
    pub fn mean_work(&self) -> Duration {
        let n = self.work.len().max(1) as f64;
        Duration::from_secs_f64(self.work.iter().sum::<f64>() / n)
    }

    /// Longest UI work in the window.
    pub fn max_work(&self) -> Duration {
        Duration::from_secs_f64(self.work.iter().copied().fold(0.0, f64::max))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_known_values() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let (mean, p95, max) = summary(&v).unwrap();
        assert_eq!(mean, 50.5);
        assert_eq!(p95, 95.0);
        assert_eq!(max, 100.0);
        assert!(summary(&[]).is_none());
    }
}
