//! Explorer tests that need its test-only hooks (fault injection), which integration tests
//! cannot reach: driven by label with egui_kittest like tests/ui.rs.

use std::time::Duration;

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;

use super::{Explorer, Settings, Tab};

#[test]
fn a_failing_worker_shows_an_error_and_the_app_keeps_running() {
    let mut settings = Settings::default();
    settings.run.width = 32;
    settings.run.height = 32;
    settings.preview.resolution = 64;
    settings.preview.reference = false;
    let mut h: Harness<'static, Explorer> = Harness::builder()
        .with_size([1280.0, 860.0])
        .build_eframe(move |cc| Explorer::with_settings(&cc.egui_ctx, settings));
    let wait = |h: &mut Harness<'static, Explorer>, done: &dyn Fn(&Explorer) -> bool| {
        for _ in 0..4000 {
            h.step();
            if done(h.state()) {
                return;
            }
            h.state().wait_for_workers(Duration::from_millis(50));
        }
        panic!("gave up; errors shown: {:?}", h.state().errors());
    };
    wait(&mut h, &|a| a.status().is_some());
    h.state_mut()
        .inject_annealer_panic("injected failure for the test");
    wait(&mut h, &|a| {
        a.errors()
            .iter()
            .any(|e| e.contains("injected failure for the test"))
    });
    h.step();
    h.get_by_label_contains("the annealer worker failed");
    // The rest of the app still works: switch tabs and keep rendering frames.
    h.get_by_label("Spectrum").click();
    h.run_steps(3);
    assert_eq!(h.state().settings.view.tab, Tab::Spectrum);
}
