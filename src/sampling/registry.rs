//! The one list of samplers: each [`SamplerKind`] has its name (as the CLI takes it), its
//! label (as the explorer's toggle shows it), its family (offsets of the paper's shared
//! pattern, or per-pixel sequences), the dimensions, spp and tile it supports (checked here,
//! once, by name) and how to build it ([`SamplerKind::build`]) into a [`Sampler`], whose
//! per-sample functions live in the samplers' own modules and are dispatched here. The CLI's
//! `--sampler`, `samples`, `render` and `report`, the renderer and the explorer's toggle and
//! split view all read it: a new sampler is a variant of both enums here, its own module and a
//! test (ARCHITECTURE.md, "Where to add things").

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::mask::{Mask, MAX_DIM};
use crate::rng::derive_seed;

use super::heitz::{Heitz2019, HEITZ_DIMS, HEITZ_TILE};
use super::keys::{SobolKeys, MAX_KEY_SPP};
use super::lattice::MAX_SEARCHED_LATTICE;
use super::offsets::Offsets;
use super::oqmc::{OpenQmc, OpenQmcVariant, OPENQMC_TILE};
use super::pattern::{Pattern, PatternKind};
use super::zsobol::ZSobol;

/// Stream of the white offsets' seed (derived from the sampler's seed).
const WHITE_STREAM: u64 = 0x0FF5;

/// The two families of samplers, told apart by what varies between pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SamplerFamily {
    /// One pattern shared by every pixel, toroidally shifted per pixel ([`Offsets`]).
    Offsets,
    /// Every pixel has a sequence of its own.
    PerPixel,
}

/// Which spp a sampler can give.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SppRule {
    /// Any number of samples per pixel.
    Any,
    /// 1 to this many.
    UpTo(usize),
    /// A power of two from 1 to this many.
    PowerOfTwoUpTo(usize),
}

/// What a sampler is built from besides its seed and dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SamplerNeeds {
    /// Nothing: it is made on the spot.
    Nothing,
    /// A blue mask of the scene's d (the caller generates, loads or anneals it).
    Mask,
    /// A mask of the scene's d annealed on the error of `pattern` at the spp
    /// ([`super::ErrorMaskOptimiser`]; the caller makes or loads it).
    ErrorMask {
        /// The pattern it shifts.
        pattern: PatternKind,
    },
    /// An optimised key table (per spp, or progressive: one for every spp up to its own).
    Keys {
        /// Optimised for every power-of-two prefix at once.
        progressive: bool,
    },
}

/// Every sampler the project knows (see the module docs). The variant names are the
/// explorer's saved settings (`OffsetMode` before the registry).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum SamplerKind {
    /// The paper's: a blue-noise mask, tiled, shifting a shared stratified pattern.
    #[default]
    Blue,
    /// Independent random offsets per pixel of the shared pattern.
    White,
    /// No offsets: every pixel uses the same pattern.
    None,
    /// Per-pixel Owen-scrambled Sobol keys optimised for the spp.
    Optimised,
    /// One key table optimised for every power-of-two prefix up to its spp.
    Progressive,
    /// The optimised sampler's sequences with keys in random order (its own white noise).
    SobolWhite,
    /// Heitz et al. 2019's published table for the spp.
    Heitz2019,
    /// Ahmed & Wonka 2020's screen-space Sobol (pbrt-v4's default).
    ZSobol,
    /// OpenQMC's `SobolSampler` (white noise between pixels, the reference).
    OpenQmcSobol,
    /// OpenQMC's `SobolBnSampler` (blue noise at every prefix).
    OpenQmcSobolBn,
    /// OpenQMC's `LatticeBnSampler` (a rank-1 lattice, blue noise at every prefix).
    OpenQmcLatticeBn,
    /// OpenQMC's `PmjBnSampler` (pmj02, blue noise at every prefix).
    OpenQmcPmjBn,
    /// A rank-1 lattice of spp points shifted by a mask annealed on its error (Belcour & Heitz
    /// 2021's screen-space lattice).
    Lattice,
    /// The rank-1 lattice shifted by the paper's mask.
    LatticePaper,
}

