//! Renderer integration tests: unbiasedness per scene, reproducibility, dimensions, stiff cases.

use bluenoise::mask::Mask;
use bluenoise::render::{
    blue_mask, blue_mask_spec, measure, render_reference, rmse, ErrorMetrics, LinearImage,
    Renderer, Scene, SceneId,
};
use bluenoise::sampling::Offsets;
use glam::{Vec2, Vec3};

/// Mean luminance over blocks of `bw × bh` pixels (the image divides evenly).
fn block_means(img: &LinearImage, bw: usize, bh: usize) -> Vec<f64> {
    let lum = img.luminance();
    let (nx, ny) = (img.width / bw, img.height / bh);
    let mut out = vec![0.0; nx * ny];
    for y in 0..img.height {
        for x in 0..img.width {
            out[(y / bh) * nx + x / bw] += lum[y * img.width + x] as f64 / (bw * bh) as f64;
        }
    }
    out
}

/// For every scene: the mean over K seeds of one-pass renders matches the reference.
///
/// The pattern has 4 points and only its first is used, so this also checks that a partial
/// pattern is unbiased; the offsets are a *fixed* stratified mask (as a blue mask is), so the
/// randomness is only the seeded pattern. The image is cut into 36 blocks of 4×3 pixels; per
/// block, z = (mean over seeds − reference) / √(s²/K + r²), s² the variance over seeds of the
/// block's mean luminance and r² a bound on the reference's variance: (mean pixel sd)² / M, as
/// if its pixels were fully correlated, each pixel with M jittered samples being no worse than M
/// independent ones. Unbiased ⇒ z ≈ N(0, 1) (K = 256), so mean z² ≈ 1 with sd √(2/36) = 0.24;
/// we require mean z² < 2 (4 sd), and the whole image's mean within 4 standard errors (its
/// standard error from the spread of the K image means, so correlations are accounted for).
/// Blocks that never vary are skipped (their pixels are deterministic).
#[test]
fn every_scene_is_unbiased_over_seeds() {
    const K: u64 = 256;
    const M: usize = 4096;
    let (w, h, bw, bh) = (24, 18, 4, 3);
    for id in SceneId::ALL {
        let scene = id.scene();
        let mask = Mask::stratified(w, h, scene.dim(), 99).unwrap();
        let images: Vec<LinearImage> = (0..K)
            .map(|seed| {
                let mut r = Renderer::new(&scene, w, h, Offsets::Blue(mask.clone()), seed)
                    .unwrap()
                    .with_pattern_size(4)
                    .unwrap();
                r.add_pass();
                r.image()
            })
            .collect();
        let reference = render_reference(&scene, w, h, M, 12345).unwrap();
        let k = K as f64;
        let mean_var = |values: &[f64]| {
            let m = values.iter().sum::<f64>() / values.len() as f64;
            let v =
                values.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (values.len() as f64 - 1.0);
            (m, v)
        };
        // Per-pixel standard deviation over seeds, for the reference's variance bound.
        let lums: Vec<Vec<f32>> = images.iter().map(|i| i.luminance()).collect();
        let mean_sd = (0..w * h)
            .map(|p| {
                mean_var(&lums.iter().map(|l| l[p] as f64).collect::<Vec<_>>())
                    .1
                    .sqrt()
            })
            .sum::<f64>()
            / (w * h) as f64;
        let ref_var = mean_sd * mean_sd / M as f64;
        let blocks: Vec<Vec<f64>> = images.iter().map(|i| block_means(i, bw, bh)).collect();
        let ref_blocks = block_means(&reference, bw, bh);
        let (mut z2, mut noisy) = (0.0, 0);
        for b in 0..ref_blocks.len() {
            let (m, v) = mean_var(&blocks.iter().map(|bl| bl[b]).collect::<Vec<_>>());
            if v == 0.0 {
                continue;
            }
            z2 += (m - ref_blocks[b]).powi(2) / (v / k + ref_var);
            noisy += 1;
        }
        let mean_z2 = z2 / noisy as f64;
        let totals: Vec<f64> = blocks
            .iter()
            .map(|bl| bl.iter().sum::<f64>() / bl.len() as f64)
            .collect();
        let (m, v) = mean_var(&totals);
        let ref_total = ref_blocks.iter().sum::<f64>() / ref_blocks.len() as f64;
        let z_total = (m - ref_total) / (v / k + ref_var).sqrt();
        println!(
            "{id}: mean z² = {mean_z2:.3} over {noisy} noisy blocks, whole-image z = {z_total:.2}"
        );
        assert!(noisy >= 6, "{id}: only {noisy} blocks vary");
        assert!(mean_z2 < 2.0, "{id}: mean z² = {mean_z2}");
        assert!(z_total.abs() < 4.0, "{id}: whole-image z = {z_total}");
    }
}

