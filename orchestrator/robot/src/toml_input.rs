//! Reading the project's TOML inputs (scenarios, gains files) with errors that name the place:
//! the line and column, the key path (`azimuth.Kp`, `world.obstacles[2].radius`) and the text of
//! the offending line, for syntax errors and schema errors alike.
use serde::de::DeserializeOwned;

/// Where and why a TOML text does not fit its schema.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", self.describe())]
pub struct TomlError {
    /// 1-based line of the offending text, when known.
    pub line: Option<usize>,
    /// 1-based column (in characters) of the offending text, when known.
    pub column: Option<usize>,
    /// The key path of the offending value (`table.key`), empty at the top level or for a
    /// syntax error.
    pub key: String,
    /// What is wrong (toml's or serde's message).
    pub message: String,
    /// The offending line itself, trimmed.
    pub source_line: Option<String>,
}

impl TomlError {
    fn describe(&self) -> String {
        let mut s = String::new();
        if let Some(line) = self.line {
            s += &format!("line {line}");
            if let Some(column) = self.column {
                s += &format!(", column {column}");
            }
        }
        if !self.key.is_empty() {
            if !s.is_empty() {
                s += ", ";
            }
            s += &format!("key `{}`", self.key);
        }
        if !s.is_empty() {
            s += ": ";
        }
        s += &self.message;
        if let Some(l) = &self.source_line {
            s += &format!(" (in `{l}`)");
        }
        s
    }

    fn new(text: &str, error: &toml::de::Error, key: String, syntax: bool) -> Self {
        let (line, column, source_line) = match error.span() {
            Some(span) => {
                let start = span.start.min(text.len());
                let before = &text[..start];
                let line = before.matches('\n').count() + 1;
                let line_start = before.rfind('\n').map_or(0, |i| i + 1);
                let column = text[line_start..start].chars().count() + 1;
                let line_text = text[line_start..].lines().next().unwrap_or("").trim();
                (Some(line), Some(column), Some(line_text.to_string()))
            }
            None => (None, None, None),
        };
        let message = error.message().trim().to_string();
        TomlError {
            line,
            column,
            key,
            message: if syntax {
                format!("invalid TOML: {message}")
            } else {
                message
            },
            source_line: source_line.filter(|l| !l.is_empty()),
        }
    }
}

/// The longest TOML input accepted, bytes (16 MiB). The parser holds about 40 bytes per byte
/// of text: a 75 MB scenario of 10⁶ obstacles peaked at 3.0 GB before its obstacle count could
/// be checked. A world at the obstacle limit ([`rapier_world::MAX_OBSTACLES`], 10⁵ circles)
/// is about 7.4 MB of TOML.
pub const MAX_TOML_BYTES: u64 = 16 << 20;

/// `Err` for an input of `len` bytes over [`MAX_TOML_BYTES`]; checked before a file is read.
pub fn check_size(len: u64) -> Result<(), TomlError> {
    if len <= MAX_TOML_BYTES {
        return Ok(());
    }
    Err(TomlError {
        line: None,
        column: None,
        key: String::new(),
        message: format!(
            "the TOML is {len} bytes, more than the limit of {MAX_TOML_BYTES} bytes (16 MiB)"
        ),
        source_line: None,
    })
}

/// Parse `text` into `T`, naming line, column and key on failure.
pub fn parse<T: DeserializeOwned>(text: &str) -> Result<T, TomlError> {
    check_size(text.len() as u64)?;
    let de = toml::Deserializer::parse(text)
        .map_err(|e| TomlError::new(text, &e, String::new(), true))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let key = if key == "." { String::new() } else { key };
        TomlError::new(text, e.inner(), key, false)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        kp: f64,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Outer {
        velocity: Inner,
        azimuth: Inner,
    }

    #[test]
    fn a_wrong_type_names_line_column_and_key() {
        let text = "[velocity]\nkp = 1.0\n\n[azimuth]\nkp = \"a\"\n";
        let e = parse::<Outer>(text).unwrap_err();
        // `"a"` starts in column 6 of line 5 (counted by hand from `text`).
        assert_eq!((e.line, e.column), (Some(5), Some(6)), "{e}");
        assert_eq!(e.key, "azimuth.kp");
        assert!(e.message.contains("expected f64"), "{e}");
        assert_eq!(e.source_line.as_deref(), Some("kp = \"a\""));
        assert!(
            e.to_string()
                .starts_with("line 5, column 6, key `azimuth.kp`: "),
            "{e}"
        );
    }

    #[test]
    fn a_syntax_error_names_its_line() {
        let e = parse::<Outer>("[velocity]\nkp = = 1\n").unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
        assert!(e.message.starts_with("invalid TOML"), "{e}");
    }

    #[test]
    fn an_unknown_key_names_the_table_and_line() {
        let e =
            parse::<Outer>("[velocity]\nkp = 1.0\nkq = 2.0\n[azimuth]\nkp = 1.0\n").unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        assert!(e.message.contains("kq"), "{e}");
    }
}
