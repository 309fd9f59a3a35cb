//! The explorer's panels. Each is a small type that borrows, for one frame, the state it
//! reads (`&`) and writes (`&mut`), and draws itself with `ui(&mut self, ui)`:
//!
//! | panel | reads | writes |
//! |---|---|---|
//! | [`bars::TopBar`] | the run's snapshot | (actions: start, pause, resume, restart) |
//! | [`bars::StatusBar`] | notices, analysis and frame times | the errors (dismissed) |
//! | [`controls::SidePanel`] | the run's d | run, export and import settings |
//! | [`mask_view::SourceSelector`] | the imported mask's name | which mask the views show |
//! | [`mask_view::MaskPanel`] | the shown mask's views | view settings, the mask's textures |
//! | [`spectrum_view::SpectrumPanel`] | the shown mask's analysis | – |
//! | [`convergence_view::ConvergencePanel`] | the run's snapshot and histories | – |
//! | [`preview_view::PreviewPanel`] | preview images and errors, keys | preview settings |
//! | [`frames_view::FramesPanel`] | the frames' images and figures | preview settings |
//! | [`samplers_view::SamplersPanel`] | keys, preview images and errors | preview settings |
//!
//! What a panel asks the explorer to do (restart, hand a mask to the preview, export...) it
//! pushes as an [`Action`]; the explorer carries the actions out once the panel is drawn.
//! Why borrowed views rather than panels owned by the explorer: what a panel shows belongs
//! to the state groups, which the workers' polls change every frame, so an owned copy would
//! have to be kept in step. Borrowing disjoint fields for one frame keeps the borrows simple
//! (the explorer builds each panel from its fields, `Explorer::*_panel` in `ui.rs`), and the
//! actions, which need the whole explorer, run after those borrows end.

use std::path::PathBuf;

use super::dialog::DialogKind;

pub mod bars;
pub mod controls;
pub mod convergence_view;
pub mod frames_view;
pub mod mask_view;
pub mod pixels;
pub mod plots;
pub mod preview_view;
pub mod samplers_view;
pub mod spectrum_view;

/// Something a panel asks the explorer to do (an `Explorer` method of the same name).
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Start a new run (Start / Restart).
    Restart,
    /// Pause the annealer.
    Pause,
    /// Resume the annealer.
    Resume,
    /// A run setting or the scene changed: restart, or hand new σ's to the annealer.
    ApplySettings,
    /// The scene or resolution changed: start the preview again.
    ConfigurePreview,
    /// Hand the selected mask to the preview.
    RefreshPreviewMask,
    /// Start or stop adding preview passes.
    SetPreviewRendering(bool),
    /// Stop the preview at this spp (`None`: run on).
    SetPreviewStop(Option<u32>),
    /// Pause the passes and add one.
    StepPreview,
    /// The spp the keys and Heitz's table are made for.
    SetTargetSpp(u32),
    /// Pause the frames and render one more of both sides.
    StepFrames,
    /// Start both frame sequences again at frame 0.
    RestartFrames,
    /// Start the key optimiser.
    OptimiseKeys,
    /// Export the selected mask next to this path.
    Export(PathBuf),
    /// Import the mask at this path.
    Import(PathBuf),
    /// Open a file dialog.
    OpenDialog(DialogKind),
}
