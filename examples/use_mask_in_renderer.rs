//! Taking a blue-noise mask into your own renderer.
//!
//! Every pixel draws the same d-dimensional sample pattern, shifted on the unit torus by the
//! mask's value at that pixel (the mask tiles the image). The shifted samples are as well
//! stratified as the pattern in every pixel, but neighbouring pixels now get different,
//! evenly spread samples: the error becomes blue noise (high-frequency), which looks far less
//! noisy at the same sample count.
//!
//! This example loads the shipped 64×64 d = 2 mask, looks one pixel's offset up, shifts a
//! 4-point pattern by it (what your renderer does per pixel and pass), and estimates the
//! fraction of a disk light visible through a half-open blind in every pixel of a small image,
//! with blue offsets and with white ones, to compare their error.
//!
//! ```sh
//! cargo run --release --example use_mask_in_renderer [path/to/mask.npy]
//! ```

use std::path::PathBuf;

use bluenoise::io::read_mask;
use bluenoise::rng::Rng;
use bluenoise::sampling::{wrap_add, Pattern};
use bluenoise::spectrum::{low_frequency_power, power_spectrum};

/// The integrand: 1 where the 2-D sample u ∈ [0,1)² (a point on a light) is visible, else 0.
fn visible(x: usize, y: usize, u: &[f32]) -> f64 {
    // A blind whose edge moves across the image; the light is the unit square.
    let edge = 0.2 + 0.6 * (x as f32 / 96.0) + 0.1 * (y as f32 / 96.0);
    f64::from(u[0] + 0.3 * u[1] < edge)
}

fn main() -> anyhow::Result<()> {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/masks/bluenoise_64_d2.npy")
        });
    // Any .npy, 16-bit PNG or EXR mask written by `bluenoise generate` (or another tool).
    let mask = read_mask(&path)?;
    let dim = mask.dim();
    println!(
        "{}: {}x{} pixels, d = {dim}",
        path.display(),
        mask.width(),
        mask.height()
    );

    // One pixel's offset: the mask tiles the image, so any (x, y) wraps onto it.
    let (x, y) = (100, 37);
    let offset = mask.at_wrapped(x, y);
    println!("offset of pixel ({x}, {y}): {offset:?}");

    // The pattern every pixel shares (a jittered grid per pair of dimensions), shifted by it.
    let pattern = Pattern::new(4, dim, 1)?;
    for i in 0..pattern.size() {
        let shifted: Vec<f32> = pattern
            .point(i)
            .iter()
            .zip(offset)
            .map(|(&p, &o)| wrap_add(p, o))
            .collect();
        println!("  pattern point {i}: {:?} -> {shifted:?}", pattern.point(i));
    }

    // A 96×96 image at 1 sample per pixel, with the mask's offsets and with white ones.
    let (w, h) = (96usize, 96usize);
    let mut white = Rng::new(5);
    let mut blue_error = Vec::with_capacity(w * h);
    let mut white_error = Vec::with_capacity(w * h);
    for py in 0..h {
        for px in 0..w {
            let exact = (0..64 * 64)
                .map(|k| visible(px, py, &[(k % 64) as f32 / 64.0, (k / 64) as f32 / 64.0]))
                .sum::<f64>()
                / 4096.0;
            let point = pattern.point(0);
            let blue_offset = mask.at_wrapped(px as i64, py as i64);
            let blue: Vec<f32> = (0..dim)
                .map(|k| wrap_add(point[k], blue_offset[k]))
                .collect();
            let random: Vec<f32> = (0..dim)
                .map(|k| wrap_add(point[k], white.next_f32()))
                .collect();
            blue_error.push((visible(px, py, &blue) - exact) as f32);
            white_error.push((visible(px, py, &random) - exact) as f32);
        }
    }
    // The error's low-frequency power (what the eye sees as noise at a distance): 1 for white
    // noise, far less when the error is pushed to high frequencies.
    println!(
        "1 spp error, low-frequency power: blue offsets {:.3}, white offsets {:.3}",
        low_frequency_power(&power_spectrum(&blue_error, w, h)),
        low_frequency_power(&power_spectrum(&white_error, w, h)),
    );
    Ok(())
}
