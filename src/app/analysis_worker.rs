//! Spectral analysis off the UI thread: the `analysis` thread owns a spectrum analyzer (FFT
//! plans made once) and turns each mask it is sent into spectra, profiles and layer images.

use eframe::egui;
use std::sync::Arc;

use egui::ColorImage;

use super::images;
use super::interim::SpectrumAnalyzer;
use super::settings::MaskSource;
use super::worker::Worker;
use crate::mask::Mask;

/// Threshold levels of the layer strip.
pub const STRIP_LEVELS: [f32; 5] = [0.1, 0.25, 0.5, 0.75, 0.9];

/// A mask to analyse.
#[derive(Debug)]
pub struct AnalysisRequest {
    /// Which view it belongs to.
    pub source: MaskSource,
    /// Run tag (for the annealed source).
    pub generation: u64,
    /// The mask.
    pub mask: Arc<Mask>,
    /// Dimension whose layers are made.
    pub layer_dim: usize,
}

/// The figures of one dimension.
#[derive(Clone, Debug)]
pub struct DimAnalysis {
    /// The 2D power spectrum, log colour scale, DC in the centre.
    pub spectrum: ColorImage,
    /// Radial average: (frequency in cycles per pixel, power).
    pub radial: Vec<[f64; 2]>,
    /// Anisotropy in dB: (frequency, value).
    pub anisotropy: Vec<[f64; 2]>,
    /// Mean power at low frequencies (white noise = 1).
    pub low_frequency_power: f64,
}

/// Results for one mask.
#[derive(Clone, Debug)]
pub struct Analysis {
    /// Which view it belongs to.
    pub source: MaskSource,
    /// Run tag.
    pub generation: u64,
    /// The mask analysed.
    pub mask: Arc<Mask>,
    /// One entry per dimension.
    pub dims: Vec<DimAnalysis>,
    /// Dimension of the layers.
    pub layer_dim: usize,
    /// Binary layers at [`STRIP_LEVELS`] with their low-frequency power.
    pub layers: Vec<(f32, ColorImage, f64)>,
    /// Seconds the analysis took.
    pub seconds: f64,
}

/// Handle of the analysis thread.
pub type AnalysisWorker = Worker<AnalysisRequest, Analysis>;

/// Starts the `analysis` thread.
pub fn spawn(wake: impl Fn() + Send + Sync + 'static) -> anyhow::Result<AnalysisWorker> {
    let wake = Arc::new(wake);
    let wake_exit = wake.clone();
    Worker::spawn(
        "analysis",
        2,
        2,
        move |rx, tx| {
            let mut analyzer = SpectrumAnalyzer::new();
            while let Ok(request) = rx.recv() {
                let analysis = analyze(&mut analyzer, request);
                if tx.send(analysis).is_err() {
                    return;
                }
                wake();
            }
        },
        move || wake_exit(),
    )
}

/// Analyses one mask (public so tests and the CLI-less screenshot path can call it directly).
pub fn analyze(analyzer: &mut SpectrumAnalyzer, request: AnalysisRequest) -> Analysis {
    let start = std::time::Instant::now();
    let mask = &request.mask;
    let (w, h, d) = (mask.width(), mask.height(), mask.dim());
    let freq = 1.0 / w.min(h) as f64;
    let dims = (0..d)
        .map(|k| {
            let s = analyzer.power(&mask.channel(k), w, h);
            DimAnalysis {
                spectrum: images::spectrum_image(&s.power, s.width, s.height),
                radial: s
                    .radial
                    .iter()
                    .enumerate()
                    .skip(1)
                    .map(|(r, &p)| [r as f64 * freq, p])
                    .collect(),
                anisotropy: s
                    .anisotropy
                    .iter()
                    .enumerate()
                    .skip(1)
                    .map(|(r, &a)| [r as f64 * freq, a])
                    .collect(),
                low_frequency_power: s.low_frequency_power,
            }
        })
        .collect();
    let k = request.layer_dim.min(d - 1);
    let channel = mask.channel(k);
    let layers = STRIP_LEVELS
        .iter()
        .map(|&t| {
            let layer: Vec<f32> = channel
                .iter()
                .map(|&v| if v < t { 1.0 } else { 0.0 })
                .collect();
            let lf = analyzer.power(&layer, w, h).low_frequency_power;
            (t, images::layer_image(mask, k, t), lf)
        })
        .collect();
    Analysis {
        source: request.source,
        generation: request.generation,
        mask: request.mask.clone(),
        dims,
        layer_dim: k,
        layers,
        seconds: start.elapsed().as_secs_f64(),
    }
}
