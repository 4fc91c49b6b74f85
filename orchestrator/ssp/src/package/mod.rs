//! Packaging of the FMUs: a zip (deflate) of `modelDescription.xml`, generated from the
//! model's variable table (the single source of truth), the built cdylib stored as
//! `binaries/linux64/<modelIdentifier>.so`, and the model's resources.
//!
//! - `FopidController.fmu`: [`fopid_fmu::model_description`] and `libfopid_controller_fmu.so`
//!   (crate `fopid-controller-fmu`).
//! - `RobotWorld.fmu`: the description of [`RobotWorldModel`] for a scenario,
//!   `libfopid_robot_world_fmu.so` (crate `fopid-robot-world-fmu`) and the scenario as
//!   `resources/scenario.toml`.
//! - `Navigator.fmu`: the description of [`NavigatorModel`] for a scenario,
//!   `libfopid_navigator_fmu.so` (crate `fopid-navigator-fmu`) and the scenario as
//!   `resources/scenario.toml`.
//! - `FopidController.fmu` for FMI 3.0 ([`write_fmu3`]): [`fopid_fmu::model_description::fmi3_model_description`]
//!   and the built `libfopid_controller_fmi3.so` as `binaries/x86_64-linux/FopidController.so`
//!   (the FMI 3.0 platform tuple).
//!
//! The orchestrator links none of the FMU binary crates (their exported symbols would leak into
//! other binaries); it only copies the built libraries, without their debug information by
//! default ([`DebugInfo`]: `strip --strip-debug` on a copy; the release profile builds them
//! with line tables, most of their size).

use std::ffi::OsString;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use fopid_fmu::fmi2::write_model_description;
use fopid_fmu::variables::MODEL_IDENTIFIER;

use fopid_robot::fmu_models::navigator::NavigatorModel;
use fopid_robot::fmu_models::robot_world::RobotWorldModel;
use fopid_robot::fmu_models::scenario_parameter::{
    SCENARIO_FILE, ScenarioModel, ScenarioParameter,
};
use fopid_robot::scenario::Scenario;

/// File name of the packaged FMU.
pub const FMU_FILE_NAME: &str = "FopidController.fmu";

/// Environment variable naming the FMU library to package (overrides the search).
pub const LIBRARY_ENV: &str = "FOPID_FMU_LIBRARY";

/// File name of the cdylib cargo builds for the `fopid-controller-fmu` crate.
pub const LIBRARY_FILE_NAME: &str = "libfopid_controller_fmu.so";

/// Path of the binary inside the FMU archive.
pub fn binary_entry() -> String {
    binary_entry_of(MODEL_IDENTIFIER)
}

/// Path of the binary of the model `identifier` inside its FMU archive (FMI 2.0 §2.3).
pub fn binary_entry_of(identifier: &str) -> String {
    format!("binaries/linux64/{identifier}.so")
}

/// Which FMU's binary: the library file cargo builds and the variable naming a replacement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmuBinary {
    /// `FopidController.fmu`.
    Controller,
    /// `RobotWorld.fmu`.
    RobotWorld,
    /// `FopidController.fmu` for FMI 3.0.
    ControllerFmi3,
    /// `Navigator.fmu`.
    Navigator,
}

/// Environment variable naming the FMI 3.0 library to package (overrides the search).
pub const FMI3_LIBRARY_ENV: &str = "FOPID_FMU3_LIBRARY";

/// File name of the cdylib cargo builds for the `fopid-controller-fmi3` crate.
pub const FMI3_LIBRARY_FILE_NAME: &str = "libfopid_controller_fmi3.so";

impl FmuBinary {
    /// The cdylib's file name.
    pub fn library_file_name(self) -> &'static str {
        match self {
            FmuBinary::Controller => LIBRARY_FILE_NAME,
            FmuBinary::RobotWorld => "libfopid_robot_world_fmu.so",
            FmuBinary::ControllerFmi3 => FMI3_LIBRARY_FILE_NAME,
            FmuBinary::Navigator => "libfopid_navigator_fmu.so",
        }
    }

    /// The crate whose cdylib it is.
    pub fn package(self) -> &'static str {
        match self {
            FmuBinary::Controller => "fopid-controller-fmu",
            FmuBinary::RobotWorld => "fopid-robot-world-fmu",
            FmuBinary::ControllerFmi3 => "fopid-controller-fmi3",
            FmuBinary::Navigator => "fopid-navigator-fmu",
        }
    }

    /// The environment variable that names the library to package instead.
    pub fn library_env(self) -> &'static str {
        match self {
            FmuBinary::Controller => LIBRARY_ENV,
            FmuBinary::RobotWorld => "FOPID_ROBOT_WORLD_LIBRARY",
            FmuBinary::ControllerFmi3 => FMI3_LIBRARY_ENV,
            FmuBinary::Navigator => "FOPID_NAVIGATOR_LIBRARY",
        }
    }
}

