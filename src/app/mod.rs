//! The egui explorer: the only place with threads and egui.

/// Opens the explorer window (blocks until it is closed).
pub fn run() -> anyhow::Result<()> {
    anyhow::bail!("the explorer is not built yet")
}
