//! The importer's `fmi3LogMessageCallback` as the instance's [`LogSink`].

use std::ffi::CString;

use crate::fmi3::LogSink;
use crate::fmi3::types::{fmi3InstanceEnvironment, fmi3LogMessageCallback, fmi3Status};

/// The logger given to an instantiation function with its instanceEnvironment. A NULL
/// callback (allowed by the C signature) silently drops messages.
#[derive(Debug, Clone, Copy)]
pub struct CLogger {
    callback: Option<fmi3LogMessageCallback>,
    environment: fmi3InstanceEnvironment,
}

// SAFETY: the environment pointer is never dereferenced by the FMU, only handed back to the
// importer's callback, and FMI 3.0 lets an instance (with its callbacks) be used from any
// thread as long as calls do not overlap, which the importer guarantees.
unsafe impl Send for CLogger {}

impl CLogger {
    /// A logger calling `callback` (if any) with `environment` as its first argument.
    pub fn new(
        callback: Option<fmi3LogMessageCallback>,
        environment: fmi3InstanceEnvironment,
    ) -> Self {
        CLogger {
            callback,
            environment,
        }
    }
}

/// The message as FMI 3.0 §2.3.1 wants it: `#` starts a value-reference reference
/// (`#<vr>#`), so a literal `#` is written `##`; an interior NUL would cut the C string.
pub fn escape_message(message: &str) -> String {
    message.replace('#', "##").replace('\0', "\\0")
}

impl LogSink for CLogger {
    fn log(&self, status: fmi3Status, category: &str, message: &str) {
        let Some(callback) = self.callback else {
            return;
        };
        let category = CString::new(category.replace('\0', "")).unwrap_or_default();
        let message = CString::new(escape_message(message)).unwrap_or_default();
        // SAFETY: `callback` is the importer's non-NULL fmi3LogMessageCallback, called with its
        // standard argument types: the importer's own environment pointer and NUL-terminated
        // strings that live for the duration of the call (FMI 3.0: the importer copies them).
        unsafe {
            callback(
                self.environment,
                status,
                category.as_ptr(),
                message.as_ptr(),
            )
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_signs_are_escaped_and_nul_is_made_visible() {
        assert_eq!(escape_message("a # b ##\0"), "a ## b ####\\0");
    }
}