fn render(
    scene: &Scene,
    w: usize,
    h: usize,
    offsets: Offsets,
    seed: u64,
    passes: u64,
) -> LinearImage {
    let mut r = Renderer::new(scene, w, h, offsets, seed).unwrap();
    let stats = r.add_passes(passes).unwrap();
    assert_eq!(stats.non_finite, 0, "{}", scene.name);
    r.image()
}

#[test]
fn renders_are_reproducible_by_seed_whatever_the_thread_count() {
    for id in SceneId::ALL {
        let scene = id.scene();
        let offsets = Offsets::White { seed: 3 };
        let a = render(&scene, 20, 14, offsets.clone(), 8, 3);
        let one_thread = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let b = one_thread.install(|| render(&scene, 20, 14, offsets.clone(), 8, 3));
        assert_eq!(a, b, "{id}");
        assert_ne!(a, render(&scene, 20, 14, offsets, 9, 3), "{id}");
    }
}

#[test]
fn each_scene_takes_a_mask_of_exactly_its_dimension() {
    for id in SceneId::ALL {
        let scene = id.scene();
        let d = scene.dim();
        let good = Mask::stratified(8, 8, d, 1).unwrap();
        assert!(
            Renderer::new(&scene, 16, 16, Offsets::Blue(good), 0).is_ok(),
            "{id}"
        );
        let bad = Mask::stratified(8, 8, d % 8 + 1, 1).unwrap();
        let e = Renderer::new(&scene, 16, 16, Offsets::Blue(bad), 0)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("mask dimension") && e.contains(&format!("d = {d}")),
            "{id}: {e}"
        );
    }
    assert_eq!(SceneId::MotionBlur.scene().dim(), 1);
}

fn assert_finite_and_measurable(img: &LinearImage, reference: &LinearImage, what: &str) {
    assert!(img.data.iter().all(|v| v.is_finite()), "{what}");
    let m = measure(img, reference, 1.0).unwrap();
    assert!(
        m.rmse.is_finite() && m.lowpass_rmse.is_finite(),
        "{what}: {m:?}"
    );
}

/// A dimension made degenerate has no effect: one pass already equals the converged image.
fn assert_noise_free(scene: &Scene, what: &str) {
    let one = render(scene, 24, 16, Offsets::White { seed: 1 }, 2, 1);
    let reference = render_reference(scene, 24, 16, 64, 5).unwrap();
    assert_finite_and_measurable(&one, &reference, what);
    let e = rmse(&one, &reference).unwrap();
    assert!(e < 1e-5, "{what}: rmse {e}");
    assert!(one.data.iter().any(|&v| v > 0.01), "{what}: image is black");
}

#[test]
fn zero_area_light_is_the_point_light_limit_and_a_tiny_bright_light_converges_to_it() {
    let mut point = SceneId::SoftShadows.scene();
    point.light.as_mut().unwrap().size = Vec2::ZERO;
    assert_noise_free(&point, "zero-area light");
    // A 1 mm light of the same power: radiance ≈ 8.6e6, no fireflies with light sampling, and
    // its image differs from the point light's by far less than the soft light's does.
    let mut tiny = SceneId::SoftShadows.scene();
    tiny.light.as_mut().unwrap().size = Vec2::splat(1e-3);
    let soft = render(&SceneId::SoftShadows.scene(), 24, 16, Offsets::None, 1, 16);
    let tiny_img = render(&tiny, 24, 16, Offsets::White { seed: 2 }, 1, 4);
    let point_img = render(&point, 24, 16, Offsets::None, 1, 1);
    assert_finite_and_measurable(&tiny_img, &point_img, "tiny light");
    let tiny_err = rmse(&tiny_img, &point_img).unwrap();
    let soft_err = rmse(&soft, &point_img).unwrap();
    assert!(
        tiny_err < 0.02 * soft_err,
        "tiny {tiny_err} vs soft {soft_err}"
    );
}

#[test]
fn lens_radius_zero_and_zero_motion_are_noise_free() {
    let mut pinhole = SceneId::DepthOfField.scene();
    pinhole.camera.lens.as_mut().unwrap().radius = 0.0;
    assert_noise_free(&pinhole, "lens radius 0");
    let mut still = SceneId::MotionBlur.scene();
    for s in &mut still.surfaces {
        if let Some(v) = s.velocity.as_mut() {
            *v = Vec3::ZERO;
        }
    }
    assert_noise_free(&still, "zero motion");
}

