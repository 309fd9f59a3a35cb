//! `bluenoise report`: error against run time for several kinds of offsets on one scene. Writes
//! `results.csv` (scene, mask, spp, seconds, rmse, lowpass_rmse), `spectrum.csv` (the error's
//! radially averaged power spectrum per render), log-log plots `error_vs_time.png` and
//! `error_vs_spp.png`, and `images.png` (renders side by side, reference last).

mod font;
mod plot;

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{bail, Context};
use image::{Rgb, RgbImage};

use self::font::draw_text;
use self::plot::{log_log_plot, Series};
use super::render::{load_scene, MaskChoice};
use crate::render::{error_spectrum, measure, ReferenceCache, Renderer, DEFAULT_REFERENCE_SPP};

/// Arguments of `bluenoise report`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A built-in scene or a scene JSON file.
    #[arg(long, default_value = "soft-shadows")]
    pub scene: String,
    /// Samples per pixel to measure, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2,4,9,16,64")]
    pub spp: Vec<usize>,
    /// Offsets to compare, comma-separated: blue, white, none.
    #[arg(long, value_delimiter = ',', default_value = "blue,white")]
    pub masks: Vec<String>,
    /// A mask file to compare as well (its d must be the scene's).
    #[arg(long)]
    pub mask: Option<PathBuf>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 256)]
    pub width: usize,
    /// Image height in pixels.
    #[arg(long, default_value_t = 256)]
    pub height: usize,
    /// Side of the generated blue mask, in pixels.
    #[arg(long, default_value_t = 128)]
    pub mask_size: usize,
    /// Samples per pixel of the reference image.
    #[arg(long, default_value_t = DEFAULT_REFERENCE_SPP)]
    pub reference_spp: usize,
    /// σ of the low-pass Gaussian, in pixels.
    #[arg(long, default_value_t = 1.0)]
    pub sigma: f64,
    /// Seed of the renders and the generated mask.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Folder for generated masks and reference images.
    #[arg(long, default_value = ".bluenoise-cache")]
    pub cache: PathBuf,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// One measured render.
struct Row {
    mask: String,
    spp: usize,
    seconds: f64,
    rmse: f64,
    lowpass_rmse: f64,
    image: RgbImage,
}

const COLORS: [Rgb<u8>; 6] = [
    Rgb([31, 119, 180]),
    Rgb([214, 39, 40]),
    Rgb([44, 160, 44]),
    Rgb([148, 103, 189]),
    Rgb([255, 127, 14]),
    Rgb([23, 190, 207]),
];

