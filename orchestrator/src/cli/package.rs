//! `fopid fmu --out DIR [--model controller|robot-world|navigator] [--scenario NAME|FILE]
//! [--fmi-version 2|3] [--keep-debug-info]`: package one FMU into DIR: the controller as
//! `FopidController.fmu` (FMI 2.0 by default, FMI 3.0 with `--fmi-version 3`), the robot world
//! of a scenario as `RobotWorld.fmu`, or its reference layer as `Navigator.fmu`; the binary
//! without its debug information unless `--keep-debug-info`.
//!
//! `--gains FILE --loop velocity|azimuth` packages the controller with one loop's table of a
//! gains file (e.g. a tune's gains.toml) as its start values: the `start` attributes of
//! modelDescription.xml and `resources/start_values.txt`, read by the binary at instantiation
//! ([`fopid_ssp::package::write_controller_fmu_with_start_values`]). The FMU runs one loop, so
//! a robot's two loops are two FMUs: package each into its own directory. A key the table does
//! not set keeps the FMU's start value, except `wrap_error`, on for the azimuth loop (as in a
//! scenario, [`fopid_robot::gains`]).

use std::path::PathBuf;

use anyhow::{Context as _, bail};

use fopid_robot::scenario::Scenario;
use fopid_ssp::package::{self, DebugInfo, FmuBinary};

/// Which FMU `fopid fmu` packages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FmuModel {
    /// The FOPID controller (`FopidController.fmu`, one loop: setpoint, measurement → u).
    Controller,
    /// The rapier robot world of `--scenario` (`RobotWorld.fmu`: u_v, u_phi → pose, ranges).
    RobotWorld,
    /// The reference layer of `--scenario` (`Navigator.fmu`: pose, scans → v_d, theta_d).
    Navigator,
}

/// The loop of a gains file whose table `fopid fmu --gains` packages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LoopChoice {
    /// `[velocity]`: setpoint v_d, measurement v.
    Velocity,
    /// `[azimuth]`: setpoint θ_d, measurement θ (`wrap_error` on unless the table says off).
    Azimuth,
}

/// The scenario of the robot-world and navigator FMUs when `--scenario` is not given.
pub const DEFAULT_SCENARIO: &str = "square_obstacles";

/// Arguments of `fopid fmu`.
#[derive(Debug, clap::Args)]
pub struct FmuArgs {
    /// Output directory (created if missing). The FMU is written into it.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Which FMU.
    #[arg(long, value_enum, default_value_t = FmuModel::Controller)]
    pub model: FmuModel,
    /// A built-in scenario name (see `fopid scenarios`) or a scenario TOML file. For
    /// --model robot-world and navigator only (the controller FMU has no scenario): the
    /// scenario whose world, robot, start pose and goal the robot world, or whose reference
    /// layer the navigator, is packaged with (its resources/scenario.toml). Default for those
    /// two: square_obstacles.
    #[arg(long, value_name = "NAME|FILE")]
    pub scenario: Option<String>,
    /// The built FMU library to package (default: $FOPID_FMU_LIBRARY, $FOPID_FMU3_LIBRARY,
    /// $FOPID_ROBOT_WORLD_LIBRARY or $FOPID_NAVIGATOR_LIBRARY when set, else the library cargo
    /// built next to this executable: libfopid_controller_fmu.so, libfopid_controller_fmi3.so,
    /// libfopid_robot_world_fmu.so or libfopid_navigator_fmu.so).
    #[arg(long, value_name = "FILE")]
    pub library: Option<PathBuf>,
    /// FMI version of the archive: 2 (binaries/linux64/) or 3 (binaries/x86_64-linux/; the
    /// controller only).
    #[arg(long, value_name = "2|3", default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub fmi_version: u8,
    /// Package the library as built, with its debug information (line tables: about 50 MB
    /// for the robot world). By default it is left out (`strip --strip-debug` on a copy, GNU
    /// binutils), which makes the binary a fifth to a tenth of that size.
    #[arg(long)]
    pub keep_debug_info: bool,
    /// A gains TOML file ([velocity] / [azimuth] tables, e.g. a tune's gains.toml). For the
    /// controller: the table of --loop becomes the FMU's start values (modelDescription and
    /// resources/start_values.txt), so a master that sets no parameter runs those gains.
    #[arg(long, value_name = "FILE", requires = "control_loop")]
    pub gains: Option<PathBuf>,
    /// Which table of --gains: velocity or azimuth (one FMU runs one loop; package the other
    /// loop into another directory).
    #[arg(long = "loop", value_name = "LOOP", value_enum, requires = "gains")]
    pub control_loop: Option<LoopChoice>,
}

/// Run `fopid fmu`.
pub fn run(args: FmuArgs) -> anyhow::Result<()> {
    let binary = match (args.model, args.fmi_version) {
        (FmuModel::Controller, 2) => FmuBinary::Controller,
        (FmuModel::Controller, _) => FmuBinary::ControllerFmi3,
        (FmuModel::RobotWorld, 2) => FmuBinary::RobotWorld,
        (FmuModel::RobotWorld, v) => {
            bail!("--fmi-version {v}: the robot world is an FMI 2.0 FMU only (use 2)")
        }
        (FmuModel::Navigator, 2) => FmuBinary::Navigator,
        (FmuModel::Navigator, v) => {
            bail!("--fmi-version {v}: the navigator is an FMI 2.0 FMU only (use 2)")
        }
    };
    let library = match args.library {
        Some(path) => path,
        None => {
            package::locate_library(binary).context("cannot find the FMU library to package")?
        }
    };
    log::info!(
        "packaging {} as FMI {}.0",
        library.display(),
        args.fmi_version
    );
    let scenario = match binary {
        FmuBinary::RobotWorld | FmuBinary::Navigator => {
            let name = args.scenario.as_deref().unwrap_or(DEFAULT_SCENARIO);
            Some(Scenario::load(name).with_context(|| format!("cannot load scenario {name}"))?)
        }
        FmuBinary::Controller | FmuBinary::ControllerFmi3 => {
            if args.scenario.is_some() {
                bail!("--scenario applies to --model robot-world and navigator only");
            }
            None
        }
    };
    let debug_info = if args.keep_debug_info {
        DebugInfo::Keep
    } else {
        DebugInfo::Strip
    };
    let fmu = match (&args.gains, args.control_loop) {
        (Some(path), Some(control_loop)) => {
            if scenario.is_some() {
                bail!("--gains applies to --model controller only");
            }
            let gains = fopid_robot::gains::GainsFile::load(path)?;
            let (table, name, wrap) = match control_loop {
                LoopChoice::Velocity => (&gains.velocity, "velocity", false),
                LoopChoice::Azimuth => (&gains.azimuth, "azimuth", true),
            };
            let params = table
                .to_parameters(name, wrap)
                .with_context(|| format!("gains file {}", path.display()))?;
            package::write_controller_fmu_with_start_values(
                &args.out, binary, &library, &params, debug_info,
            )
        }
        _ => package::write_binary_fmu(&args.out, binary, &library, scenario.as_ref(), debug_info),
    }
    .with_context(|| format!("cannot write the FMU into {}", args.out.display()))?;
    println!("{}", fmu.display());
    Ok(())
}
