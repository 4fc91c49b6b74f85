//! Tests of the FMU packaging: archive layout, binary lookup and debug-info stripping.
use super::*;
use std::io::Read as _;

/// `binary`'s FMU written from `library` into `out` (no scenario, debug information kept),
/// checked for what every such archive must be: the packager's file name, no temporary file
/// left beside it, exactly `binary_entry` (the library's bytes unchanged) and a deflated
/// model description. Returns the description's text.
fn packaged_description(
    out: &Path,
    binary: FmuBinary,
    library: &Path,
    binary_entry: &str,
) -> String {
    let fmu = write_binary_fmu(out, binary, library, None, DebugInfo::Keep).unwrap();
    assert_eq!(fmu.file_name().unwrap(), FMU_FILE_NAME);
    assert_eq!(fs::read_dir(fmu.parent().unwrap()).unwrap().count(), 1);
    let mut archive = zip::ZipArchive::new(fs::File::open(&fmu).unwrap()).unwrap();
    let mut names: Vec<String> = archive
        .file_names()
        .map(|n| n.unwrap().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, [binary_entry, "modelDescription.xml"]);
    let mut packaged = Vec::new();
    archive
        .by_name(binary_entry)
        .unwrap()
        .read_to_end(&mut packaged)
        .unwrap();
    assert_eq!(packaged, fs::read(library).unwrap());
    let mut xml = String::new();
    let mut entry = archive.by_name("modelDescription.xml").unwrap();
    assert_eq!(entry.compression(), zip::CompressionMethod::Deflated);
    entry.read_to_string(&mut xml).unwrap();
    xml
}

#[test]
fn archive_holds_exactly_the_generated_description_and_the_library() {
    let library = locate_fmu_library().expect("the test build produces libfopid_controller_fmu.so");
    assert_eq!(&fs::read(&library).unwrap()[..4], b"\x7fELF");
    let dir = tempfile::tempdir().unwrap();
    let xml = packaged_description(
        &dir.path().join("new dir"),
        FmuBinary::Controller,
        &library,
        "binaries/linux64/FopidController.so",
    );
    assert_eq!(xml, fopid_fmu::model_description::model_description());
    // The checked-in copy (modelDescription/) is the same text (tested in fmu/tests).
    assert!(xml.contains(r#"modelIdentifier="FopidController""#));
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

/// The sections of an ELF64 little-endian file: name, offset, size (System V ABI, the
/// section header table).
fn sections(elf: &[u8]) -> Vec<(String, usize, usize)> {
    let int = |at: usize, n: usize| {
        let mut b = [0; 8];
        b[..n].copy_from_slice(&elf[at..at + n]);
        u64::from_le_bytes(b) as usize
    };
    let (table, entry_size, count, names) =
        (int(0x28, 8), int(0x3A, 2), int(0x3C, 2), int(0x3E, 2));
    let header = |i: usize| table + i * entry_size;
    let strings = int(header(names) + 0x18, 8);
    (0..count)
        .map(|i| {
            let name = &elf[strings + int(header(i), 4)..];
            let end = name.iter().position(|&c| c == 0).unwrap();
            let name = String::from_utf8_lossy(&name[..end]).into_owned();
            (name, int(header(i) + 0x18, 8), int(header(i) + 0x20, 8))
        })
        .collect()
}

#[test]
fn packaging_strips_the_debug_sections_and_keeps_the_code() {
    let library = locate_fmu_library().expect("the test build produces libfopid_controller_fmu.so");
    let built = fs::read(&library).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let fmu = write_fmu(dir.path(), &library).unwrap();
    let mut archive = zip::ZipArchive::new(fs::File::open(&fmu).unwrap()).unwrap();
    let mut packaged = Vec::new();
    archive
        .by_name("binaries/linux64/FopidController.so")
        .unwrap()
        .read_to_end(&mut packaged)
        .unwrap();
    let is_debug = |(name, _, _): &&(String, usize, usize)| name.starts_with(".debug_");
    let (built_sections, packaged_sections) = (sections(&built), sections(&packaged));
    assert!(
        built_sections.iter().any(|s| is_debug(&s)),
        "the release profile builds with line tables"
    );
    assert_eq!(packaged_sections.iter().filter(is_debug).count(), 0);
    assert!(packaged.len() < built.len());
    // The code, its dynamic symbols and unwind tables are the built ones, byte for byte.
    for wanted in [".text", ".rodata", ".dynsym", ".eh_frame"] {
        let bytes = |elf: &[u8], list: &[(String, usize, usize)]| {
            let (_, at, size) = list.iter().find(|s| s.0 == wanted).unwrap().clone();
            elf[at..at + size].to_vec()
        };
        assert!(
            bytes(&built, &built_sections) == bytes(&packaged, &packaged_sections),
            "{wanted} differs"
        );
    }
    // Kept on request.
    let out = dir.path().join("kept");
    let kept = write_binary_fmu(&out, FmuBinary::Controller, &library, None, DebugInfo::Keep);
    let mut archive = zip::ZipArchive::new(fs::File::open(kept.unwrap()).unwrap()).unwrap();
    let mut as_built = Vec::new();
    archive
        .by_name("binaries/linux64/FopidController.so")
        .unwrap()
        .read_to_end(&mut as_built)
        .unwrap();
    assert!(as_built == built);
}

#[test]
fn stripping_a_file_that_is_no_library_names_the_tool_and_the_way_out() {
    let dir = tempfile::tempdir().unwrap();
    let library = dir.path().join("not-elf.so");
    fs::write(&library, b"not an ELF file").unwrap();
    let err = write_fmu(dir.path(), &library).unwrap_err().to_string();
    for needle in ["not-elf.so", "`strip`", "--keep-debug-info"] {
        assert!(err.contains(needle), "{needle} not in: {err}");
    }
    assert!(!dir.path().join(FMU_FILE_NAME).exists());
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
    let xml = packaged_description(
        &dir.path().join("fmu3"),
        FmuBinary::ControllerFmi3,
        &library,
        "binaries/x86_64-linux/FopidController.so",
    );
    assert_eq!(xml, fopid_fmu::model_description::fmi3_model_description());
    assert!(xml.contains(r#"fmiVersion="3.0""#));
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