/// What [`SamplerKind::build`] takes.
#[derive(Clone, Debug)]
pub struct SamplerInputs {
    /// Dimensions per sample (the scene's d).
    pub dim: usize,
    /// Samples per pixel the sampler is made for (per-spp samplers), or the most it will
    /// render.
    pub spp: usize,
    /// Side of a generated table (random key tables), pixels.
    pub tile: usize,
    /// Seed of every random choice.
    pub seed: u64,
    /// The mask, for [`SamplerNeeds::Mask`].
    pub mask: Option<Mask>,
    /// The key table, for [`SamplerNeeds::Keys`].
    pub keys: Option<SobolKeys>,
}

impl SamplerInputs {
    /// Inputs with no mask and no keys.
    pub fn new(dim: usize, spp: usize, tile: usize, seed: u64) -> Self {
        SamplerInputs {
            dim,
            spp,
            tile,
            seed,
            mask: None,
            keys: None,
        }
    }
}

impl SamplerKind {
    /// How many kinds there are (the length of per-kind arrays).
    pub const COUNT: usize = 14;

    /// Every kind, in the explorer's toggle order.
    pub const ALL: [SamplerKind; Self::COUNT] = [
        SamplerKind::Blue,
        SamplerKind::White,
        SamplerKind::None,
        SamplerKind::Optimised,
        SamplerKind::Progressive,
        SamplerKind::SobolWhite,
        SamplerKind::Heitz2019,
        SamplerKind::ZSobol,
        SamplerKind::OpenQmcSobol,
        SamplerKind::OpenQmcSobolBn,
        SamplerKind::OpenQmcLatticeBn,
        SamplerKind::OpenQmcPmjBn,
        SamplerKind::Lattice,
        SamplerKind::LatticePaper,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            SamplerKind::Blue => "paper",
            SamplerKind::White => "white",
            SamplerKind::None => "none",
            SamplerKind::Optimised => "optimised",
            SamplerKind::Progressive => "progressive",
            SamplerKind::SobolWhite => "sobol-white",
            SamplerKind::Heitz2019 => "heitz2019",
            SamplerKind::ZSobol => "zsobol",
            SamplerKind::OpenQmcSobol => "openqmc-sobol",
            SamplerKind::OpenQmcSobolBn => "openqmc-sobolbn",
            SamplerKind::OpenQmcLatticeBn => "openqmc-latticebn",
            SamplerKind::OpenQmcPmjBn => "openqmc-pmjbn",
            SamplerKind::Lattice => "lattice",
            SamplerKind::LatticePaper => "lattice-paper",
        }
    }

    /// Other names the command line takes.
    pub fn aliases(self) -> &'static [&'static str] {
        match self {
            SamplerKind::Blue => &["blue"],
            SamplerKind::Optimised => &["optimized"],
            SamplerKind::Heitz2019 => &["heitz"],
            _ => &[],
        }
    }

    /// The kind named `name` (or one of its aliases).
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name || k.aliases().contains(&name))
    }

    /// The name shown in the explorer.
    pub fn label(self) -> &'static str {
        match self {
            SamplerKind::Blue => "Blue",
            SamplerKind::White => "White",
            SamplerKind::None => "None",
            SamplerKind::Optimised => "Optimised",
            SamplerKind::Progressive => "Progressive",
            SamplerKind::SobolWhite => "Sobol white",
            SamplerKind::Heitz2019 => "Heitz 2019",
            SamplerKind::ZSobol => "ZSobol",
            SamplerKind::OpenQmcSobol => "OpenQMC Sobol",
            SamplerKind::OpenQmcSobolBn => "OpenQMC SobolBn",
            SamplerKind::OpenQmcLatticeBn => "OpenQMC LatticeBn",
            SamplerKind::OpenQmcPmjBn => "OpenQMC PmjBn",
            SamplerKind::Lattice => "Lattice",
            SamplerKind::LatticePaper => "Lattice (paper's mask)",
        }
    }

    /// What the sampler is, for captions, hover texts and help.
    pub fn description(self) -> &'static str {
        match self {
            SamplerKind::Blue => "blue offsets (the paper's mask shifting a shared pattern)",
            SamplerKind::White => "white offsets (independent random shifts)",
            SamplerKind::None => "no offsets (one pattern for every pixel)",
            SamplerKind::Optimised => "optimised Sobol keys (error-optimised for the target spp)",
            SamplerKind::Progressive => {
                "progressive Sobol keys (error-optimised for every power-of-two spp)"
            }
            SamplerKind::SobolWhite => "Sobol keys in random order",
            SamplerKind::Heitz2019 => "Heitz et al. 2019's table for the target spp",
            SamplerKind::ZSobol => {
                "Ahmed & Wonka 2020's Morton-ordered Sobol (pbrt-v4's default) for the target spp"
            }
            SamplerKind::OpenQmcSobol => "OpenQMC's Owen-scrambled Sobol (white between pixels)",
            SamplerKind::OpenQmcSobolBn => "OpenQMC's blue-noise Sobol (progressive)",
            SamplerKind::OpenQmcLatticeBn => "OpenQMC's blue-noise rank-1 lattice (progressive)",
            SamplerKind::OpenQmcPmjBn => "OpenQMC's blue-noise pmj02 (progressive)",
            SamplerKind::Lattice => {
                "a rank-1 lattice shifted by a mask annealed on its error at the target spp"
            }
            SamplerKind::LatticePaper => "a rank-1 lattice shifted by the paper's mask",
        }
    }

    /// Index into per-kind arrays (its place in [`Self::ALL`]).
    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether the explorer's preview renders it. Progressive keys are the Optimised
    /// accumulation with "progressive" ticked; random keys are `report`'s reference only.
    pub fn in_explorer(self) -> bool {
        !matches!(self, SamplerKind::Progressive | SamplerKind::SobolWhite)
    }

    /// Offsets of a shared pattern, or per-pixel sequences.
    pub fn family(self) -> SamplerFamily {
        match self {
            SamplerKind::Blue
            | SamplerKind::White
            | SamplerKind::None
            | SamplerKind::Lattice
            | SamplerKind::LatticePaper => SamplerFamily::Offsets,
            _ => SamplerFamily::PerPixel,
        }
    }

    /// What it is built from.
    pub fn needs(self) -> SamplerNeeds {
        match self {
            SamplerKind::Blue | SamplerKind::LatticePaper => SamplerNeeds::Mask,
            SamplerKind::Lattice => SamplerNeeds::ErrorMask {
                pattern: PatternKind::Lattice,
            },
            SamplerKind::Optimised => SamplerNeeds::Keys { progressive: false },
            SamplerKind::Progressive => SamplerNeeds::Keys { progressive: true },
            _ => SamplerNeeds::Nothing,
        }
    }

    /// Whether one sampler is made per spp (rather than one serving every spp up to the
    /// largest rendered).
    pub fn per_spp(self) -> bool {
        matches!(
            self,
            SamplerKind::Optimised
                | SamplerKind::SobolWhite
                | SamplerKind::Heitz2019
                | SamplerKind::ZSobol
                | SamplerKind::Lattice
                | SamplerKind::LatticePaper
        )
    }

    /// The most dimensions it gives.
    pub fn max_dim(self) -> usize {
        match self {
            SamplerKind::Heitz2019 => HEITZ_DIMS,
            _ => MAX_DIM,
        }
    }

    /// The spp it can be made for.
    pub fn spp_rule(self) -> SppRule {
        match self {
            SamplerKind::Heitz2019 => SppRule::PowerOfTwoUpTo(256),
            SamplerKind::Optimised | SamplerKind::Progressive | SamplerKind::SobolWhite => {
                SppRule::UpTo(MAX_KEY_SPP)
            }
            SamplerKind::ZSobol => SppRule::UpTo(1 << 20),
            SamplerKind::Lattice | SamplerKind::LatticePaper => SppRule::UpTo(MAX_SEARCHED_LATTICE),
            _ => SppRule::Any,
        }
    }

    /// The side of its fixed table, when it has one the tile must equal (`samples --size`).
    pub fn fixed_tile(self) -> Option<usize> {
        match self {
            SamplerKind::Heitz2019 => Some(HEITZ_TILE),
            _ => None,
        }
    }

    /// The period in pixels after which its samples repeat, when it is fixed.
    pub fn period(self) -> Option<usize> {
        match self {
            SamplerKind::Heitz2019 => Some(HEITZ_TILE),
            SamplerKind::OpenQmcSobol
            | SamplerKind::OpenQmcSobolBn
            | SamplerKind::OpenQmcLatticeBn
            | SamplerKind::OpenQmcPmjBn => Some(OPENQMC_TILE),
            _ => None,
        }
    }

    /// Checks that it can give `dim` dimensions; the error names the sampler.
    pub fn check_dim(self, dim: usize) -> Result<()> {
        let max = self.max_dim();
        if dim == 0 || dim > max {
            let why = match self {
                SamplerKind::Heitz2019 => {
                    format!("Heitz et al. 2019's tables hold 1 to {HEITZ_DIMS} dimensions")
                }
                _ => format!("{} gives 1 to {max} dimensions", self.name()),
            };
            return Err(Error::invalid("dims", dim, why));
        }
        Ok(())
    }

    /// Checks that it can be made for `spp` samples per pixel; the error names the sampler.
    pub fn check_spp(self, spp: usize) -> Result<()> {
        let ok = match self.spp_rule() {
            SppRule::Any => spp >= 1,
            SppRule::UpTo(max) => (1..=max).contains(&spp),
            SppRule::PowerOfTwoUpTo(max) => spp.is_power_of_two() && spp <= max,
        };
        if ok {
            return Ok(());
        }
        let why = match (self, self.spp_rule()) {
            (SamplerKind::Heitz2019, _) => "Heitz et al. 2019 publish tables for 1, 2, 4, 8, 16, \
                                            32, 64, 128 and 256 spp only"
                .to_string(),
            (_, SppRule::UpTo(max)) => format!("{} gives 1 to {max} spp", self.name()),
            (_, SppRule::PowerOfTwoUpTo(max)) => {
                format!("{} gives a power of two from 1 to {max} spp", self.name())
            }
            (_, SppRule::Any) => format!("{} needs at least 1 spp", self.name()),
        };
        Err(Error::invalid("spp", spp, why))
    }

    /// Checks dimensions and spp together (what every caller runs before building).
    pub fn check(self, dim: usize, spp: usize) -> Result<()> {
        self.check_dim(dim)?;
        self.check_spp(spp)
    }

    /// The sampler for `inputs` (checked with [`Self::check`]); a needed mask or key table
    /// that is missing, or of another d, is an error naming it.
    pub fn build(self, inputs: SamplerInputs) -> Result<Sampler> {
        let SamplerInputs {
            dim,
            spp,
            tile,
            seed,
            mask,
            keys,
        } = inputs;
        self.check(dim, spp)?;
        let sampler = match self {
            SamplerKind::Blue => match mask {
                Some(mask) => Sampler::Shifted(Offsets::Blue(mask)),
                None => return Err(Error::invalid("mask", "none", "paper needs a blue mask")),
            },
            SamplerKind::White => Sampler::Shifted(Offsets::White {
                seed: derive_seed(seed, WHITE_STREAM),
            }),
            SamplerKind::None => Sampler::Shifted(Offsets::None),
            SamplerKind::Optimised | SamplerKind::Progressive => match keys {
                Some(keys) => Sampler::Sobol(keys),
                None => {
                    return Err(Error::invalid(
                        "key table",
                        "none",
                        format!("{} needs an optimised key table", self.name()),
                    ))
                }
            },
            SamplerKind::SobolWhite => Sampler::Sobol(SobolKeys::new(tile, tile, dim, spp, seed)?),
            SamplerKind::Heitz2019 => Sampler::Heitz2019(Heitz2019::new(spp)?),
            SamplerKind::ZSobol => Sampler::ZSobol(ZSobol::new(spp, seed)?),
            SamplerKind::OpenQmcSobol => {
                Sampler::OpenQmc(OpenQmc::new(OpenQmcVariant::Sobol, seed))
            }
            SamplerKind::OpenQmcSobolBn => {
                Sampler::OpenQmc(OpenQmc::new(OpenQmcVariant::SobolBn, seed))
            }
            SamplerKind::OpenQmcLatticeBn => {
                Sampler::OpenQmc(OpenQmc::new(OpenQmcVariant::LatticeBn, seed))
            }
            SamplerKind::OpenQmcPmjBn => {
                Sampler::OpenQmc(OpenQmc::new(OpenQmcVariant::PmjBn, seed))
            }
            SamplerKind::Lattice | SamplerKind::LatticePaper => match mask {
                Some(mask) => Sampler::ShiftedPattern {
                    kind: self,
                    pattern: Pattern::lattice(spp, dim)?,
                    offsets: Offsets::Blue(mask),
                },
                None => {
                    let which = if self == SamplerKind::Lattice {
                        "a mask annealed on the lattice's error"
                    } else {
                        "a blue mask"
                    };
                    return Err(Error::invalid(
                        "mask",
                        "none",
                        format!("{} needs {which}", self.name()),
                    ));
                }
            },
        };
        sampler.check_dim(dim)?;
        Ok(sampler)
    }
}

