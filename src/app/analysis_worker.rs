//! Spectral analysis off the UI thread: the `analysis` thread owns a spectrum analyzer (FFT
//! plans made once) and turns each mask it is sent into spectra, profiles and layer images.

use eframe::egui;
use std::sync::Arc;

use egui::ColorImage;

use super::images;
use super::settings::MaskSource;
use super::worker::Worker;
use crate::mask::{Mask, Volume};
use crate::spectrum::{
    temporal_spectra, ChannelSpectrum, SpectrumAnalyzer, TemporalSpectrum, CONSTANT_LABEL,
};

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
    /// The annealing seconds at which the run had this mask (0 for an imported one), so that
    /// its figures are plotted on the energy curve's time axis.
    pub mask_seconds: f64,
    /// Dimension whose layers are made.
    pub layer_dim: usize,
    /// The volume `mask` is a slice of, if it is one (its temporal spectra are analysed too).
    pub volume: Option<Arc<Volume>>,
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
    /// Set when the dimension is constant (no spectrum).
    pub label: Option<&'static str>,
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
    /// The annealing seconds at which the run had it (as requested).
    pub mask_seconds: f64,
    /// One entry per dimension.
    pub dims: Vec<DimAnalysis>,
    /// Dimension of the layers.
    pub layer_dim: usize,
    /// Binary layers at [`STRIP_LEVELS`] with their low-frequency power.
    pub layers: Vec<(f32, ColorImage, f64)>,
    /// Seconds the analysis took.
    pub seconds: f64,
    /// The temporal spectrum of every dimension of the request's volume (averaged over the
    /// pixels), empty for a mask.
    pub temporal: Arc<Vec<TemporalSpectrum>>,
    /// The volume they are of (the request's).
    pub volume: Option<Arc<Volume>>,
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
        move |rx: std::sync::mpsc::Receiver<AnalysisRequest>, tx| {
            // The strip levels are constants in (0, 1), which `with_thresholds` accepts.
            let mut analyzer = SpectrumAnalyzer::with_thresholds(&STRIP_LEVELS)
                .unwrap_or_else(|_| SpectrumAnalyzer::new());
            // The last volume's temporal spectra: its slices share them.
            let mut temporal: Option<(Arc<Volume>, Arc<Vec<TemporalSpectrum>>)> = None;
            while let Ok(request) = rx.recv() {
                let spectra = match &request.volume {
                    Some(v) => match &temporal {
                        Some((seen, spectra)) if Arc::ptr_eq(seen, v) => spectra.clone(),
                        _ => {
                            let spectra = Arc::new(temporal_spectra(v));
                            temporal = Some((v.clone(), spectra.clone()));
                            spectra
                        }
                    },
                    None => Arc::default(),
                };
                let volume = request.volume.clone();
                let mut analysis = analyze(&mut analyzer, request);
                analysis.temporal = spectra;
                analysis.volume = volume;
                if tx.send(analysis).is_err() {
                    return;
                }
                wake();
            }
        },
        move || wake_exit(),
    )
}

fn dim_analysis(c: &ChannelSpectrum) -> DimAnalysis {
    let (s, r) = (&c.spectrum, &c.radial);
    DimAnalysis {
        spectrum: images::spectrum_image(&s.power, s.width, s.height),
        radial: r
            .frequency
            .iter()
            .zip(&r.power)
            .skip(1)
            .map(|(&f, &p)| [f, p])
            .collect(),
        anisotropy: r
            .frequency
            .iter()
            .zip(r.anisotropy_db())
            .skip(1)
            .map(|(&f, a)| [f, a])
            .collect(),
        low_frequency_power: c.low_frequency_power,
        label: s.constant.then_some(CONSTANT_LABEL),
    }
}

/// Analyses one mask: every dimension's spectrum and the layers of `request.layer_dim`.
pub fn analyze(analyzer: &mut SpectrumAnalyzer, request: AnalysisRequest) -> Analysis {
    let start = std::time::Instant::now();
    let mask = &request.mask;
    let spectra = analyzer.analyze(mask);
    let dims: Vec<DimAnalysis> = spectra
        .dims
        .iter()
        .map(|d| dim_analysis(&d.values))
        .collect();
    let k = request.layer_dim.min(mask.dim() - 1);
    let layers = spectra
        .dims
        .get(k)
        .map(|d| {
            d.layers
                .iter()
                .map(|l| {
                    (
                        l.threshold,
                        images::layer_image(mask, k, l.threshold),
                        l.channel.low_frequency_power,
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    Analysis {
        source: request.source,
        generation: request.generation,
        mask: request.mask.clone(),
        mask_seconds: request.mask_seconds,
        dims,
        layer_dim: k,
        layers,
        seconds: start.elapsed().as_secs_f64(),
        temporal: Arc::default(),
        volume: None,
    }
}
