//! Unpacking an `.fmu` (a zip archive) into a private directory, safely.
//!
//! Every entry is checked *before anything is written*: an absolute name, a `..` component, a
//! NUL byte, a symbolic link or a special file is refused with [`ImportError::UnsafeEntry`]
//! naming the entry (zip-slip); so is an archive whose declared sizes add up to more than the
//! limit ([`ImportError::TooLarge`]). While extracting, the bytes actually written are counted
//! too, so an entry that lies about its size cannot exceed the limit either. An entry over
//! [`RATIO_FLOOR`] that inflates more than `max_ratio` times its compressed size (a zip bomb:
//! 2 GB of zeros deflate to 2 MB, 1000:1) is refused with [`ImportError::CompressionRatio`],
//! by its header first and by the bytes it yields while extracting. Files are created
//! with `create_new`, so nothing pre-existing is ever followed or overwritten.

use std::fs;
use std::io::{Read, Write};
use std::path::{Component, Path, PathBuf};

use super::error::ImportError;

/// Limits applied while unpacking.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Largest total uncompressed size, bytes.
    pub max_total_size: u64,
    /// Largest number of entries.
    pub max_entries: usize,
    /// Largest ratio of an entry's uncompressed to compressed size, once it is over
    /// [`RATIO_FLOOR`] bytes uncompressed ([`super::OpenOptions::max_ratio`]).
    pub max_ratio: u64,
}

/// An entry up to this size (1 MiB) is never refused for its compression ratio: small
/// entries of repeated text compress far (a zero-filled page, an XML header).
pub const RATIO_FLOOR: u64 = 1 << 20;

/// The most bytes an entry of `compressed` bytes may inflate to under `max_ratio`.
fn inflation_bound(compressed: u64, max_ratio: u64) -> u64 {
    compressed.saturating_mul(max_ratio).max(RATIO_FLOOR)
}

/// Unix file-type bits of `st_mode`.
const S_IFMT: u32 = 0o170000;
const S_IFREG: u32 = 0o100000;
const S_IFDIR: u32 = 0o040000;

/// A checked entry: its index in the archive and where it goes.
struct Planned {
    index: usize,
    name: String,
    compressed: u64,
    relative: PathBuf,
    is_dir: bool,
}

/// Checks an entry name and returns the relative path it may be written to.
fn safe_relative_path(name: &str) -> Result<PathBuf, &'static str> {
    if name.contains('\0') {
        return Err("the name contains a NUL byte");
    }
    // Zip names use '/', but archives made on Windows sometimes use '\': treat both as
    // separators so that "..\\x" is refused as well.
    let normalized = name.replace('\\', "/");
    if normalized.starts_with('/') {
        return Err("absolute paths are not allowed");
    }
    let bytes = normalized.as_bytes();
    if bytes.len() >= 2 && bytes[1] == b':' && bytes[0].is_ascii_alphabetic() {
        return Err("absolute (drive-letter) paths are not allowed");
    }
    let mut relative = PathBuf::new();
    for component in Path::new(&normalized).components() {
        match component {
            Component::Normal(part) => relative.push(part),
            Component::CurDir => {}
            Component::ParentDir => {
                return Err("'..' components would escape the unpack directory");
            }
            Component::RootDir | Component::Prefix(_) => {
                return Err("absolute paths are not allowed");
            }
        }
    }
    if relative.as_os_str().is_empty() {
        return Err("the name is empty");
    }
    Ok(relative)
}

