//! `bluenoise render`.

/// Arguments of `bluenoise render`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs `bluenoise render`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`bluenoise render` is not built yet")
}