/// Runs `bluenoise report`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.spp.is_empty() || args.spp.contains(&0) {
        bail!("--spp {:?}: every value must be at least 1", args.spp);
    }
    let scene = load_scene(&args.scene)?;
    let mut choices: Vec<MaskChoice> = args.masks.iter().map(|m| MaskChoice::parse(m)).collect();
    if let Some(path) = &args.mask {
        choices.push(MaskChoice::File(path.clone()));
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let cache = ReferenceCache::new(args.cache.join("references"));
    let (reference, cached) = cache.get_or_render(
        &scene,
        args.width,
        args.height,
        args.reference_spp,
        args.seed,
    )?;
    println!(
        "reference: {} {}x{} at {} spp ({})",
        scene.name,
        args.width,
        args.height,
        args.reference_spp,
        if cached {
            "cached"
        } else {
            "rendered and cached"
        }
    );
    let mut rows = Vec::new();
    let mut spectra = String::from("scene,mask,spp,frequency,power\n");
    println!(
        "{:<8} {:>5} {:>10} {:>12} {:>14}",
        "mask", "spp", "seconds", "rmse", "lowpass_rmse"
    );
    for choice in &choices {
        let offsets = choice.offsets(scene.dim(), args.mask_size, args.seed, &args.cache)?;
        for &spp in &args.spp {
            let mut r = Renderer::new(&scene, args.width, args.height, offsets.clone(), args.seed)?
                .with_pattern_size(spp)?;
            r.add_passes(spp as u64);
            let image = r.image();
            let m = measure(&image, &reference, args.sigma)?;
            let spectrum = error_spectrum(&image, &reference)?;
            for (f, p) in spectrum.frequency.iter().zip(&spectrum.power) {
                writeln!(spectra, "{},{},{spp},{f},{p:e}", scene.name, choice.label())?;
            }
            println!(
                "{:<8} {spp:>5} {:>10.4} {:>12.6} {:>14.6}",
                choice.label(),
                r.total_seconds(),
                m.rmse,
                m.lowpass_rmse
            );
            rows.push(Row {
                mask: choice.label(),
                spp,
                seconds: r.total_seconds(),
                rmse: m.rmse,
                lowpass_rmse: m.lowpass_rmse,
                image: r.image_srgb(),
            });
        }
    }
    let mut csv = String::from("scene,mask,spp,seconds,rmse,lowpass_rmse\n");
    for row in &rows {
        writeln!(
            csv,
            "{},{},{},{},{},{}",
            scene.name, row.mask, row.spp, row.seconds, row.rmse, row.lowpass_rmse
        )?;
    }
    let write = |name: &str, bytes: &[u8]| {
        let path = args.out.join(name);
        std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))
    };
    write("results.csv", csv.as_bytes())?;
    write("spectrum.csv", spectra.as_bytes())?;
    let labels: Vec<String> = choices.iter().map(|c| c.label()).collect();
    let series = |x: fn(&Row) -> f64| -> Vec<Series> {
        let mut out = Vec::new();
        for (i, label) in labels.iter().enumerate() {
            for (metric, dashed, y) in [
                ("rmse", false, (|r: &Row| r.rmse) as fn(&Row) -> f64),
                ("lowpass", true, |r: &Row| r.lowpass_rmse),
            ] {
                out.push(Series {
                    label: format!("{label} {metric}"),
                    color: COLORS[i % COLORS.len()],
                    dashed,
                    points: rows
                        .iter()
                        .filter(|r| &r.mask == label)
                        .map(|r| (x(r), y(r)))
                        .collect(),
                });
            }
        }
        out
    };
    let title = format!("{} {}x{}", scene.name, args.width, args.height);
    let save = |img: RgbImage, name: &str| {
        let path = args.out.join(name);
        img.save(&path)
            .with_context(|| format!("writing {}", path.display()))
    };
    save(
        log_log_plot(&title, "seconds", "error", &series(|r| r.seconds)),
        "error_vs_time.png",
    )?;
    save(
        log_log_plot(
            &title,
            "samples per pixel",
            "error",
            &series(|r| r.spp as f64),
        ),
        "error_vs_spp.png",
    )?;
    save(
        side_by_side(&rows, &labels, &args.spp, reference.to_srgb(scene.exposure)),
        "images.png",
    )?;
    println!(
        "wrote results.csv, spectrum.csv, error_vs_time.png, error_vs_spp.png, images.png to {}",
        args.out.display()
    );
    Ok(())
}

/// Renders in a grid: one row per mask, one column per spp, the reference in a last column.
fn side_by_side(rows: &[Row], labels: &[String], spps: &[usize], reference: RgbImage) -> RgbImage {
    let (w, h) = reference.dimensions();
    let gap = 4;
    let cols = spps.len() as u32 + 1;
    let mut out = RgbImage::from_pixel(
        cols * (w + gap) - gap,
        labels.len() as u32 * (h + gap) - gap,
        Rgb([255, 255, 255]),
    );
    let mut paste = |img: &RgbImage, col: u32, row: u32, text: &str| {
        let (x0, y0) = (col * (w + gap), row * (h + gap));
        for (x, y, p) in img.enumerate_pixels() {
            out.put_pixel(x0 + x, y0 + y, *p);
        }
        let tw = font::text_width(text, 2) + 6;
        for y in 0..16.min(h) {
            for x in 0..tw.min(w) {
                out.put_pixel(x0 + x, y0 + y, Rgb([0, 0, 0]));
            }
        }
        draw_text(
            &mut out,
            x0 as i64 + 3,
            y0 as i64 + 3,
            text,
            2,
            Rgb([255, 255, 255]),
        );
    };
    for (ri, label) in labels.iter().enumerate() {
        for (ci, &spp) in spps.iter().enumerate() {
            if let Some(r) = rows.iter().find(|r| &r.mask == label && r.spp == spp) {
                paste(
                    &r.image,
                    ci as u32,
                    ri as u32,
                    &format!("{label} {spp} spp"),
                );
            }
        }
        paste(&reference, spps.len() as u32, ri as u32, "reference");
    }
    out
}
