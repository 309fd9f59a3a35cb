//! Power spectra of masks with rustfft: per-dimension 2D spectra, radial averages, anisotropy,
//! low-frequency power and thresholded binary layers.
