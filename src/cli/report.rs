//! `bluenoise report`: error against run time for several kinds of offsets on one scene. Writes
//! `results.csv` (scene, mask, spp, seconds, rmse, lowpass_rmse), `spectrum.csv` (the error's
//! radially averaged power spectrum per render), log-log plots `error_vs_time.png` and
//! `error_vs_spp.png`, and `images.png` (renders side by side, reference last).

mod font;
mod frames;
mod plot;

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{bail, Context};
use image::{Rgb, RgbImage};

use self::font::draw_text;
use self::plot::{log_log_plot, Series};
use super::render::load_scene;
use super::samplers::{KeyArgs, SamplerChoice};
use crate::render::{
    error_spectrum, measure, oracle_keys, LinearImage, OracleSpec, ReferenceCache, Renderer, Scene,
    DEFAULT_REFERENCE_SPP,
};
use crate::rng::{derive_seed, Rng};

/// Arguments of `bluenoise report`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A built-in scene or a scene JSON file.
    #[arg(long, default_value = "soft-shadows")]
    pub scene: String,
    /// Samples per pixel to measure, comma-separated; with --frames, per frame [default:
    /// 1,2,4,9,16,64; with --frames: 1].
    #[arg(long, value_delimiter = ',')]
    pub spp: Vec<usize>,
    /// Samplers to compare, comma-separated: blue (or paper: the paper's pattern shifted by a
    /// blue mask), optimised (Sobol keys optimised for each spp), any other of the registry
    /// (progressive, heitz2019, sobol-white, white, none, zsobol, openqmc-sobol,
    /// openqmc-sobolbn, openqmc-latticebn, openqmc-pmjbn, lattice: a rank-1 lattice shifted by a
    /// mask annealed on its error at each spp, lattice-paper: by the paper's mask), or oracle (keys arranged with this
    /// scene's own errors: a bound for screen-space samplers, no sampler a renderer could
    /// use).
    #[arg(
        long,
        visible_alias = "samplers",
        value_delimiter = ',',
        default_value = "blue,white"
    )]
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
    /// Side of the generated blue mask and optimised key tables, in pixels.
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
    /// Renders per sampler and spp, each with its own seed (masks and key tables made anew)
    /// and its sampler shifted by a random number of pixels; errors are root mean squares
    /// over them and ratios carry a ± (their standard error). One render is one arrangement
    /// of pixels and sequences: ratios between samplers scatter by ±10% from one to the next.
    #[arg(long, default_value_t = 1)]
    pub repeats: usize,
    /// Folder for generated masks and reference images.
    #[arg(long, default_value = ".bluenoise-cache")]
    pub cache: PathBuf,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// The key optimiser's settings.
    #[command(flatten)]
    pub keys: KeyArgs,
    /// Frame sequences instead of still images (see `report/frames.rs`).
    #[command(flatten)]
    pub sequence: super::frames::FrameArgs,
    /// With --frames: the per-frame methods, comma-separated (white, static, golden, volume,
    /// optimised, progressive, heitz2019, sobol-white, paper) [default:
    /// white,static,golden,progressive,heitz2019, and volume with --volume]. --mask then gives
    /// the static and golden methods' mask (a blue one is generated per repeat otherwise).
    #[arg(long, value_delimiter = ',', requires = "frames")]
    pub methods: Vec<String>,
    /// With --frames: the summary covers frames FROM..N (0-based; the earlier ones are the
    /// filter's warm-up).
    #[arg(long, default_value_t = 16)]
    pub from: usize,
}

/// The spp measured when `--spp` is not given (still images).
const DEFAULT_SPP: [usize; 6] = [1, 2, 4, 9, 16, 64];

/// One sampler at one spp, measured over the repeats.
struct Row {
    mask: String,
    spp: usize,
    /// Mean render time, seconds.
    seconds: f64,
    /// Root mean square over the repeats of the RMSE and of the low-pass RMSE.
    rmse: f64,
    lowpass_rmse: f64,
    /// Each repeat's RMSE and low-pass RMSE.
    each: Vec<(f64, f64)>,
    /// The first repeat's render.
    image: RgbImage,
}

/// Seed and sampler shift of repeat `r` (repeat 0 is the plain render of `seed`).
fn repeat_setup(seed: u64, r: usize, width: usize, height: usize) -> (u64, (usize, usize)) {
    if r == 0 {
        return (seed, (0, 0));
    }
    let s = derive_seed(seed, 0x0E9E_A700 + r as u64);
    let mut rng = Rng::new(s);
    (s, (rng.index(width), rng.index(height)))
}

/// Root mean square of `values`.
fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    if n == 0 {
        0.0
    } else {
        (sum / n as f64).sqrt()
    }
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
pub fn run(mut args: Args) -> anyhow::Result<()> {
    check_args(&mut args)?;
    if let Some(n) = args.sequence.frames {
        return frames::run(&args, n);
    }
    let scene = load_scene(&args.scene)?;
    let mut choices: Vec<SamplerChoice> =
        args.masks.iter().map(|m| SamplerChoice::parse(m)).collect();
    if let Some(path) = &args.mask {
        choices.push(SamplerChoice::File(path.clone()));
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
        rows.extend(measure_choice(
            &args,
            &scene,
            &reference,
            choice,
            &mut spectra,
        )?);
    }
    write_outputs(&args, &scene, &reference, &choices, &rows, &spectra)
}