/// Why the FMU could not be packaged.
#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    /// The library variable (`FOPID_FMU_LIBRARY`, …) names a file that does not exist.
    #[error("{env}={} does not name an existing file", .path.display())]
    EnvLibraryMissing {
        /// The variable.
        env: &'static str,
        /// Its value.
        path: PathBuf,
    },
    /// The library was not found next to the executable or in its parent directory.
    #[error(
        "the FMU library {file} was not found (looked in: {}); build it with \
         `cargo build --release -p {package}` (or set {env} to its path)",
        .searched.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
    )]
    LibraryNotFound {
        /// The library's file name.
        file: &'static str,
        /// The variable that would name it.
        env: &'static str,
        /// The crate that builds it.
        package: &'static str,
        /// Every path that was tried.
        searched: Vec<PathBuf>,
    },
    /// The model's description could not be made (e.g. a scenario with too many rays).
    #[error("{0}")]
    Model(String),
    /// The current executable's path is unknown.
    #[error("cannot determine the current executable's path: {0}")]
    CurrentExe(#[source] std::io::Error),
    /// A file could not be read or written.
    #[error("{}: {source}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The tool that strips the debug information could not be run or failed.
    #[error(
        "cannot strip the debug information of {}: `{tool}` {why} (install binutils, or package \
         the binary as built: `fopid fmu --keep-debug-info`)",
        .library.display()
    )]
    Strip {
        /// The library.
        library: PathBuf,
        /// The tool.
        tool: &'static str,
        /// What went wrong (the tool's message).
        why: String,
    },
    /// The archive could not be written.
    #[error("{}: {source}", .path.display())]
    Zip {
        /// The archive.
        path: PathBuf,
        /// The zip error.
        #[source]
        source: zip::result::ZipError,
    },
}

/// Locate the built `libfopid_controller_fmu.so`: `$FOPID_FMU_LIBRARY` if set, else the newest of the copies
/// next to the current executable (`target/<profile>/`), in its `deps/` directory (where cargo
/// leaves a dependency's cdylib) and in its parent directory (test binaries live in
/// `target/<profile>/deps/`).
pub fn locate_fmu_library() -> Result<PathBuf, PackageError> {
    locate_library(FmuBinary::Controller)
}

/// [`locate_fmu_library`] for any FMU's binary.
pub fn locate_library(binary: FmuBinary) -> Result<PathBuf, PackageError> {
    let exe = std::env::current_exe().map_err(PackageError::CurrentExe)?;
    locate_binary_from(binary, std::env::var_os(binary.library_env()), &exe)
}

/// [`locate_fmu_library`] with the environment value and executable path given explicitly.
pub fn locate_library_from(env: Option<OsString>, exe: &Path) -> Result<PathBuf, PackageError> {
    locate_binary_from(FmuBinary::Controller, env, exe)
}

/// [`locate_library`] with the environment value and executable path given explicitly.
pub fn locate_binary_from(
    binary: FmuBinary,
    env: Option<OsString>,
    exe: &Path,
) -> Result<PathBuf, PackageError> {
    let file_name = binary.library_file_name();
    if let Some(value) = env.filter(|v| !v.is_empty()) {
        let path = PathBuf::from(value);
        return if path.is_file() {
            Ok(path)
        } else {
            Err(PackageError::EnvLibraryMissing {
                env: binary.library_env(),
                path,
            })
        };
    }
    // When the FMU crate is built for its tests (`cargo test`), cargo leaves its cdylib in
    // `target/<profile>/deps/`, while an older top-level copy from an earlier `cargo build` may
    // remain: take the newest of the candidates.
    let mut searched = Vec::new();
    if let Some(dir) = exe.parent() {
        searched.push(dir.join(file_name));
        searched.push(dir.join("deps").join(file_name));
        if let Some(parent) = dir.parent() {
            searched.push(parent.join(file_name));
        }
    }
    let newest = searched
        .iter()
        .filter_map(|path| {
            let modified = fs::metadata(path)
                .ok()
                .filter(|m| m.is_file())?
                .modified()
                .ok()?;
            Some((modified, path))
        })
        .max_by_key(|(modified, _)| *modified);
    if let Some((_, path)) = newest {
        return Ok(path.clone());
    }
    Err(PackageError::LibraryNotFound {
        file: file_name,
        env: binary.library_env(),
        package: binary.package(),
        searched,
    })
}

