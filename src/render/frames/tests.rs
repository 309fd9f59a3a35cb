//! Tests of frame sequences against the documented formulas and the progressive renderer.

use super::*;
use crate::mask::{unit_f32, Mask, Volume};
use crate::render::integrator::Prepared;
use crate::render::{Renderer, SceneId};
use crate::rng::{derive_seed, Rng};
use crate::sampling::{wrap_add, Heitz2019, Offsets, PixelSamples, Sampler, SobolKeys};

const W: usize = 13;
const H: usize = 9;

fn masks(dim: usize) -> (Mask, Volume) {
    let mask = Mask::stratified(5, 4, dim, 3).unwrap();
    let slices: Vec<Mask> = (0..3)
        .map(|s| Mask::white(5, 4, dim, 10 + s).unwrap())
        .collect();
    (mask, Volume::from_slices(&slices).unwrap())
}

/// Every offset method, for a scene of dimension `dim`.
fn offset_methods(dim: usize) -> Vec<FrameMethod> {
    let (mask, volume) = masks(dim);
    vec![
        FrameMethod::White { seed: 42 },
        FrameMethod::Static(mask.clone()),
        FrameMethod::Golden(mask),
        FrameMethod::Volume(volume),
    ]
}

/// The module docs' formula for sample j of pixel (x, y) at frame t, written out afresh.
fn documented_sample(
    method: &FrameMethod,
    (x, y, t, j): (usize, usize, u64, usize),
    (k, dim, shift): (usize, usize, (usize, usize)),
) -> Vec<f32> {
    let alpha = rd_alpha(dim);
    let frac = |n: u64, a: f64| unit_f32((n as f64 * a).fract());
    let (xs, ys) = (x + shift.0, y + shift.1);
    let offset: Vec<f32> = match method {
        FrameMethod::White { seed } => {
            let mut rng = Rng::new(derive_seed(*seed, t));
            let table: Vec<f32> = (0..W * H * dim).map(|_| rng.next_f32()).collect();
            let i = ((ys % H) * W + xs % W) * dim;
            table[i..i + dim].to_vec()
        }
        FrameMethod::Static(m) => m.at_wrapped(xs as i64, ys as i64).to_vec(),
        FrameMethod::Golden(m) => m
            .at_wrapped(xs as i64, ys as i64)
            .iter()
            .zip(&alpha)
            .map(|(&v, &a)| wrap_add(v, frac(t * k as u64, a)))
            .collect(),
        FrameMethod::Volume(v) => v.at_wrapped(xs as i64, ys as i64, t as i64).to_vec(),
        FrameMethod::Sampler(_) => unreachable!("not an offset method"),
    };
    offset
        .iter()
        .zip(&alpha)
        .map(|(&o, &a)| wrap_add(o, frac(j as u64, a)))
        .collect()
}

