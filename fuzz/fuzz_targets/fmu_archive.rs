//! Fuzz target: opening an `.fmu` archive with the importer (`Fmu::open_with`): unpacking
//! (zip parsing, zip-slip and size checks), then modelDescription parsing and library lookup.
//! The fuzz bytes are written as `fuzz.fmu`; half of the inputs are a real zip (built here)
//! holding a fuzzed modelDescription.xml and fuzzed entry names. Never a panic, and nothing
//! is ever written outside the private unpack directory.
#![no_main]

use fopid_importer::{Fmu, OpenOptions};
use libfuzzer_sys::fuzz_target;

#[path = "common/zip_of.rs"]
mod zip_file;
use zip_file::zip_of;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else { return };
    let bytes = if mode & 1 == 1 {
        // Entry names and bodies separated by 0xFF bytes: name, body, name, body...
        let parts: Vec<&[u8]> = rest.split(|&b| b == 0xFF).collect();
        let mut entries: Vec<(String, Vec<u8>)> = parts
            .chunks(2)
            .map(|c| (String::from_utf8_lossy(c[0]).into_owned(), c.get(1).map_or(Vec::new(), |b| b.to_vec())))
            .collect();
        if mode & 2 == 2 {
            if let Some(first) = entries.first_mut() {
                first.0 = "modelDescription.xml".to_string();
            }
        }
        zip_of(&entries)
    } else {
        rest.to_vec()
    };
    let work = tempfile::tempdir().expect("tempdir");
    let archive = work.path().join("fuzz.fmu");
    std::fs::write(&archive, &bytes).expect("write");
    let unpack = work.path().join("unpack");
    std::fs::create_dir(&unpack).expect("mkdir");
    let options = OpenOptions {
        unpack_parent: Some(unpack.clone()),
        max_unpacked_size: 1 << 20,
        max_entries: 64,
        max_ratio: 100,
    };
    match Fmu::open_with(&archive, &options) {
        Ok(_) => {}
        Err(e) => assert!(!e.to_string().is_empty()),
    }
    // Nothing escaped: the work directory holds only the archive and the unpack directory.
    let mut names: Vec<_> = std::fs::read_dir(work.path())
        .expect("read_dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    names.sort();
    assert_eq!(names, ["fuzz.fmu", "unpack"], "an entry escaped the unpack directory");
});
