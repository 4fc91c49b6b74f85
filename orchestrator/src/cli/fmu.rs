//! `fopid fmu`.

/// Arguments of `fopid fmu`.
#[derive(Debug, clap::Args)]
pub struct FmuArgs {}

/// Run `fopid fmu`.
pub fn run(args: FmuArgs) -> anyhow::Result<()> {
    let _ = args;
    anyhow::bail!("fopid fmu is not implemented yet")
}
