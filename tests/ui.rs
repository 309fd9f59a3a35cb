//! The explorer, driven by its accessible labels with egui_kittest (rendered with wgpu; on a
//! machine without a GPU that is Mesa's software Vulkan driver).
//!
//! Waiting on the workers: every wait is a bounded loop of frames, each followed by a short
//! blocking wait for a worker message; nothing depends on how fast the machine is except how
//! many of those iterations are used.

use std::time::Duration;

use bluenoise::app::{
    AnnealSnapshot, Explorer, FrameChoice, ImageZoom, MaskSource, PreviewMode, RunState,
    ScheduleChoice, Settings, Tab,
};
use bluenoise::sampling::SamplerKind;
use eframe::egui;
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;

/// Most frames any wait may take.
const MAX_FRAMES: usize = 4000;

/// Small, quick settings: a 32×32 mask and a 64×64 preview.
fn small_settings() -> Settings {
    let mut s = Settings::default();
    s.run.width = 32;
    s.run.height = 32;
    s.preview.resolution = 64;
    s.preview.max_spp = Some(8);
    s.preview.reference = false;
    s
}

fn app_harness(settings: Settings) -> Harness<'static, Explorer> {
    Harness::builder()
        .with_size([1280.0, 860.0])
        .build_eframe(move |cc| Explorer::with_settings(&cc.egui_ctx, settings))
}

/// Steps the harness until `done` holds, or fails after [`MAX_FRAMES`] frames.
fn drive<S>(
    h: &mut Harness<'_, S>,
    what: &str,
    app: impl Fn(&S) -> Option<&Explorer>,
    done: impl Fn(&Explorer) -> bool,
) {
    drive_for(MAX_FRAMES, h, what, app, done);
}

/// Steps the harness until `done` holds, or fails after `max_frames` frames.
fn drive_for<S>(
    max_frames: usize,
    h: &mut Harness<'_, S>,
    what: &str,
    app: impl Fn(&S) -> Option<&Explorer>,
    done: impl Fn(&Explorer) -> bool,
) {
    for _ in 0..max_frames {
        h.step();
        if let Some(a) = app(h.state()) {
            if done(a) {
                return;
            }
            a.wait_for_workers(Duration::from_millis(50));
        }
    }
    let errors = app(h.state()).map(|a| a.errors().to_vec());
    panic!("gave up waiting for {what} after {max_frames} frames; errors shown: {errors:?}");
}

fn this(a: &Explorer) -> Option<&Explorer> {
    Some(a)
}

#[test]
fn changing_sigma_i_reaches_the_running_annealer() {
    let mut h = app_harness(small_settings());
    drive(&mut h, "the first snapshot", this, |a| a.status().is_some());
    let before = h
        .state()
        .status()
        .map(|s| (s.swaps_tried, s.params.sigma_image))
        .unwrap();
    assert_eq!(before.1, 2.1);

    h.get_by_role_and_label(Role::Slider, "σ_i")
        .set_value_accesskit(3.5);
    drive(&mut h, "the annealer to use σ_i = 3.5", this, |a| {
        a.status().is_some_and(|s| s.params.sigma_image == 3.5)
    });
    let s = h.state().status().unwrap();
    // It continued from its mask (same run, more swaps), it did not restart.
    assert!(
        s.swaps_tried >= before.0,
        "{} < {}",
        s.swaps_tried,
        before.0
    );
    assert_eq!(h.state().settings.run.sigma_image, 3.5);
    h.step();
    h.get_by_label_contains("annealing with σ_i = 3.5");
}

#[test]
fn the_value_moves_slider_restarts_the_run_with_the_new_share() {
    let mut h = app_harness(small_settings());
    drive(&mut h, "the first snapshot", this, |a| a.status().is_some());
    let first = h.state().status().unwrap().generation;
    assert_eq!(h.state().settings.run.value_fraction, 0.7);
    h.get_by_role_and_label(Role::Slider, "Value moves")
        .set_value_accesskit(0.0);
    drive(&mut h, "a run with the new share", this, |a| {
        a.status().is_some_and(|s| s.generation > first)
    });
    assert_eq!(h.state().settings.run.value_fraction, 0.0);
}

/// Once the run has converged the top bar offers "New run" (not "Start"), and it begins one.
#[test]
fn after_convergence_the_top_bar_offers_a_new_run_by_that_name() {
    let mut settings = small_settings();
    settings.run.swaps_per_pixel = 8.0;
    let mut h = app_harness(settings);
    drive(&mut h, "the schedule to end", this, |a| {
        a.status().is_some_and(|s| s.state == RunState::Converged)
    });
    let first = h.state().status().unwrap().generation;
    assert!(h.query_by_role_and_label(Role::Button, "Start").is_none());
    h.get_by_role_and_label(Role::Button, "New run").click();
    drive(&mut h, "a new run", this, |a| {
        a.status().is_some_and(|s| s.generation > first)
    });
}

fn run_pixels(h: &Harness<'_, Explorer>) -> usize {
    let run = &h.state().settings.run;
    run.width * run.height
}

/// Clicks the method button `button`, checks the settings it set with `check`, waits for the
/// run it restarts to reach the end of its schedule and checks that run: every scheduled
/// attempt made, the energy lowered, the button no longer offered. Returns its last snapshot.
fn run_method_button(
    h: &mut Harness<'_, Explorer>,
    button: &str,
    check: impl Fn(&Settings),
) -> AnnealSnapshot {
    drive(h, "the first snapshot", this, |a| a.status().is_some());
    let first = h.state().status().unwrap().generation;
    h.get_by_label(button).click();
    h.step();
    check(&h.state().settings);
    let run = &h.state().settings.run;
    let attempts = (run.width * run.height) as u64 * run.swaps_per_pixel as u64;
    drive(h, "the new run to converge", this, |a| {
        a.status()
            .is_some_and(|s| s.generation > first && s.state == RunState::Converged)
    });
    let s = h.state().status().unwrap().clone();
    // Tiled on 2 threads (the CLI's default) a run ends with its last parallel phase: under
    // one attempt per pixel past the schedule's length.
    let pixels = (run_pixels(h)) as u64;
    assert!(
        (attempts..attempts + pixels).contains(&s.swaps_tried),
        "{} attempts for a schedule of {attempts}",
        s.swaps_tried
    );
    assert!(
        s.energy < s.start_energy,
        "{} vs {}",
        s.energy,
        s.start_energy
    );
    h.step();
    assert!(
        h.query_by_label(button).is_none(),
        "still offered once chosen"
    );
    s
}

#[test]
fn the_fastest_short_run_button_switches_a_d2_run_to_ordered_greedy_and_value_moves() {
    let mut h = app_harness(small_settings());
    run_method_button(&mut h, "Use the fastest short-run method", |s| {
        assert_eq!(s.run.init, bluenoise::mask::Init::Ordered);
        assert_eq!(s.run.schedule, ScheduleChoice::Greedy);
        assert_eq!(s.run.value_fraction, 0.7);
    });
}

#[test]
fn the_best_d1_method_button_switches_a_d1_run_to_ordered_and_greedy() {
    const BUTTON: &str = "Use the best d = 1 method";
    // The default scene consumes d = 2: no button.
    let mut h = app_harness(small_settings());
    drive(&mut h, "the first snapshot", this, |a| a.status().is_some());
    assert!(h.query_by_label(BUTTON).is_none(), "offered at d = 2");

    let mut settings = small_settings();
    settings.run.dim_from_scene = false;
    settings.run.dim = 1;
    let mut h = app_harness(settings);
    // The run restarts with it and ends at the schedule's 32 attempts per pixel.
    let s = run_method_button(&mut h, BUTTON, |s| {
        assert_eq!(s.run.init, bluenoise::mask::Init::Ordered);
        assert_eq!(s.run.schedule, ScheduleChoice::Greedy);
        assert_eq!(s.run.swaps_per_pixel, 32.0);
        assert_eq!(s.run.value_fraction, 0.0);
    });
    assert_eq!(s.mask.dim(), 1);
}