#[test]
fn grazing_light_and_grazing_view_stay_finite() {
    // A light whose normal is almost parallel to the floor and a camera skimming the floor.
    let mut scene = SceneId::SoftShadows.scene();
    let light = scene.light.as_mut().unwrap();
    light.normal = Vec3::new(1.0, -1e-4, 0.0);
    light.tangent = Vec3::Z;
    light.center = Vec3::new(-0.95, 1.0, 0.0);
    scene.camera.position = Vec3::new(0.0, 1e-4, 3.8);
    scene.camera.look_at = Vec3::new(0.0, 1e-4, 0.0);
    let img = render(&scene, 24, 16, Offsets::White { seed: 4 }, 3, 4);
    let reference = render_reference(&scene, 24, 16, 64, 5).unwrap();
    assert_finite_and_measurable(&img, &reference, "grazing");
    assert!(
        img.data.iter().any(|&v| v > 0.01),
        "grazing: image is black"
    );
}

fn metrics_at(
    scene: &Scene,
    reference: &LinearImage,
    offsets: Offsets,
    spp: usize,
) -> ErrorMetrics {
    let (w, h) = (reference.width, reference.height);
    let mut r = Renderer::new(scene, w, h, offsets, 1)
        .unwrap()
        .with_pattern_size(spp)
        .unwrap();
    r.add_passes(spp as u64);
    measure(&r.image(), reference, 1.0).unwrap()
}

/// The paper's claim on the default scene with a 128×128 d = 2 annealed mask: at 1 spp the
/// same error magnitude as white offsets (RMSE within ±10%) but far less low-frequency error
/// (low-pass RMSE ≤ 0.75× white's), and at 9 spp (a 3×3 jittered pattern) low-pass RMSE
/// still below white's. Same pattern seed for both, so only the offsets differ.
#[test]
fn blue_offsets_keep_the_error_magnitude_and_lower_the_low_pass_error() {
    let scene = SceneId::SoftShadows.scene();
    // Cached under Cargo's per-target test folder, so the annealing (minutes unoptimised) runs
    // once; the key covers every generation parameter.
    let cache = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render-masks");
    let spec = blue_mask_spec(2, 128, 1);
    let mask = blue_mask(&spec, Some(&cache)).unwrap();
    assert_eq!((mask.width(), mask.height(), mask.dim()), (128, 128, 2));
    assert!(bluenoise::render::blue_mask_path(&cache, &spec).exists());
    // A second call reads the cached file and gets the same mask.
    assert_eq!(blue_mask(&spec, Some(&cache)).unwrap(), mask);
    let reference = render_reference(&scene, 128, 128, 1024, 7).unwrap();
    let mut ratios = Vec::new();
    for spp in [1, 9] {
        let blue = metrics_at(&scene, &reference, Offsets::Blue(mask.clone()), spp);
        let white = metrics_at(&scene, &reference, Offsets::White { seed: 2 }, spp);
        let (r, l) = (
            blue.rmse / white.rmse,
            blue.lowpass_rmse / white.lowpass_rmse,
        );
        println!(
            "soft-shadows 128x128, {spp} spp: blue/white RMSE = {r:.3}, low-pass RMSE = {l:.3} \
             (blue {:.5}/{:.5}, white {:.5}/{:.5})",
            blue.rmse, blue.lowpass_rmse, white.rmse, white.lowpass_rmse
        );
        ratios.push((r, l));
    }
    let ((r1, l1), (_, l9)) = (ratios[0], ratios[1]);
    assert!((0.9..=1.1).contains(&r1), "1 spp RMSE ratio {r1}");
    assert!(l1 <= 0.75, "1 spp low-pass RMSE ratio {l1}");
    assert!(l9 < 1.0, "9 spp low-pass RMSE ratio {l9}");
}

#[test]
fn a_one_dimensional_scene_is_given_a_one_dimensional_mask() {
    let scene = SceneId::MotionBlur.scene();
    let mask = blue_mask(&blue_mask_spec(scene.dim(), 32, 3), None).unwrap();
    assert_eq!(mask.dim(), 1);
    let mut r = Renderer::new(&scene, 40, 24, Offsets::Blue(mask), 0).unwrap();
    assert_eq!(r.add_pass().non_finite, 0);
}
