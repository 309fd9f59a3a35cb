//! The explorer's persisted settings. Every struct is `#[serde(default)]`, so settings saved by
//! an older version (missing fields) still load; runtime handles live elsewhere.

use crate::sampling::SamplerKind;
use serde::{Deserialize, Serialize};

pub use super::frames_settings::{FrameChoice, FrameFilter, FramesSettings, PreviewMode};
pub use super::volume_settings::{VolumeEnergyChoice, VolumeRunSpec};

use crate::mask::{
    EnergyParams, GenerateSpec, Init, Method, Proposal, SampleDistance, Schedule, ValueMoves,
    DEFAULT_LOCAL_RADIUS, DEFAULT_SIGMA_IMAGE, DEFAULT_SIGMA_SAMPLE, DEFAULT_SIGMA_TIME,
    DEFAULT_VAC_SIGMA,
};

/// The revision of the settings this version writes (see [`Settings::migrated`]).
pub const SETTINGS_REVISION: u32 = 1;

/// Everything the explorer remembers between runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// The revision they were saved with: 0 for files written before revisions were recorded
    /// (a missing field reads as 0, not as the current revision).
    #[serde(default)]
    pub revision: u32,
    /// What the annealer builds.
    pub run: RunSettings,
    /// How the mask, layers and spectra are shown.
    pub view: ViewSettings,
    /// The preview renderer.
    pub preview: PreviewSettings,
    /// Export choices.
    pub export: ExportSettings,
    /// Import choices.
    pub import: ImportSettings,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            revision: SETTINGS_REVISION,
            run: RunSettings::default(),
            view: ViewSettings::default(),
            preview: PreviewSettings::default(),
            export: ExportSettings::default(),
            import: ImportSettings::default(),
        }
    }
}

impl Settings {
    /// Settings loaded from storage, brought up to `SETTINGS_REVISION`. Revision 0 files
    /// stored the local radius with a default of 3; the default is now 1 (lower energy at every
    /// size measured, docs/notes/schedule.md), so a stored 3 (which a saved file cannot tell
    /// from a choice) becomes the new default. Other radii, and every setting of newer files,
    /// are kept.
    pub fn migrated(mut self) -> Self {
        if self.revision < 1 && self.run.local_radius == 3 {
            self.run.local_radius = DEFAULT_LOCAL_RADIUS;
        }
        self.revision = SETTINGS_REVISION;
        self
    }
}

/// How a mask is generated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum MethodChoice {
    /// Simulated annealing of the paper's energy.
    #[default]
    Anneal,
    /// Ulichney's void-and-cluster (d = 1 only, as in the library).
    VoidAndCluster,
    /// Independent uniform values: the baseline blue noise is compared with.
    White,
}

impl MethodChoice {
    /// All choices, in menu order.
    pub const ALL: [MethodChoice; 3] = [
        MethodChoice::Anneal,
        MethodChoice::VoidAndCluster,
        MethodChoice::White,
    ];

    /// The name shown in the UI.
    pub fn label(self) -> &'static str {
        match self {
            MethodChoice::Anneal => "anneal",
            MethodChoice::VoidAndCluster => "void-and-cluster",
            MethodChoice::White => "white",
        }
    }

    /// The library's method.
    pub fn method(self) -> Method {
        match self {
            MethodChoice::Anneal => Method::Anneal,
            MethodChoice::VoidAndCluster => Method::VoidAndCluster,
            MethodChoice::White => Method::White,
        }
    }
}

/// Which pixel pairs the annealer proposes to swap.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ProposalChoice {
    /// Any two pixels (the paper).
    Global,
    /// A partner within `local_radius` pixels.
    #[default]
    Local,
}

impl ProposalChoice {
    /// All choices, in menu order.
    pub const ALL: [ProposalChoice; 2] = [ProposalChoice::Local, ProposalChoice::Global];

