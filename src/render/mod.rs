//! Scenes that declare the sample dimensions they consume, a progressive CPU renderer, reference
//! images and error metrics.