#[test]
fn the_preview_toggle_switches_between_blue_and_white() {
    let mut h = app_harness(small_settings());
    drive(
        &mut h,
        "a blue preview image",
        this,
        |a| matches!(a.preview_shown(), (SamplerKind::Blue, Some(spp)) if spp > 0),
    );
    h.get_by_label_contains("Blue offsets ·");

    h.get_by_label("White").click();
    drive(
        &mut h,
        "the white preview",
        this,
        |a| matches!(a.preview_shown(), (SamplerKind::White, Some(spp)) if spp > 0),
    );
    h.step();
    h.get_by_label_contains("White offsets ·");
    assert!(
        h.query_by_label_contains("Blue offsets ·").is_none(),
        "blue is still shown"
    );

    // Back to blue: its accumulation was kept, so an image is there at once.
    h.get_by_label("Blue").click();
    h.step();
    assert!(matches!(h.state().preview_shown(), (SamplerKind::Blue, Some(spp)) if spp > 0));
}

/// The spp of the blue and the white images shown, when both have one.
fn blue_and_white_spp(a: &Explorer) -> Option<(u32, u32)> {
    Some((
        a.preview_spp(SamplerKind::Blue)?,
        a.preview_spp(SamplerKind::White)?,
    ))
}

#[test]
fn the_split_view_compares_blue_and_white_at_the_same_spp_after_a_restart() {
    let mut settings = small_settings();
    settings.preview.split = true;
    settings.preview.max_spp = Some(64);
    let mut h = app_harness(settings);
    drive(&mut h, "blue and white at 64 spp", this, |a| {
        blue_and_white_spp(a) == Some((64, 64))
    });
    // Paused, restart the blue accumulation: white starts again with it (the old preview
    // showed "Blue · 28 spp" beside "White · 256 spp"), and both wait at 0 spp.
    h.get_by_label("Render passes").click();
    h.step();
    assert!(!h.state().settings.preview.render);
    h.get_by_label("Use current mask").click();
    drive(&mut h, "both to start again", this, |a| {
        blue_and_white_spp(a) == Some((0, 0))
    });
    h.get_by_label("Step one pass").click();
    drive(&mut h, "both at 1 spp", this, |a| {
        blue_and_white_spp(a) == Some((1, 1))
    });
    // Rendering again, no frame shows them at different spp on the way to 64.
    h.get_by_label("Render passes").click();
    for _ in 0..MAX_FRAMES {
        h.step();
        let a = h.state();
        let (blue, white) = blue_and_white_spp(a).expect("both images stay shown");
        assert_eq!(blue, white, "split view at unequal spp");
        if blue == 64 {
            break;
        }
        a.wait_for_workers(Duration::from_millis(50));
    }
    assert_eq!(blue_and_white_spp(h.state()), Some((64, 64)));
    h.step();
    h.get_by_label_contains("Blue offsets · 64 spp");
    h.get_by_label_contains("White offsets · 64 spp");
    // The toggle shows the same spp for each mode.
    h.state_mut().settings.preview.split = false;
    for mode in ["White", "None", "Blue"] {
        h.get_by_label(mode).click();
        h.run_steps(2);
        h.get_by_label_contains(&format!("{mode} offsets · 64 spp"));
    }
}

#[test]
fn the_preview_stops_at_the_chosen_spp_and_steps_one_pass() {
    let mut settings = small_settings();
    settings.preview.max_spp = Some(64);
    let mut h = app_harness(settings);
    drive(&mut h, "the preview at 64 spp", this, |a| {
        blue_and_white_spp(a) == Some((64, 64))
    });
    // Below the current spp: every accumulation starts again and stops at 9.
    h.get_by_label("9 spp").click();
    drive(&mut h, "the preview to stop at 9 spp", this, |a| {
        blue_and_white_spp(a) == Some((9, 9))
    });
    assert_eq!(h.state().settings.preview.max_spp, Some(9));
    for _ in 0..20 {
        h.step();
        h.state().wait_for_workers(Duration::from_millis(20));
        assert_eq!(blue_and_white_spp(h.state()), Some((9, 9)), "went past 9");
    }
    h.get_by_label("Step one pass").click();
    drive(&mut h, "one more pass", this, |a| {
        blue_and_white_spp(a) == Some((10, 10))
    });
    assert!(
        !h.state().settings.preview.render,
        "stepping pauses the passes"
    );
    assert_eq!(h.state().preview_spp(SamplerKind::None), Some(10));
    // Run on, rendering again: past the old stop.
    h.get_by_label("Run on").click();
    h.get_by_label("Render passes").click();
    drive(&mut h, "the preview to run on", this, |a| {
        blue_and_white_spp(a).is_some_and(|(b, w)| b > 10 && w > 10)
    });
    assert_eq!(h.state().settings.preview.max_spp, None);
}

#[test]
fn a_volume_anneals_to_the_end_and_the_frame_slider_moves_the_shown_frame() {
    let mut settings = small_settings();
    settings.run.swaps_per_pixel = 8.0;
    let mut h = app_harness(settings);
    drive(&mut h, "the first snapshot", this, |a| a.status().is_some());
    assert!(
        h.state().status().unwrap().volume.is_none(),
        "T = 1 is a mask"
    );
    h.get_by_role_and_label(Role::SpinButton, "Frames (T)")
        .set_value_accesskit(4.0);
    drive(&mut h, "the volume's run to end", this, |a| {
        a.status().is_some_and(|s| {
            s.volume.as_ref().is_some_and(|v| v.frames() == 4) && s.state == RunState::Converged
        })
    });
    let s = h.state().status().unwrap().clone();
    let volume = s.volume.clone().unwrap();
    let spec = *h.state().current_volume_spec().unwrap();
    assert_eq!((spec.frames, spec.width, spec.height), (4, 32, 32));
    assert!(
        s.swaps_tried >= spec.attempts_per_frame() * 4,
        "{}",
        s.swaps_tried
    );
    assert!(
        s.energy < s.start_energy,
        "{} vs {}",
        s.energy,
        s.start_energy
    );
    // What the library makes of the same description.
    assert_eq!(*volume, bluenoise::mask::generate_volume(&spec).unwrap());

    h.get_by_label(Tab::Mask.label()).click();
    h.step();
    h.get_by_label("annealing a volume of T = 4 frames");
    assert_eq!(h.state().shown_frame(), Some((0, 4)));
    h.get_by_role_and_label(Role::Slider, "Frame")
        .set_value_accesskit(2.0);
    h.step();
    assert_eq!(h.state().shown_frame(), Some((2, 4)));
    let shown = h.state().selected_mask().unwrap();
    assert_eq!(*shown, volume.slice(2));
    assert_ne!(*shown, volume.slice(0));
    // The views follow: the slice's image, spectra and layers.
    drive(&mut h, "the views of frame 2", this, |a| {
        a.views_show(MaskSource::Annealed)
    });
    // Playing: the harness's clock moves a quarter second a step, two frames at 8 a second.
    h.get_by_label("Play frames").click();
    let mut shown = std::collections::BTreeSet::new();
    for _ in 0..8 {
        h.step();
        shown.insert(h.state().shown_frame().unwrap().0);
    }
    assert!(shown.len() >= 2, "the frames did not play: {shown:?}");
    h.get_by_label("Play frames").click();
    h.step();
    let stopped = h.state().shown_frame();
    h.run_steps(4);
    assert_eq!(h.state().shown_frame(), stopped, "still playing");
    h.get_by_role_and_label(Role::Slider, "Frame")
        .set_value_accesskit(2.0);
    h.step();
    // The spectrum view: the library's temporal spectra and an x–t slice of W × T texels.
    h.get_by_label(Tab::Spectrum.label()).click();
    drive(&mut h, "the temporal spectrum", this, |a| {
        a.shown_temporal_spectra().is_some() && a.shown_xt_slice().is_some()
    });
    assert_eq!(
        h.state().shown_temporal_spectra().unwrap(),
        bluenoise::spectrum::temporal_spectra(&volume).as_slice()
    );
    assert_eq!(h.state().shown_xt_slice(), Some(([32, 4], 0)));
    h.get_by_role_and_label(Role::Slider, "Row y")
        .set_value_accesskit(5.0);
    h.run_steps(2);
    assert_eq!(h.state().shown_xt_slice(), Some(([32, 4], 5)));
    h.get_by_label("x–t slice");
    // Back to T = 1: a 2-D mask again, and no frame slider.
    h.get_by_role_and_label(Role::SpinButton, "Frames (T)")
        .set_value_accesskit(1.0);
    drive(&mut h, "a 2-D run", this, |a| {
        a.status().is_some_and(|s| s.volume.is_none())
    });
    h.step();
    assert!(h.query_by_role_and_label(Role::Slider, "Frame").is_none());
}