/// Unpacks `archive_path` into the (existing, empty) directory `target`.
pub fn unpack(archive_path: &Path, target: &Path, limits: Limits) -> Result<(), ImportError> {
    let file = fs::File::open(archive_path).map_err(|source| ImportError::Io {
        action: "cannot open",
        path: archive_path.to_path_buf(),
        source,
    })?;
    let zip_error = |source| ImportError::Zip {
        path: archive_path.to_path_buf(),
        source,
    };
    let mut archive = zip::ZipArchive::new(std::io::BufReader::new(file)).map_err(zip_error)?;
    if archive.len() > limits.max_entries {
        return Err(ImportError::TooManyEntries {
            archive: archive_path.to_path_buf(),
            count: archive.len(),
            limit: limits.max_entries,
        });
    }
    let unsafe_entry = |entry: &str, reason: &'static str| ImportError::UnsafeEntry {
        archive: archive_path.to_path_buf(),
        entry: entry.to_string(),
        reason,
    };

    // Pass 1: check every entry; nothing is written yet.
    let mut plan = Vec::with_capacity(archive.len());
    let mut declared_total: u64 = 0;
    for index in 0..archive.len() {
        let entry = archive.by_index_raw(index).map_err(zip_error)?;
        let name = match entry.name() {
            Ok(name) => name.into_owned(),
            Err(_) => String::from_utf8_lossy(entry.name_raw()).into_owned(),
        };
        let relative = safe_relative_path(&name).map_err(|reason| unsafe_entry(&name, reason))?;
        if entry.is_symlink() {
            return Err(unsafe_entry(&name, "symbolic links are not allowed"));
        }
        let is_dir = entry.is_dir();
        if let Some(mode) = entry.unix_mode() {
            let kind = mode & S_IFMT;
            if kind != 0 && kind != S_IFREG && kind != S_IFDIR {
                return Err(unsafe_entry(
                    &name,
                    "only regular files and directories are allowed",
                ));
            }
        }
        if entry.encrypted() {
            return Err(unsafe_entry(&name, "encrypted entries are not supported"));
        }
        let bound = inflation_bound(entry.compressed_size(), limits.max_ratio);
        if entry.size() > bound {
            return Err(ImportError::CompressionRatio {
                archive: archive_path.to_path_buf(),
                entry: name,
                compressed: entry.compressed_size(),
                limit: limits.max_ratio,
            });
        }
        declared_total = declared_total.saturating_add(entry.size());
        if declared_total > limits.max_total_size {
            return Err(ImportError::TooLarge {
                archive: archive_path.to_path_buf(),
                total: declared_total,
                limit: limits.max_total_size,
                entry: Some(name),
            });
        }
        plan.push(Planned {
            index,
            name,
            compressed: entry.compressed_size(),
            relative,
            is_dir,
        });
    }

    // Pass 2: extract. Parent directories are created as needed; files never overwrite.
    let mut written_total: u64 = 0;
    for planned in plan {
        let destination = target.join(&planned.relative);
        let parent = if planned.is_dir {
            destination.as_path()
        } else {
            destination.parent().unwrap_or(target)
        };
        fs::create_dir_all(parent).map_err(|source| ImportError::Io {
            action: "cannot create directory",
            path: parent.to_path_buf(),
            source,
        })?;
        if planned.is_dir {
            continue;
        }
        let mut entry = archive.by_index(planned.index).map_err(zip_error)?;
        let mut output = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&destination)
            .map_err(|source| ImportError::Io {
                action: "cannot create (duplicate entry?)",
                path: destination.clone(),
                source,
            })?;
        // An entry whose header lies about its size is stopped one byte past either limit.
        let remaining = limits.max_total_size - written_total;
        let bound = inflation_bound(planned.compressed, limits.max_ratio);
        let mut limited = (&mut entry).take(remaining.min(bound).saturating_add(1));
        let copied =
            std::io::copy(&mut limited, &mut output).map_err(|source| ImportError::Io {
                action: "cannot extract",
                path: destination.clone(),
                source,
            })?;
        written_total += copied;
        if copied > bound {
            return Err(ImportError::CompressionRatio {
                archive: archive_path.to_path_buf(),
                entry: planned.name,
                compressed: planned.compressed,
                limit: limits.max_ratio,
            });
        }
        if written_total > limits.max_total_size {
            return Err(ImportError::TooLarge {
                archive: archive_path.to_path_buf(),
                total: written_total,
                limit: limits.max_total_size,
                entry: Some(planned.name),
            });
        }
        output.flush().map_err(|source| ImportError::Io {
            action: "cannot write",
            path: destination.clone(),
            source,
        })?;
    }
    Ok(())
}

/// Percent-encodes an absolute path as a `file://` URI (RFC 3986 / RFC 8089), with the FMU
/// side's encoder ([`fopid_fmu::fmi2::shell::file_uri`]): a space is `%20`.
pub fn file_uri(path: &Path) -> String {
    use std::os::unix::ffi::OsStrExt;
    fopid_fmu::fmi2::shell::file_uri(path.as_os_str().as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_names_that_escape_are_refused() {
        assert!(safe_relative_path("../evil.txt").is_err());
        assert!(safe_relative_path("a/../../evil.txt").is_err());
        assert!(safe_relative_path("a/..\\..\\evil.txt").is_err());
        assert!(safe_relative_path("/etc/passwd").is_err());
        assert!(safe_relative_path("C:/x").is_err());
        assert!(safe_relative_path("a\0b").is_err());
        assert_eq!(
            safe_relative_path("./binaries/linux64/M.so").unwrap(),
            PathBuf::from("binaries/linux64/M.so")
        );
    }

    #[test]
    fn file_uri_percent_encodes_like_rfc_3986() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/résumé")),
            "file:///tmp/a%20b/r%C3%A9sum%C3%A9"
        );
        assert_eq!(file_uri(Path::new("/x/100%/y#z")), "file:///x/100%25/y%23z");
    }
}
