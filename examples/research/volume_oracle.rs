//! How far below golden could a volume of `generate --energy error --frames T` go on a scene?
//! The oracle ([`bluenoise::render::oracle_volume`]) arranges the same time lattice's base
//! values over the whole image on the scene's own accumulated error; the error volume arranges
//! a 64² tile on test integrands. Both, and golden (the blue mask shifted by R_d each frame),
//! render 64 frames at 1 spp under ema:0.1; the low-pass RMSE and RMSE over frames 16–63 per
//! seed, and their ratios to golden's. Behind BENCHMARKS.md "Noise over time".
//!
//! With `--tile S` a third arrangement: the same base values in an S² tile repeated over the
//! image, arranged on the scene's error (every copy of a swapped pixel rendered): the lowest an
//! S² tile of this family reaches on the scene, so a bound for every a-priori tile of that size
//! (the error volume's is 64²), as far as the search finds.
//!
//! `cargo run --release --features research --example volume_oracle -- [SCENE ...] [--seeds N]
//! [--first-seed S] [--attempts A] [--tile S [--alignments K] [--tile-only]]` (A: the oracles'
//! swap attempts per pixel, 32 by default; K: the alignments of the image the tile is arranged
//! for at once, 1 by default, see `VolumeOracleSpec::alignments`; `--tile-only` leaves out the
//! image-sized oracle). The tile oracle is measured at its first alignment and at three others.

use bluenoise::render::{
    blue_mask, blue_mask_spec, measure_frames, oracle_volume, Accumulate, FrameMethod,
    FrameRenderer, ReferenceCache, SceneId, VolumeOracleSpec, DEFAULT_REFERENCE_SPP,
};
use bluenoise::sampling::{ErrorVolumeOptimiser, ErrorVolumeSpec, KeySpec};
use std::time::Instant;

const SIDE: usize = 256;
const FRAMES: usize = 64;
const FIRST: usize = 16;

/// Shifts (pixels) at which the tile oracle is measured besides the alignment it was made at:
/// none a multiple of 64, so each puts other parts of the image under each tile pixel.
const SHIFTS: [(usize, usize); 3] = [(17, 43), (29, 5), (51, 60)];

/// Root mean squares of low-pass RMSE and RMSE over frames FIRST.. of one sequence.
fn figures(
    scene: &bluenoise::render::Scene,
    method: FrameMethod,
    seed: u64,
    reference: &bluenoise::render::LinearImage,
) -> (f64, f64) {
    figures_at(scene, method, seed, reference, (0, 0))
}

/// [`figures`] with the method's values read `shift` pixels away.
fn figures_at(
    scene: &bluenoise::render::Scene,
    method: FrameMethod,
    seed: u64,
    reference: &bluenoise::render::LinearImage,
    shift: (usize, usize),
) -> (f64, f64) {
    let r = FrameRenderer::new(
        scene,
        SIDE,
        SIDE,
        1,
        method,
        Accumulate::ema(0.1).unwrap(),
        seed,
    )
    .unwrap();
    let mut r = r.with_shift(shift.0, shift.1);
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
    let mut tile_side = None;
    let mut image_oracle = true;
    let mut alignments = 1usize;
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
        } else if a == "--alignments" {
            alignments = args
                .next()
                .and_then(|n| n.parse().ok())
                .expect("--alignments K");
        } else if a == "--tile-only" {
            image_oracle = false;
        } else if a == "--tile" {
            tile_side = Some(
                args.next()
                    .and_then(|n| n.parse::<usize>().ok())
                    .expect("--tile S"),
            );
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
        let mut ratios = (Vec::new(), Vec::new(), Vec::new());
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
            let spec = VolumeOracleSpec {
                attempts_per_pixel: attempts,
                ..VolumeOracleSpec::new(seed)
            };
            let g = figures(
                &scene,
                FrameMethod::Golden(golden.clone()),
                seed,
                &reference,
            );
            let e = figures(&scene, FrameMethod::Volume(tile.volume()), seed, &reference);
            if image_oracle {
                let start = Instant::now();
                let oracle = oracle_volume(&scene, &reference, &spec).unwrap();
                let oracle_seconds = start.elapsed().as_secs_f64();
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
                ratios.1.push(o.0 / g.0);
            } else {
                println!(
                    "{} seed {seed}: low-pass golden {:.5} error volume {:.5} ({:.3}x); RMSE error volume {:.3}x",
                    scene.name,
                    g.0,
                    e.0,
                    e.0 / g.0,
                    e.1 / g.1
                );
            }
            ratios.0.push(e.0 / g.0);
            if let Some(side) = tile_side {
                let start = Instant::now();
                let spec = VolumeOracleSpec {
                    tile: Some(side),
                    alignments,
                    ..spec
                };
                let tiled = oracle_volume(&scene, &reference, &spec).unwrap();
                let seconds = start.elapsed().as_secs_f64();
                let t = figures(&scene, FrameMethod::Volume(tiled.clone()), seed, &reference);
                // Shifted, against the error volume and golden shifted alike.
                let shifted: Vec<f64> = SHIFTS
                    .iter()
                    .map(|&at| {
                        let t = figures_at(
                            &scene,
                            FrameMethod::Volume(tiled.clone()),
                            seed,
                            &reference,
                            at,
                        );
                        let g = figures_at(
                            &scene,
                            FrameMethod::Golden(golden.clone()),
                            seed,
                            &reference,
                            at,
                        );
                        t.0 / g.0
                    })
                    .collect();
                println!(
                    "{} seed {seed}: {side}² tile oracle low-pass {:.5} ({:.3}x golden), RMSE {:.3}x golden; \
                     shifted {SHIFTS:?}: {shifted:.3?}x golden's; {seconds:.1} s",
                    scene.name,
                    t.0,
                    t.0 / g.0,
                    t.1 / g.1
                );
                ratios.2.push(t.0 / g.0);
            }
        }
        let mean = |name: &str, v: &[f64]| {
            if v.is_empty() {
                String::new()
            } else {
                format!(", {name} {:.3}", v.iter().sum::<f64>() / v.len() as f64)
            }
        };
        println!(
            "{}: low-pass / golden, mean of {seeds}{}{}{}",
            scene.name,
            mean("error volume", &ratios.0),
            mean("oracle", &ratios.1),
            mean("tile oracle", &ratios.2)
        );
    }
}
