//! A volume's settings (Frames T > 1): the energy's name and what the run settings make of a
//! volume, checked by the library.

use serde::{Deserialize, Serialize};

use super::settings::{MethodChoice, RunSettings};
use crate::mask::{check_frames, Combine, Filter, VolumeEnergy, VolumeSpec};
use crate::sampling::{ErrorVolumeSpec, KeySpec};

/// The energy of a volume (the library's [`VolumeEnergy`], by name).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum VolumeEnergyChoice {
    /// The paper's energy in every frame plus each pixel's pairs over time (σ_t).
    #[default]
    Paper,
    /// The squared response to a spatial and a temporal filter (Donnelly et al. 2024).
    Filter,
    /// Every pixel walks a lattice over the frames; the base mask is arranged on the error of
    /// the frames accumulated by a filter (`bluenoise generate --energy error --frames T`).
    Error,
}

impl VolumeEnergyChoice {
    /// All choices, in menu order.
    pub const ALL: [VolumeEnergyChoice; 3] = [
        VolumeEnergyChoice::Paper,
        VolumeEnergyChoice::Filter,
        VolumeEnergyChoice::Error,
    ];

    /// The name shown in the UI.
    pub fn label(self) -> &'static str {
        match self {
            VolumeEnergyChoice::Paper => "paper (σ_t)",
            VolumeEnergyChoice::Filter => "filter",
            VolumeEnergyChoice::Error => "error (accumulated frames)",
        }
    }
}

/// What the volume annealer runs: a volume of the mask annealer's energies, or one annealed on
/// the accumulated frames' error.
#[derive(Clone, Debug, PartialEq)]
pub enum VolumeRunSpec {
    /// The paper's or the filter energy ([`crate::mask::VolumeAnnealer`]).
    Anneal(VolumeSpec),
    /// The error energy ([`crate::sampling::ErrorVolumeOptimiser`]).
    Error(ErrorVolumeSpec),
}

impl VolumeRunSpec {
    /// Frames T.
    pub fn frames(&self) -> usize {
        match self {
            VolumeRunSpec::Anneal(s) => s.frames,
            VolumeRunSpec::Error(s) => s.frames,
        }
    }

    /// The mask annealer's volume spec, when it is one.
    pub fn anneal(&self) -> Option<&VolumeSpec> {
        match self {
            VolumeRunSpec::Anneal(s) => Some(s),
            VolumeRunSpec::Error(_) => None,
        }
    }

    /// The error volume's spec, when it is one.
    pub fn error(&self) -> Option<&ErrorVolumeSpec> {
        match self {
            VolumeRunSpec::Error(s) => Some(s),
            VolumeRunSpec::Anneal(_) => None,
        }
    }
}

impl RunSettings {
    /// The volume these settings describe for sample dimension `dim` (what `bluenoise generate
    /// --frames T` makes of the same choices: the error energy at 1 spp per frame, with its
    /// default integrands and schedule), `None` at T = 1 (a 2-D mask), or why they are refused,
    /// naming the value.
    pub fn volume_spec(&self, dim: usize) -> Result<Option<VolumeRunSpec>, String> {
        if self.frames == 1 {
            return Ok(None);
        }
        check_frames(self.frames).map_err(|e| e.to_string())?;
        if self.method != MethodChoice::Anneal {
            return Err(format!(
                "method = {} makes 2-D masks only: a volume (Frames T = {}) is annealed",
                self.method.label(),
                self.frames
            ));
        }
        let mask = self.spec(dim);
        let energy = match self.volume_energy {
            VolumeEnergyChoice::Error => {
                let temporal = Filter::parse(&self.accumulate_filter, true)
                    .map_err(|e| format!("accumulated by: {e}"))?;
                let spec = ErrorVolumeSpec {
                    frames: self.frames,
                    temporal,
                    anneal: KeySpec {
                        width: mask.width,
                        height: mask.height,
                        dim,
                        spp: 1,
                        seed: mask.seed,
                        sigma_image: mask.params.sigma_image,
                        ..ErrorVolumeSpec::default().anneal
                    },
                };
                spec.validate().map_err(|e| e.to_string())?;
                return Ok(Some(VolumeRunSpec::Error(spec)));
            }
            VolumeEnergyChoice::Paper => VolumeEnergy::Paper {
                params: mask.params,
                sigma_time: self.sigma_time,
            },
            VolumeEnergyChoice::Filter => {
                let named = |what: &str, e: crate::error::Error| format!("{what}: {e}");
                VolumeEnergy::Filter {
                    spatial: Filter::parse(&self.spatial_filter, false)
                        .map_err(|e| named("spatial filter", e))?,
                    temporal: Filter::parse(&self.temporal_filter, true)
                        .map_err(|e| named("temporal filter", e))?,
                    combine: Combine::parse(&self.combine).map_err(|e| named("combine", e))?,
                }
            }
        };
        let spec = VolumeSpec {
            width: mask.width,
            height: mask.height,
            frames: self.frames,
            dim,
            energy,
            seed: mask.seed,
            init: mask.init,
            proposal: mask.proposal,
            value_moves: mask.value_moves,
            schedule: mask.schedule,
            tolerance: mask.tolerance,
            threads: mask.threads,
            // Independent frames, as `generate --frames` without `--start`.
            ..VolumeSpec::default()
        };
        spec.validate().map_err(|e| e.to_string())?;
        Ok(Some(VolumeRunSpec::Anneal(spec)))
    }
}