#[test]
fn a_volume_is_exported_with_its_sidecar_made_again_by_the_cli_and_imported_back() {
    let dir = tempfile::tempdir().unwrap();
    let mut settings = small_settings();
    settings.run.swaps_per_pixel = 8.0;
    settings.run.frames = 3;
    let mut h = app_harness(settings);
    drive(&mut h, "the volume's run to end", this, |a| {
        a.status()
            .is_some_and(|s| s.volume.is_some() && s.state == RunState::Converged)
    });
    let volume = h.state().status().unwrap().volume.clone().unwrap();
    // .npy and 16-bit PNG slices, by the export path's button.
    h.state_mut().settings.export.png16 = true;
    h.state_mut().settings.export.path = dir.path().join("vol").display().to_string();
    h.step();
    h.get_by_label("Export to path").click();
    h.step();
    assert!(h.state().errors().is_empty(), "{:?}", h.state().errors());
    let npy = dir.path().join("vol.npy");
    assert_eq!(bluenoise::io::read_volume_npy(&npy).unwrap(), *volume);
    let sidecar: bluenoise::io::VolumeSidecar =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("vol.json")).unwrap())
            .unwrap();
    assert_eq!(sidecar.spec.as_ref(), h.state().current_volume_spec());
    assert_eq!(sidecar.frames, 3);
    for t in 0..3 {
        assert!(dir.path().join(format!("vol_16bit_{t}.png")).is_file());
    }
    assert!(dir.path().join("vol_16bit.json").is_file());
    // The CLI makes the same volume again from the sidecar, bit for bit.
    let again = dir.path().join("again.npy");
    let out = generate_from(&dir.path().join("vol.json"), &again);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(std::fs::read(&npy).unwrap(), std::fs::read(&again).unwrap());

    // Imported back: the .npy exactly, the slice set through one of its slices.
    drop_files(&mut h, &[&npy]);
    assert_eq!(h.state().settings.view.source, MaskSource::Imported);
    assert_eq!(h.state().shown_frame(), Some((0, 3)));
    assert_eq!(*h.state().selected_volume().unwrap(), *volume);
    let slice = dir.path().join("vol_16bit_1.png");
    drop_files(&mut h, &[&slice]);
    assert!(h.state().errors().is_empty(), "{:?}", h.state().errors());
    let read = bluenoise::io::read_volume(&slice, None).unwrap();
    assert_eq!(*h.state().selected_volume().unwrap(), read);
    assert_eq!(h.state().shown_frame(), Some((0, 3)));
    // EXR holds no volume: refused by name, nothing written.
    h.state_mut().settings.export.exr = true;
    h.state_mut().settings.export.path = dir.path().join("exr").display().to_string();
    h.step();
    h.get_by_label("Export to path").click();
    h.step();
    assert!(
        h.state().errors().iter().any(|e| e.contains("not EXR")),
        "{:?}",
        h.state().errors()
    );
    assert!(!dir.path().join("exr.npy").exists());
}

/// The error energy chosen by its label anneals the library's volume (every frame the base
/// mask shifted), and its export's sidecar makes it again through the CLI, bit for bit.
#[test]
fn an_error_volume_chosen_by_label_is_the_librarys_and_the_cli_makes_it_again() {
    let dir = tempfile::tempdir().unwrap();
    let mut settings = small_settings();
    settings.run.frames = 4;
    let mut h = app_harness(settings);
    drive(&mut h, "the paper volume's first snapshot", this, |a| {
        a.status().is_some_and(|s| s.volume.is_some())
    });
    h.get_by_label("Volume energy").click();
    h.run_steps(2);
    h.get_by_label("error (accumulated frames)").click();
    h.run_steps(2);
    h.get_by_label("Accumulated by");
    drive(&mut h, "the error volume's run to end", this, |a| {
        a.current_error_volume_spec().is_some()
            && a.status()
                .is_some_and(|s| s.volume.is_some() && s.state == RunState::Converged)
    });
    let spec = h.state().current_error_volume_spec().unwrap().clone();
    assert_eq!(
        (spec.frames, spec.anneal.width, spec.anneal.dim),
        (4, 32, 2)
    );
    assert_eq!(spec.temporal.to_string(), "ema:0.1");
    let volume = h.state().status().unwrap().volume.clone().unwrap();
    let mut library = bluenoise::sampling::ErrorVolumeOptimiser::new(&spec).unwrap();
    library.run();
    assert_eq!(*volume, library.volume());
    assert_ne!(volume.slice(1), volume.slice(0));

    h.state_mut().settings.export.path = dir.path().join("ev").display().to_string();
    h.step();
    h.get_by_label("Export to path").click();
    h.step();
    assert!(h.state().errors().is_empty(), "{:?}", h.state().errors());
    let sidecar: bluenoise::io::VolumeSidecar =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("ev.json")).unwrap())
            .unwrap();
    assert_eq!(sidecar.error_volume.as_ref(), Some(&spec));
    assert!(sidecar.spec.is_none());
    let again = dir.path().join("again.npy");
    let out = generate_from(&dir.path().join("ev.json"), &again);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read(dir.path().join("ev.npy")).unwrap(),
        std::fs::read(&again).unwrap()
    );
}

#[test]
fn a_bad_volume_setting_is_refused_by_name_and_the_run_goes_on() {
    let mut settings = small_settings();
    settings.run.method = bluenoise::app::MethodChoice::White;
    let mut h = app_harness(settings);
    drive(&mut h, "the first snapshot", this, |a| a.status().is_some());
    let generation = h.state().status().unwrap().generation;
    h.state_mut().settings.run.frames = 4;
    h.state_mut().apply_settings();
    h.step();
    let errors = h.state().errors();
    assert!(
        errors.iter().any(|e| e.contains("method = white")),
        "{errors:?}"
    );
    assert_eq!(h.state().status().unwrap().generation, generation);
    h.state_mut().settings.run.method = bluenoise::app::MethodChoice::Anneal;
    h.state_mut().settings.run.volume_energy = bluenoise::app::VolumeEnergyChoice::Filter;
    h.state_mut().settings.run.temporal_filter = "ema:7".into();
    h.state_mut().apply_settings();
    h.step();
    let errors = h.state().errors();
    assert!(
        errors
            .iter()
            .any(|e| e.contains("temporal filter") && e.contains("7")),
        "{errors:?}"
    );
}

