//! Errors of the importer: [`ImportError`] (opening an FMU) and [`FmiError`] (calling it), plus
//! the FMI status and the log records the FMU produced.

use std::fmt;
use std::path::PathBuf;

/// `fmi2Status` as a Rust enum (FMI 2.0 standard, section 2.1.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// `fmi2OK`.
    Ok,
    /// `fmi2Warning`: the call succeeded, something deserves attention.
    Warning,
    /// `fmi2Discard`: the call was not (fully) carried out, e.g. doStep could not reach the end
    /// of the communication step; the instance stays usable.
    Discard,
    /// `fmi2Error`: the call failed; only `fmi2Reset`/`fmi2FreeInstance` are safe afterwards.
    Error,
    /// `fmi2Fatal`: every instance of the FMU is corrupted; no further call is allowed.
    Fatal,
    /// `fmi2Pending`: an asynchronous doStep is running (never requested by this importer).
    Pending,
    /// A value outside the `fmi2Status` enum (a broken FMU).
    Unknown(i32),
}

impl Status {
    /// Decodes a raw `fmi2Status`.
    pub fn from_raw(raw: i32) -> Self {
        match raw {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            other => Status::Unknown(other),
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Ok => f.write_str("fmi2OK"),
            Status::Warning => f.write_str("fmi2Warning"),
            Status::Discard => f.write_str("fmi2Discard"),
            Status::Error => f.write_str("fmi2Error"),
            Status::Fatal => f.write_str("fmi2Fatal"),
            Status::Pending => f.write_str("fmi2Pending"),
            Status::Unknown(raw) => write!(f, "an invalid fmi2Status ({raw})"),
        }
    }
}

/// One message the FMU passed to the logger callback, already formatted.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogRecord {
    /// The instance name the FMU passed (normally the one given to `fmi2Instantiate`).
    pub instance_name: String,
    /// The status the FMU attached to the message.
    pub status: Status,
    /// The log category (e.g. `logStatusError`, `logEvents`).
    pub category: String,
    /// The formatted message text.
    pub message: String,
}

impl fmt::Display for LogRecord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[{}] {} ({}): {}",
            self.instance_name, self.status, self.category, self.message
        )
    }
}

/// Formats the FMU's messages for an error text: nothing, or `: msg1 | msg2`.
struct Messages<'a>(&'a [LogRecord]);

impl fmt::Display for Messages<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str(" (the FMU logged no message)");
        }
        f.write_str("; the FMU logged: ")?;
        for (i, record) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(" | ")?;
            }
            write!(f, "{}: {}", record.status, record.message)?;
        }
        Ok(())
    }
}