    /// The name shown in the UI.
    pub fn label(self) -> &'static str {
        match self {
            ProposalChoice::Global => "global pairs",
            ProposalChoice::Local => "local pairs",
        }
    }
}

/// How the annealer's temperature evolves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ScheduleChoice {
    /// Metropolis acceptance with geometric cooling from a calibrated start temperature.
    #[default]
    Geometric,
    /// Accept only improving swaps (T = 0).
    Greedy,
}

impl ScheduleChoice {
    /// All choices, in menu order.
    pub const ALL: [ScheduleChoice; 2] = [ScheduleChoice::Geometric, ScheduleChoice::Greedy];

    /// The name shown in the UI.
    pub fn label(self) -> &'static str {
        match self {
            ScheduleChoice::Geometric => "geometric cooling",
            ScheduleChoice::Greedy => "greedy (T = 0)",
        }
    }
}

/// Parameters of one generation run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RunSettings {
    /// Mask width in pixels.
    pub width: usize,
    /// Mask height in pixels.
    pub height: usize,
    /// Take d from the preview scene (the default) rather than [`Self::dim`].
    pub dim_from_scene: bool,
    /// Sample dimension d when not taken from the scene.
    pub dim: usize,
    /// Seed of the starting mask and of the annealer.
    pub seed: u64,
    /// σ_i, the image-space kernel width in pixels.
    pub sigma_image: f64,
    /// σ_s, the sample-space kernel width.
    pub sigma_sample: f64,
    /// Wrapped rather than plain sample-space distance.
    pub toroidal_samples: bool,
    /// How the mask is made.
    pub method: MethodChoice,
    /// Which pairs are proposed.
    pub proposal: ProposalChoice,
    /// Partner radius of local proposals, in pixels.
    pub local_radius: usize,
    /// Share of swap attempts that are value moves (partner: the holder of a nearby value
    /// anywhere in the mask).
    pub value_fraction: f64,
    /// Cooling schedule.
    pub schedule: ScheduleChoice,
    /// Length of the cooling schedule in swap attempts per pixel; the run stops (converged)
    /// at its end.
    pub swaps_per_pixel: f64,
    /// The starting mask.
    pub init: Init,
    /// σ of void-and-cluster's Gaussian filter.
    pub vac_sigma: f64,
    /// Annealing threads: 2 (the CLI's default) tiles the local swaps and runs value moves in
    /// strips; any count ≥ 2 gives the same mask, 1 the sequential annealer's.
    pub threads: usize,
    /// Frames T of a spatiotemporal volume (1: a 2-D mask, as before volumes).
    pub frames: usize,
    /// The energy a volume is annealed for.
    pub volume_energy: VolumeEnergyChoice,
    /// σ_t of the paper's energy over time, in frames.
    pub sigma_time: f64,
    /// The filter energy's spatial filter: gauss:σ, box:n or binomial:n.
    pub spatial_filter: String,
    /// The filter energy's temporal filter: ema:α, gauss:σ, box:n or binomial:n.
    pub temporal_filter: String,
    /// How the filter energy combines the two: separate:w or product.
    pub combine: String,
    /// The filter the error energy's frames are accumulated with (ema:α, box:n, ...).
    pub accumulate_filter: String,
}

impl RunSettings {
    /// The energy these settings describe.
    pub fn energy_params(&self) -> EnergyParams {
        EnergyParams {
            sigma_image: self.sigma_image,
            sigma_sample: self.sigma_sample,
            sample_distance: if self.toroidal_samples {
                SampleDistance::Toroidal
            } else {
                SampleDistance::Plain
            },
        }
    }

