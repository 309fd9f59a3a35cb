//! `bluenoise analyze`.

/// Arguments of `bluenoise analyze`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs `bluenoise analyze`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`bluenoise analyze` is not built yet")
}