/// Fills the default spp and checks the flags every report shares.
fn check_args(args: &mut Args) -> anyhow::Result<()> {
    if args.spp.is_empty() {
        args.spp = match args.sequence.frames {
            Some(_) => vec![1],
            None => DEFAULT_SPP.to_vec(),
        };
    }
    if args.spp.is_empty() || args.spp.contains(&0) {
        bail!("--spp {:?}: every value must be at least 1", args.spp);
    }
    if args.repeats == 0 || args.repeats > 1000 {
        bail!("--repeats {}: must be between 1 and 1000", args.repeats);
    }
    Ok(())
}

/// One sampler at every `--spp`, over the repeats: its rows, and repeat 0's error spectra
/// appended to `spectra`.
fn measure_choice(
    args: &Args,
    scene: &Scene,
    reference: &LinearImage,
    choice: &SamplerChoice,
    spectra: &mut String,
) -> anyhow::Result<Vec<Row>> {
    let mut rows = Vec::new();
    // A sampler for every spp is made once per repeat, for the largest spp.
    let mut shared: Vec<Option<crate::sampling::Sampler>> = vec![None; args.repeats];
    for &spp in &args.spp {
        let mut each = Vec::with_capacity(args.repeats);
        let mut seconds = 0.0;
        let mut image = None;
        for (r, slot) in shared.iter_mut().enumerate() {
            let (seed, (dx, dy)) = repeat_setup(args.seed, r, args.width, args.height);
            let oracle = *choice == SamplerChoice::Oracle;
            // The oracle's keys belong to their pixels: it is not shifted.
            let (dx, dy) = if oracle { (0, 0) } else { (dx, dy) };
            let sampler = match slot {
                Some(s) => Clone::clone(s),
                None => {
                    let s = repeat_sampler(args, scene, reference, choice, spp, seed)?;
                    if !oracle && !choice.per_spp() {
                        *slot = Some(s.clone());
                    }
                    s
                }
            };
            let mut renderer =
                Renderer::with_sampler(scene, args.width, args.height, sampler, seed)?
                    .with_pattern_size(spp)?
                    .with_sampler_shift(dx, dy);
            renderer.add_passes(spp as u64);
            let rendered = renderer.image();
            let m = measure(&rendered, reference, args.sigma)?;
            if r == 0 {
                let spectrum = error_spectrum(&rendered, reference)?;
                for (f, p) in spectrum.frequency.iter().zip(&spectrum.power) {
                    writeln!(spectra, "{},{},{spp},{f},{p:e}", scene.name, choice.label())?;
                }
                image = Some(renderer.image_srgb());
            }
            seconds += renderer.total_seconds();
            each.push((m.rmse, m.lowpass_rmse));
        }
        let row = Row {
            mask: choice.label(),
            spp,
            seconds: seconds / args.repeats as f64,
            rmse: rms(each.iter().map(|e| e.0)),
            lowpass_rmse: rms(each.iter().map(|e| e.1)),
            each,
            image: image.expect("at least one repeat"),
        };
        println!(
            "{:<8} {spp:>5} {:>10.4} {:>12.6} {:>14.6}",
            row.mask, row.seconds, row.rmse, row.lowpass_rmse
        );
        rows.push(row);
    }
    Ok(rows)
}

/// The sampler of one repeat at `spp`: the oracle's keys for this scene, or the choice's
/// sampler (made for the largest spp when one table serves every spp).
fn repeat_sampler(
    args: &Args,
    scene: &Scene,
    reference: &LinearImage,
    choice: &SamplerChoice,
    spp: usize,
    seed: u64,
) -> anyhow::Result<crate::sampling::Sampler> {
    if *choice == SamplerChoice::Oracle {
        // The oracle minimises the low-pass error the report measures.
        let spec = OracleSpec {
            sigma: args.sigma,
            ..OracleSpec::new(spp, seed)
        };
        return Ok(crate::sampling::Sampler::Sobol(
            oracle_keys(scene, reference, &spec).with_context(|| format!("oracle at {spp} spp"))?,
        ));
    }
    let table_spp = if choice.per_spp() {
        spp
    } else {
        args.spp.iter().copied().max().unwrap_or(spp)
    };
    choice
        .sampler(
            scene.dim(),
            table_spp,
            args.mask_size,
            seed,
            &args.cache,
            &args.keys,
        )
        .with_context(|| format!("{} at {spp} spp", choice.label()))
}

