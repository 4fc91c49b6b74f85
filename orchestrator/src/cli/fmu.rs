//! `fopid fmu --out DIR`: package the controller as `DIR/FopidController.fmu`.

use std::path::PathBuf;

use anyhow::Context as _;

use crate::package;

/// Arguments of `fopid fmu`.
#[derive(Debug, clap::Args)]
pub struct FmuArgs {
    /// Directory to write FopidController.fmu into (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The built FMU library to package (default: $FOPID_FMU_LIBRARY, else libfopid_controller_fmu.so
    /// next to this executable).
    #[arg(long, value_name = "FILE")]
    pub library: Option<PathBuf>,
}

/// Run `fopid fmu`.
pub fn run(args: FmuArgs) -> anyhow::Result<()> {
    let library = match args.library {
        Some(path) => path,
        None => package::locate_fmu_library().context("cannot find the FMU library to package")?,
    };
    log::info!("packaging {}", library.display());
    let fmu = package::write_fmu(&args.out, &library).with_context(|| {
        format!(
            "cannot write {} into {}",
            package::FMU_FILE_NAME,
            args.out.display()
        )
    })?;
    println!("{}", fmu.display());
    Ok(())
}