/// Opening an FMU failed: the archive, the model description or the shared library is wrong.
/// Every message names the file, entry, attribute or symbol at fault.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// A file or directory could not be read or written.
    #[error("{action} {}: {source}", path.display())]
    Io {
        /// What was being done ("cannot read", "cannot create directory", ...).
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The path is neither an `.fmu` archive nor an unpacked FMU directory.
    #[error("{} does not exist", path.display())]
    NotFound {
        /// The path given to `Fmu::open`.
        path: PathBuf,
    },
    /// The file is not a readable zip archive.
    #[error("{} is not a valid FMU archive (zip): {source}", path.display())]
    Zip {
        /// The archive.
        path: PathBuf,
        /// The zip reader's error.
        source: zip::result::ZipError,
    },
    /// An archive entry would be written outside the unpack directory (zip-slip), or is a link
    /// or special file.
    #[error("refusing archive entry '{entry}' of {}: {reason}", archive.display())]
    UnsafeEntry {
        /// The archive.
        archive: PathBuf,
        /// The entry name as stored in the archive.
        entry: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// The archive would unpack to more than the allowed total size.
    #[error(
        "refusing {}: it unpacks to {total} bytes or more, above the limit of {limit} bytes{}",
        archive.display(),
        entry.as_ref().map(|e| format!(" (reached at entry '{e}')")).unwrap_or_default()
    )]
    TooLarge {
        /// The archive.
        archive: PathBuf,
        /// Bytes counted so far.
        total: u64,
        /// The limit ([`super::OpenOptions::max_unpacked_size`]).
        limit: u64,
        /// The entry at which the limit was passed, when known.
        entry: Option<String>,
    },
    /// An archive entry inflates more than the allowed ratio (a zip bomb).
    #[error(
        "refusing {}: entry '{entry}' inflates from {compressed} bytes to more than {limit} \
         times that (a zip bomb?)",
        archive.display()
    )]
    CompressionRatio {
        /// The archive.
        archive: PathBuf,
        /// The entry name.
        entry: String,
        /// Its compressed size, bytes.
        compressed: u64,
        /// The ratio limit ([`super::OpenOptions::max_ratio`]).
        limit: u64,
    },
    /// The archive has more entries than allowed.
    #[error("refusing {}: {count} entries, above the limit of {limit}", archive.display())]
    TooManyEntries {
        /// The archive.
        archive: PathBuf,
        /// Number of entries.
        count: usize,
        /// The limit.
        limit: usize,
    },
    /// `modelDescription.xml` is not well-formed XML or does not have the FMI structure.
    #[error("{}:{line}:{column} (byte {offset}): {message}", path.display())]
    Xml {
        /// The model description file.
        path: PathBuf,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column (in characters) of the error.
        column: usize,
        /// Byte offset of the error.
        offset: u64,
        /// What is wrong.
        message: String,
    },
    /// An attribute of the model description has a value the standard does not allow.
    #[error("{}: {context}: {message}", path.display())]
    InvalidModelDescription {
        /// The model description file.
        path: PathBuf,
        /// Where (e.g. "ScalarVariable 'u'", "CoSimulation").
        context: String,
        /// What is wrong.
        message: String,
    },
    /// The FMU is not FMI 2.0.
    #[error(
        "{}: fmiVersion is \"{found}\", but this importer supports FMI 2.0 only (fmiVersion=\"2.0\")",
        path.display()
    )]
    UnsupportedFmiVersion {
        /// The model description file.
        path: PathBuf,
        /// The declared version.
        found: String,
    },
    /// The FMU has no `<CoSimulation>` element.
    #[error(
        "{}: model '{model_name}' has no <CoSimulation> element{}; this importer runs co-simulation FMUs only",
        path.display(),
        if *has_model_exchange { " (it is a Model Exchange FMU)" } else { "" }
    )]
    NoCoSimulation {
        /// The model description file.
        path: PathBuf,
        /// The model name.
        model_name: String,
        /// Whether a `<ModelExchange>` element is present.
        has_model_exchange: bool,
    },
    /// The shared library for this platform is missing.
    #[error(
        "the FMU has no binary for this platform: expected {}; platforms present in binaries/: {}",
        expected.display(),
        if present.is_empty() { "none".to_string() } else { present.join(", ") }
    )]
    MissingBinary {
        /// The expected path `binaries/linux64/<modelIdentifier>.so`.
        expected: PathBuf,
        /// The sub-directories of `binaries/` that exist.
        present: Vec<String>,
    },
    /// `dlopen` failed.
    #[error("cannot load {}: {message}{hint}", path.display())]
    Load {
        /// The shared library.
        path: PathBuf,
        /// The loader's message (dlerror).
        message: String,
        /// Advice for known causes (e.g. pythonfmu needs libpython preloaded).
        hint: String,
    },
    /// A required `fmi2*` function is not exported by the shared library.
    #[error(
        "{} does not export {symbol} (missing FMI 2.0 functions: {})",
        library.display(),
        all_missing.join(", ")
    )]
    MissingSymbol {
        /// The first missing symbol, in the order of `fmi2Functions.h`.
        symbol: String,
        /// The shared library.
        library: PathBuf,
        /// Every missing symbol.
        all_missing: Vec<String>,
    },
    /// `fmi2GetVersion` or `fmi2GetTypesPlatform` returned something other than FMI 2.0 says.
    #[error("{} reports {function}() = \"{found}\", expected \"{expected}\"", library.display())]
    WrongBinary {
        /// The shared library.
        library: PathBuf,
        /// `fmi2GetVersion` or `fmi2GetTypesPlatform`.
        function: &'static str,
        /// What it returned.
        found: String,
        /// What FMI 2.0 requires.
        expected: &'static str,
    },
}

