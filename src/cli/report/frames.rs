//! `bluenoise report --frames N`: per-frame errors of frame sequences, one per method and spp,
//! against the reference. Writes `frames.csv` (scene, method, accumulate, spp, frame, rmse,
//! lowpass_rmse, flicker, raw_rmse, raw_lowpass_rmse, raw_flicker, repeats: root mean squares
//! over the repeats; flicker empty at frame 0), `frames-summary.md` (each method over frames
//! `--from`..N, with ratios to white and golden ± standard errors, and the volume targets),
//! log-log plots of each figure against the frame (`frames-{lowpass,rmse,flicker}-Kspp.png`,
//! accumulated solid, raw dashed) and `frames-images.png` (every method's last accumulated
//! frame, the reference last).

use std::fmt::Write as _;

use anyhow::{bail, Context};
use image::{Rgb, RgbImage};

use super::plot::{log_log_plot, Series};
use super::{ratio_cell, repeat_setup, rms, Args, COLORS};
use crate::cli::frames::{MethodChoice, MethodContext};
use crate::cli::render::load_scene;
use crate::render::{measure_frames, FrameRecord, FrameRenderer, ReferenceCache};

/// Methods measured when `--methods` is not given (and `volume` when `--volume` is).
const DEFAULT_METHODS: [&str; 5] = ["white", "static", "golden", "progressive", "heitz2019"];

/// One method at one spp: every repeat's records.
struct Run {
    method: String,
    spp: usize,
    /// Per repeat, the records of frames 0..N.
    repeats: Vec<Vec<FrameRecord>>,
    /// Mean seconds per frame.
    seconds: f64,
    /// Repeat 0's last accumulated frame.
    image: RgbImage,
}

/// A figure of a record: accumulated or raw RMSE, low-pass RMSE, flicker.
type Figure = fn(&FrameRecord) -> Option<f64>;

const FIGURES: [(&str, Figure); 6] = [
    ("rmse", |r| Some(r.accumulated.rmse)),
    ("lowpass_rmse", |r| Some(r.accumulated.lowpass_rmse)),
    ("flicker", |r| r.flicker),
    ("raw_rmse", |r| Some(r.raw.rmse)),
    ("raw_lowpass_rmse", |r| Some(r.raw.lowpass_rmse)),
    ("raw_flicker", |r| r.raw_flicker),
];

impl Run {
    /// Per repeat: the RMS over frames `from..` of `figure` (frames without it left out).
    fn window(&self, from: usize, figure: Figure) -> Vec<f64> {
        self.repeats
            .iter()
            .map(|recs| rms(recs.iter().skip(from).filter_map(figure)))
            .collect()
    }

    /// RMS over the repeats of `figure` at frame `t` (none if no repeat has it).
    fn at(&self, t: usize, figure: Figure) -> Option<f64> {
        let values: Vec<f64> = self.repeats.iter().filter_map(|r| figure(&r[t])).collect();
        (!values.is_empty()).then(|| rms(values.into_iter()))
    }
}