/// Opens the Preview tab's Frames mode by its labels.
fn open_frames_mode(h: &mut Harness<'_, Explorer>) {
    h.step();
    h.get_by_label(Tab::Preview.label()).click();
    h.step();
    h.get_by_label("Frames").click();
    h.step();
    assert_eq!(h.state().settings.preview.view, PreviewMode::Frames);
}

#[test]
fn frames_play_with_both_sides_at_the_same_frame_and_stop_at_n() {
    let mut settings = small_settings();
    // Paced, so that the rounds (at most 30 a second) show the frames on their way to 32.
    settings.preview.frames.fps = Some(60);
    settings.preview.frames.stop = Some(32);
    settings.preview.frames.left = FrameChoice::Golden;
    settings.preview.frames.right = FrameChoice::White;
    let mut h = app_harness(settings);
    open_frames_mode(&mut h);
    // Golden needs the annealed mask: wait until both sides render, paused at frame 0.
    drive(&mut h, "both sides built", this, |a| {
        a.frames_problems().iter().all(Option::is_none) && a.frames_shown() == [Some(0), Some(0)]
    });
    h.get_by_label("Play").click();
    let mut seen = Vec::new();
    for _ in 0..MAX_FRAMES {
        h.step();
        let a = h.state();
        let [left, right] = a.frames_shown();
        assert_eq!(left, right, "the two sides at different frames");
        if let Some(n) = left {
            if seen.last() != Some(&n) {
                seen.push(n);
            }
        }
        if left == Some(32) {
            break;
        }
        a.wait_for_workers(Duration::from_millis(50));
    }
    assert_eq!(h.state().frames_shown(), [Some(32), Some(32)], "{seen:?}");
    assert!(seen.len() > 2, "played in one jump: {seen:?}");
    // It stays at the stop.
    for _ in 0..10 {
        h.step();
        h.state().wait_for_workers(Duration::from_millis(20));
        assert_eq!(
            h.state().frames_shown(),
            [Some(32), Some(32)],
            "went past 32"
        );
    }
    h.get_by_label_contains("Golden-shifted mask · frame 32");
    h.get_by_label_contains("White · frame 32");
    // One more frame, paused.
    h.get_by_label("Step one frame").click();
    drive(&mut h, "frame 33", this, |a| {
        a.frames_shown() == [Some(33), Some(33)]
    });
    assert!(!h.state().settings.preview.frames.playing);
    // Every frame's figures arrived, in order: flicker from the second frame on.
    for figures in h.state().frames_figures() {
        let frames: Vec<u64> = figures.iter().map(|f| f.frame).collect();
        assert_eq!(frames, (1..=33).collect::<Vec<_>>());
        assert!(figures[0].flicker.is_none());
        assert!(figures[1..]
            .iter()
            .all(|f| f.flicker.is_some_and(|x| x > 0.0)));
    }
}

#[test]
fn a_bad_frames_alpha_is_refused_by_name() {
    let mut settings = small_settings();
    settings.preview.view = PreviewMode::Frames;
    settings.preview.frames.alpha = 0.0;
    let mut h = app_harness(settings);
    drive(&mut h, "the refusal", this, |a| {
        a.errors().iter().any(|e| e.contains("alpha"))
    });
    assert_eq!(h.state().frames_shown(), [None, None]);
}

#[test]
fn from_the_frames_mode_the_papers_figure_is_still_two_clicks_away() {
    let mut settings = small_settings();
    settings.preview.view = PreviewMode::Frames;
    let mut h = app_harness(settings);
    h.step();
    h.get_by_label(Tab::Preview.label()).click();
    h.step();
    h.get_by_label("Blue vs white at 1 and 9 spp").click();
    h.step();
    let p = &h.state().settings.preview;
    assert_eq!(p.view, PreviewMode::Progressive);
    assert!(p.paper_figure);
    drive(&mut h, "blue and white kept at 9 spp", this, |a| {
        [SamplerKind::Blue, SamplerKind::White]
            .into_iter()
            .all(|m| a.preview_kept(m, 9).is_some())
    });
}

#[test]
fn the_papers_blue_vs_white_figure_is_two_clicks_away() {
    let mut h = app_harness(small_settings());
    h.step();
    h.get_by_label(Tab::Preview.label()).click();
    h.step();
    h.get_by_label("Blue vs white at 1 and 9 spp").click();
    h.step();
    assert!(h.state().settings.preview.paper_figure);
    // The stop (8 spp in these settings) moved up to 9 so that both rows exist.
    assert_eq!(h.state().settings.preview.max_spp, Some(9));
    drive(&mut h, "blue and white kept at 1 and 9 spp", this, |a| {
        [SamplerKind::Blue, SamplerKind::White]
            .into_iter()
            .all(|m| a.preview_kept(m, 1).is_some() && a.preview_kept(m, 9).is_some())
    });
    h.step();
    for label in [
        "Blue offsets at 1 spp",
        "White offsets at 1 spp",
        "Blue offsets at 9 spp",
        "White offsets at 9 spp",
    ] {
        h.get_by_label(label);
    }
}

#[test]
fn at_1400x900_the_preview_tab_shows_the_images_and_the_error_plot_without_scrolling() {
    let dir = tempfile::tempdir().unwrap();
    let mut settings = small_settings();
    settings.preview.reference = true;
    settings.preview.reference_dir = Some(dir.path().display().to_string());
    settings.preview.reference_spp = 16;
    settings.preview.max_spp = Some(16);
    settings.view.tab = Tab::Preview;
    let mut h = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_eframe(move |cc| Explorer::with_settings(&cc.egui_ctx, settings));
    drive(&mut h, "error curves of blue and white", this, |a| {
        !a.preview_errors()[SamplerKind::Blue.index()].is_empty()
            && !a.preview_errors()[SamplerKind::White.index()].is_empty()
    });
    for (split, paper, caption) in [
        (false, false, "Blue offsets ·"),
        (true, false, "White offsets ·"),
        (false, true, "White offsets at 9 spp"),
    ] {
        h.state_mut().settings.preview.split = split;
        h.state_mut().settings.preview.paper_figure = paper;
        h.run_steps(3);
        // The status bar's top is the bottom of what shows without scrolling.
        let bottom = h.get_by_label_contains("ms/frame").rect().min.y;
        let legend = h.get_by_label_contains("White low-pass RMSE").rect();
        let image_caption = h.get_by_label_contains(caption).rect();
        assert!(
            legend.max.y <= bottom,
            "split {split}, paper {paper}: the plot's legend ends at {} below {bottom}",
            legend.max.y
        );
        assert!(
            image_caption.max.y < legend.min.y - 200.0,
            "split {split}, paper {paper}: the images reach {} with the legend at {}",
            image_caption.max.y,
            legend.min.y
        );
    }
}

