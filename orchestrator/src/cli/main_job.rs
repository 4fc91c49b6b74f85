//! `fopid` with no subcommand (`cargo run --release`): the main job.

/// Run the main job on the embedded default scenario.
pub fn run() -> anyhow::Result<()> {
    anyhow::bail!("the main job is not implemented yet")
}
