//! `bluenoise stability`.

/// Arguments of `bluenoise stability`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs `bluenoise stability`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`bluenoise stability` is not built yet")
}