#[test]
fn export_writes_valid_files_to_the_typed_path() {
    let dir = tempfile::tempdir().unwrap();
    let mut settings = small_settings();
    settings.run.swaps_per_pixel = 8.0;
    let mut h = app_harness(settings);
    drive(&mut h, "the schedule to end", this, |a| {
        a.status().is_some_and(|s| s.state == RunState::Converged)
    });
    let base = dir.path().join("exported");
    let field = h.get_by_role_and_label(Role::TextInput, "Export path");
    field.click();
    field.type_text(&base.display().to_string());
    h.step();
    h.get_by_label("Export to path").click();
    h.step();
    h.step();
    assert!(h.state().errors().is_empty(), "{:?}", h.state().errors());

    let npy = dir.path().join("exported.npy");
    let mask = bluenoise::io::read_mask(&npy).expect("the exported .npy reads back");
    let shown = h.state().status().unwrap().mask.clone();
    assert_eq!(
        mask.values(),
        shown.values(),
        "the .npy holds the annealed mask exactly"
    );
    let png = bluenoise::io::read_mask(&dir.path().join("exported_16bit.png"))
        .expect("the 16-bit PNG reads back");
    assert_eq!((png.width(), png.height(), png.dim()), (32, 32, 2));
    for (a, b) in png.values().iter().zip(shown.values()) {
        assert!(
            (a - b).abs() <= 0.5 / 65536.0 + 1e-7,
            "PNG value {a} vs {b}: more than half an LSB"
        );
    }
    let sidecar = bluenoise::io::read_sidecar(&npy)
        .unwrap()
        .expect("a sidecar beside the .npy");
    assert_eq!(sidecar.seed, Some(1));
    // The last parallel phase ends under one attempt per pixel past the schedule.
    let swaps = sidecar.swaps.unwrap();
    assert!((8 * 32 * 32..9 * 32 * 32).contains(&swaps), "{swaps}");
    assert!(sidecar.energy.is_some_and(f64::is_finite));
    h.get_by_label_contains("wrote ");
}

/// Sets "Export path" to `base` and clicks "Export to path" (the .npy only).
fn export_npy(h: &mut Harness<'_, Explorer>, base: &std::path::Path) {
    h.state_mut().settings.export.png16 = false;
    h.state_mut().settings.export.path = base.display().to_string();
    h.step();
    h.get_by_label("Export to path").click();
    h.step();
    assert!(h.state().errors().is_empty(), "{:?}", h.state().errors());
}

/// `bluenoise generate --from SIDECAR --out OUT --quiet`.
fn generate_from(sidecar: &std::path::Path, out: &std::path::Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_bluenoise"))
        .args(["generate", "--quiet", "--from"])
        .arg(sidecar)
        .arg("--out")
        .arg(out)
        .output()
        .expect("the binary runs")
}

#[test]
fn a_mask_exported_by_the_explorer_is_made_again_by_generate_from_its_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let mut settings = small_settings();
    settings.run.swaps_per_pixel = 8.0;
    let mut h = app_harness(settings);
    drive(&mut h, "the schedule to end", this, |a| {
        a.status().is_some_and(|s| s.state == RunState::Converged)
    });
    // The explorer runs the CLI's description: tiled on 2 threads.
    assert_eq!(h.state().current_spec().map(|s| s.threads), Some(2));
    export_npy(&mut h, &dir.path().join("explorer"));
    let again = dir.path().join("cli.npy");
    let o = generate_from(&dir.path().join("explorer.json"), &again);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(dir.path().join("explorer.npy")).unwrap(),
        std::fs::read(&again).unwrap(),
        "the CLI made another mask from the explorer's sidecar"
    );

    // σ changed after the end: the explorer goes on from its mask, which no description
    // makes; the sidecar says so and --from refuses it by name.
    h.get_by_role_and_label(Role::Slider, "σ_i")
        .set_value_accesskit(3.0);
    drive(&mut h, "the run under σ_i = 3 to end", this, |a| {
        a.status().is_some_and(|s| {
            s.params.sigma_image == 3.0 && s.state == RunState::Converged && !s.edits.is_empty()
        })
    });
    h.state_mut().settings.export.overwrite = true;
    export_npy(&mut h, &dir.path().join("edited"));
    let sidecar = bluenoise::io::read_sidecar(&dir.path().join("edited.npy"))
        .unwrap()
        .unwrap();
    assert!(sidecar.extra.contains_key("edits"), "{sidecar:?}");
    let o = generate_from(&dir.path().join("edited.json"), &dir.path().join("no.npy"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "an edited run was made again");
    assert!(
        err.contains("edits") && err.contains("sigma_i = 3"),
        "{err}"
    );
    assert!(!dir.path().join("no.npy").exists());
}

/// A file dropped on the window, as egui-winit hands it over.
#[derive(Debug)]
struct DroppedPath(std::path::PathBuf);

impl egui::DroppedFile for DroppedPath {
    fn path(&self) -> &std::path::Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

/// Drops `paths` on the window in the next frame.
fn drop_files(h: &mut Harness<'_, Explorer>, paths: &[&std::path::Path]) {
    h.input_mut().dropped_files = paths
        .iter()
        .map(|p| std::sync::Arc::new(DroppedPath(p.to_path_buf())) as egui::DroppedFileHandle)
        .collect();
    h.step();
}

/// Writes a white-noise 32×32 d = 2 mask (the default scene's d) as .npy.
fn write_white_mask(path: &std::path::Path, seed: u64) -> bluenoise::mask::Mask {
    let mask = bluenoise::mask::Mask::white(32, 32, 2, seed).unwrap();
    let sidecar = bluenoise::io::Sidecar::for_mask(&mask);
    bluenoise::io::write_mask(path, &mask, bluenoise::io::Format::Npy, &sidecar, false).unwrap();
    mask
}

/// Waits until the imported mask is `mask` and every view shows it: its image and analysis,
/// the source selector, and a blue preview accumulation made with it.
fn assert_imported_everywhere(
    h: &mut Harness<'_, Explorer>,
    mask: &bluenoise::mask::Mask,
    name: &str,
) {
    drive(h, "the imported mask in every view", this, |a| {
        a.views_show(MaskSource::Imported)
            && a.preview_mask()
                .is_some_and(|m| m.values() == mask.values())
            && a.preview_spp(SamplerKind::Blue).is_some_and(|spp| spp > 0)
    });
    let a = h.state();
    assert_eq!(a.settings.view.source, MaskSource::Imported);
    assert_eq!(a.imported_mask().unwrap().values(), mask.values());
    assert_eq!(a.selected_mask().unwrap().values(), mask.values());
    assert!(a.errors().is_empty(), "{:?}", a.errors());
    h.step();
    h.get_by_label(&format!("Imported: {name}"));
    for tab in [Tab::Mask, Tab::Spectrum, Tab::Preview] {
        h.get_by_label(tab.label()).click();
        h.run_steps(2);
        assert_eq!(h.state().settings.view.tab, tab);
        assert_eq!(h.state().selected_mask().unwrap().values(), mask.values());
    }
    h.get_by_label(Tab::Mask.label()).click();
    h.run_steps(2);
    h.get_by_label(&format!("Imported: {name}"));
}

#[test]
fn a_dropped_mask_is_imported_and_shown_in_every_view() {
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("dropped.npy");
    let mask = write_white_mask(&first, 5);
    let second = dir.path().join("second.npy");
    write_white_mask(&second, 6);
    let mut h = app_harness(small_settings());
    drive(&mut h, "the first snapshot", this, |a| a.status().is_some());

    // While a file hovers, the window says what dropping it will do.
    h.input_mut().hovered_files = vec![egui::HoveredFile {
        path: Some(first.clone()),
        mime: String::new(),
    }];
    h.run_steps(2); // a new area is laid out invisibly in its first frame
    h.get_by_label_contains("Drop to import dropped.npy");
    h.input_mut().hovered_files.clear();
    h.run_steps(2);
    assert!(h.query_by_label_contains("Drop to import").is_none());

    drop_files(&mut h, &[&first, &second]);
    assert_imported_everywhere(&mut h, &mask, "dropped.npy");
    let notices = h.state().notices().join(" | ");
    assert!(
        notices.contains("1 more dropped file ignored (second.npy)"),
        "{notices}"
    );
}

#[test]
fn a_typed_import_path_imports_on_enter() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("typed.npy");
    let mask = write_white_mask(&path, 9);
    let mut h = app_harness(small_settings());
    drive(&mut h, "the first snapshot", this, |a| a.status().is_some());
    let field = h.get_by_role_and_label(Role::TextInput, "Import path");
    field.click();
    field.type_text(&path.display().to_string());
    h.step();
    h.key_press(egui::Key::Enter);
    h.step();
    assert_eq!(h.state().settings.import.path, path.display().to_string());
    assert_imported_everywhere(&mut h, &mask, "typed.npy");
    h.get_by_label_contains("imported ");
}