/// A built sampler (usually by [`SamplerKind::build`]): the offsets of the paper's shared
/// pattern, or one of the per-pixel samplers.
#[derive(Clone, Debug, PartialEq)]
pub enum Sampler {
    /// The paper's: a stratified pattern shared by all pixels, toroidally shifted per pixel
    /// (a blue mask, white offsets or none).
    Shifted(Offsets),
    /// Per-pixel blocks of one Owen-scrambled Sobol sequence (keys optimised by
    /// [`super::KeyOptimiser`], or in random order).
    Sobol(SobolKeys),
    /// Heitz et al. 2019's table for one spp. Past its 256 samples each further block of 256
    /// passes is shifted by a random vector shared by all pixels (unbiased, unoptimised).
    Heitz2019(Heitz2019),
    /// Ahmed & Wonka 2020's Morton-ordered Sobol (pbrt-v4's `ZSobolSampler`).
    ZSobol(ZSobol),
    /// One of OpenQMC's samplers.
    OpenQmc(OpenQmc),
    /// A fixed pattern (a rank-1 lattice) shared by all pixels and shifted per pixel by
    /// `offsets`: pass k < N reads the pattern's point k; each further block of N passes reads
    /// the pattern shifted by a random vector shared by all pixels (unbiased, unoptimised).
    ShiftedPattern {
        /// The registry's kind it was built as.
        kind: SamplerKind,
        /// The N points.
        pattern: Pattern,
        /// The per-pixel shifts.
        offsets: Offsets,
    },
}

