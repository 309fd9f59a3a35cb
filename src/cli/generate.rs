//! `bluenoise generate`.

/// Arguments of `bluenoise generate`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs `bluenoise generate`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`bluenoise generate` is not built yet")
}
