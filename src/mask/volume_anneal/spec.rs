//! What a volume is made of: its shape, its energy and the annealer's settings.

use crate::error::{Error, Result};
use crate::mask::anneal::{AnnealConfig, Proposal, Schedule, ValueMoves, MAX_THREADS};
use crate::mask::energy::kernel::DEFAULT_ANNEAL_TOLERANCE;
use crate::mask::energy::params::EnergyParams;
use crate::mask::generate::{GenerateSpec, Method};
use crate::mask::sample_mask::check_shape;
use crate::mask::starts::Init;
use crate::mask::volume::{check_frames, DEFAULT_FRAMES};

use super::filters::{Combine, Filter};
use super::temporal::check_sigma_time;

/// σ_t of the paper's energy carried to volumes unless asked otherwise, in frames.
pub const DEFAULT_SIGMA_TIME: f64 = 1.5;

/// How a volume's frames start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VolumeStart {
    /// Every frame its own start of `init`, with a seed of its own.
    #[default]
    Frames,
    /// The golden-shifted mask: the 2-D mask of the same settings (the paper's energy at the
    /// default σ's), shifted toroidally at frame t by frac(t · α), α the R_d generator
    /// ([`crate::mask::rd_alpha`]): frame t is the golden method's offsets at 1 spp, which the
    /// anneal then improves for its energy. Every frame keeps the mask's histogram shifted.
    Golden,
}

/// The energy a volume is annealed for.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum VolumeEnergy {
    /// The paper's energy in every frame plus, for every pixel, its pairs with itself at the
    /// other frames: exp(−Δt²/σ_t² − ‖Δs‖^{d/2}/σ_s²), Δt wrapped.
    Paper {
        /// σ_i, σ_s and the sample distance (shared by both terms).
        params: EnergyParams,
        /// σ_t in frames.
        sigma_time: f64,
    },
    /// The squared response of the centred values (v − ½) to a spatial and a temporal filter
    /// (Donnelly et al. 2024).
    Filter {
        /// The filter applied to every frame (separably in x and y).
        spatial: Filter,
        /// The filter applied to every pixel's sequence.
        temporal: Filter,
        /// How the two make one energy.
        combine: Combine,
    },
}

impl Default for VolumeEnergy {
    fn default() -> Self {
        VolumeEnergy::Paper {
            params: EnergyParams::default(),
            sigma_time: DEFAULT_SIGMA_TIME,
        }
    }
}

impl VolumeEnergy {
    /// Checks every number, naming a bad one.
    pub fn validate(&self) -> Result<()> {
        match self {
            VolumeEnergy::Paper { params, sigma_time } => {
                params.validate()?;
                check_sigma_time(*sigma_time)
            }
            VolumeEnergy::Filter {
                spatial,
                temporal,
                combine,
            } => {
                spatial.validate(false)?;
                temporal.validate(true)?;
                combine.validate()
            }
        }
    }
}

/// A full description of a volume to make; the same spec and seed give the same volume for
/// any thread count (1 included, except at T = 1, which is the 2-D mask of the same settings).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct VolumeSpec {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Frames T (1..=256).
    pub frames: usize,
    /// Sample dimension d.
    pub dim: usize,
    /// The energy annealed.
    pub energy: VolumeEnergy,
    /// Seed of every random choice.
    pub seed: u64,
    /// Every frame's starting mask (each frame has its own seed), or the golden base mask's.
    pub init: Init,
    /// Independent frames or the golden-shifted mask.
    pub start: VolumeStart,
    /// The partner choice of swaps (within a frame).
    pub proposal: Proposal,
    /// The value moves (within a frame).
    pub value_moves: ValueMoves,
    /// The schedule: its attempts per pixel are per pixel of every frame.
    pub schedule: Schedule,
    /// The in-frame kernel's truncation tolerance, also the temporal weights'.
    pub tolerance: f64,
    /// Worker threads (frames that share no pair anneal in parallel).
    pub threads: usize,
}

impl Default for VolumeSpec {
    fn default() -> Self {
        VolumeSpec {
            width: 64,
            height: 64,
            frames: DEFAULT_FRAMES,
            dim: 1,
            energy: VolumeEnergy::default(),
            seed: 1,
            init: Init::default(),
            start: VolumeStart::default(),
            proposal: Proposal::default(),
            value_moves: ValueMoves::default(),
            schedule: Schedule::default(),
            tolerance: DEFAULT_ANNEAL_TOLERANCE,
            threads: 1,
        }
    }
}

impl VolumeSpec {
    /// Checks the shape, the energy and the annealer's settings, naming a bad value.
    pub fn validate(&self) -> Result<()> {
        check_shape(self.width, self.height, self.dim)?;
        check_frames(self.frames)?;
        if self.width * self.height < 2 {
            return Err(Error::invalid(
                "size",
                format!("{}x{}", self.width, self.height),
                "a frame needs at least two pixels to swap",
            ));
        }
        self.energy.validate()?;
        if self.threads == 0 || self.threads > MAX_THREADS {
            return Err(Error::invalid(
                "threads",
                self.threads,
                format!("must be between 1 and {MAX_THREADS}"),
            ));
        }
        self.anneal_config(EnergyParams::default()).validate()
    }

    /// The 2-D annealer's configuration of these settings with `params`.
    pub(crate) fn anneal_config(&self, params: EnergyParams) -> AnnealConfig {
        AnnealConfig {
            params,
            proposal: self.proposal,
            value_moves: self.value_moves,
            schedule: self.schedule,
            seed: self.seed,
            tolerance: self.tolerance,
            threads: self.threads,
        }
    }

    /// The 2-D mask's spec of the same settings (what a one-frame volume of the paper's
    /// energy is).
    pub fn mask_spec(&self, params: EnergyParams) -> GenerateSpec {
        GenerateSpec {
            width: self.width,
            height: self.height,
            dim: self.dim,
            method: Method::Anneal,
            params,
            seed: self.seed,
            init: self.init,
            proposal: self.proposal,
            value_moves: self.value_moves,
            schedule: self.schedule,
            budget: None,
            tolerance: self.tolerance,
            threads: self.threads,
            ..GenerateSpec::default()
        }
    }

    /// Swap attempts per frame over the whole schedule.
    pub fn attempts_per_frame(&self) -> u64 {
        ((self.schedule.swaps_per_pixel() * (self.width * self.height) as f64).round() as u64)
            .max(1)
    }
}
