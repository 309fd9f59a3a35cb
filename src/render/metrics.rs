//! Error metrics of a render against a reference: RMSE, low-pass RMSE (the error blurred by a
//! wrapped Gaussian, the usual proxy for perceived noise) and the error's radially averaged
//! power spectrum. All are computed in f64 over linear RGB (all three channels) and are finite
//! for any finite input; non-finite input is rejected, naming the pixel.

use rustfft::{num_complex::Complex, FftPlanner};

use super::image::LinearImage;
use crate::error::{Error, Result};

/// Default σ of the low-pass Gaussian, in pixels.
pub const DEFAULT_LOWPASS_SIGMA: f64 = 1.0;
/// Largest low-pass σ accepted, in pixels.
pub const MAX_LOWPASS_SIGMA: f64 = 1024.0;

/// RMSE and low-pass RMSE of one image.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ErrorMetrics {
    /// Root-mean-square error over all pixels and channels.
    pub rmse: f64,
    /// RMSE of the error after a wrapped Gaussian blur.
    pub lowpass_rmse: f64,
}

/// RMSE and low-pass RMSE (blur σ = `sigma` pixels) of `image` against `reference`.
pub fn measure(image: &LinearImage, reference: &LinearImage, sigma: f64) -> Result<ErrorMetrics> {
    Ok(ErrorMetrics {
        rmse: rmse(image, reference)?,
        lowpass_rmse: lowpass_rmse(image, reference, sigma)?,
    })
}

/// The per-value error `image − reference`, after checking sizes and finiteness.
fn error(image: &LinearImage, reference: &LinearImage) -> Result<Vec<f64>> {
    reference.check_same_size(image)?;
    for (which, img) in [("image", image), ("reference", reference)] {
        if let Some(i) = img.data.iter().position(|v| !v.is_finite()) {
            let p = i / 3;
            return Err(Error::invalid(
                "pixel value",
                img.data[i],
                format!(
                    "{which} pixel ({}, {}) must be finite",
                    p % img.width,
                    p / img.width
                ),
            ));
        }
    }
    Ok(image
        .data
        .iter()
        .zip(&reference.data)
        .map(|(&a, &b)| a as f64 - b as f64)
        .collect())
}

fn rms(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt()
}

/// Root-mean-square error over all pixels and channels.
pub fn rmse(image: &LinearImage, reference: &LinearImage) -> Result<f64> {
    Ok(rms(&error(image, reference)?))
}

/// RMSE of the error blurred by a Gaussian of σ = `sigma` pixels, wrapped at the image edges
/// (the image is treated as a torus, like the tiled mask).
pub fn lowpass_rmse(image: &LinearImage, reference: &LinearImage, sigma: f64) -> Result<f64> {
    if !(sigma.is_finite() && sigma > 0.0 && sigma <= MAX_LOWPASS_SIGMA) {
        return Err(Error::invalid(
            "lowpass sigma",
            sigma,
            format!("must be in (0, {MAX_LOWPASS_SIGMA}]"),
        ));
    }
    let mut e = error(image, reference)?;
    blur_wrapped(&mut e, image.width, image.height, 3, sigma);
    Ok(rms(&e))
}

