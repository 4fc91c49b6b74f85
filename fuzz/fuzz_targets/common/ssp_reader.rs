//! The property of the `ssp_reader` fuzz target, shared with its regression replay
//! (`tests/tests/fuzz_regressions/`): the SSD reader (`SystemStructure::parse`) and the SSP
//! archive reader (`System::open_in`: unpacking, the SSD, the components' FMUs).
//!
//! The first input byte selects: bit 0 the input, 0: the rest as SSD text, 1: a zip archive
//! built from the rest (entry names and bodies separated by 0xFF bytes: name, body, name, …);
//! bit 1 (archives): the first entry is named `SystemStructure.ssd`; bit 2 (both): the text, or
//! the first entry's body, is the interop suite's real SSD (`tests/interop/SystemStructure.ssd`)
//! cut at a point the next byte chooses, with the rest laid over its end.
//!
//! Property: an SSD that parses writes back (`to_xml`) into text that parses to the same
//! text again; one that does not is an `SsdError` whose message starts with
//! `SystemStructure.ssd`. An archive opens into a system, or is refused with an error naming
//! the archive, the SSD or the component at fault; nothing is ever written outside the private
//! unpack directory, which is empty again once the system is dropped. Never a panic.
use fopid_ssp::System;
use fopid_ssp::ssd::SystemStructure;

#[path = "zip_of.rs"]
mod zip_file;
use zip_file::zip_of;

/// The interop suite's SSD: two FopidController components in a closed loop.
pub const INTEROP_SSD: &str = include_str!("../../../tests/interop/SystemStructure.ssd");

/// What became of one input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// SSD text refused.
    BadSsd,
    /// SSD text parsed.
    Ssd,
    /// Archive refused.
    BadArchive,
    /// Archive opened.
    Archive,
}

/// The interop SSD cut at `cut / 256` of its length with `rest` after it.
fn spliced(cut: u8, rest: &[u8]) -> Vec<u8> {
    let keep = usize::from(cut) * INTEROP_SSD.len() / 256;
    let mut text = INTEROP_SSD.as_bytes()[..keep].to_vec();
    text.extend_from_slice(rest);
    text
}

/// Checks the property for one fuzz input (see the module docs); panics when it fails.
pub fn check(data: &[u8]) -> Outcome {
    let Some((&mode, rest)) = data.split_first() else {
        return Outcome::BadSsd;
    };
    if mode & 1 == 0 {
        let bytes = match (mode & 4, rest) {
            (4, [cut, rest @ ..]) => spliced(*cut, rest),
            _ => rest.to_vec(),
        };
        return ssd_text(&String::from_utf8_lossy(&bytes));
    }
    let parts: Vec<&[u8]> = rest.split(|&b| b == 0xFF).collect();
    let mut entries: Vec<(String, Vec<u8>)> = parts
        .chunks(2)
        .map(|c| {
            let body = c.get(1).map_or(Vec::new(), |b| b.to_vec());
            (String::from_utf8_lossy(c[0]).into_owned(), body)
        })
        .collect();
    if let Some(first) = entries.first_mut() {
        if mode & 2 == 2 {
            first.0 = "SystemStructure.ssd".to_string();
        }
        if mode & 4 == 4 {
            first.1 = match &first.1[..] {
                [cut, rest @ ..] => spliced(*cut, rest),
                [] => INTEROP_SSD.as_bytes().to_vec(),
            };
        }
    }
    archive(&zip_of(&entries))
}

fn ssd_text(text: &str) -> Outcome {
    match SystemStructure::parse(text) {
        Err(e) => {
            assert!(e.to_string().starts_with("SystemStructure.ssd"), "{e}");
            Outcome::BadSsd
        }
        Ok(s) => {
            let xml = s.to_xml();
            let again = SystemStructure::parse(&xml)
                .unwrap_or_else(|e| panic!("the written SSD does not parse: {e}\n{xml}"));
            assert_eq!(again.to_xml(), xml, "the written SSD is not stable");
            Outcome::Ssd
        }
    }
}

fn archive(bytes: &[u8]) -> Outcome {
    let work = tempfile::tempdir().expect("tempdir");
    let path = work.path().join("fuzz.ssp");
    std::fs::write(&path, bytes).expect("write");
    let unpack = work.path().join("unpack");
    std::fs::create_dir(&unpack).expect("mkdir");
    let outcome = match System::open_in(&path, &unpack) {
        Ok(system) => {
            drop(system);
            Outcome::Archive
        }
        Err(e) => {
            let text = e.to_string();
            assert!(
                text.contains("fuzz.ssp")
                    || text.starts_with("SystemStructure.ssd")
                    || text.starts_with("component "),
                "the error names neither the archive, the SSD nor a component: {text}"
            );
            Outcome::BadArchive
        }
    };
    let mut names: Vec<_> = std::fs::read_dir(work.path())
        .expect("read_dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["fuzz.ssp", "unpack"],
        "an entry escaped the unpack directory"
    );
    let left = std::fs::read_dir(&unpack).expect("read_dir").count();
    assert_eq!(left, 0, "the unpack directory was not removed");
    outcome
}