impl Sampler {
    /// A short name: `blue`, `white`, `none`, `sobol`, or the registry's name of the others.
    pub fn label(&self) -> &'static str {
        match self {
            Sampler::Shifted(o) => o.label(),
            Sampler::Sobol(_) => "sobol",
            Sampler::Heitz2019(_) => SamplerKind::Heitz2019.name(),
            Sampler::ZSobol(_) => SamplerKind::ZSobol.name(),
            Sampler::OpenQmc(q) => q.kind().name(),
            Sampler::ShiftedPattern { kind, .. } => kind.name(),
        }
    }

    /// Offsets of a shared pattern, or per-pixel sequences.
    pub fn family(&self) -> SamplerFamily {
        match self {
            Sampler::Shifted(_) | Sampler::ShiftedPattern { .. } => SamplerFamily::Offsets,
            _ => SamplerFamily::PerPixel,
        }
    }

    /// Checks that the sampler can give `dim` dimensions: the registry's limit of its kind,
    /// and a mask's or key table's own d. [`super::PixelSamples::new`] runs it, once.
    pub fn check_dim(&self, dim: usize) -> Result<()> {
        match self {
            Sampler::Shifted(Offsets::Blue(mask)) if mask.dim() != dim => Err(Error::invalid(
                "mask dimension",
                mask.dim(),
                format!("the scene consumes d = {dim}, so its mask must have d = {dim}"),
            )),
            Sampler::Sobol(keys) if keys.dim() != dim => Err(Error::invalid(
                "key table dimension",
                keys.dim(),
                format!("the scene consumes d = {dim}, so its key table must have d = {dim}"),
            )),
            Sampler::Shifted(Offsets::Blue(_)) => SamplerKind::Blue.check_dim(dim),
            Sampler::Shifted(Offsets::White { .. }) => SamplerKind::White.check_dim(dim),
            Sampler::Shifted(Offsets::None) => SamplerKind::None.check_dim(dim),
            Sampler::Sobol(_) => SamplerKind::Optimised.check_dim(dim),
            Sampler::Heitz2019(_) => SamplerKind::Heitz2019.check_dim(dim),
            Sampler::ZSobol(_) => SamplerKind::ZSobol.check_dim(dim),
            Sampler::OpenQmc(q) => q.kind().check_dim(dim),
            Sampler::ShiftedPattern {
                kind,
                pattern,
                offsets,
            } => {
                if pattern.dim() != dim {
                    return Err(Error::invalid(
                        "pattern dimension",
                        pattern.dim(),
                        format!("the scene consumes d = {dim}, so its pattern must have d = {dim}"),
                    ));
                }
                if let Offsets::Blue(mask) = offsets {
                    if mask.dim() != dim {
                        return Err(Error::invalid(
                            "mask dimension",
                            mask.dim(),
                            format!(
                                "the scene consumes d = {dim}, so its mask must have d = {dim}"
                            ),
                        ));
                    }
                }
                kind.check_dim(dim)
            }
        }
    }

    /// The sampler laid over a `width × height` image (zsobol's Morton order needs the size;
    /// the others are unchanged).
    pub(crate) fn for_image(self, width: usize, height: usize) -> Result<Self> {
        Ok(match self {
            Sampler::ZSobol(z) => Sampler::ZSobol(z.for_image(width, height)?),
            other => other,
        })
    }

    /// Sample `pass` of pixel (x, y) of a per-pixel sampler, written to `out` (one value per
    /// dimension); `seed` is the render's. A shifted sampler's samples need its pattern and
    /// offsets, which [`super::PixelSamples`] holds: it gives none here.
    #[inline]
    pub(crate) fn sample_per_pixel(
        &self,
        seed: u64,
        x: usize,
        y: usize,
        pass: u64,
        out: &mut [f32],
    ) {
        match self {
            Sampler::Shifted(_) | Sampler::ShiftedPattern { .. } => {
                debug_assert!(false, "shifted samples come from PixelSamples")
            }
            Sampler::Sobol(keys) => keys.sample(x, y, pass, out),
            Sampler::Heitz2019(t) => t.sample(seed, x, y, pass, out),
            Sampler::ZSobol(z) => z.sample(x, y, pass, out),
            Sampler::OpenQmc(q) => q.sample(x, y, pass, out),
        }
    }
}