    /// The library's run description for a mask of sample dimension `dim`: what `bluenoise
    /// generate` runs for the same choices (validated by the library when the run begins).
    pub fn spec(&self, dim: usize) -> GenerateSpec {
        let swaps_per_pixel = self.swaps_per_pixel;
        GenerateSpec {
            width: self.width,
            height: self.height,
            dim,
            method: self.method.method(),
            params: self.energy_params(),
            seed: self.seed,
            init: self.init,
            proposal: match self.proposal {
                ProposalChoice::Global => Proposal::Global,
                ProposalChoice::Local => Proposal::Local {
                    radius: self.local_radius,
                },
            },
            value_moves: ValueMoves {
                fraction: self.value_fraction,
                ..ValueMoves::default()
            },
            schedule: match self.schedule {
                // The library's default cooling, with the chosen length.
                ScheduleChoice::Geometric => {
                    Schedule::default().with_swaps_per_pixel(swaps_per_pixel)
                }
                ScheduleChoice::Greedy => Schedule::Greedy { swaps_per_pixel },
            },
            budget: None,
            vac_sigma: self.vac_sigma,
            threads: self.threads,
            ..GenerateSpec::default()
        }
    }
}

impl Default for RunSettings {
    fn default() -> Self {
        RunSettings {
            width: 128,
            height: 128,
            dim_from_scene: true,
            dim: 2,
            seed: 1,
            sigma_image: DEFAULT_SIGMA_IMAGE,
            sigma_sample: DEFAULT_SIGMA_SAMPLE,
            toroidal_samples: false,
            method: MethodChoice::Anneal,
            proposal: ProposalChoice::Local,
            local_radius: DEFAULT_LOCAL_RADIUS,
            value_fraction: ValueMoves::default().fraction,
            schedule: ScheduleChoice::Geometric,
            swaps_per_pixel: 64.0,
            init: Init::Stratified,
            vac_sigma: DEFAULT_VAC_SIGMA,
            threads: 2,
            frames: 1,
            volume_energy: VolumeEnergyChoice::Paper,
            sigma_time: DEFAULT_SIGMA_TIME,
            spatial_filter: "gauss:1".to_owned(),
            temporal_filter: "gauss:1".to_owned(),
            combine: "separate:0.5".to_owned(),
            accumulate_filter: "ema:0.1".to_owned(),
        }
    }
}

/// Which mask the views show.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum MaskSource {
    /// The mask being annealed.
    #[default]
    Annealed,
    /// The last imported mask.
    Imported,
}

/// How a mask is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Channel {
    /// d ≤ 3 as colour (dimension k → red, green, blue).
    #[default]
    Colour,
    /// One dimension as grey.
    Dim(usize),
}

/// Which tab the central area shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Tab {
    /// Mask, spectrum, convergence and preview together.
    #[default]
    Overview,
    /// The mask and its thresholded layers.
    Mask,
    /// Power spectra, radial profile and anisotropy.
    Spectrum,
    /// Energy and low-frequency power against time.
    Convergence,
    /// The progressive renderer.
    Preview,
    /// Optimised keys against Heitz et al. 2019: the key optimiser and both side by side.
    Samplers,
}

impl Tab {
    /// All tabs, in order.
    pub const ALL: [Tab; 6] = [
        Tab::Overview,
        Tab::Mask,
        Tab::Spectrum,
        Tab::Convergence,
        Tab::Preview,
        Tab::Samplers,
    ];

    /// The tab's title.
    pub fn label(self) -> &'static str {
        match self {
            Tab::Overview => "Overview",
            Tab::Mask => "Mask & layers",
            Tab::Spectrum => "Spectrum",
            Tab::Convergence => "Convergence",
            Tab::Preview => "Preview",
            Tab::Samplers => "Samplers",
        }
    }
}

/// How the views look.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ViewSettings {
    /// The tab shown.
    pub tab: Tab,
    /// Annealed or imported mask.
    pub source: MaskSource,
    /// Colour or one dimension.
    pub channel: Channel,
    /// Screen pixels per mask pixel: an integer, so that no mask pixel is dropped or repeated.
    pub mask_zoom: ImageZoom,
    /// Show the mask tiled 2×2 (its seams should be invisible).
    pub tiled: bool,
    /// Threshold level of the single layer view, in (0, 1).
    pub level: f32,
    /// Dimension used for the spectrum image and the layers.
    pub spectrum_dim: usize,
    /// Play a volume's frames in the mask view.
    pub play_frames: bool,
    /// The row y of a volume's x–t slice in the spectrum view.
    pub xt_row: usize,
}