/// Normalised Gaussian weights for offsets −r..=r, r = ⌈4σ⌉.
fn gaussian_kernel(sigma: f64) -> Vec<f64> {
    let r = (4.0 * sigma).ceil() as i64;
    let w: Vec<f64> = (-r..=r)
        .map(|k| (-(k * k) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let sum: f64 = w.iter().sum();
    w.into_iter().map(|v| v / sum).collect()
}

/// Separable Gaussian blur of interleaved `channels`-valued data, wrapped on the torus. A
/// kernel wider than the image wraps around several times, which is the periodic blur.
pub fn blur_wrapped(values: &mut [f64], width: usize, height: usize, channels: usize, sigma: f64) {
    let kernel = gaussian_kernel(sigma);
    let r = (kernel.len() / 2) as i64;
    let mut tmp = vec![0.0; values.len()];
    for y in 0..height {
        for x in 0..width {
            for c in 0..channels {
                let mut acc = 0.0;
                for (j, w) in kernel.iter().enumerate() {
                    let xs = (x as i64 + j as i64 - r).rem_euclid(width as i64) as usize;
                    acc += w * values[(y * width + xs) * channels + c];
                }
                tmp[(y * width + x) * channels + c] = acc;
            }
        }
    }
    for y in 0..height {
        for x in 0..width {
            for c in 0..channels {
                let mut acc = 0.0;
                for (j, w) in kernel.iter().enumerate() {
                    let ys = (y as i64 + j as i64 - r).rem_euclid(height as i64) as usize;
                    acc += w * tmp[(ys * width + x) * channels + c];
                }
                values[(y * width + x) * channels + c] = acc;
            }
        }
    }
}

/// A radially averaged power spectrum.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RadialSpectrum {
    /// Bin centre frequencies, cycles per pixel (bin width 1 / min(width, height)).
    pub frequency: Vec<f64>,
    /// Mean power per bin. Power is |DFT|² / (pixel count), so its mean over all frequencies
    /// is the error's variance (Parseval): white noise of variance v is flat at v.
    pub power: Vec<f64>,
}

/// The radially averaged power spectrum of the luminance error `image − reference`, mean
/// removed (the DC bin is 0). Empty bins are dropped.
pub fn error_spectrum(image: &LinearImage, reference: &LinearImage) -> Result<RadialSpectrum> {
    error(image, reference)?;
    let (w, h) = (image.width, image.height);
    let a = image.luminance();
    let b = reference.luminance();
    let mut e: Vec<f64> = a
        .iter()
        .zip(&b)
        .map(|(&x, &y)| x as f64 - y as f64)
        .collect();
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    e.iter_mut().for_each(|v| *v -= mean);
    let mut data: Vec<Complex<f64>> = e.iter().map(|&v| Complex::new(v, 0.0)).collect();
    let mut planner = FftPlanner::new();
    let row_fft = planner.plan_fft_forward(w);
    for row in data.chunks_exact_mut(w) {
        row_fft.process(row);
    }
    let col_fft = planner.plan_fft_forward(h);
    let mut col = vec![Complex::new(0.0, 0.0); h];
    for x in 0..w {
        for y in 0..h {
            col[y] = data[y * w + x];
        }
        col_fft.process(&mut col);
        for y in 0..h {
            data[y * w + x] = col[y];
        }
    }
    let n = (w * h) as f64;
    let side = w.min(h) as f64;
    let signed = |k: usize, len: usize| {
        if k <= len / 2 {
            k as f64
        } else {
            k as f64 - len as f64
        }
    };
    let max_bin = ((0.5f64.hypot(0.5)) * side).round() as usize + 1;
    let mut sum = vec![0.0; max_bin + 1];
    let mut count = vec![0usize; max_bin + 1];
    for y in 0..h {
        for x in 0..w {
            let f = (signed(x, w) / w as f64).hypot(signed(y, h) / h as f64);
            let bin = ((f * side).round() as usize).min(max_bin);
            sum[bin] += data[y * w + x].norm_sqr() / n;
            count[bin] += 1;
        }
    }
    let (frequency, power) = (0..=max_bin)
        .filter(|&k| count[k] > 0)
        .map(|k| (k as f64 / side, sum[k] / count[k] as f64))
        .unzip();
    Ok(RadialSpectrum { frequency, power })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn noise_image(w: usize, h: usize, seed: u64, amplitude: f32) -> LinearImage {
        let mut rng = Rng::new(seed);
        LinearImage {
            width: w,
            height: h,
            data: (0..w * h * 3)
                .map(|_| amplitude * (rng.next_f32() - 0.5))
                .collect(),
        }
    }

    #[test]
    fn rmse_of_a_constant_error_is_that_constant_and_blur_keeps_it() {
        let r = LinearImage::black(8, 5);
        let mut a = r.clone();
        a.data.iter_mut().for_each(|v| *v = 0.25);
        assert!((rmse(&a, &r).unwrap() - 0.25).abs() < 1e-12);
        // A wrapped blur keeps a constant; σ far above the image size too.
        for sigma in [0.5, 1.0, 30.0] {
            assert!(
                (lowpass_rmse(&a, &r, sigma).unwrap() - 0.25).abs() < 1e-9,
                "σ = {sigma}"
            );
        }
    }

    #[test]
    fn lowpass_of_white_noise_matches_the_gaussian_filter_gain() {
        // Blurring iid noise by normalised weights g scales its variance by Σg² (2-D: (Σg_1²)²),
        // ≈ 1/(4πσ²) = 0.0796 at σ = 1. 128² × 3 values blurred over ~4πσ² pixels leave ~4000
        // independent ones: the variance estimate has sd ≈ √(2/4000) = 2.2%; allow 10%.
        let r = LinearImage::black(128, 128);
        let a = noise_image(128, 128, 3, 1.0);
        let g = gaussian_kernel(1.0);
        let gain: f64 = g.iter().map(|v| v * v).sum::<f64>().powi(2);
        let ratio = (lowpass_rmse(&a, &r, 1.0).unwrap() / rmse(&a, &r).unwrap()).powi(2);
        assert!((ratio / gain - 1.0).abs() < 0.1, "{ratio} vs {gain}");
    }

    #[test]
    fn spectrum_of_white_noise_is_flat_at_its_variance_and_sums_by_parseval() {
        let r = LinearImage::black(32, 32);
        let a = noise_image(32, 32, 5, 1.0);
        let s = error_spectrum(&a, &r).unwrap();
        assert_eq!(s.power[0], 0.0);
        // Luminance variance of iid U(−½, ½) channels: (Σ w²) / 12 with the Rec. 709 weights.
        let var = (0.2126f64.powi(2) + 0.7152f64.powi(2) + 0.0722f64.powi(2)) / 12.0;
        let mid: Vec<f64> = s.power[4..14].to_vec();
        let mean = mid.iter().sum::<f64>() / mid.len() as f64;
        assert!((mean / var - 1.0).abs() < 0.25, "{mean} vs {var}");
    }

    #[test]
    fn bad_input_is_rejected_by_name() {
        let r = LinearImage::black(4, 4);
        let mut a = r.clone();
        a.data[5] = f32::NAN;
        let e = rmse(&a, &r).unwrap_err().to_string();
        assert!(e.contains("pixel (1, 0)"), "{e}");
        assert!(lowpass_rmse(&r, &r, 0.0)
            .unwrap_err()
            .to_string()
            .contains("lowpass sigma = 0"));
        assert!(rmse(&LinearImage::black(3, 4), &r).is_err());
    }
}
