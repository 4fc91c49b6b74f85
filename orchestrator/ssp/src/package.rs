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
//! - `FopidController.fmu` for FMI 3.0 ([`write_fmu3`]): [`fopid_fmu::fmi3::model_description`]
//!   and the built `libfopid_controller_fmi3.so` as `binaries/x86_64-linux/FopidController.so`
//!   (the FMI 3.0 platform tuple).
//!
//! The orchestrator links none of the FMU binary crates (their exported symbols would leak into
//! other binaries); it only copies the built libraries.

use std::ffi::OsString;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use fopid_fmu::fmi2::write_model_description;
use fopid_fmu::variables::MODEL_IDENTIFIER;

use fopid_robot::fmus::navigator::{self, NavigatorModel};
use fopid_robot::fmus::resources::SCENARIO_FILE;
use fopid_robot::fmus::robot_world::{self, RobotWorldModel};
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
/// written to a temporary file first, then renamed, so a reader never sees half an archive).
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
    let temporary = out_dir.join(format!(".{file_name}.{}.tmp", std::process::id()));
    let zip_error = |source| PackageError::Zip {
        path: target.clone(),
        source,
    };
    let result = (|| {
        let file = fs::File::create(&temporary).map_err(io(&temporary))?;
        let mut zip = zip::ZipWriter::new(file);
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
            zip.write_all(&entry.bytes).map_err(io(&temporary))?;
        }
        let file = zip.finish().map_err(zip_error)?;
        file.sync_all().map_err(io(&temporary))?;
        fs::rename(&temporary, &target).map_err(io(&target))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temporary);
    }
    result.map(|()| target)
}

fn read_library(library: &Path) -> Result<Vec<u8>, PackageError> {
    fs::read(library).map_err(|source| PackageError::Io {
        path: library.to_path_buf(),
        source,
    })
}