/// One file of an FMU archive.
#[derive(Debug, Clone)]
pub struct ArchiveEntry {
    /// Path inside the archive.
    pub name: String,
    /// Its bytes.
    pub bytes: Vec<u8>,
    /// Unix permissions.
    pub mode: u32,
}

/// Write `out_dir/file_name` as a deflated zip of `entries` (creating `out_dir` if needed;
/// built in memory and written with [`fopid_output::write_atomic`], so a reader never sees
/// half an archive and a failed write leaves no temporary file behind).
/// Returns the path of the archive.
pub fn write_archive(
    out_dir: &Path,
    file_name: &str,
    entries: &[ArchiveEntry],
) -> Result<PathBuf, PackageError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| PackageError::Io { path, source }
    };
    fs::create_dir_all(out_dir).map_err(io(out_dir))?;
    let target = out_dir.join(file_name);
    let zip_error = |source| PackageError::Zip {
        path: target.clone(),
        source,
    };
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .large_file(
            entries
                .iter()
                .any(|e| e.bytes.len() > u32::MAX as usize / 2),
        );
    for entry in entries {
        zip.start_file(entry.name.as_str(), options.unix_permissions(entry.mode))
            .map_err(zip_error)?;
        zip.write_all(&entry.bytes).map_err(io(&target))?;
    }
    let bytes = zip.finish().map_err(zip_error)?.into_inner();
    fopid_output::write_atomic(&target, bytes).map_err(io(&target))?;
    Ok(target)
}

/// What the packager does with the debug information of an FMU binary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DebugInfo {
    /// Leave it out (`strip --strip-debug` on a copy): the code, its symbols and unwind tables
    /// stay, the DWARF sections (most of a release build's size) go.
    #[default]
    Strip,
    /// Package the binary as built.
    Keep,
}

/// The tool that strips the debug information (GNU binutils).
pub const STRIP_TOOL: &str = "strip";

