//! An FMU's `resources/` directory and the scenario file it carries (FMI 2.0 §2.1.6:
//! `fmuResourceLocation` is a URI, `file:///abs/path` or `file:/abs/path`, percent-encoded).
use std::path::{Path, PathBuf};

use fopid_fmu::fmi2::shell::ShellError;

use crate::scenario::Scenario;

/// The file name of the scenario packaged in an FMU's `resources/`.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// The directory named by an `fmuResourceLocation` URI (`file:` scheme only; `%XX` escapes
/// decoded). The error names the URI and what is wrong with it.
pub fn resource_dir(uri: &str) -> Result<PathBuf, ShellError> {
    let bad = |why: &str| ShellError::Model(format!("fmuResourceLocation \"{uri}\" {why}"));
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| bad("is not a file: URI"))?;
    // file:///path, file://localhost/path or file:/path
    let path = if let Some(authority) = rest.strip_prefix("//") {
        let slash = authority.find('/').ok_or_else(|| bad("has no path"))?;
        let host = &authority[..slash];
        if !(host.is_empty() || host == "localhost") {
            return Err(bad("names a remote host"));
        }
        &authority[slash..]
    } else {
        rest
    };
    let bytes = path.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| bad("has a malformed %-escape"))?;
            decoded.push(hex);
            i += 3;
        } else {
            decoded.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(decoded).map_err(|_| bad("is not UTF-8 once decoded"))?;
    Ok(PathBuf::from(text))
}

/// Load the scenario `name` for an FMU: a path relative to the FMU's resources directory (when
/// it has one), else an absolute path, a path relative to the working directory, or a
/// built-in scenario name. The error names the file and the scenario's own message.
pub fn load_scenario(resources: Option<&Path>, name: &str) -> Result<Scenario, ShellError> {
    if name.is_empty() {
        return Err(ShellError::Model(
            "the scenario file name is empty (a path, or a built-in scenario name)".into(),
        ));
    }
    let candidate = resources.map(|dir| dir.join(name));
    let target = match &candidate {
        Some(path) if path.is_file() => path.to_string_lossy().into_owned(),
        _ => name.to_string(),
    };
    Scenario::load(&target).map_err(|e| {
        let looked = candidate
            .map(|p| format!(" (looked for {} first)", p.display()))
            .unwrap_or_default();
        ShellError::Model(format!("scenario \"{name}\"{looked}: {e}"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_of_every_form_name_the_same_directory() {
        for uri in [
            "file:///tmp/a%20b/resources",
            "file://localhost/tmp/a%20b/resources",
            "file:/tmp/a%20b/resources",
        ] {
            assert_eq!(
                resource_dir(uri).unwrap(),
                PathBuf::from("/tmp/a b/resources")
            );
        }
        for (uri, why) in [
            ("http://x/y", "not a file: URI"),
            ("file://host/y", "remote host"),
            ("file:///a%2", "malformed"),
        ] {
            let e = resource_dir(uri).unwrap_err().to_string();
            assert!(e.contains(why), "{uri}: {e}");
        }
    }
}