/// An FMU archive: `modelDescription.xml` = `description`, the library's bytes at
/// `binary_entry`, then `resources` (atomically, see [`write_archive`]).
fn write_model_fmu(
    out_dir: &Path,
    file_name: &str,
    description: String,
    binary_entry: String,
    library: &Path,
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
            bytes: read_library(library)?,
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

/// Write `out_dir/FopidController.fmu` from the given library (atomically, see
/// [`write_archive`]). Returns the path of the FMU.
pub fn write_fmu(out_dir: &Path, library: &Path) -> Result<PathBuf, PackageError> {
    write_model_fmu(
        out_dir,
        FMU_FILE_NAME,
        fopid_fmu::model_description::model_description(),
        binary_entry(),
        library,
        Vec::new(),
    )
}

/// Locate the built FMI 3.0 library `libfopid_controller_fmi3.so` by the same rules as
/// [`locate_fmu_library`], with `$FOPID_FMU3_LIBRARY` as the override.
pub fn locate_fmi3_library() -> Result<PathBuf, PackageError> {
    locate_library(FmuBinary::ControllerFmi3)
}

/// Write the FMI 3.0 `out_dir/FopidController.fmu` from the given library (built by the
/// `fopid-controller-fmi3` crate, see [`locate_fmi3_library`]): `modelDescription.xml` from
/// [`fopid_fmu::fmi3::model_description`] and the library as
/// `binaries/x86_64-linux/FopidController.so`. Same atomic write as [`write_fmu`].
pub fn write_fmu3(out_dir: &Path, library: &Path) -> Result<PathBuf, PackageError> {
    write_model_fmu(
        out_dir,
        FMU_FILE_NAME,
        fopid_fmu::fmi3::model_description(),
        fopid_fmu::fmi3::binary_entry(),
        library,
        Vec::new(),
    )
}

/// File name of the packaged robot world.
pub const ROBOT_WORLD_FILE_NAME: &str = "RobotWorld.fmu";

/// The `modelDescription.xml` of `RobotWorld.fmu` packaged with `scenario`.
pub fn robot_world_description(scenario: &Scenario) -> Result<String, PackageError> {
    let model = RobotWorldModel::from_scenario(scenario.clone(), SCENARIO_FILE, None)
        .map_err(|e| PackageError::Model(e.to_string()))?;
    Ok(write_model_description(&model))
}

/// Write `out_dir/RobotWorld.fmu` for `scenario` (its world, robot, start pose and goal) from
/// the given library: the description, the binary and `resources/scenario.toml`.
pub fn write_robot_world_fmu(
    out_dir: &Path,
    library: &Path,
    scenario: &Scenario,
) -> Result<PathBuf, PackageError> {
    write_model_fmu(
        out_dir,
        ROBOT_WORLD_FILE_NAME,
        robot_world_description(scenario)?,
        binary_entry_of(robot_world::MODEL_IDENTIFIER),
        library,
        vec![scenario_resource(scenario)?],
    )
}

/// File name of the packaged reference layer.
pub const NAVIGATOR_FILE_NAME: &str = "Navigator.fmu";

/// The `modelDescription.xml` of `Navigator.fmu` packaged with `scenario`.
pub fn navigator_description(scenario: &Scenario) -> Result<String, PackageError> {
    let model = NavigatorModel::from_scenario(scenario.clone(), SCENARIO_FILE, None)
        .map_err(|e| PackageError::Model(e.to_string()))?;
    Ok(write_model_description(&model))
}

/// Write `out_dir/Navigator.fmu` for `scenario` (its reference, `[avoidance]`, `[navigation]`
/// and world) from the given library: the description, the binary and
/// `resources/scenario.toml`.
pub fn write_navigator_fmu(
    out_dir: &Path,
    library: &Path,
    scenario: &Scenario,
) -> Result<PathBuf, PackageError> {
    write_model_fmu(
        out_dir,
        NAVIGATOR_FILE_NAME,
        navigator_description(scenario)?,
        binary_entry_of(navigator::MODEL_IDENTIFIER),
        library,
        vec![scenario_resource(scenario)?],
    )
}

/// Locate the library ([`locate_fmu_library`]) and write `out_dir/FopidController.fmu`.
pub fn package_fmu(out_dir: &Path) -> Result<PathBuf, PackageError> {
    write_fmu(out_dir, &locate_fmu_library()?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read as _;

    #[test]
    fn archive_holds_exactly_the_generated_description_and_the_library() {
        let library =
            locate_fmu_library().expect("the test build produces libfopid_controller_fmu.so");
        let dir = tempfile::tempdir().unwrap();
        let fmu = write_fmu(&dir.path().join("new dir"), &library).unwrap();
        assert_eq!(fmu.file_name().unwrap(), FMU_FILE_NAME);

        let mut archive = zip::ZipArchive::new(fs::File::open(&fmu).unwrap()).unwrap();
        let mut names: Vec<String> = archive
            .file_names()
            .map(|n| n.unwrap().into_owned())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                "binaries/linux64/FopidController.so",
                "modelDescription.xml"
            ]
        );

        let mut xml = String::new();
        let mut entry = archive.by_name("modelDescription.xml").unwrap();
        assert_eq!(entry.compression(), zip::CompressionMethod::Deflated);
        entry.read_to_string(&mut xml).unwrap();
        drop(entry);
        assert_eq!(xml, fopid_fmu::model_description::model_description());
        // The checked-in copy (modelDescription/) is the same text (tested in fmu/tests).
        assert!(xml.contains(r#"modelIdentifier="FopidController""#));

        let mut binary = Vec::new();
        archive
            .by_name("binaries/linux64/FopidController.so")
            .unwrap()
            .read_to_end(&mut binary)
            .unwrap();
        assert_eq!(binary, fs::read(&library).unwrap());
        assert_eq!(&binary[..4], b"\x7fELF");
        // No temporary file is left behind.
        assert_eq!(fs::read_dir(fmu.parent().unwrap()).unwrap().count(), 1);
    }

    #[test]
    fn locating_reports_every_searched_place_and_a_build_hint() {
        let dir = tempfile::tempdir().unwrap();
        let exe = dir.path().join("deps").join("fopid");
        let err = locate_library_from(None, &exe).unwrap_err().to_string();
        assert!(err.contains("cargo build --release"), "{err}");
        assert!(
            err.contains(
                &dir.path()
                    .join("deps")
                    .join(LIBRARY_FILE_NAME)
                    .display()
                    .to_string()
            )
        );
        assert!(err.contains(&dir.path().join(LIBRARY_FILE_NAME).display().to_string()));

        // Found in the parent directory (the layout of test binaries).
        fs::write(dir.path().join(LIBRARY_FILE_NAME), b"x").unwrap();
        assert_eq!(
            locate_library_from(None, &exe).unwrap(),
            dir.path().join(LIBRARY_FILE_NAME)
        );
        // A fresher copy in `deps/` (a dependency's cdylib, not uplifted) wins over a stale
        // top-level one.
        let release = tempfile::tempdir().unwrap();
        let top = release.path().join(LIBRARY_FILE_NAME);
        let fresh = release.path().join("deps").join(LIBRARY_FILE_NAME);
        fs::create_dir_all(fresh.parent().unwrap()).unwrap();
        fs::write(&top, b"old").unwrap();
        fs::write(&fresh, b"new").unwrap();
        let old = std::time::SystemTime::now() - std::time::Duration::from_secs(3600);
        fs::File::options()
            .write(true)
            .open(&top)
            .unwrap()
            .set_modified(old)
            .unwrap();
        let fopid = release.path().join("fopid");
        assert_eq!(locate_library_from(None, &fopid).unwrap(), fresh);
        // The environment variable wins, and must name an existing file.
        let other = dir.path().join("other.so");
        let err = locate_library_from(Some(other.clone().into()), &exe).unwrap_err();
        assert!(err.to_string().contains("other.so"), "{err}");
        fs::write(&other, b"y").unwrap();
        assert_eq!(
            locate_library_from(Some(other.clone().into()), &exe).unwrap(),
            other
        );
    }

    #[test]
    fn unreadable_library_is_an_error_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("missing.so");
        let err = write_fmu(dir.path(), &missing).unwrap_err().to_string();
        assert!(err.contains("missing.so"), "{err}");
        assert!(!dir.path().join(FMU_FILE_NAME).exists());
    }

    #[test]
    fn fmi3_archive_has_the_platform_tuple_directory_and_the_fmi3_description() {
        let dir = tempfile::tempdir().unwrap();
        // The packager copies bytes; which library it is does not matter for the layout.
        let library = dir.path().join("libstand-in.so");
        fs::write(
            &library,
            b"\x7fELF stand-in for libfopid_controller_fmi3.so",
        )
        .unwrap();
        let fmu = write_fmu3(&dir.path().join("fmu3"), &library).unwrap();
        assert_eq!(fmu.file_name().unwrap(), FMU_FILE_NAME);
        let mut archive = zip::ZipArchive::new(fs::File::open(&fmu).unwrap()).unwrap();
        let mut names: Vec<String> = archive
            .file_names()
            .map(|n| n.unwrap().into_owned())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                "binaries/x86_64-linux/FopidController.so",
                "modelDescription.xml"
            ]
        );
        let mut xml = String::new();
        archive
            .by_name("modelDescription.xml")
            .unwrap()
            .read_to_string(&mut xml)
            .unwrap();
        assert_eq!(xml, fopid_fmu::fmi3::model_description());
        assert!(xml.contains(r#"fmiVersion="3.0""#));
        let mut binary = Vec::new();
        archive
            .by_name("binaries/x86_64-linux/FopidController.so")
            .unwrap()
            .read_to_end(&mut binary)
            .unwrap();
        assert_eq!(binary, fs::read(&library).unwrap());
        assert_eq!(fs::read_dir(fmu.parent().unwrap()).unwrap().count(), 1);
    }

    #[test]
    fn locating_the_fmi3_library_uses_its_own_file_name_and_variable() {
        let dir = tempfile::tempdir().unwrap();
        let exe = dir.path().join("deps").join("fopid");
        // The FMI 2.0 library next to it is not the FMI 3.0 one.
        fs::write(dir.path().join(LIBRARY_FILE_NAME), b"fmi2").unwrap();
        let err = locate_binary_from(FmuBinary::ControllerFmi3, None, &exe)
            .unwrap_err()
            .to_string();
        assert!(err.contains(FMI3_LIBRARY_FILE_NAME), "{err}");
        assert!(err.contains("-p fopid-controller-fmi3"), "{err}");
        fs::write(dir.path().join(FMI3_LIBRARY_FILE_NAME), b"fmi3").unwrap();
        assert_eq!(
            locate_binary_from(FmuBinary::ControllerFmi3, None, &exe).unwrap(),
            dir.path().join(FMI3_LIBRARY_FILE_NAME)
        );
        let missing = dir.path().join("missing.so");
        let err =
            locate_binary_from(FmuBinary::ControllerFmi3, Some(missing.into()), &exe).unwrap_err();
        assert!(err.to_string().contains(FMI3_LIBRARY_ENV), "{err}");
    }
}
