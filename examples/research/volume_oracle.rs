//! How far below golden could a volume of `generate --energy error --frames T` go on a scene?
//! The oracle ([`bluenoise::render::oracle_volume`]) arranges the same time lattice's base
//! values over the whole image on the scene's own accumulated error; the error volume arranges
//! a 64² tile on test integrands. Both, and golden (the blue mask shifted by R_d each frame),
//! render 64 frames at 1 spp under ema:0.1; the low-pass RMSE and RMSE over frames 16–63 per
//! seed, and their ratios to golden's. Behind BENCHMARKS.md "Noise over time".
//!
//! `cargo run --release --features research --example volume_oracle -- [SCENE ...] [--seeds N]
//! [--first-seed S] [--attempts A]` (A: the oracle's swap attempts per pixel, 32 by default)

use bluenoise::render::{
    blue_mask, blue_mask_spec, measure_frames, oracle_volume, Accumulate, FrameMethod,
    FrameRenderer, ReferenceCache, SceneId, VolumeOracleSpec, DEFAULT_REFERENCE_SPP,
};
use bluenoise::sampling::{ErrorVolumeOptimiser, ErrorVolumeSpec, KeySpec};
use std::time::Instant;

const SIDE: usize = 256;
const FRAMES: usize = 64;
const FIRST: usize = 16;

/// Root mean squares of low-pass RMSE and RMSE over frames FIRST.. of one sequence.
fn figures(
    scene: &bluenoise::render::Scene,
    method: FrameMethod,
    seed: u64,
    reference: &bluenoise::render::LinearImage,
) -> (f64, f64) {
    let mut r = FrameRenderer::new(
        scene,
        SIDE,
        SIDE,
        1,
        method,
        Accumulate::ema(0.1).unwrap(),
        seed,
    )
    .unwrap();
    let records = measure_frames(&mut r, FRAMES, reference, 1.0).unwrap();
    let rms = |f: &dyn Fn(&bluenoise::render::FrameRecord) -> f64| {
        let tail = &records[FIRST..];
        (tail.iter().map(|r| f(r).powi(2)).sum::<f64>() / tail.len() as f64).sqrt()
    };
    (
        rms(&|r| r.accumulated.lowpass_rmse),
        rms(&|r| r.accumulated.rmse),
    )
}

fn main() {
    let mut scenes = Vec::new();
    let mut seeds = 2u64;
    let mut first_seed = 1u64;
    let mut attempts = VolumeOracleSpec::new(1).attempts_per_pixel;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--seeds" {
            seeds = args.next().and_then(|n| n.parse().ok()).expect("--seeds N");
        } else if a == "--first-seed" {
            first_seed = args
                .next()
                .and_then(|n| n.parse().ok())
                .expect("--first-seed S");
        } else if a == "--attempts" {
            attempts = args
                .next()
                .and_then(|n| n.parse().ok())
                .expect("--attempts A");
        } else {
            scenes.push(a.parse::<SceneId>().expect("a built-in scene"));
        }
    }
    if scenes.is_empty() {
        scenes.push(SceneId::DepthOfField);
    }
    let cache = ReferenceCache::new(".bluenoise-cache/references");
    for id in scenes {
        let scene = id.scene();
        let dim = scene.dim();
        let (reference, _) = cache
            .get_or_render(&scene, SIDE, SIDE, DEFAULT_REFERENCE_SPP, 1)
            .unwrap();
        let mut ratios = (Vec::new(), Vec::new());
        for seed in first_seed..first_seed + seeds {
            let golden = blue_mask(&blue_mask_spec(dim, 128, seed), None).unwrap();
            let spec = ErrorVolumeSpec {
                anneal: KeySpec {
                    dim,
                    seed,
                    ..ErrorVolumeSpec::default().anneal
                },
                ..ErrorVolumeSpec::default()
            };
            let mut tile = ErrorVolumeOptimiser::new(&spec).unwrap();
            tile.run();
            let start = Instant::now();
            let spec = VolumeOracleSpec {
                attempts_per_pixel: attempts,
                ..VolumeOracleSpec::new(seed)
            };
            let oracle = oracle_volume(&scene, &reference, &spec).unwrap();
            let oracle_seconds = start.elapsed().as_secs_f64();
            let g = figures(&scene, FrameMethod::Golden(golden), seed, &reference);
            let e = figures(&scene, FrameMethod::Volume(tile.volume()), seed, &reference);
            let o = figures(&scene, FrameMethod::Volume(oracle), seed, &reference);
            println!(
                "{} seed {seed}: low-pass golden {:.5} error volume {:.5} ({:.3}x) oracle {:.5} ({:.3}x); \
                 RMSE golden {:.5} error volume {:.3}x oracle {:.3}x; oracle {oracle_seconds:.1} s",
                scene.name,
                g.0,
                e.0,
                e.0 / g.0,
                o.0,
                o.0 / g.0,
                g.1,
                e.1 / g.1,
                o.1 / g.1
            );
            ratios.0.push(e.0 / g.0);
            ratios.1.push(o.0 / g.0);
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        println!(
            "{}: low-pass / golden, mean of {seeds}: error volume {:.3}, oracle {:.3}",
            scene.name,
            mean(&ratios.0),
            mean(&ratios.1)
        );
    }
}