#[test]
fn a_bad_dropped_file_shows_the_clis_error_and_leaves_the_annealed_mask_alone() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.npy");
    std::fs::write(&bad, b"this is not a mask").unwrap();
    // What `bluenoise analyze` says about it.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bluenoise"))
        .arg("analyze")
        .arg(&bad)
        .output()
        .expect("the binary runs");
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    let cli_error = stderr
        .trim()
        .strip_prefix("error: ")
        .unwrap_or_else(|| panic!("unexpected CLI output: {stderr}"))
        .to_owned();
    assert!(cli_error.contains("bad.npy"), "{cli_error}");

    let mut settings = small_settings();
    settings.run.swaps_per_pixel = 8.0;
    let mut h = app_harness(settings);
    drive(&mut h, "the schedule to end", this, |a| {
        a.status().is_some_and(|s| s.state == RunState::Converged)
    });
    let annealed = h.state().selected_mask().unwrap();
    drop_files(&mut h, &[&bad]);
    h.step();
    let errors = h.state().errors().to_vec();
    assert!(
        errors.iter().any(|e| e.contains(&cli_error)),
        "{errors:?} vs {cli_error}"
    );
    h.get_by_label_contains(&cli_error);
    let a = h.state();
    assert_eq!(a.settings.view.source, MaskSource::Annealed);
    assert!(a.imported_mask().is_none());
    let after = a.selected_mask().unwrap();
    assert!(
        std::sync::Arc::ptr_eq(&annealed, &after),
        "the annealed mask was replaced"
    );
    assert_eq!(a.status().unwrap().mask.values(), annealed.values());
}

#[test]
fn settings_persist_through_eframe_storage() {
    let mut settings = small_settings();
    settings.run.sigma_sample = 0.5;
    settings.preview.mode = SamplerKind::White;
    let mut h = app_harness(settings.clone());
    h.step();
    let mut storage = MemoryStorage::default();
    eframe::App::save(h.state_mut(), &mut storage);
    let back: Settings = eframe::get_value(&storage, eframe::APP_KEY).expect("settings were saved");
    assert_eq!(back.run.sigma_sample, 0.5);
    assert_eq!(back.preview.mode, SamplerKind::White);
}

#[derive(Default)]
struct MemoryStorage(std::collections::HashMap<String, String>);

impl eframe::Storage for MemoryStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_owned(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}

/// One tab of an app built inside the harness, so that its textures live in the harness's
/// context. Only the tab is drawn: no status bars, whose figures depend on timing.
struct TabOnly {
    settings: Settings,
    tab: Tab,
    app: Option<Explorer>,
}

fn tab_harness(settings: Settings, tab: Tab, size: [f32; 2]) -> Harness<'static, TabOnly> {
    Harness::builder()
        .with_size(size)
        .with_render_cursor(false)
        .build_ui_state(
            |ui, s: &mut TabOnly| {
                let settings = s.settings.clone();
                let app = s
                    .app
                    .get_or_insert_with(|| Explorer::with_settings(ui.ctx(), settings));
                app.poll_workers();
                egui::CentralPanel::default().show(ui, |ui| app.show_tab(ui, s.tab));
            },
            TabOnly {
                settings,
                tab,
                app: None,
            },
        )
}

fn paused_settings() -> Settings {
    let mut s = small_settings();
    s.run.swaps_per_pixel = 16.0;
    s.run.schedule = ScheduleChoice::Greedy;
    s.view.mask_zoom = ImageZoom::Times(4);
    s
}

/// Snapshot of one tab once the run has spent its swap budget and the views have settled.
fn snapshot_settled_tab(tab: Tab, name: &str, size: [f32; 2]) {
    let mut h = tab_harness(paused_settings(), tab, size);
    drive(
        &mut h,
        "a settled, paused run",
        |s: &TabOnly| s.app.as_ref(),
        |a| a.status().is_some_and(|s| s.state == RunState::Converged) && a.analysis_is_current(),
    );
    h.run_steps(2);
    h.snapshot(name);
}

#[test]
fn snapshot_of_the_mask_tab_after_a_fixed_swap_budget() {
    snapshot_settled_tab(Tab::Mask, "mask_tab", [520.0, 620.0]);
}

#[test]
fn snapshot_of_the_spectrum_tab_after_a_fixed_swap_budget() {
    snapshot_settled_tab(Tab::Spectrum, "spectrum_tab", [520.0, 720.0]);
}

/// In a window eframe opened (`adapt_to_renderer`) the panels are drawn without a fill: the
/// window's clear, which is the panels' colour made opaque, paints their background (a
/// window-sized fill is half of a frame on a software renderer). The harness clears to
/// transparent, so a pixel of the side panel's margin shows which of the two drew it.
#[test]
fn in_a_window_the_clear_paints_the_panels_background() {
    let margin_pixel = |adapt: bool| {
        let mut h = Harness::builder()
            .with_size([1280.0, 860.0])
            .build_eframe(move |cc| {
                let mut app = Explorer::with_settings(&cc.egui_ctx, small_settings());
                if adapt {
                    app.adapt_to_renderer(cc);
                }
                app
            });
        h.run_steps(2);
        assert_eq!(h.state().clear_paints_panels(), adapt);
        let visuals = h.ctx.global_style().visuals.clone();
        let clear = eframe::App::clear_color(h.state(), &visuals);
        let image = h.render().expect("rendering the window");
        (image.get_pixel(2, 430).0, clear, visuals.panel_fill)
    };
    let (filled, clear, panel) = margin_pixel(false);
    assert_eq!(
        filled,
        panel.to_array(),
        "without it the panel paints its fill"
    );
    assert_eq!(clear, panel.to_opaque().to_normalized_gamma_f32());
    assert_eq!(clear[3], 1.0, "the clear is opaque");
    let (unfilled, _, _) = margin_pixel(true);
    assert_eq!(
        unfilled[3], 0,
        "in a window the panel leaves it to the clear: {unfilled:?}"
    );
}

#[test]
fn snapshot_of_the_controls() {
    let mut h = Harness::builder()
        .with_size([300.0, 760.0])
        .with_render_cursor(false)
        .build_ui_state(
            |ui, s: &mut TabOnly| {
                let settings = s.settings.clone();
                let app = s
                    .app
                    .get_or_insert_with(|| Explorer::with_settings(ui.ctx(), settings));
                egui::CentralPanel::default().show(ui, |ui| app.show_controls(ui));
            },
            TabOnly {
                settings: paused_settings(),
                tab: Tab::Overview,
                app: None,
            },
        );
    h.run_steps(3);
    h.snapshot("controls");
}

