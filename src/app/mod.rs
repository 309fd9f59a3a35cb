//! The egui explorer: the only place with threads and egui.
//!
//! Named worker threads do the work, each a `Worker` (joined when dropped) driving
//! the synchronous core step by step: `annealer` (the library's run description, stepped),
//! `volume-annealer` (a volume's run, Frames T > 1),
//! `analysis` (spectra and layers), `preview` (the progressive renderer) with its `reference`
//! (the converged image for the error plot), `frames` (the preview's Frames mode: two frame
//! sequences in lock-step), and `file-dialog` while a dialog is open. The UI
//! talks to them over bounded channels, never blocks, and repaints when one of them sends
//! something (while the annealer runs 2.5 times a second, once a second on a software
//! renderer, so that the drawing yields to it; at once when a run ends).

use eframe::egui;

mod analysis_worker;
mod anneal_state;
mod anneal_worker;
mod dialog;
mod explorer;
mod files;
mod frames_mode;
mod frames_settings;
mod frames_state;
mod frames_worker;
mod images;
mod key_state;
mod key_worker;
mod measure;
mod messages;
mod panels;
mod preview_state;
mod preview_worker;
mod settings;
mod stats;
mod ui;
#[cfg(test)]
mod ui_tests;
mod views;
mod volume_settings;
mod volume_worker;
mod worker;

pub use anneal_worker::{AnnealSnapshot, RunState};
pub use dialog::{DialogKind, NO_DIALOG};
pub use explorer::Explorer;
pub use frames_worker::FrameFigures;
pub use key_state::KeyRun;
pub use preview_worker::ErrorSample;
pub use settings::{
    Channel, FrameChoice, FrameFilter, FramesSettings, ImageZoom, MaskSource, MethodChoice,
    PreviewMode, ProposalChoice, ScheduleChoice, Settings, Tab, VolumeEnergyChoice, VolumeRunSpec,
    TARGET_SPP,
};
pub use views::Series;

/// The window icon: a 64×64 d = 3 blue-noise mask made by the project's generator
/// (assets/README.md), shown as colour.
fn window_icon() -> Result<egui::IconData, image::ImageError> {
    eframe::icon_data::from_png_bytes(include_bytes!("../../assets/icon.png"))
}

/// Opens the explorer window (blocks until it is closed).
///
/// Environment: `BLUENOISE_MEASURE_SECONDS=N` opens it with the default settings (none are
/// read or saved), times the first run and a Restart in the open window, closes it when the
/// second converges (or after N seconds), then times the library's `generate` on the same
/// description and prints the times and their ratios (`app::measure`, BENCHMARKS.md,
/// "Explorer"); `BLUENOISE_MEASURE_WINDOW=WxH` (points, e.g. `800x560`) opens that
/// measurement's window at another size than the default 1400×900.
pub fn run() -> anyhow::Result<()> {
    // The global pool (the preview's passes when not yielding, the reference, the key
    // optimiser) with named threads, so that profilers and the measurement tell them apart
    // (unnamed, they take the name of the thread that first used the pool). Fails only if the
    // pool already exists, which then keeps its names.
    let _ = rayon::ThreadPoolBuilder::new()
        .thread_name(|i| format!("rayon-{i}"))
        .build_global();
    let measure_seconds = env_var("BLUENOISE_MEASURE_SECONDS", measure::parse_seconds)?;
    let measure_window = match measure_seconds {
        Some(_) => env_var("BLUENOISE_MEASURE_WINDOW", measure::parse_window_size)?,
        None => None,
    };
    let mut viewport = egui::ViewportBuilder::default()
        .with_title("bluenoise explorer")
        .with_inner_size(measure_window.unwrap_or(measure::DEFAULT_WINDOW))
        .with_min_inner_size(measure::SMALLEST_WINDOW);
    // The shipped icon decodes (tested below); without it the window keeps the default icon.
    if let Ok(icon) = window_icon() {
        viewport = viewport.with_icon(icon);
    }
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport,
        // A measurement opens the window at its default size, not the last one used.
        persist_window: measure_seconds.is_none(),
        ..Default::default()
    };
    let seen = std::sync::Arc::new(std::sync::Mutex::new(measure::Seen::default()));
    let seen_by_app = seen.clone();
    let result = eframe::run_native(
        "bluenoise",
        options,
        Box::new(move |cc| -> Result<Box<dyn eframe::App>, _> {
            Ok(match measure_seconds {
                Some(limit) => {
                    let mut app = Explorer::with_settings(&cc.egui_ctx, Settings::default());
                    app.adapt_to_renderer(cc);
                    Box::new(measure::Measured::new(app, limit, seen_by_app))
                }
                None => Box::new(Explorer::new(cc)),
            })
        }),
    );
    result.map_err(|e| {
        anyhow::anyhow!(
            "could not open the explorer window: {e}. It needs a display (X11 or Wayland) \
             and a GPU or software Vulkan/GL driver; the subcommands (`bluenoise --help`) work without one"
        )
    })?;
    if let Some(limit) = measure_seconds {
        let seen = seen
            .lock()
            .map(|s| s.clone())
            .map_err(|_| anyhow::anyhow!("the measurement was lost"))?;
        println!("{}", measure::report(&seen, limit)?);
    }
    Ok(())
}

/// An environment variable read with `parse`: `None` if it is unset, an error that names it
/// and says what it should be if it does not parse.
fn env_var<T>(name: &str, parse: impl Fn(&str) -> Result<T, String>) -> anyhow::Result<Option<T>> {
    match std::env::var(name) {
        Ok(text) => parse(text.trim())
            .map(Some)
            .map_err(|why| anyhow::anyhow!("{name}={text:?}: {why}")),
        Err(std::env::VarError::NotPresent) => Ok(None),
        Err(std::env::VarError::NotUnicode(_)) => {
            anyhow::bail!("{name} is not valid UTF-8")
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_window_icon_decodes_to_64_by_64() {
        let icon = super::window_icon().expect("assets/icon.png decodes");
        assert_eq!((icon.width, icon.height), (64, 64));
        assert_eq!(icon.rgba.len(), 64 * 64 * 4);
    }
}