impl Default for ViewSettings {
    fn default() -> Self {
        ViewSettings {
            tab: Tab::Overview,
            source: MaskSource::Annealed,
            channel: Channel::Colour,
            mask_zoom: ImageZoom::Times(2),
            tiled: false,
            level: 0.5,
            spectrum_dim: 0,
            play_frames: false,
            xt_row: 0,
        }
    }
}

/// How many screen pixels an image pixel takes: always a whole number, so that a
/// nearest-filtered texture neither drops nor repeats pixels of the noise it shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ImageZoom {
    /// The largest whole zoom that fits the space (1× and a crop that pans if even that does
    /// not).
    #[default]
    Fit,
    /// This many screen pixels per image pixel (1 to 8).
    Times(u8),
}

impl ImageZoom {
    /// The choices offered.
    pub const CHOICES: [ImageZoom; 7] = [
        ImageZoom::Fit,
        ImageZoom::Times(1),
        ImageZoom::Times(2),
        ImageZoom::Times(3),
        ImageZoom::Times(4),
        ImageZoom::Times(6),
        ImageZoom::Times(8),
    ];

    /// Its name on the control.
    pub fn label(self) -> String {
        match self {
            ImageZoom::Fit => "Fit".to_owned(),
            ImageZoom::Times(k) => format!("{k}×"),
        }
    }

    /// Screen pixels per image pixel for an image of `texels` (width, height) in `space`
    /// screen pixels: the fixed zoom, or the largest whole one that fits (at least 1).
    pub fn factor(self, texels: [usize; 2], space: [f32; 2]) -> u32 {
        match self {
            ImageZoom::Times(k) => u32::from(k.clamp(1, 8)),
            ImageZoom::Fit => {
                let fit = |space: f32, n: usize| (space / n.max(1) as f32).floor();
                let z = fit(space[0], texels[0]).min(fit(space[1], texels[1]));
                if z.is_finite() {
                    z.clamp(1.0, 64.0) as u32
                } else {
                    1
                }
            }
        }
    }
}

/// Samples per pixel that optimised keys and Heitz's tables can be made for.
pub const TARGET_SPP: [u32; 9] = [1, 2, 4, 8, 16, 32, 64, 128, 256];

/// Preview renderer settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PreviewSettings {
    /// Scene name (from the render registry).
    pub scene: String,
    /// Which sampler is shown.
    pub mode: SamplerKind,
    /// Show the shown mode and [`PreviewSettings::compare`] side by side.
    pub split: bool,
    /// The sampler on the right of the split view.
    pub compare: SamplerKind,
    /// Samples per pixel the optimised keys and Heitz's table are made for.
    pub target_spp: u32,
    /// Side of the optimised key table, pixels.
    pub key_size: usize,
    /// Length of the key optimiser's schedule, swap attempts per pixel.
    pub key_attempts: f64,
    /// Optimise the keys for every power-of-two spp up to the target at once.
    pub key_progressive: bool,
    /// Image side in pixels.
    pub resolution: usize,
    /// Stop adding passes at this many samples per pixel (`None`: run on).
    pub max_spp: Option<u32>,
    /// Show the paper's comparison: blue and white offsets at 1 and at 9 spp.
    pub paper_figure: bool,
    /// Hand the annealed mask to the preview whenever the annealer pauses or converges.
    pub auto_refresh: bool,
    /// Add passes (off: the accumulations are kept but not advanced, leaving the CPU to the
    /// annealer).
    pub render: bool,
    /// Compute (or load from the cache) the scene's reference image for the error plot.
    pub reference: bool,
    /// Folder of the reference cache; `None`: `references/` in eframe's storage folder.
    pub reference_dir: Option<String>,
    /// Samples per pixel of the reference image.
    pub reference_spp: usize,
    /// Screen pixels per rendered pixel (whole numbers only; side-by-side images share it).
    pub zoom: ImageZoom,
    /// The progressive still image or the frame sequences.
    pub view: PreviewMode,
    /// The Frames mode's settings.
    pub frames: FramesSettings,
}