#[test]
fn every_offset_methods_pixels_equal_the_documented_formula() {
    // For every scene's d, every offset method, k = 1 and 2, a shift or none: the sample the
    // renderer reports is the formula's, and the raw frame's pixel is the integrator's radiance
    // of those samples (their f64 mean), bit for bit.
    for id in [
        SceneId::SoftShadows,
        SceneId::MotionBlur,
        SceneId::AreaLightDof,
    ] {
        let scene = id.scene();
        let dim = scene.dim();
        let prepared = Prepared::new(&scene, W, H);
        for method in offset_methods(dim) {
            for (k, shift) in [(1, (0, 0)), (2, (3, 7))] {
                let mut r =
                    FrameRenderer::new(&scene, W, H, k, method.clone(), Accumulate::None, 5)
                        .unwrap()
                        .with_shift(shift.0, shift.1);
                for t in 0..5u64 {
                    r.render_frame();
                    let raw = r.raw_image();
                    for (x, y) in [(0, 0), (4, 3), (12, 8), (7, 1)] {
                        let mut sum = [0.0f64; 3];
                        for j in 0..k {
                            let want = documented_sample(&method, (x, y, t, j), (k, dim, shift));
                            let mut got = [0.0f32; 8];
                            r.sample(x, y, t, j, &mut got);
                            assert_eq!(&got[..dim], &want[..], "{id} {} t={t}", method.label());
                            let hit = prepared
                                .caches_primary_hits()
                                .then(|| prepared.static_hit(&prepared.pinhole_ray(x, y, W, H)));
                            let c = prepared.radiance(x, y, W, H, hit.as_ref(), &want);
                            sum[0] += c.x as f64;
                            sum[1] += c.y as f64;
                            sum[2] += c.z as f64;
                        }
                        let i = (y * W + x) * 3;
                        for (ch, total) in sum.iter().enumerate() {
                            let v = (total * (1.0 / k as f64)) as f32;
                            assert_eq!(raw.data[i + ch], v, "{id} {} t={t}", method.label());
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn golden_shift_adds_t_over_phi_at_one_spp_and_static_repeats_its_frame() {
    let scene = SceneId::MotionBlur.scene(); // d = 1
    let (mask, _) = masks(1);
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let golden = FrameRenderer::new(
        &scene,
        W,
        H,
        1,
        FrameMethod::Golden(mask.clone()),
        Accumulate::None,
        1,
    )
    .unwrap();
    let mut s = [0.0f32; 1];
    for t in 0..20u64 {
        golden.sample(2, 3, t, 0, &mut s);
        let want = wrap_add(mask.at_wrapped(2, 3)[0], unit_f32((t as f64 / phi).fract()));
        assert_eq!(s[0], want, "t = {t}");
    }
    let mut fixed = FrameRenderer::new(
        &scene,
        W,
        H,
        1,
        FrameMethod::Static(mask),
        Accumulate::None,
        1,
    )
    .unwrap();
    fixed.render_frame();
    let first = fixed.raw_image();
    fixed.render_frame();
    assert_eq!(fixed.raw_image(), first);
    // White offsets change from frame to frame.
    let mut white = FrameRenderer::new(
        &scene,
        W,
        H,
        1,
        FrameMethod::White { seed: 2 },
        Accumulate::None,
        1,
    )
    .unwrap();
    white.render_frame();
    let first = white.raw_image();
    white.render_frame();
    assert_ne!(white.raw_image(), first);
}

#[test]
fn a_samplers_frame_t_takes_its_samples_t_k_to_t_k_plus_k_minus_1() {
    let scene = SceneId::SoftShadows.scene();
    let sampler = Sampler::Sobol(SobolKeys::new(8, 8, 2, 4, 3).unwrap());
    let r = FrameRenderer::new(
        &scene,
        W,
        H,
        3,
        FrameMethod::Sampler(sampler.clone()),
        Accumulate::Mean,
        9,
    )
    .unwrap()
    .with_shift(2, 5);
    let mut samples = PixelSamples::new(sampler, W, H, 2, crate::render::DEFAULT_PATTERN_SIZE, 9)
        .unwrap()
        .with_shift(2, 5);
    let (mut got, mut want) = ([0.0f32; 2], [0.0f32; 2]);
    for t in 0..6u64 {
        for j in 0..3 {
            samples.prepare(t * 3 + j as u64);
            samples.sample(6, 4, t * 3 + j as u64, &mut want);
            r.sample(6, 4, t, j, &mut got);
            assert_eq!(got, want, "t = {t}, j = {j}");
        }
    }
}

#[test]
fn mean_accumulation_equals_the_progressive_renderer_bit_for_bit() {
    let scene = SceneId::SoftShadows.scene();
    let mask = Mask::stratified(8, 8, 2, 1).unwrap();
    let samplers = [
        Sampler::Shifted(Offsets::Blue(mask)),
        Sampler::Shifted(Offsets::White { seed: 4 }),
        Sampler::Sobol(SobolKeys::new(8, 8, 2, 16, 3).unwrap()),
        Sampler::Heitz2019(Heitz2019::new(4).unwrap()),
    ];
    for sampler in samplers {
        for k in [1, 3] {
            let mut frames = FrameRenderer::new(
                &scene,
                W,
                H,
                k,
                FrameMethod::Sampler(sampler.clone()),
                Accumulate::Mean,
                11,
            )
            .unwrap()
            .with_shift(1, 2);
            let mut still = Renderer::with_sampler(&scene, W, H, sampler.clone(), 11)
                .unwrap()
                .with_sampler_shift(1, 2);
            // 7 frames of 3 cross the 16-point pattern's block boundary.
            for _ in 0..7 {
                frames.render_frame();
                still.add_passes(k as u64);
                assert_eq!(frames.image(), still.image(), "{} k = {k}", sampler.label());
            }
        }
    }
}

#[test]
fn frames_do_not_depend_on_the_thread_count() {
    let scene = SceneId::DepthOfField.scene();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (mask, _) = masks(2);
            let mut r = FrameRenderer::new(
                &scene,
                W,
                H,
                2,
                FrameMethod::Golden(mask),
                Accumulate::ema(0.2).unwrap(),
                3,
            )
            .unwrap();
            for _ in 0..4 {
                r.render_frame();
            }
            r.image()
        })
    };
    assert_eq!(run(1), run(3));
}

#[test]
fn ema_of_the_renderer_folds_raw_frames_with_alpha() {
    // The accumulated image of an EMA is (1 − α) · previous + α · raw; the raw frames are f32
    // roundings of the f64 values folded in, so each value may differ by a rounding of the raw
    // frame (2^-24 relative) and of the image: 1e-6 relative is a safe bound.
    let scene = SceneId::AmbientOcclusion.scene();
    let alpha = 0.25;
    let mut r = FrameRenderer::new(
        &scene,
        W,
        H,
        1,
        FrameMethod::White { seed: 8 },
        Accumulate::ema(alpha).unwrap(),
        2,
    )
    .unwrap();
    r.render_frame();
    let mut acc: Vec<f64> = r.image().data.iter().map(|&v| v as f64).collect();
    assert_eq!(r.image(), r.raw_image());
    for _ in 1..6 {
        r.render_frame();
        let raw = r.raw_image();
        for (a, &v) in acc.iter_mut().zip(&raw.data) {
            *a = (1.0 - alpha) * *a + alpha * v as f64;
        }
        for (&got, &want) in r.image().data.iter().zip(&acc) {
            assert!(
                (got as f64 - want).abs() <= 1e-6 * want.abs().max(1e-3),
                "{got} vs {want}"
            );
        }
    }
}

#[test]
fn bad_input_is_refused_by_name() {
    let scene = SceneId::SoftShadows.scene();
    let new = |k: usize, m: FrameMethod, a: Accumulate| {
        FrameRenderer::new(&scene, W, H, k, m, a, 1)
            .unwrap_err()
            .to_string()
    };
    let white = FrameMethod::White { seed: 1 };
    let e = new(0, white.clone(), Accumulate::Mean);
    assert!(e.contains("spp = 0"), "{e}");
    let e = new(1, white.clone(), Accumulate::Ema { alpha: 0.0 });
    assert!(e.contains("alpha = 0"), "{e}");
    let e = new(1, white.clone(), Accumulate::Ema { alpha: 1.5 });
    assert!(e.contains("alpha = 1.5"), "{e}");
    let (_, volume) = masks(1);
    let e = new(1, FrameMethod::Volume(volume), Accumulate::Mean);
    assert!(e.contains("volume dimension = 1"), "{e}");
    let (mask, _) = masks(4);
    let e = new(1, FrameMethod::Golden(mask), Accumulate::Mean);
    assert!(e.contains("mask dimension = 4"), "{e}");
    let mut r = FrameRenderer::new(&scene, W, H, 1, white, Accumulate::Mean, 1).unwrap();
    let reference = crate::render::LinearImage::black(W, H);
    let e = measure_frames(&mut r, 0, &reference, 1.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("frames = 0"), "{e}");
}

#[test]
fn measured_frames_carry_flicker_from_the_second_frame_on() {
    let scene = SceneId::SoftShadows.scene();
    let mut r = FrameRenderer::new(
        &scene,
        W,
        H,
        1,
        FrameMethod::White { seed: 3 },
        Accumulate::None,
        1,
    )
    .unwrap();
    let reference = crate::render::render_reference(&scene, W, H, 64, 1).unwrap();
    let records = measure_frames(&mut r, 3, &reference, 1.0).unwrap();
    assert_eq!(records.len(), 3);
    assert!(records[0].flicker.is_none() && records[0].raw_flicker.is_none());
    for rec in &records[1..] {
        // No accumulation: the accumulated image is the raw frame.
        assert_eq!(rec.flicker, rec.raw_flicker);
        assert_eq!(rec.accumulated, rec.raw);
        assert!(rec.flicker.unwrap() > 0.0);
    }
    assert_eq!(
        records.iter().map(|r| r.frame).collect::<Vec<_>>(),
        [0, 1, 2]
    );
    let (a, b) = (reference.clone(), reference);
    assert_eq!(flicker(&a, &b).unwrap(), 0.0);
}
