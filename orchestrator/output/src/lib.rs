//! Writing result files: every output of `fopid` (trajectories, summaries, gains, checkpoints,
//! convergence histories, plots, reports) is written through [`AtomicFile`], so that
//!
//! - a reader never sees a half-written file: the bytes go to a temporary file in the target's
//!   directory, which is fsynced and then renamed over the target, and the directory is fsynced
//!   so the rename survives a crash (a killed run leaves the old file or the new one, never a
//!   mix);
//! - the file gets the mode any program's `creat(path, 0666)` gets under the caller's umask
//!   (0644 under the usual 022), not the 0600 of a bare temporary file: results are for sharing.
//!
//! Numbers in the CSV files (trajectories, SSP signals) are written by [`csv_number`].
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The mode requested for every output file; the process umask then clears bits as for any
/// newly created file.
#[cfg(unix)]
const OUTPUT_MODE: u32 = 0o666;

/// An output file being written: bytes go to a temporary sibling of `path`, which
/// [`AtomicFile::commit`] moves into place. Dropped without `commit`, it leaves nothing behind.
pub struct AtomicFile {
    path: PathBuf,
    dir: PathBuf,
    tmp: BufWriter<tempfile::NamedTempFile>,
}

impl AtomicFile {
    /// Start writing `path` (its directory must exist).
    pub fn create(path: &Path) -> io::Result<Self> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
            _ => PathBuf::from("."),
        };
        // tempfile's default name, `.tmpXXXXXX`: hidden, and recognisable as a leftover of a
        // killed run.
        let mut builder = tempfile::Builder::new();
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(OUTPUT_MODE));
        }
        let tmp = builder.tempfile_in(&dir)?;
        Ok(Self {
            path: path.to_owned(),
            dir,
            tmp: BufWriter::with_capacity(1 << 16, tmp),
        })
    }

    /// The file this writes.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flush, fsync, rename over the target and fsync the directory.
    pub fn commit(self) -> io::Result<()> {
        let tmp = self.tmp.into_inner().map_err(|e| e.into_error())?;
        tmp.as_file().sync_all()?;
        tmp.persist(&self.path).map_err(|e| e.error)?;
        File::open(&self.dir)?.sync_all()
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.tmp.write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.tmp.write_all(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.tmp.flush()
    }
}

/// Write `contents` to `path` atomically (see the module docs).
pub fn write_atomic(path: &Path, contents: impl AsRef<[u8]>) -> io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(contents.as_ref())?;
    f.commit()
}

/// An output file or directory cannot be written: the error every result writer
/// (simulation, tuning, reproduction) reports, with the path it was writing.
#[derive(Debug, thiserror::Error)]
#[error("writing {}: {source}", path.display())]
pub struct WriteError {
    /// The file or directory.
    pub path: PathBuf,
    /// The OS error.
    #[source]
    pub source: io::Error,
}

impl WriteError {
    /// A `map_err` adapter: the OS error, while writing `path`.
    pub fn at(path: &Path) -> impl FnOnce(io::Error) -> Self + '_ {
        move |source| Self {
            path: path.to_owned(),
            source,
        }
    }
}

/// Append `v` to `out` in the shortest digits that read back to the same f64 (Rust's `{}` and
/// `{:e}` both print those), positional between 10⁻⁵ and 10¹⁶ and in exponent form outside:
/// a decaying error of 3.5·10⁻¹⁹ is `3.5e-19`, not 18 zeros and the digits (positional,
/// 10⁻³⁰⁰ alone would take 300 characters, and a converged run's rows grew to kilobytes).
pub fn csv_number(out: &mut String, v: f64) {
    let a = v.abs();
    if a != 0.0 && a.is_finite() && !(1e-5..1e16).contains(&a) {
        out.push_str(&format!("{v:e}"));
    } else {
        out.push_str(&v.to_string());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_the_file_whole_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_atomic(&path, b"old").unwrap();
        write_atomic(&path, b"new contents").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new contents");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["a.txt"]);
    }

    #[test]
    fn dropped_without_commit_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("b.txt");
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"partial").unwrap();
        drop(f);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    /// The independent truth for "the usual mode" is what `File::create` (open with 0666,
    /// then the umask) gives in the same directory.
    #[cfg(unix)]
    #[test]
    fn mode_is_what_file_create_gets_under_the_umask() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("plain");
        File::create(&plain).unwrap();
        let ours = dir.path().join("ours");
        write_atomic(&ours, b"x").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(
            mode(&ours),
            mode(&plain),
            "a temporary file's mode leaked out"
        );
    }
}
