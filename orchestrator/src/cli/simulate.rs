//! `fopid simulate`.

/// Arguments of `fopid simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {}

/// Run `fopid simulate`.
pub fn run(args: SimulateArgs) -> anyhow::Result<()> {
    let _ = args;
    anyhow::bail!("fopid simulate is not implemented yet")
}
