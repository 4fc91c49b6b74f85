//! Packaging of `FopidController.fmu`: a zip (deflate) of `modelDescription.xml`, generated
//! by [`fopid_fmu::model_description`] (the single source of truth), and the built cdylib
//! `libfopid_controller_fmu.so` (crate `fopid-controller-fmu`) stored as
//! `binaries/linux64/FopidController.so`.

use std::ffi::OsString;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use fopid_fmu::variables::MODEL_IDENTIFIER;

/// File name of the packaged FMU.
pub const FMU_FILE_NAME: &str = "FopidController.fmu";

/// Environment variable naming the FMU library to package (overrides the search).
pub const LIBRARY_ENV: &str = "FOPID_FMU_LIBRARY";

/// File name of the cdylib cargo builds for the `fopid-controller-fmu` crate.
pub const LIBRARY_FILE_NAME: &str = "libfopid_controller_fmu.so";

/// Path of the binary inside the FMU archive.
pub fn binary_entry() -> String {
    format!("binaries/linux64/{MODEL_IDENTIFIER}.so")
}

/// Why the FMU could not be packaged.
#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    /// `FOPID_FMU_LIBRARY` names a file that does not exist.
    #[error("{LIBRARY_ENV}={} does not name an existing file", .0.display())]
    EnvLibraryMissing(PathBuf),
    /// The library was not found next to the executable or in its parent directory.
    #[error(
        "the FMU library {LIBRARY_FILE_NAME} was not found (looked in: {}); build it with \
         `cargo build --release` (or set {LIBRARY_ENV} to its path)",
        .searched.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
    )]
    LibraryNotFound {
        /// Every path that was tried.
        searched: Vec<PathBuf>,
    },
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
    let exe = std::env::current_exe().map_err(PackageError::CurrentExe)?;
    locate_library_from(std::env::var_os(LIBRARY_ENV), &exe)
}

/// [`locate_fmu_library`] with the environment value and executable path given explicitly.
pub fn locate_library_from(env: Option<OsString>, exe: &Path) -> Result<PathBuf, PackageError> {
    if let Some(value) = env.filter(|v| !v.is_empty()) {
        let path = PathBuf::from(value);
        return if path.is_file() {
            Ok(path)
        } else {
            Err(PackageError::EnvLibraryMissing(path))
        };
    }
    // When the FMU crate is built for its tests (`cargo test`), cargo leaves its cdylib in
    // `target/<profile>/deps/`, while an older top-level copy from an earlier `cargo build` may
    // remain: take the newest of the candidates.
    let mut searched = Vec::new();
    if let Some(dir) = exe.parent() {
        searched.push(dir.join(LIBRARY_FILE_NAME));
        searched.push(dir.join("deps").join(LIBRARY_FILE_NAME));
        if let Some(parent) = dir.parent() {
            searched.push(parent.join(LIBRARY_FILE_NAME));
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
    Err(PackageError::LibraryNotFound { searched })
}

/// Write `out_dir/FopidController.fmu` from the given library (creating `out_dir` if needed;
/// written to a temporary file first, then renamed, so a reader never sees half an archive).
/// Returns the path of the FMU.
pub fn write_fmu(out_dir: &Path, library: &Path) -> Result<PathBuf, PackageError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| PackageError::Io { path, source }
    };
    let binary = fs::read(library).map_err(io(library))?;
    fs::create_dir_all(out_dir).map_err(io(out_dir))?;
    let target = out_dir.join(FMU_FILE_NAME);
    let temporary = out_dir.join(format!(".{FMU_FILE_NAME}.{}.tmp", std::process::id()));
    let zip_error = |source| PackageError::Zip {
        path: target.clone(),
        source,
    };
    let result = (|| {
        let file = fs::File::create(&temporary).map_err(io(&temporary))?;
        let mut zip = zip::ZipWriter::new(file);
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        zip.start_file("modelDescription.xml", options.unix_permissions(0o644))
            .map_err(zip_error)?;
        zip.write_all(fopid_fmu::model_description::model_description().as_bytes())
            .map_err(io(&temporary))?;
        zip.start_file(binary_entry(), options.unix_permissions(0o755))
            .map_err(zip_error)?;
        zip.write_all(&binary).map_err(io(&temporary))?;
        let file = zip.finish().map_err(zip_error)?;
        file.sync_all().map_err(io(&temporary))?;
        fs::rename(&temporary, &target).map_err(io(&target))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temporary);
    }
    result.map(|()| target)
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
}
