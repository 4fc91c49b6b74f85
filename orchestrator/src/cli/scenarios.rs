//! `fopid scenarios`.

/// Arguments of `fopid scenarios`.
#[derive(Debug, clap::Args)]
pub struct ScenariosArgs {}

/// Run `fopid scenarios`.
pub fn run(args: ScenariosArgs) -> anyhow::Result<()> {
    let _ = args;
    anyhow::bail!("fopid scenarios is not implemented yet")
}