/// The bytes of `library` as packaged with `debug_info`.
fn read_library(library: &Path, debug_info: DebugInfo) -> Result<Vec<u8>, PackageError> {
    let read = |path: &Path| {
        fs::read(path).map_err(|source| PackageError::Io {
            path: path.to_path_buf(),
            source,
        })
    };
    let bytes = read(library)?;
    if debug_info == DebugInfo::Keep {
        return Ok(bytes);
    }
    let strip_error = |why: String| PackageError::Strip {
        library: library.to_path_buf(),
        tool: STRIP_TOOL,
        why,
    };
    let staging = tempfile::tempdir().map_err(|source| PackageError::Io {
        path: std::env::temp_dir(),
        source,
    })?;
    let stripped = staging.path().join("stripped.so");
    let output = std::process::Command::new(STRIP_TOOL)
        .arg("--strip-debug")
        .arg("-o")
        .arg(&stripped)
        .arg(library)
        .output()
        .map_err(|e| strip_error(format!("cannot be run: {e}")))?;
    if !output.status.success() {
        return Err(strip_error(format!(
            "failed ({}): {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        )));
    }
    read(&stripped)
}

/// An FMU archive: `modelDescription.xml` = `description`, the library's bytes (as
/// `debug_info` says) at `binary_entry`, then `resources` (atomically, see [`write_archive`]).
fn write_model_fmu(
    out_dir: &Path,
    file_name: &str,
    description: String,
    binary_entry: String,
    (library, debug_info): (&Path, DebugInfo),
    resources: Vec<ArchiveEntry>,
) -> Result<PathBuf, PackageError> {
    let mut entries = vec![
        ArchiveEntry {
            name: "modelDescription.xml".into(),
            bytes: description.into_bytes(),
            mode: 0o644,
        },
        ArchiveEntry {
            name: binary_entry,
            bytes: read_library(library, debug_info)?,
            mode: 0o755,
        },
    ];
    entries.extend(resources);
    write_archive(out_dir, file_name, &entries)
}

/// `resources/scenario.toml` of an FMU packaged with `scenario`.
fn scenario_resource(scenario: &Scenario) -> Result<ArchiveEntry, PackageError> {
    let toml = scenario
        .to_toml()
        .map_err(|e| PackageError::Model(e.to_string()))?;
    Ok(ArchiveEntry {
        name: format!("resources/{SCENARIO_FILE}"),
        bytes: toml.into_bytes(),
        mode: 0o644,
    })
}

/// Write the FMU of `binary` into `out_dir` from `library` (atomically, see
/// [`write_archive`]), its binary as `debug_info` says; the robot world and the navigator are
/// packaged with `scenario` (see [`write_robot_world_fmu`], [`write_navigator_fmu`]). Returns
/// the path of the FMU.
pub fn write_binary_fmu(
    out_dir: &Path,
    binary: FmuBinary,
    library: &Path,
    scenario: Option<&Scenario>,
    debug_info: DebugInfo,
) -> Result<PathBuf, PackageError> {
    let library = (library, debug_info);
    let scenario = || {
        scenario.ok_or_else(|| {
            PackageError::Model(format!(
                "{binary:?} is packaged with a scenario; none given"
            ))
        })
    };
    match binary {
        FmuBinary::Controller => write_model_fmu(
            out_dir,
            FMU_FILE_NAME,
            fopid_fmu::model_description::model_description(),
            binary_entry(),
            library,
            Vec::new(),
        ),
        FmuBinary::ControllerFmi3 => write_model_fmu(
            out_dir,
            FMU_FILE_NAME,
            fopid_fmu::model_description::fmi3_model_description(),
            fopid_fmu::model_description::fmi3_binary_entry(),
            library,
            Vec::new(),
        ),
        FmuBinary::RobotWorld => write_scenario_model_fmu::<RobotWorldModel>(
            out_dir,
            ROBOT_WORLD_FILE_NAME,
            library,
            scenario()?,
        ),
        FmuBinary::Navigator => write_scenario_model_fmu::<NavigatorModel>(
            out_dir,
            NAVIGATOR_FILE_NAME,
            library,
            scenario()?,
        ),
    }
}

/// Write `out_dir/FopidController.fmu` (FMI 2.0, or 3.0 for [`FmuBinary::ControllerFmi3`])
/// whose start values are `params` instead of the table's: the `start` attributes of its
/// `modelDescription.xml` and `resources/start_values.txt`, which the binary reads when it is
/// instantiated ([`fopid_fmu::controller::start_values`]), so a master that sets nothing runs
/// this controller. The binary is the same as [`write_binary_fmu`]'s (and so is the GUID).
pub fn write_controller_fmu_with_start_values(
    out_dir: &Path,
    binary: FmuBinary,
    library: &Path,
    params: &fopid_fmu::core::Parameters,
    debug_info: DebugInfo,
) -> Result<PathBuf, PackageError> {
    use fopid_fmu::controller::{model_description as md, start_values};
    params
        .validate()
        .map_err(|e| PackageError::Model(format!("start values: {e}")))?;
    let (description, entry) = match binary {
        FmuBinary::Controller => (md::model_description_with(params), binary_entry()),
        FmuBinary::ControllerFmi3 => (
            md::fmi3_model_description_with(params),
            md::fmi3_binary_entry(),
        ),
        FmuBinary::RobotWorld | FmuBinary::Navigator => {
            return Err(PackageError::Model(format!(
                "{binary:?} has no controller start values"
            )));
        }
    };
    let resource = ArchiveEntry {
        name: format!("resources/{}", start_values::START_VALUES_FILE),
        bytes: start_values::start_values_text(params).into_bytes(),
        mode: 0o644,
    };
    write_model_fmu(
        out_dir,
        FMU_FILE_NAME,
        description,
        entry,
        (library, debug_info),
        vec![resource],
    )
}

/// Write `out_dir/FopidController.fmu` from the given library, without its debug information
/// ([`write_binary_fmu`]). Returns the path of the FMU.
pub fn write_fmu(out_dir: &Path, library: &Path) -> Result<PathBuf, PackageError> {
    write_binary_fmu(
        out_dir,
        FmuBinary::Controller,
        library,
        None,
        DebugInfo::Strip,
    )
}

/// Locate the built FMI 3.0 library `libfopid_controller_fmi3.so` by the same rules as
/// [`locate_fmu_library`], with `$FOPID_FMU3_LIBRARY` as the override.
pub fn locate_fmi3_library() -> Result<PathBuf, PackageError> {
    locate_library(FmuBinary::ControllerFmi3)
}

/// Write the FMI 3.0 `out_dir/FopidController.fmu` from the given library (built by the
/// `fopid-controller-fmi3` crate, see [`locate_fmi3_library`]): `modelDescription.xml` from
/// [`fopid_fmu::model_description::fmi3_model_description`] and the library as
/// `binaries/x86_64-linux/FopidController.so`. Same atomic write as [`write_fmu`].
pub fn write_fmu3(out_dir: &Path, library: &Path) -> Result<PathBuf, PackageError> {
    write_binary_fmu(
        out_dir,
        FmuBinary::ControllerFmi3,
        library,
        None,
        DebugInfo::Strip,
    )
}

/// File name of the packaged robot world.
pub const ROBOT_WORLD_FILE_NAME: &str = "RobotWorld.fmu";

/// File name of the packaged reference layer.
pub const NAVIGATOR_FILE_NAME: &str = "Navigator.fmu";

/// The `modelDescription.xml` of the model `M` packaged with `scenario`.
fn scenario_model_description<M: ScenarioModel>(
    scenario: &Scenario,
) -> Result<String, PackageError> {
    let parameter = ScenarioParameter::new(scenario.clone(), SCENARIO_FILE, None);
    let model = M::from_parameter(parameter).map_err(|e| PackageError::Model(e.to_string()))?;
    Ok(write_model_description(&model))
}

/// `out_dir/file_name` of the model `M` for `scenario`: the description, the binary and the
/// scenario as `resources/scenario.toml`.
fn write_scenario_model_fmu<M: ScenarioModel>(
    out_dir: &Path,
    file_name: &str,
    library: (&Path, DebugInfo),
    scenario: &Scenario,
) -> Result<PathBuf, PackageError> {
    write_model_fmu(
        out_dir,
        file_name,
        scenario_model_description::<M>(scenario)?,
        binary_entry_of(M::MODEL_IDENTIFIER),
        library,
        vec![scenario_resource(scenario)?],
    )
}

/// The `modelDescription.xml` of `RobotWorld.fmu` packaged with `scenario`.
pub fn robot_world_description(scenario: &Scenario) -> Result<String, PackageError> {
    scenario_model_description::<RobotWorldModel>(scenario)
}

/// Write `out_dir/RobotWorld.fmu` for `scenario` (its world, robot, start pose and goal) from
/// the given library: the description, the binary without its debug information and
/// `resources/scenario.toml`.
pub fn write_robot_world_fmu(
    out_dir: &Path,
    library: &Path,
    scenario: &Scenario,
) -> Result<PathBuf, PackageError> {
    let binary = FmuBinary::RobotWorld;
    write_binary_fmu(out_dir, binary, library, Some(scenario), DebugInfo::Strip)
}

/// The `modelDescription.xml` of `Navigator.fmu` packaged with `scenario`.
pub fn navigator_description(scenario: &Scenario) -> Result<String, PackageError> {
    scenario_model_description::<NavigatorModel>(scenario)
}

/// Write `out_dir/Navigator.fmu` for `scenario` (its reference, `[avoidance]`, `[navigation]`
/// and world) from the given library: the description, the binary without its debug
/// information and `resources/scenario.toml`.
pub fn write_navigator_fmu(
    out_dir: &Path,
    library: &Path,
    scenario: &Scenario,
) -> Result<PathBuf, PackageError> {
    let binary = FmuBinary::Navigator;
    write_binary_fmu(out_dir, binary, library, Some(scenario), DebugInfo::Strip)
}

/// Locate the library ([`locate_fmu_library`]) and write `out_dir/FopidController.fmu`.
pub fn package_fmu(out_dir: &Path) -> Result<PathBuf, PackageError> {
    write_fmu(out_dir, &locate_fmu_library()?)
}

#[cfg(test)]
mod tests;
