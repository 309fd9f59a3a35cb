//! Starting masks: white noise, the stratified set, void-and-cluster (d = 1) and the ordered
//! start built on it.

mod init;
mod ordered;
mod stratified;
mod void_cluster;

pub use init::Init;
// The ordered start's curve key, for `tooling::research` only.
#[cfg(feature = "research")]
pub use ordered::curve_key;
pub use stratified::grid_shape;
pub use void_cluster::{void_and_cluster, DEFAULT_VAC_SIGMA, MAX_VAC_PIXELS};
