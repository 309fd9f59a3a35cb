//! `bluenoise report`.

/// Arguments of `bluenoise report`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs `bluenoise report`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`bluenoise report` is not built yet")
}