/// Regenerates the README images in `screenshots/`: the real app after a full default anneal
/// (128×128, d from the soft-shadow scene; a 32 swaps/pixel schedule to keep it short) with
/// the preview at 64 spp and its error plot.
/// Run: `cargo test --release --test ui -- --ignored screenshots` (the reference image is
/// cached in `target/screenshot-references`).
#[test]
#[ignore]
fn screenshots() {
    let mut settings = Settings::default();
    settings.preview.max_spp = Some(64);
    settings.preview.reference_dir = Some("target/screenshot-references".into());
    settings.preview.reference_spp = 1024;
    settings.run.swaps_per_pixel = 32.0;
    let mut h = Harness::builder()
        .with_size([1400.0, 900.0])
        .with_render_cursor(false)
        .with_max_steps(1000)
        .build_eframe(move |cc| Explorer::with_settings(&cc.egui_ctx, settings));
    // The reference image takes a while the first time.
    drive_for(
        100_000,
        &mut h,
        "a converged mask and a finished preview",
        this,
        |a| {
            let done = |m: SamplerKind| a.preview_spp(m) == Some(64);
            a.status().is_some_and(|s| s.state == RunState::Converged)
                && a.analysis_is_current()
                && done(SamplerKind::Blue)
                && done(SamplerKind::White)
                && !a.preview_errors()[SamplerKind::Blue.index()].is_empty()
        },
    );
    std::fs::create_dir_all("screenshots").unwrap();
    for (tab, split, name) in [
        (Tab::Overview, false, "overview"),
        (Tab::Spectrum, false, "spectrum"),
        (Tab::Preview, true, "preview"),
        (Tab::Mask, false, "mask"),
    ] {
        h.state_mut().settings.view.tab = tab;
        h.state_mut().settings.preview.split = split;
        h.run_steps(4);
        let image = h.render().expect("rendering the window");
        image.save(format!("screenshots/{name}.png")).unwrap();
    }
    // The Samplers tab: keys optimised for 4 spp beside Heitz's 4-spp table, both at 64 spp.
    h.state_mut().settings.view.tab = Tab::Samplers;
    h.run_steps(2);
    h.get_by_label("Optimise keys").click();
    drive_for(100_000, &mut h, "optimised keys at 64 spp", this, |a| {
        a.keys.keys.is_some()
            && a.preview_spp(SamplerKind::Optimised) == Some(64)
            && a.preview_spp(SamplerKind::Heitz2019) == Some(64)
    });
    h.run_steps(4);
    let image = h.render().expect("rendering the window");
    image.save("screenshots/samplers.png").unwrap();
}

/// `bluenoise` with no subcommand (the explorer) and no display to open a window on.
fn explorer_without_a_display() -> std::process::Command {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_bluenoise"));
    command
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", std::env::temp_dir());
    command
}