impl From<Offsets> for Sampler {
    fn from(offsets: Offsets) -> Self {
        Sampler::Shifted(offsets)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_indices_follow_the_list() {
        for (i, k) in SamplerKind::ALL.into_iter().enumerate() {
            assert_eq!(k.index(), i);
            assert_eq!(SamplerKind::parse(k.name()), Some(k));
            for a in k.aliases() {
                assert_eq!(SamplerKind::parse(a), Some(k));
            }
        }
        assert_eq!(SamplerKind::parse("sobol"), None);
    }

    #[test]
    fn limits_are_checked_by_name() {
        let e = SamplerKind::Heitz2019.check(9, 4).unwrap_err().to_string();
        assert!(e.starts_with("dims = 9") && e.contains("Heitz"), "{e}");
        let e = SamplerKind::Heitz2019.check(2, 3).unwrap_err().to_string();
        assert!(e.starts_with("spp = 3"), "{e}");
        let e = SamplerKind::ZSobol.check(9, 4).unwrap_err().to_string();
        assert!(e.contains("zsobol gives 1 to 8"), "{e}");
        assert!(SamplerKind::OpenQmcPmjBn.check(8, 1000).is_ok());
        assert!(SamplerKind::White.check(2, 0).is_err());
        let e = SamplerKind::Blue
            .build(SamplerInputs::new(2, 4, 16, 1))
            .unwrap_err()
            .to_string();
        assert!(e.contains("blue mask"), "{e}");
        let mask = Mask::white(4, 4, 3, 1).unwrap();
        let inputs = SamplerInputs {
            mask: Some(mask),
            ..SamplerInputs::new(2, 4, 16, 1)
        };
        let e = SamplerKind::Blue.build(inputs).unwrap_err().to_string();
        assert!(e.starts_with("mask dimension = 3"), "{e}");
    }
}