impl Default for PreviewSettings {
    fn default() -> Self {
        PreviewSettings {
            scene: String::new(),
            mode: SamplerKind::Blue,
            split: false,
            compare: SamplerKind::White,
            target_spp: 4,
            key_size: 128,
            key_attempts: 256.0,
            key_progressive: false,
            resolution: 256,
            max_spp: Some(256),
            paper_figure: false,
            auto_refresh: true,
            render: true,
            reference: true,
            reference_dir: None,
            reference_spp: crate::render::DEFAULT_REFERENCE_SPP,
            zoom: ImageZoom::Fit,
            view: PreviewMode::Progressive,
            frames: FramesSettings::default(),
        }
    }
}

/// Export choices.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ExportSettings {
    /// Write float32 .npy (any d).
    pub npy: bool,
    /// Write 16-bit PNG (d ≤ 4).
    pub png16: bool,
    /// Write 8-bit PNG (d ≤ 4; quantised).
    pub png8: bool,
    /// Write float32 OpenEXR (d ≤ 4).
    pub exr: bool,
    /// Path (without extension) typed or chosen last.
    pub path: String,
    /// Replace existing files.
    pub overwrite: bool,
}

impl Default for ExportSettings {
    fn default() -> Self {
        ExportSettings {
            npy: true,
            png16: true,
            png8: false,
            exr: false,
            path: String::new(),
            overwrite: false,
        }
    }
}

/// Import choices.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ImportSettings {
    /// Path of the mask file typed or chosen last.
    pub path: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_run_is_the_clis_default_description_at_128() {
        let spec = RunSettings::default().spec(2);
        let cli = GenerateSpec {
            width: 128,
            height: 128,
            threads: 2,
            ..GenerateSpec::default()
        };
        assert_eq!(spec, cli);
    }

    #[test]
    fn settings_round_trip_and_missing_fields_default() {
        let mut s = Settings::default();
        s.run.sigma_image = 3.5;
        s.preview.mode = SamplerKind::White;
        let text = serde_json::to_string(&s).unwrap();
        let back: Settings = serde_json::from_str(&text).unwrap();
        assert_eq!(back, s);
        // An older file with only some fields still loads, the rest from defaults.
        let partial: Settings = serde_json::from_str(r#"{"run":{"seed":7}}"#).unwrap();
        assert_eq!(partial.run.seed, 7);
        assert_eq!(partial.run.width, RunSettings::default().width);
        assert_eq!(partial.view, ViewSettings::default());
    }

    #[test]
    fn older_settings_move_to_the_new_default_radius_and_newer_ones_keep_theirs() {
        // A file from before revisions: the old default radius 3 becomes 1, another radius stays.
        let old: Settings = serde_json::from_str(r#"{"run":{"local_radius":3,"seed":9}}"#).unwrap();
        assert_eq!(old.revision, 0);
        let m = old.migrated();
        assert_eq!(
            (m.revision, m.run.local_radius, m.run.seed),
            (SETTINGS_REVISION, 1, 9)
        );
        let other: Settings = serde_json::from_str(r#"{"run":{"local_radius":5}}"#).unwrap();
        assert_eq!(other.migrated().run.local_radius, 5);
        // Saved by this version: a chosen 3 is kept.
        let mut s = Settings::default();
        s.run.local_radius = 3;
        let back: Settings = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        assert_eq!(back.revision, SETTINGS_REVISION);
        assert_eq!(back.migrated().run.local_radius, 3);
    }
}
