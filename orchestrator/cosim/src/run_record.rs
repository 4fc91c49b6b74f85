//! A results directory of `fopid simulate --out DIR` read back: the trajectory's columns (CSV,
//! else Arrow) and the navigator's `navigation.json`, for the exporters that turn a run into
//! another format ([`crate::mcap_export`], [`crate::replay`]).
use std::path::{Path, PathBuf};

use crate::simulation::NAVIGATION_FILE;
use crate::trajectory::TrajectoryFormat;
use fopid_navigation::NavigationRecord;

/// Why a results directory cannot be read; each names the directory or the file at fault.
#[derive(Debug, thiserror::Error)]
pub enum RunRecordError {
    /// The results directory does not exist.
    #[error("{}: no such directory", path.display())]
    NoDirectory {
        /// The directory.
        path: PathBuf,
    },
    /// Neither `trajectory.csv` nor `trajectory.arrow` is in the directory.
    #[error("{}: no such file (nor trajectory.arrow): `fopid simulate --out DIR` writes it", path.display())]
    NoTrajectory {
        /// The `trajectory.csv` looked for.
        path: PathBuf,
    },
    /// A file cannot be read.
    #[error("reading {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The trajectory is larger than a run is read back with
    /// ([`crate::trajectory::MAX_TRAJECTORY_BYTES`]).
    #[error(transparent)]
    TooLarge(#[from] crate::trajectory::TooLarge),
    /// A file's contents cannot be used.
    #[error("{}: {message}", path.display())]
    Data {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// What a results directory holds: the trajectory's columns and the navigator's plans and
/// map.
#[derive(Debug, Clone)]
pub struct RunRecord {
    /// The directory.
    pub dir: PathBuf,
    /// The trajectory file read (`trajectory.csv`, else `trajectory.arrow`).
    pub trajectory: PathBuf,
    /// Every trajectory column in file order, `(name, values)`.
    pub columns: Vec<(String, Vec<f64>)>,
    /// `navigation.json`, when the run was navigated.
    pub navigation: Option<NavigationRecord>,
}

/// `path`'s bytes, or the error naming it.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, RunRecordError> {
    std::fs::read(path).map_err(|source| RunRecordError::Read {
        path: path.into(),
        source,
    })
}

impl RunRecord {
    /// Read the trajectory (CSV, else Arrow; it must have `time`, `x`, `y`, `theta` and a
    /// row) and `navigation.json` (if present) of `dir`.
    pub fn read(dir: &Path) -> Result<Self, RunRecordError> {
        if !dir.is_dir() {
            return Err(RunRecordError::NoDirectory { path: dir.into() });
        }
        let csv = dir.join(TrajectoryFormat::Csv.file_name());
        let arrow = dir.join(TrajectoryFormat::Arrow.file_name());
        let data = |path: &Path, message: String| RunRecordError::Data {
            path: path.into(),
            message,
        };
        let (trajectory, columns) = if csv.is_file() {
            crate::trajectory::check_size(&csv)?;
            let text = String::from_utf8(read_file(&csv)?)
                .map_err(|_| data(&csv, "not UTF-8 text".into()))?;
            let origin = csv.display().to_string();
            let columns = crate::plot::numeric_columns(&text, &origin)
                .map_err(|e| data(&csv, strip_origin(&e.to_string(), &origin)))?;
            (csv, columns)
        } else if arrow.is_file() {
            crate::trajectory::check_size(&arrow)?;
            let columns = crate::trajectory::arrow_columns(&read_file(&arrow)?)
                .map_err(|message| data(&arrow, message))?;
            (arrow, columns)
        } else {
            return Err(RunRecordError::NoTrajectory { path: csv });
        };
        for needed in ["time", "x", "y", "theta"] {
            if !columns.iter().any(|(n, _)| n == needed) {
                return Err(data(&trajectory, format!("no column {needed:?}")));
            }
        }
        if columns[0].1.is_empty() {
            return Err(data(&trajectory, "no data rows".into()));
        }
        let nav_path = dir.join(NAVIGATION_FILE);
        let navigation = if nav_path.is_file() {
            let bytes = read_file(&nav_path)?;
            Some(
                serde_json::from_slice(&bytes)
                    .map_err(|e| data(&nav_path, format!("not a navigation record: {e}")))?,
            )
        } else {
            None
        };
        Ok(RunRecord {
            dir: dir.into(),
            trajectory,
            columns,
            navigation,
        })
    }

    /// The values of column `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// The range columns `range_0`, `range_1`, … in ray order (empty without range sensors).
    pub fn ranges(&self) -> Vec<&[f64]> {
        (0..)
            .map_while(|i| self.column(&format!("range_{i}")))
            .collect()
    }
}

/// A message of the plot's `PlotError::Data` without its `origin: ` prefix (the reader's own
/// error names the file).
fn strip_origin(message: &str, origin: &str) -> String {
    message
        .strip_prefix(origin)
        .and_then(|m| m.strip_prefix(": "))
        .unwrap_or(message)
        .to_string()
}
