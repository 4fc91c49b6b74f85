//! Tests of the FMU importer against FMUs made at test time:
//! - our FopidController.fmu (archive and unpacked directory), checked against the analytic
//!   fractional integral of a step, t^λ/Γ(1+λ), and the exact discrete integral for λ = 1;
//! - a third-party FMU built by pythonfmu 0.7.0 (an integrator whose numbers are known exactly);
//! - "Probe", a small C FMU compiled here with gcc, whose behaviour is known by construction:
//!   it reports how often it was called, reads a resource file through the resource URI it was
//!   given, logs long printf-style messages, and returns Warning/Discard/Error on demand;
//! - broken FMUs: zip-slip, absolute and symlink entries, an oversized archive, a missing
//!   symbol, malformed XML, fmiVersion 3.0, a missing linux64 binary.
//!
//! Every fixture is written under a fresh temporary directory. A module per kind of FMU:
//! `fopid_controller`, `pythonfmu`, `broken_fmus` and `instance_api` (the Instance API on the
//! Probe FMU, which `probe_fmu` builds); the helpers all of them use are here.

mod broken_fmus;
mod fopid_controller;
mod instance_api;
mod probe_fmu;
mod pythonfmu;

use std::io::Write;
use std::path::Path;
use std::sync::{Mutex, OnceLock};

// ---------------------------------------------------------------------------------------------
// helpers

/// The error's message contains every needle.
fn assert_says(err: &impl std::fmt::Display, needles: &[&str]) {
    let text = err.to_string();
    for n in needles {
        assert!(text.contains(n), "{n:?} not in: {text}");
    }
}

/// Writes a zip archive with the given (name, bytes) entries, stored uncompressed.
fn write_zip(path: &Path, entries: &[(&str, &[u8])]) {
    let file = std::fs::File::create(path).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let options =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, bytes) in entries {
        zip.start_file(*name, options).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

/// Zips a whole directory tree (relative names with '/').
fn zip_dir(dir: &Path, archive: &Path) {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for path in entries {
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                let name = path
                    .strip_prefix(root)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.push((name, std::fs::read(&path).unwrap()));
            }
        }
    }
    let mut files = Vec::new();
    walk(dir, dir, &mut files);
    let entries: Vec<(&str, &[u8])> = files
        .iter()
        .map(|(n, b)| (n.as_str(), b.as_slice()))
        .collect();
    write_zip(archive, &entries);
}

/// A `log` logger that keeps every record (target, level, text) for the assertions.
struct Capture(Mutex<Vec<(String, log::Level, String)>>);

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }
    fn log(&self, record: &log::Record<'_>) {
        self.0.lock().unwrap().push((
            record.target().to_string(),
            record.level(),
            record.args().to_string(),
        ));
    }
    fn flush(&self) {}
}

/// The logger of this test binary, installed on first use.
fn capture() -> &'static Capture {
    static CAPTURE: OnceLock<&'static Capture> = OnceLock::new();
    CAPTURE.get_or_init(|| {
        let capture: &'static Capture = Box::leak(Box::new(Capture(Mutex::new(Vec::new()))));
        log::set_logger(capture).expect("no other logger in this test binary");
        log::set_max_level(log::LevelFilter::Trace);
        capture
    })
}

/// Sets up the experiment at t = 0 and runs the initialisation mode through.
fn start(instance: &mut fopid_importer::Instance) {
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
}