/// Runs `report --frames N` (the flags are checked before anything is rendered).
pub(super) fn run(args: &Args, frames: usize) -> anyhow::Result<()> {
    let scene = load_scene(&args.scene)?;
    let plan = args.sequence.plan(frames, scene.dim())?;
    if args.from >= frames {
        bail!("--from {}: must be below --frames {frames}", args.from);
    }
    let names: Vec<String> = if args.methods.is_empty() {
        let mut names: Vec<String> = DEFAULT_METHODS.iter().map(|s| s.to_string()).collect();
        if plan.volume.is_some() {
            names.insert(3, "volume".into());
        }
        names
    } else {
        args.methods.clone()
    };
    let choices = names
        .iter()
        .map(|n| MethodChoice::parse(n))
        .collect::<anyhow::Result<Vec<_>>>()?;
    if choices.contains(&MethodChoice::Volume) && plan.volume.is_none() {
        bail!("method = volume needs a volume: pass --volume FILE.npy");
    }
    let mask = match &args.mask {
        Some(path) => Some(crate::io::read_mask(path)?),
        None => None,
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let cache = ReferenceCache::new(args.cache.join("references"));
    let (w, h) = (args.width, args.height);
    let (reference, cached) = cache.get_or_render(&scene, w, h, args.reference_spp, args.seed)?;
    println!(
        "reference: {} {w}x{h} at {} spp ({}); {frames} frames, {}, {} repeats",
        scene.name,
        args.reference_spp,
        if cached {
            "cached"
        } else {
            "rendered and cached"
        },
        plan.accumulate,
        args.repeats
    );
    let mut runs = Vec::new();
    for &spp in &args.spp {
        let ctx = MethodContext {
            dim: scene.dim(),
            total_spp: frames.saturating_mul(spp),
            tile: args.mask_size,
            cache: &args.cache,
            keys: &args.keys,
            mask: mask.as_ref(),
            volume: plan.volume.as_ref(),
        };
        for choice in &choices {
            let mut repeats = Vec::with_capacity(args.repeats);
            let (mut seconds, mut image) = (0.0, None);
            for r in 0..args.repeats {
                let (seed, (dx, dy)) = repeat_setup(args.seed, r, w, h);
                let method = ctx.method(choice, seed)?;
                let mut renderer =
                    FrameRenderer::new(&scene, w, h, spp, method, plan.accumulate, seed)?
                        .with_shift(dx, dy);
                let start = std::time::Instant::now();
                repeats.push(measure_frames(
                    &mut renderer,
                    frames,
                    &reference,
                    args.sigma,
                )?);
                seconds += start.elapsed().as_secs_f64();
                if r == 0 {
                    image = Some(renderer.image_srgb());
                }
            }
            let run = Run {
                method: choice.label(),
                spp,
                repeats,
                seconds: seconds / (args.repeats * frames) as f64,
                image: image.expect("at least one repeat"),
            };
            let figure = |f: Figure| rms(run.window(args.from, f).into_iter());
            println!(
                "{:<12} {spp:>3} spp: frames {}..{frames}: rmse {:.6}  lowpass {:.6}  flicker {:.6}",
                run.method,
                args.from,
                figure(FIGURES[0].1),
                figure(FIGURES[1].1),
                figure(FIGURES[2].1)
            );
            runs.push(run);
        }
    }
    let write = |name: &str, bytes: &[u8]| {
        let path = args.out.join(name);
        std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))
    };
    write(
        "frames.csv",
        csv(&scene.name, &plan.accumulate.to_string(), &runs)?.as_bytes(),
    )?;
    let summary = summary(
        &scene.name,
        args,
        frames,
        &plan.accumulate.to_string(),
        &runs,
    );
    print!("{summary}");
    write("frames-summary.md", summary.as_bytes())?;
    for &spp in &args.spp {
        plots(args, &scene.name, spp, &runs)?;
    }
    let images = side_by_side(&runs, reference.to_srgb(scene.exposure));
    let path = args.out.join("frames-images.png");
    images
        .save(&path)
        .with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {}", args.out.display());
    Ok(())
}

/// `frames.csv`: one line per method, spp and frame.
fn csv(scene: &str, accumulate: &str, runs: &[Run]) -> anyhow::Result<String> {
    let mut out = String::from("scene,method,accumulate,spp,frame");
    for (name, _) in FIGURES {
        out += ",";
        out += name;
    }
    out += ",repeats\n";
    for run in runs {
        for t in 0..run.repeats[0].len() {
            write!(out, "{scene},{},{accumulate},{},{t}", run.method, run.spp)?;
            for (_, f) in FIGURES {
                match run.at(t, f) {
                    Some(v) => write!(out, ",{v}")?,
                    None => out += ",",
                }
            }
            writeln!(out, ",{}", run.repeats.len())?;
        }
    }
    Ok(out)
}

