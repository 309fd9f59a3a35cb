//! `bluenoise bench`.

/// Arguments of `bluenoise bench`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs `bluenoise bench`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`bluenoise bench` is not built yet")
}
