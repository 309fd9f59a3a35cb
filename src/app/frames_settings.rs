//! The Preview tab's Frames mode settings (persisted with the others in
//! [`super::settings::Settings`]): which view the tab shows, the temporal filter, the two
//! sides' methods and how the frames advance.

use serde::{Deserialize, Serialize};

use crate::sampling::SamplerKind;

/// What the Preview tab shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum PreviewMode {
    /// The progressive still image: one sample per pixel more every pass.
    #[default]
    Progressive,
    /// A frame sequence: k samples per pixel per frame, accumulated by a temporal filter.
    Frames,
}

/// The temporal filter of the Frames mode (the library's [`crate::render::Accumulate`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum FrameFilter {
    /// Exponential moving average with weight α on the new frame.
    #[default]
    Ema,
    /// The mean of all frames so far.
    Mean,
    /// The raw frame.
    None,
}

impl FrameFilter {
    /// All choices, in menu order.
    pub const ALL: [FrameFilter; 3] = [FrameFilter::Ema, FrameFilter::Mean, FrameFilter::None];

    /// The name shown in the UI.
    pub fn label(self) -> &'static str {
        match self {
            FrameFilter::Ema => "EMA",
            FrameFilter::Mean => "Mean",
            FrameFilter::None => "Raw frame",
        }
    }
}

/// Which samples a side's frames take (the library's [`crate::render::FrameMethod`], by name).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrameChoice {
    /// Independent uniform offsets per pixel and frame.
    White,
    /// The preview's mask, the same every frame.
    Static,
    /// The preview's mask shifted by the golden ratio / R2 / R_d each frame.
    Golden,
    /// The annealed (or imported) volume, slice t mod T at frame t.
    Volume,
    /// A per-pixel sampler of the registry: frame t takes the pixel's samples t·k … t·k + k − 1.
    Sampler(SamplerKind),
}

impl FrameChoice {
    /// Every choice, in menu order: the four offset methods, then the registry's per-pixel
    /// samplers the explorer shows (the optimised keys are the Samplers tab's).
    pub fn all() -> Vec<FrameChoice> {
        let mut all = vec![
            FrameChoice::White,
            FrameChoice::Static,
            FrameChoice::Golden,
            FrameChoice::Volume,
        ];
        all.extend(
            SamplerKind::ALL
                .into_iter()
                .filter(|k| {
                    k.in_explorer() && k.family() == crate::sampling::SamplerFamily::PerPixel
                })
                .map(FrameChoice::Sampler),
        );
        all
    }

    /// The name shown in the UI.
    pub fn label(self) -> &'static str {
        match self {
            FrameChoice::White => "White",
            FrameChoice::Static => "Static mask",
            FrameChoice::Golden => "Golden-shifted mask",
            FrameChoice::Volume => "Volume",
            FrameChoice::Sampler(k) => k.label(),
        }
    }
}

/// The Frames mode's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FramesSettings {
    /// Samples per pixel per frame (k).
    pub spp: u32,
    /// The temporal filter.
    pub filter: FrameFilter,
    /// The EMA's weight on the new frame, in (0, 1].
    pub alpha: f64,
    /// The left side's method.
    pub left: FrameChoice,
    /// The right side's method.
    pub right: FrameChoice,
    /// Stop after this many frames (`None`: run on).
    pub stop: Option<u64>,
    /// Most frames per second (`None`: as fast as they render).
    pub fps: Option<u32>,
    /// Frames are rendered (off: paused).
    pub playing: bool,
}

impl Default for FramesSettings {
    fn default() -> Self {
        FramesSettings {
            spp: 1,
            filter: FrameFilter::Ema,
            alpha: 0.1,
            left: FrameChoice::Golden,
            right: FrameChoice::White,
            stop: Some(64),
            fps: Some(30),
            playing: false,
        }
    }
}

impl FramesSettings {
    /// The library's filter, or why the settings do not make one (naming the value).
    pub fn accumulate(&self) -> crate::error::Result<crate::render::Accumulate> {
        match self.filter {
            FrameFilter::Ema => crate::render::Accumulate::ema(self.alpha),
            FrameFilter::Mean => Ok(crate::render::Accumulate::Mean),
            FrameFilter::None => Ok(crate::render::Accumulate::None),
        }
    }

    /// The samples per pixel per frame, or why they are refused (naming the value).
    pub fn checked_spp(&self) -> crate::error::Result<usize> {
        let max = crate::render::MAX_FRAME_SPP;
        if self.spp == 0 || self.spp as usize > max {
            return Err(crate::error::Error::invalid(
                "spp per frame",
                self.spp,
                format!("must be between 1 and {max}"),
            ));
        }
        Ok(self.spp as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_settings_refuse_bad_values_by_name_and_offer_every_per_pixel_sampler() {
        let mut f = FramesSettings::default();
        assert_eq!(
            f.accumulate().unwrap(),
            crate::render::Accumulate::Ema { alpha: 0.1 }
        );
        f.alpha = 0.0;
        assert!(f.accumulate().unwrap_err().to_string().contains("alpha"));
        f.filter = FrameFilter::Mean;
        assert_eq!(f.accumulate().unwrap(), crate::render::Accumulate::Mean);
        f.spp = 0;
        assert!(f
            .checked_spp()
            .unwrap_err()
            .to_string()
            .contains("spp per frame"));
        f.spp = 257;
        assert!(f.checked_spp().is_err());
        let all = FrameChoice::all();
        assert!(all.contains(&FrameChoice::Sampler(SamplerKind::ZSobol)));
        assert!(all.contains(&FrameChoice::Sampler(SamplerKind::Optimised)));
        assert!(!all.contains(&FrameChoice::Sampler(SamplerKind::Blue)));
        let text = serde_json::to_string(&f).unwrap();
        assert_eq!(serde_json::from_str::<FramesSettings>(&text).unwrap(), f);
    }
}
