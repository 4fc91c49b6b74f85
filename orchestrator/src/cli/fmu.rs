//! `fopid fmu --out DIR [--fmi-version 2|3]`: package the controller as
//! `DIR/FopidController.fmu` (FMI 2.0 by default, FMI 3.0 with `--fmi-version 3`).

use std::path::PathBuf;

use anyhow::Context as _;

use crate::package;

/// Arguments of `fopid fmu`.
#[derive(Debug, clap::Args)]
pub struct FmuArgs {
    /// Directory to write FopidController.fmu into (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The built FMU library to package (default: $FOPID_FMU_LIBRARY, else libfopid_fmu.so
    /// next to this executable; with --fmi-version 3: $FOPID_FMU3_LIBRARY, else
    /// libfopid_controller_fmi3.so).
    #[arg(long, value_name = "FILE")]
    pub library: Option<PathBuf>,
    /// FMI version of the archive: 2 (binaries/linux64/) or 3 (binaries/x86_64-linux/).
    #[arg(long, value_name = "2|3", default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub fmi_version: u8,
}

/// Run `fopid fmu`.
pub fn run(args: FmuArgs) -> anyhow::Result<()> {
    let fmi3 = args.fmi_version == 3;
    let library = match args.library {
        Some(path) => path,
        None if fmi3 => package::locate_fmi3_library()
            .context("cannot find the FMI 3.0 FMU library to package")?,
        None => package::locate_fmu_library().context("cannot find the FMU library to package")?,
    };
    log::info!(
        "packaging {} as FMI {}.0",
        library.display(),
        args.fmi_version
    );
    let write = if fmi3 {
        package::write_fmu3
    } else {
        package::write_fmu
    };
    let fmu = write(&args.out, &library).with_context(|| {
        format!(
            "cannot write {} into {}",
            package::FMU_FILE_NAME,
            args.out.display()
        )
    })?;
    println!("{}", fmu.display());
    Ok(())
}
