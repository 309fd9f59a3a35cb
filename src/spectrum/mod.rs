//! Power spectra of masks with rustfft: per-dimension 2D spectra, radial averages, anisotropy,
//! low-frequency power and thresholded binary layers.
//!
//! Conventions (see [`PowerSpectrum`]): mean removed, normalised by N·variance so white noise
//! averages 1 in every bin, DC-centred layout like numpy's `fftshift`. Radial rings and
//! anisotropy follow Ulichney (see [`RadialProfile`]); the scalar [`low_frequency_power`] is the
//! mean power for 0 < r ≤ 1/8 cycle per pixel. [`SpectrumAnalyzer`] plans the FFTs once per
//! size, reuses its buffers, and packs two real channels into each complex transform.
//! [`temporal_spectra`] gives a volume's per-pixel spectra over time.

mod analyzer;
mod fft;
mod power;
mod radial;
mod temporal;

pub use analyzer::{
    threshold_layer, ChannelSpectrum, DimensionSpectrum, LayerSpectrum, MaskSpectra,
    SpectrumAnalyzer, DEFAULT_THRESHOLDS,
};
pub use power::{power_spectrum, PowerSpectrum, CONSTANT_LABEL};
pub use radial::{low_frequency_power, radial_profile, RadialProfile, LOW_FREQUENCY_RADIUS};
pub use temporal::{
    low_frequency_bins, temporal_spectra, TemporalSpectrum, TEMPORAL_LOW_FREQUENCY,
};