/// A call into an FMU instance failed. [`FmiError::Status`] carries the FMI function name, the
/// status and every message the FMU logged during that call.
#[derive(Debug, thiserror::Error)]
pub enum FmiError {
    /// The FMU returned a status other than fmi2OK / fmi2Warning.
    #[error(
        "{function} returned {status} for instance '{instance}'{}",
        Messages(messages)
    )]
    Status {
        /// The FMI function (e.g. `fmi2DoStep`).
        function: &'static str,
        /// What it returned.
        status: Status,
        /// The instance name.
        instance: String,
        /// The messages the FMU logged during the call.
        messages: Vec<LogRecord>,
    },
    /// `fmi2Instantiate` returned NULL.
    #[error(
        "fmi2Instantiate returned NULL for instance '{instance}' of model '{model}'{}",
        Messages(messages)
    )]
    InstantiateFailed {
        /// The instance name.
        instance: String,
        /// The model name.
        model: String,
        /// The messages the FMU logged during the call.
        messages: Vec<LogRecord>,
    },
    /// The value-reference and value slices of a get/set have different lengths; no call was
    /// made.
    #[error(
        "{function}: {value_references} value references but {values} values were given (no call was made)"
    )]
    LengthMismatch {
        /// The FMI function that was not called.
        function: &'static str,
        /// Length of the value-reference slice.
        value_references: usize,
        /// Length of the value slice.
        values: usize,
    },
    /// No model variable has this name.
    #[error("model '{model}' has no variable named '{name}'")]
    UnknownVariable {
        /// The name asked for.
        name: String,
        /// The model name.
        model: String,
    },
    /// A string argument contains a NUL byte, which C cannot represent.
    #[error("{function}: {what} contains a NUL byte: {value:?}")]
    NulInString {
        /// The FMI function that was not called.
        function: &'static str,
        /// Which argument.
        what: String,
        /// The offending string.
        value: String,
    },
    /// The model description does not declare the capability this call needs.
    #[error(
        "{function}: model '{model}' does not declare {capability}=\"true\" (no call was made)"
    )]
    NotSupported {
        /// The FMI function that was not called.
        function: &'static str,
        /// The `<CoSimulation>` attribute that is false.
        capability: &'static str,
        /// The model name.
        model: String,
    },
    /// `canBeInstantiatedOnlyOncePerProcess` and an instance already exists.
    #[error(
        "model '{model}' declares canBeInstantiatedOnlyOncePerProcess=\"true\" and an instance already exists"
    )]
    OnlyOncePerProcess {
        /// The model name.
        model: String,
    },
    /// An earlier call returned fmi2Fatal: FMI 2.0 forbids any further call.
    #[error(
        "{function}: instance '{instance}' is unusable: an earlier call returned fmi2Fatal (no call was made)"
    )]
    AfterFatal {
        /// The FMI function that was not called.
        function: &'static str,
        /// The instance name.
        instance: String,
    },
    /// The FMU returned a NULL string from fmi2GetString.
    #[error("{function} returned a NULL string for value reference {value_reference}")]
    NullString {
        /// `fmi2GetString`.
        function: &'static str,
        /// The value reference.
        value_reference: u32,
    },
}

impl FmiError {
    /// The FMI status, when the FMU returned one.
    pub fn status(&self) -> Option<Status> {
        match self {
            FmiError::Status { status, .. } => Some(*status),
            _ => None,
        }
    }

    /// True when the FMU returned fmi2Discard (e.g. a doStep it could not complete).
    pub fn is_discard(&self) -> bool {
        self.status() == Some(Status::Discard)
    }

    /// The messages the FMU logged during the failed call (empty when no call was made).
    pub fn messages(&self) -> &[LogRecord] {
        match self {
            FmiError::Status { messages, .. } | FmiError::InstantiateFailed { messages, .. } => {
                messages
            }
            _ => &[],
        }
    }
}
