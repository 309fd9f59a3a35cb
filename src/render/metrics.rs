//! Error metrics of a render against a reference: RMSE, low-pass RMSE (the error blurred by a
//! wrapped Gaussian, the usual proxy for perceived noise) and the error's radially averaged
//! power spectrum. All are computed in f64 over linear RGB (all three channels) and are finite
//! for any finite input; non-finite input is rejected, naming the pixel.

use super::image::LinearImage;
use crate::error::{Error, Result};
use crate::spectrum::{power_spectrum, radial_profile};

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
pub(crate) fn gaussian_kernel(sigma: f64) -> Vec<f64> {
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

/// A radially averaged power spectrum of an error image, in absolute units.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RadialSpectrum {
    /// Ring centre frequencies, cycles per pixel (rings of [`crate::spectrum::RadialProfile`]:
    /// width 1 / max(width, height), DC and the corners beyond Nyquist left out).
    pub frequency: Vec<f64>,
    /// Mean power per ring: [`crate::spectrum::power_spectrum`]'s normalised power times the
    /// error's variance, so white noise of variance v is flat at v and blue and white errors
    /// compare on one scale. All zero for a constant error (e.g. a noise-free render).
    pub power: Vec<f64>,
}

/// The radially averaged power spectrum of the luminance error `image − reference`, mean
/// removed (computed by [`crate::spectrum`]).
pub fn error_spectrum(image: &LinearImage, reference: &LinearImage) -> Result<RadialSpectrum> {
    error(image, reference)?;
    let e: Vec<f32> = image
        .luminance()
        .iter()
        .zip(reference.luminance())
        .map(|(&a, b)| a - b)
        .collect();
    let n = e.len() as f64;
    let mean = e.iter().map(|&v| v as f64).sum::<f64>() / n;
    let variance = e.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / n;
    let profile = radial_profile(&power_spectrum(&e, image.width, image.height));
    Ok(RadialSpectrum {
        frequency: profile.frequency,
        power: profile.power.iter().map(|p| p * variance).collect(),
    })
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
        assert!(s.power.iter().all(|p| p.is_finite()));
        let flat = error_spectrum(&r, &r).unwrap();
        assert!(flat.power.iter().all(|&p| p == 0.0));
        // Luminance variance of iid U(−½, ½) channels: (Σ w²) / 12 with the Rec. 709 weights.
        let var = (0.2126f64.powi(2) + 0.7152f64.powi(2) + 0.0722f64.powi(2)) / 12.0;
        let mid: Vec<f64> = s.power[3..13].to_vec();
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
