//! `fopid scenarios`: list the built-in scenarios or print one as TOML.
use anyhow::Context;

use fopid_robot::scenario::{Scenario, all_builtins, builtin};

/// Arguments of `fopid scenarios`.
#[derive(Debug, clap::Args)]
pub struct ScenariosArgs {
    /// Print this built-in scenario's TOML (a starting point for your own scenario file).
    #[arg(long, value_name = "NAME")]
    pub show: Option<String>,
}

/// Run `fopid scenarios`.
pub fn run(args: ScenariosArgs) -> anyhow::Result<()> {
    match args.show {
        Some(name) => {
            let b = builtin(&name).with_context(|| {
                format!(
                    "no built-in scenario named {name:?}; built-ins: {}",
                    all_builtins()
                        .map(|b| b.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })?;
            print!("{}", b.toml);
        }
        None => {
            for b in all_builtins() {
                let s = Scenario::from_toml(b.toml, b.name)
                    .with_context(|| format!("built-in scenario {}", b.name))?;
                println!("{:<17} {}", b.name, s.description);
            }
        }
    }
    Ok(())
}
