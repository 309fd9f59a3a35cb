//! How a starting mask is drawn: the [`Init`] choice and [`Mask::from_init`].

use crate::error::Result;
use crate::mask::sample_mask::Mask;

/// How a starting mask is drawn from a seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Init {
    /// Independent uniform values: the paper's starting point.
    White,
    /// A stratified point set, randomly assigned to pixels: every 1-D marginal is exactly
    /// uniform (N strata, one value each), so annealing (which only permutes values) ends with
    /// a perfectly uniform histogram. This is the default for that reason.
    #[default]
    Stratified,
    /// The stratified values sorted along a space-filling curve of the value space and
    /// assigned in void-and-cluster rank order (see `mask::starts::ordered`): blue before any swap.
    /// Void-and-cluster's searches are O(N²), so at most `MAX_VAC_PIXELS` pixels.
    Ordered,
}

impl std::fmt::Display for Init {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Init::White => "white",
            Init::Stratified => "stratified",
            Init::Ordered => "ordered",
        })
    }
}

impl Mask {
    /// A starting mask drawn from `seed` as `init` says.
    pub fn from_init(
        init: Init,
        width: usize,
        height: usize,
        dim: usize,
        seed: u64,
    ) -> Result<Self> {
        match init {
            Init::White => Self::white(width, height, dim, seed),
            Init::Stratified => Self::stratified(width, height, dim, seed),
            Init::Ordered => super::ordered::ordered(width, height, dim, seed),
        }
    }
}