/// Writes results.csv, summary.md, spectrum.csv, the two plots and images.png.
fn write_outputs(
    args: &Args,
    scene: &Scene,
    reference: &LinearImage,
    choices: &[SamplerChoice],
    rows: &[Row],
    spectra: &str,
) -> anyhow::Result<()> {
    let mut csv = String::from("scene,mask,spp,seconds,rmse,lowpass_rmse,repeats\n");
    for row in rows {
        writeln!(
            csv,
            "{},{},{},{},{},{},{}",
            scene.name,
            row.mask,
            row.spp,
            row.seconds,
            row.rmse,
            row.lowpass_rmse,
            row.each.len()
        )?;
    }
    let write = |name: &str, bytes: &[u8]| {
        let path = args.out.join(name);
        std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))
    };
    write("results.csv", csv.as_bytes())?;
    let labels: Vec<String> = choices.iter().map(|c| c.label()).collect();
    let summary = comparison_table(&scene.name, rows, &labels, &args.spp);
    print!("{summary}");
    write("summary.md", summary.as_bytes())?;
    write("spectrum.csv", spectra.as_bytes())?;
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
        side_by_side(rows, &labels, &args.spp, reference.to_srgb(scene.exposure)),
        "images.png",
    )?;
    println!(
        "wrote results.csv, summary.md, spectrum.csv, error_vs_time.png, error_vs_spp.png, images.png to {}",
        args.out.display()
    );
    Ok(())
}

/// A markdown table per spp: each sampler's low-pass RMSE over white's, and its low-pass RMSE
/// and RMSE over Heitz et al. 2019's (when those were measured).
fn comparison_table(scene: &str, rows: &[Row], labels: &[String], spps: &[usize]) -> String {
    let find = |label: &str, spp: usize| rows.iter().find(|r| r.mask == label && r.spp == spp);
    let others: Vec<&String> = labels.iter().filter(|l| *l != "white").collect();
    let heitz = labels.iter().any(|l| l == "heitz2019");
    let mut out = format!("\n### {scene}\n\n| spp |");
    for l in &others {
        out += &format!(" {l} low-pass / white |");
    }
    if heitz {
        for l in others.iter().filter(|l| **l != "heitz2019") {
            out += &format!(" {l} low-pass / heitz2019 | {l} RMSE / heitz2019 |");
        }
    }
    out += "\n|---|";
    let columns = others.len() + if heitz { 2 * (others.len() - 1) } else { 0 };
    out += &"---|".repeat(columns);
    out += "\n";
    let cell = |a: Option<&Row>, b: Option<&Row>, low_pass: bool| match (a, b) {
        (Some(a), Some(b)) => {
            let pick = |e: &(f64, f64)| if low_pass { e.1 } else { e.0 };
            let (ta, tb) = if low_pass {
                (a.lowpass_rmse, b.lowpass_rmse)
            } else {
                (a.rmse, b.rmse)
            };
            ratio_cell(ta, tb, a.each.iter().map(pick), b.each.iter().map(pick))
        }
        _ => " – |".to_string(),
    };
    for &spp in spps {
        out += &format!("| {spp} |");
        let white = find("white", spp);
        for l in &others {
            out += &cell(find(l, spp), white, true);
        }
        if heitz {
            let h = find("heitz2019", spp);
            for l in others.iter().filter(|l| **l != "heitz2019") {
                let r = find(l, spp);
                out += &cell(r, h, true);
                out += &cell(r, h, false);
            }
        }
        out += "\n";
    }
    if let Some(r) = rows.first().filter(|r| r.each.len() > 1) {
        let _ = write!(
            out,
            "\nOver {} renders each (their own seeds and sampler shifts): ratios of root mean \
             squares, ± the standard error of the per-render ratios.\n",
            r.each.len()
        );
    }
    out
}

/// A table cell: `a / b`, with ± the standard error of the paired per-repeat ratios when
/// there are several.
fn ratio_cell(
    a: f64,
    b: f64,
    each_a: impl Iterator<Item = f64>,
    each_b: impl Iterator<Item = f64>,
) -> String {
    if b.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return " – |".to_string();
    }
    let ratios: Vec<f64> = each_a
        .zip(each_b)
        .filter(|(_, b)| *b > 0.0)
        .map(|(a, b)| a / b)
        .collect();
    let n = ratios.len();
    if n < 2 {
        return format!(" {:.3} |", a / b);
    }
    let mean = ratios.iter().sum::<f64>() / n as f64;
    let var = ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    format!(" {:.3} ± {:.3} |", a / b, (var / n as f64).sqrt())
}

/// Copies `img` into `out` with its top-left corner at (x0, y0) and writes `text` on a black
/// strip across its top (the image grids of `report` and `report --frames`).
pub(super) fn paste_labelled(out: &mut RgbImage, img: &RgbImage, (x0, y0): (u32, u32), text: &str) {
    let (w, h) = img.dimensions();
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
        out,
        x0 as i64 + 3,
        y0 as i64 + 3,
        text,
        2,
        Rgb([255, 255, 255]),
    );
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
        paste_labelled(&mut out, img, (col * (w + gap), row * (h + gap)), text);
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