/// Per spp a table of the methods over frames `from..N`, then the volume targets.
fn summary(scene: &str, args: &Args, frames: usize, accumulate: &str, runs: &[Run]) -> String {
    let from = args.from;
    let mut out = format!(
        "\n### {scene}, {accumulate}, frames {from}–{} of {frames}\n\n\
         Root mean squares over the frames and the {} repeats (seeds of their own, methods \
         shifted by random pixels); ratios ± the standard error of the per-repeat ratios.\n",
        frames - 1,
        args.repeats
    );
    let find = |m: &str, spp: usize| runs.iter().find(|r| r.method == m && r.spp == spp);
    let (low, rmse_f, flick) = (FIGURES[1].1, FIGURES[0].1, FIGURES[2].1);
    let ratio = |a: Option<&Run>, b: Option<&Run>, f: Figure| match (a, b) {
        (Some(a), Some(b)) => {
            let (ea, eb) = (a.window(from, f), b.window(from, f));
            let (ta, tb) = (rms(ea.iter().copied()), rms(eb.iter().copied()));
            ratio_cell(ta, tb, ea.into_iter(), eb.into_iter())
        }
        _ => " – |".to_string(),
    };
    for &spp in &args.spp {
        let _ = write!(
            out,
            "\n{spp} spp per frame:\n\n| method | RMSE | low-pass RMSE | flicker | raw low-pass \
             | low-pass / white | low-pass / golden | RMSE / golden | flicker / golden | ms per \
             frame |\n|---|---|---|---|---|---|---|---|---|---|\n"
        );
        let (white, golden) = (find("white", spp), find("golden", spp));
        for run in runs.iter().filter(|r| r.spp == spp) {
            let f = |g: Figure| rms(run.window(from, g).into_iter());
            let _ = writeln!(
                out,
                "| {} | {:.5} | {:.5} | {:.5} | {:.5} |{}{}{}{} {:.2} |",
                run.method,
                f(rmse_f),
                f(low),
                f(flick),
                f(FIGURES[4].1),
                ratio(Some(run), white, low),
                ratio(Some(run), golden, low),
                ratio(Some(run), golden, rmse_f),
                ratio(Some(run), golden, flick),
                1e3 * run.seconds
            );
        }
        match find("volume", spp) {
            Some(v) => {
                let _ = write!(
                    out,
                    "\nTargets of the volume at {spp} spp: low-pass / golden ≤ 0.85:{} \
                     low-pass / white ≤ 0.6:{} RMSE / golden ≤ 1.02:{} flicker / golden ≤ 1:{}\n",
                    ratio(Some(v), golden, low).trim_end_matches('|'),
                    ratio(Some(v), white, low).trim_end_matches('|'),
                    ratio(Some(v), golden, rmse_f).trim_end_matches('|'),
                    ratio(Some(v), golden, flick).trim_end_matches('|'),
                );
            }
            None => {
                let _ = write!(
                    out,
                    "\nNo volume given (--volume FILE.npy): the volume's targets are not \
                     measured.\n"
                );
            }
        }
    }
    out
}

/// The three plots of one spp: low-pass RMSE, RMSE and flicker against the frame (counted
/// from 1), accumulated solid and raw dashed.
fn plots(args: &Args, scene: &str, spp: usize, runs: &[Run]) -> anyhow::Result<()> {
    let pairs: [(&str, &str, usize, usize); 3] = [
        ("lowpass", "low-pass RMSE", 1, 4),
        ("rmse", "RMSE", 0, 3),
        ("flicker", "flicker (RMS change)", 2, 5),
    ];
    for (file, y_label, acc, raw) in pairs {
        let mut series = Vec::new();
        for (i, run) in runs.iter().filter(|r| r.spp == spp).enumerate() {
            for (which, dashed, f) in [("", false, FIGURES[acc].1), (" raw", true, FIGURES[raw].1)]
            {
                series.push(Series {
                    label: format!("{}{which}", run.method),
                    color: COLORS[i % COLORS.len()],
                    dashed,
                    points: (0..run.repeats[0].len())
                        .filter_map(|t| run.at(t, f).map(|v| ((t + 1) as f64, v)))
                        .collect(),
                });
            }
        }
        let title = format!("{scene} {}x{}, {spp} spp a frame", args.width, args.height);
        let img = log_log_plot(&title, "frame", y_label, &series);
        let path = args.out.join(format!("frames-{file}-{spp}spp.png"));
        img.save(&path)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// Every run's last accumulated frame in a grid (one row per spp), the reference last.
fn side_by_side(runs: &[Run], reference: RgbImage) -> RgbImage {
    let (w, h) = reference.dimensions();
    let gap = 4;
    let mut spps: Vec<usize> = runs.iter().map(|r| r.spp).collect();
    spps.dedup();
    let cols = runs.iter().filter(|r| r.spp == spps[0]).count() as u32 + 1;
    let mut out = RgbImage::from_pixel(
        cols * (w + gap) - gap,
        spps.len() as u32 * (h + gap) - gap,
        Rgb([255, 255, 255]),
    );
    let mut paste = |img: &RgbImage, col: u32, row: u32, text: &str| {
        super::paste_labelled(&mut out, img, (col * (w + gap), row * (h + gap)), text);
    };
    for (row, &spp) in spps.iter().enumerate() {
        let mut col = 0;
        for run in runs.iter().filter(|r| r.spp == spp) {
            paste(
                &run.image,
                col,
                row as u32,
                &format!("{} {spp} spp", run.method),
            );
            col += 1;
        }
        paste(&reference, col, row as u32, "reference");
    }
    out
}
