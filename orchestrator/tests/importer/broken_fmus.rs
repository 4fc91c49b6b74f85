//! FMUs the importer must refuse, each with an error that names what is wrong: (c) archives
//! that try to escape or explode, (d) a missing symbol, (e), (f), (g) broken model
//! descriptions and binaries, and files that are no FMU at all.

use fopid_importer::{Fmu, ImportError, OpenOptions};

use crate::probe_fmu::{make_probe_dir, probe_model_description};
use crate::{assert_says, write_zip};

// ---------------------------------------------------------------------------------------------
// (c) archives that try to escape or explode

#[test]
fn zip_slip_entry_is_refused_by_name_and_nothing_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let parent = tmp.path().join("unpack");
    std::fs::create_dir(&parent).unwrap();
    let archive = tmp.path().join("evil.fmu");
    let md = probe_model_description("2.0");
    write_zip(
        &archive,
        &[
            ("modelDescription.xml", md.as_bytes()),
            ("../evil.txt", b"pwned"),
        ],
    );
    let options = OpenOptions {
        unpack_parent: Some(parent.clone()),
        ..OpenOptions::default()
    };
    let err = Fmu::open_with(&archive, &options).unwrap_err();
    assert!(
        matches!(&err, ImportError::UnsafeEntry { entry, .. } if entry == "../evil.txt"),
        "{err}"
    );
    assert_says(&err, &["'../evil.txt'"]);
    assert!(!parent.join("evil.txt").exists() && !tmp.path().join("evil.txt").exists());
    // The private unpack directory is gone again and no entry was written at all.
    assert_eq!(std::fs::read_dir(&parent).unwrap().count(), 0);

    for (name, reason) in [
        ("/etc/evil.txt", "absolute paths are not allowed"),
        (
            "resources/../../evil.txt",
            "'..' components would escape the unpack directory",
        ),
    ] {
        write_zip(&archive, &[(name, b"x")]);
        let err = Fmu::open_with(&archive, &options).unwrap_err().to_string();
        assert!(
            err.contains(&format!("'{name}'")) && err.contains(reason),
            "{err}"
        );
    }
}

#[test]
fn symlink_entry_is_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let archive = tmp.path().join("link.fmu");
    let file = std::fs::File::create(&archive).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default();
    zip.add_symlink("resources/passwd", "/etc/passwd", options)
        .unwrap();
    zip.finish().unwrap();
    let err = Fmu::open(&archive).unwrap_err().to_string();
    assert!(
        err.contains("'resources/passwd'") && err.contains("symbolic links are not allowed"),
        "{err}"
    );
}

#[test]
fn oversized_archive_is_refused_with_the_limit() {
    let tmp = tempfile::tempdir().unwrap();
    let archive = tmp.path().join("big.fmu");
    let big = vec![0u8; 4096];
    write_zip(&archive, &[("a.bin", &big), ("b.bin", &big)]);
    let options = OpenOptions {
        max_unpacked_size: 6000,
        ..OpenOptions::default()
    };
    let err = Fmu::open_with(&archive, &options).unwrap_err();
    assert!(
        matches!(&err, ImportError::TooLarge { total: 8192, limit: 6000, entry: Some(e), .. } if e == "b.bin"),
        "{err}"
    );
    assert_says(&err, &["above the limit of 6000 bytes"]);
}

// ---------------------------------------------------------------------------------------------
// (d) a missing symbol

#[test]
fn missing_symbol_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &["PROBE_OMIT_SOME"]);
    let err = Fmu::open(&dir).unwrap_err();
    match &err {
        ImportError::MissingSymbol {
            symbol,
            all_missing,
            ..
        } => {
            // fmi2DoStep comes before fmi2GetBooleanStatus in fmi2Functions.h.
            assert_eq!(symbol, "fmi2DoStep");
            assert_eq!(all_missing, &["fmi2DoStep", "fmi2GetBooleanStatus"]);
        }
        other => panic!("expected MissingSymbol, got {other}"),
    }
    assert_says(&err, &["does not export fmi2DoStep"]);
}

// ---------------------------------------------------------------------------------------------
// (e), (f), (g): broken model descriptions and binaries

#[test]
fn malformed_xml_reports_its_position() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    let good = probe_model_description("2.0");
    // Break the end tag of the 2nd ScalarVariable; find its line independently.
    let broken = good.replacen(
        "<Real start=\"0\"/></ScalarVariable>",
        "<Real start=\"0\"/></ScalarVariabel>",
        1,
    );
    assert_ne!(broken, good);
    let line = broken
        .lines()
        .position(|l| l.contains("</ScalarVariabel>"))
        .unwrap()
        + 1;
    std::fs::write(dir.join("modelDescription.xml"), &broken).unwrap();
    let err = Fmu::open(&dir).unwrap_err();
    match &err {
        ImportError::Xml {
            line: l, column, ..
        } => {
            assert_eq!(*l, line, "{err}");
            assert!(*column > 1, "{err}");
        }
        other => panic!("expected an Xml error, got {other}"),
    }
    let text = err.to_string();
    assert!(
        text.contains(&format!("modelDescription.xml:{line}:")) && text.contains("ScalarVariabel"),
        "{text}"
    );

    // Not XML at all: a position too, not a panic.
    std::fs::write(dir.join("modelDescription.xml"), "garbage <<< >>>").unwrap();
    let err = Fmu::open(&dir).unwrap_err();
    assert!(matches!(err, ImportError::Xml { line: 1, .. }), "{err}");
}

#[test]
fn fmi_version_3_is_refused_clearly() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    std::fs::write(
        dir.join("modelDescription.xml"),
        probe_model_description("3.0"),
    )
    .unwrap();
    let err = Fmu::open(&dir).unwrap_err();
    assert!(
        matches!(&err, ImportError::UnsupportedFmiVersion { found, .. } if found == "3.0"),
        "{err}"
    );
    assert_says(&err, &["fmiVersion is \"3.0\"", "FMI 2.0 only"]);
}

#[test]
fn missing_linux64_binary_names_the_expected_path_and_the_platforms_present() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    std::fs::rename(dir.join("binaries/linux64"), dir.join("binaries/win64")).unwrap();
    std::fs::create_dir(dir.join("binaries/darwin64")).unwrap();
    let err = Fmu::open(&dir).unwrap_err();
    assert_eq!(
        err.to_string(),
        "the FMU has no binary for this platform: expected binaries/linux64/Probe.so; \
         platforms present in binaries/: darwin64, win64"
    );
}

#[test]
fn model_exchange_only_fmu_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    let md = probe_model_description("2.0")
        .replace("<CoSimulation", "<ModelExchange")
        .replace("</CoSimulation>", "</ModelExchange>");
    std::fs::write(dir.join("modelDescription.xml"), md).unwrap();
    let err = Fmu::open(&dir).unwrap_err().to_string();
    assert!(
        err.contains("no <CoSimulation> element (it is a Model Exchange FMU)"),
        "{err}"
    );
}

#[test]
fn not_an_fmu_gives_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("nothing.fmu");
    assert_eq!(
        Fmu::open(&missing).unwrap_err().to_string(),
        format!("{} does not exist", missing.display())
    );
    let text = tmp.path().join("text.fmu");
    std::fs::write(&text, "this is not a zip file").unwrap();
    let err = Fmu::open(&text).unwrap_err();
    assert!(matches!(err, ImportError::Zip { .. }), "{err}");
    assert_says(&err, &["is not a valid FMU archive (zip)"]);
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let err = Fmu::open(&empty).unwrap_err().to_string();
    assert!(
        err.ends_with("modelDescription.xml does not exist"),
        "{err}"
    );
}