#[test]
fn without_a_display_the_explorer_exits_with_a_clear_message() {
    let out = explorer_without_a_display()
        .env_remove("BLUENOISE_MEASURE_SECONDS")
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "it should fail without a display");
    assert!(
        stderr.contains("could not open the explorer window"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// A measurement variable that does not parse stops the explorer before any window opens, with
/// a message that names it and says what it should be (it used to be ignored).
#[test]
fn a_bad_measurement_setting_is_refused_by_name() {
    for (seconds, window, named, says) in [
        (
            "sixty",
            None,
            "BLUENOISE_MEASURE_SECONDS",
            "number of seconds",
        ),
        ("-1", None, "BLUENOISE_MEASURE_SECONDS", "number of seconds"),
        (
            "60",
            Some("800"),
            "BLUENOISE_MEASURE_WINDOW",
            "WIDTHxHEIGHT",
        ),
        (
            "60",
            Some("100x100"),
            "BLUENOISE_MEASURE_WINDOW",
            "WIDTHxHEIGHT",
        ),
    ] {
        let mut command = explorer_without_a_display();
        command.env("BLUENOISE_MEASURE_SECONDS", seconds);
        match window {
            Some(w) => command.env("BLUENOISE_MEASURE_WINDOW", w),
            None => command.env_remove("BLUENOISE_MEASURE_WINDOW"),
        };
        let out = command.output().expect("the binary runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{seconds} {window:?}");
        assert!(stderr.contains(named) && stderr.contains(says), "{stderr}");
        assert!(
            !stderr.contains("could not open the explorer window"),
            "{stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

/// The Samplers tab: "Optimise keys" runs the key optimiser on its thread with live figures,
/// the finished table reaches the preview's Optimised accumulation, which renders beside
/// Heitz 2019's table at the same spp; another target spp drops the keys until "Optimise keys"
/// is pressed again (the one action that starts the optimiser).
#[test]
fn the_samplers_tab_optimises_keys_and_compares_them_with_heitz_at_equal_spp() {
    let mut settings = small_settings();
    settings.view.tab = Tab::Samplers;
    settings.preview.max_spp = Some(4);
    settings.preview.key_size = 32;
    settings.preview.key_attempts = 32.0;
    let mut h = app_harness(settings);
    h.run_steps(2);
    assert!(h.state().keys.keys.is_none(), "no keys before asking");
    h.get_by_label_contains("Optimised keys · none yet");
    h.get_by_label("Optimise keys").click();
    drive(&mut h, "optimised keys", this, |a| a.keys.keys.is_some());
    let a = h.state();
    let keys = a.keys.keys.clone().unwrap();
    assert_eq!((keys.width(), keys.dim(), keys.block_size()), (32, 2, 4));
    let progress = a.keys.progress.as_ref().expect("figures shown");
    assert!(progress.stats.progress >= 1.0);
    assert!(
        progress.stats.energy_ratio < 0.9,
        "the keys' energy fell below white noise's: {}",
        progress.stats.energy_ratio
    );
    assert!(progress.spectrum.is_some(), "the error spectrum is shown");
    assert!(!a.keys.energy_history.points.is_empty());
    // Both samplers reach the stop together.
    let both = |a: &Explorer| {
        (
            a.preview_spp(SamplerKind::Optimised),
            a.preview_spp(SamplerKind::Heitz2019),
        )
    };
    drive(&mut h, "optimised and Heitz at 4 spp", this, |a| {
        both(a) == (Some(4), Some(4))
    });
    h.step();
    h.get_by_label_contains("Optimised keys (4 spp) · 4 spp");
    h.get_by_label_contains("Heitz 2019 (4 spp table) · 4 spp");
    // A new target: the old keys go, keys for 1 spp are optimised, Heitz's 1-spp table renders.
    // Open the combo box, then pick "1 spp" in its list (the first of the labels: the "Stop at"
    // row has one too).
    h.get_by_label("Target").click();
    h.run_steps(2);
    let entries: Vec<_> = h.get_all_by_label("1 spp").collect();
    assert_eq!(entries.len(), 2, "the stop row's and the open list's");
    entries.first().unwrap().click();
    h.run_steps(2);
    assert_eq!(h.state().settings.preview.target_spp, 1);
    assert!(
        h.state().keys.keys.is_none() && !h.state().keys.running(),
        "a new target alone starts nothing"
    );
    h.get_by_label("Optimise keys").click();
    drive(&mut h, "keys for 1 spp", this, |a| {
        a.keys.keys.as_ref().is_some_and(|k| k.block_size() == 1)
    });
    drive(&mut h, "both at 4 spp again", this, |a| {
        both(a) == (Some(4), Some(4))
    });
    h.step();
    h.get_by_label_contains("Heitz 2019 (1 spp table) · 4 spp");
}

/// "Optimise keys" also anneals the rank-1 lattice's mask on its error for the same spec once
/// the key table is done (the Samplers tab says which phase runs); the preview's Lattice toggle
/// says what it waits for until then and renders with a lattice sampler built from that mask
/// at the target spp after.
#[test]
fn optimise_keys_anneals_the_lattices_mask_and_the_lattice_toggle_renders_with_it() {
    let mut settings = small_settings();
    settings.view.tab = Tab::Preview;
    settings.preview.max_spp = Some(4);
    settings.preview.key_size = 32;
    settings.preview.key_attempts = 32.0;
    let mut h = app_harness(settings);
    h.run_steps(2);
    h.get_by_label("Lattice").click();
    h.run_steps(2);
    assert_eq!(h.state().settings.preview.mode, SamplerKind::Lattice);
    h.get_by_label_contains("Lattice (4 spp) · no mask yet");
    assert_eq!(h.state().preview_spp(SamplerKind::Lattice), None);

    h.get_by_label("Samplers").click();
    h.run_steps(2);
    h.get_by_label("Optimise keys").click();
    drive(&mut h, "the keys, then the lattice's mask", this, |a| {
        a.keys.lattice_running() || a.keys.lattice_mask.is_some()
    });
    drive(&mut h, "the lattice's mask", this, |a| {
        a.keys.lattice_mask.is_some()
    });
    let a = h.state();
    assert!(a.keys.keys.is_some(), "the keys came first");
    assert!(!a.keys.running(), "both phases are done");
    let lattice = a.keys.lattice_mask.clone().unwrap();
    let mask = &lattice.mask;
    assert_eq!(
        (lattice.spp, mask.dim(), mask.width(), mask.height()),
        (4, 2, 32, 32),
        "N = the target spp, d = the scene's, the key table's tile"
    );
    let progress = a.keys.lattice_progress.as_ref().expect("its figures shown");
    assert!(progress.stats.progress >= 1.0);
    assert!(
        progress.stats.energy_ratio < 1.0,
        "the mask's error energy fell below white noise's: {}",
        progress.stats.energy_ratio
    );
    h.step();
    h.get_by_label_contains("Lattice's mask (32×32, d = 2, N = 4 points): finished");

    h.get_by_label("Preview").click();
    drive(&mut h, "the lattice at 4 spp", this, |a| {
        a.preview_shown() == (SamplerKind::Lattice, Some(4))
    });
    assert_eq!(
        h.state().preview_sampler(SamplerKind::Lattice),
        Some("lattice")
    );
    h.step();
    h.get_by_label_contains("Lattice (4 spp) · 4 spp");
}

/// The lattice with the paper's mask renders from the annealed mask, like Blue, at the target
/// spp's N.
#[test]
fn the_lattice_with_the_papers_mask_renders_once_a_mask_exists() {
    let mut settings = small_settings();
    settings.view.tab = Tab::Preview;
    settings.preview.max_spp = Some(4);
    let mut h = app_harness(settings);
    drive(&mut h, "a blue preview image", this, |a| {
        a.preview_spp(SamplerKind::Blue).is_some_and(|spp| spp > 0)
    });
    h.get_by_label("Lattice (paper's mask)").click();
    drive(
        &mut h,
        "the lattice with the paper's mask at 4 spp",
        this,
        |a| a.preview_shown() == (SamplerKind::LatticePaper, Some(4)),
    );
    assert_eq!(
        h.state().preview_sampler(SamplerKind::LatticePaper),
        Some("lattice-paper")
    );
    h.step();
    h.get_by_label_contains("Lattice (paper's mask) (4 spp) · 4 spp");
}

/// Each message belongs to its action and the action's next outcome replaces it: a failed
/// import takes the place of "imported …", a good one clears the error, a scene change clears
/// "imported …", the error names the path once, and the no-dialog hint fits the action.
#[test]
fn messages_are_replaced_by_their_actions_next_outcome() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.npy");
    write_white_mask(&good, 3);
    let bad = dir.path().join("bad.npy");
    std::fs::write(&bad, b"this is not a mask").unwrap();
    let mut h = app_harness(small_settings());
    drive(&mut h, "the first snapshot", this, |a| a.status().is_some());
    let import = |h: &mut Harness<'_, Explorer>, path: &std::path::Path| {
        h.state_mut().settings.import.path = path.display().to_string();
        h.step();
        h.get_by_label("Import from path").click();
        h.step();
        h.step();
    };

    import(&mut h, &good);
    assert!(h.state().errors().is_empty(), "{:?}", h.state().errors());
    assert!(h.state().notices().iter().any(|n| n.contains("imported ")));

    import(&mut h, &bad);
    let errors = h.state().errors();
    assert_eq!(errors.len(), 1, "{errors:?}");
    let shown = bad.display().to_string();
    assert_eq!(errors[0].matches(&shown).count(), 1, "{}", errors[0]);
    assert!(
        !h.state().notices().iter().any(|n| n.contains("imported ")),
        "{:?}",
        h.state().notices()
    );
    h.get_by_label_contains("could not import");

    import(&mut h, &good);
    assert!(h.state().errors().is_empty(), "{:?}", h.state().errors());
    assert!(h.state().notices().iter().any(|n| n.contains("imported ")));

    // A scene change: the notice about the last import goes with the scene it was shown for.
    h.state_mut().settings.preview.scene = "motion-blur".into();
    h.state_mut().configure_preview();
    h.step();
    assert!(
        !h.state().notices().iter().any(|n| n.contains("imported ")),
        "{:?}",
        h.state().notices()
    );

    // The export's no-dialog message hints at the export path, not at dropping a file.
    let message = bluenoise::app::DialogKind::Export.no_dialog_message();
    assert!(
        message.contains("Export path") && !message.contains("drop"),
        "{message}"
    );
    let message = bluenoise::app::DialogKind::Import.no_dialog_message();
    assert!(message.contains("drop"), "{message}");
}

/// The drawn size of an image found by its accessible name, in screen pixels, as a multiple
/// of `texels`: fails unless it is a whole multiple (the same in x and y).
fn whole_zoom_of(h: &Harness<'_, Explorer>, name: &str, texels: f32) -> u32 {
    let rect = h.get_by_label(name).rect();
    let ppp = h.ctx.pixels_per_point();
    let (w, hgt) = (rect.width() * ppp / texels, rect.height() * ppp / texels);
    assert!(
        (w - w.round()).abs() < 1e-3 && (hgt - hgt.round()).abs() < 1e-3 && w.round() >= 1.0,
        "{name} is drawn {}×{} px for {texels} texels",
        rect.width() * ppp,
        rect.height() * ppp
    );
    assert_eq!(w.round(), hgt.round(), "{name}: x and y scaled differently");
    w.round() as u32
}

/// Every render and mask is drawn pixel for pixel: at a whole zoom, side-by-side images at
/// the same one, in a small window and a large one, in the Preview tab and the overview.
#[test]
fn images_are_drawn_at_whole_zooms() {
    for size in [[1000.0, 700.0], [1600.0, 1000.0]] {
        for tab in [Tab::Preview, Tab::Overview] {
            let mut settings = small_settings();
            settings.preview.resolution = 128;
            settings.preview.max_spp = Some(2);
            settings.preview.split = true;
            settings.preview.compare = SamplerKind::White;
            settings.view.tab = tab;
            let mut h = Harness::builder()
                .with_size(size)
                .build_eframe(move |cc| Explorer::with_settings(&cc.egui_ctx, settings));
            drive(&mut h, "both sides of the split", this, |a| {
                a.preview_spp(SamplerKind::Blue).is_some_and(|s| s > 0)
                    && a.preview_spp(SamplerKind::White).is_some_and(|s| s > 0)
            });
            h.run_steps(2);
            let blue = whole_zoom_of(&h, "Blue image", 128.0);
            let white = whole_zoom_of(&h, "White image", 128.0);
            assert_eq!(blue, white, "{tab:?} at {size:?}: the split's sides differ");
            if tab == Tab::Overview {
                whole_zoom_of(&h, "mask", 32.0);
            }
        }
    }
}
