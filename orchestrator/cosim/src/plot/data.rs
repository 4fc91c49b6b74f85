//! The data the plots read: `trajectory.csv` of `fopid simulate` and `convergence.csv` of
//! `fopid tune`, parsed by column name (so a CSV with extra or reordered columns still works).
use serde::Deserialize;

use super::PlotError;

/// The columns of a `trajectory.csv` the plots use (one entry per recorded step).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// t_n, s.
    pub time: Vec<f64>,
    /// Robot position x, m (eq. 5).
    pub x: Vec<f64>,
    /// Robot position y, m (eq. 5).
    pub y: Vec<f64>,
    /// Reference position x_ref, m (the ideal robot, or the current waypoint).
    pub x_ref: Vec<f64>,
    /// Reference position y_ref, m.
    pub y_ref: Vec<f64>,
    /// Velocity error e_v = v_d − v, m/s (eq. 18).
    pub e_v: Vec<f64>,
    /// Azimuth error e_θ = θ_d − θ, rad (eq. 19).
    pub e_theta: Vec<f64>,
    /// Right wheel input u_r = u_v + u_φ (eq. 16), N·m.
    pub u_r: Vec<f64>,
    /// Left wheel input u_l = u_v − u_φ (eq. 17), N·m.
    pub u_l: Vec<f64>,
    /// 1 while the avoidance layer turned away (empty without range sensors).
    pub avoiding: Vec<f64>,
    /// Range readings per ray, m: `ranges[i][n]` is ray i at row n (empty without sensors).
    pub ranges: Vec<Vec<f64>>,
}

/// The column names [`Trajectory::from_csv`] needs, in the order of [`TrajectoryRow`].
const TRAJECTORY_COLUMNS: [&str; 9] = [
    "time", "x", "y", "x_ref", "y_ref", "e_v", "e_theta", "u_r", "u_l",
];

/// The fixed columns of one `trajectory.csv` row the plots use (an empty field is `None`).
#[derive(Debug, Deserialize)]
struct TrajectoryRow {
    time: Option<f64>,
    x: Option<f64>,
    y: Option<f64>,
    x_ref: Option<f64>,
    y_ref: Option<f64>,
    e_v: Option<f64>,
    e_theta: Option<f64>,
    u_r: Option<f64>,
    u_l: Option<f64>,
}

/// A number field: empty is a missing value (NaN); `inf` and `NaN` are accepted.
fn parse_number(field: &str) -> Result<f64, String> {
    let f = field.trim();
    if f.is_empty() {
        return Ok(f64::NAN);
    }
    f.parse::<f64>()
        .map_err(|_| format!("{f:?} is not a number"))
}

/// A missing value (an empty field) is NaN.
fn value(field: Option<f64>) -> f64 {
    field.unwrap_or(f64::NAN)
}

pub(super) fn data_error(origin: &str, message: String) -> PlotError {
    PlotError::Data {
        origin: origin.to_owned(),
        message,
    }
}

/// Where a record starts, shown as its line number (computed only for an error message).
#[derive(Debug, Clone, Copy)]
struct Line<'a> {
    text: &'a str,
    byte: usize,
}

impl std::fmt::Display for Line<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let before = self.text.get(..self.byte).unwrap_or(self.text);
        // The reader's offset is where it started looking: before any empty lines it skipped.
        let skipped = self.text.get(self.byte..).map_or(0, |rest| {
            let blank = rest.len() - rest.trim_start_matches(['\r', '\n']).len();
            rest[..blank].matches('\n').count()
        });
        write!(f, "{}", before.matches('\n').count() + skipped + 1)
    }
}

/// A CSV file with a header, parsed by column name: fields and header names trimmed, blank
/// lines skipped, every row as long as the header.
struct Table<'a> {
    text: &'a str,
    origin: &'a str,
    headers: csv::StringRecord,
    records: csv::StringRecordsIntoIter<&'a [u8]>,
}

impl<'a> Table<'a> {
    fn new(text: &'a str, origin: &'a str) -> Result<Self, PlotError> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .flexible(true)
            .from_reader(text.as_bytes());
        let headers = reader
            .headers()
            .map_err(|e| data_error(origin, format!("header: {e}")))?
            .clone();
        if headers.is_empty() {
            return Err(data_error(origin, "empty file (no header)".into()));
        }
        Ok(Table {
            text,
            origin,
            headers,
            records: reader.into_records(),
        })
    }

    /// The index of the column `name`.
    fn column(&self, name: &str) -> Result<usize, PlotError> {
        self.headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| data_error(self.origin, format!("no column {name:?} in the header")))
    }

    /// The line (1-based) `record` starts on. Counted from its byte offset: the csv reader's own
    /// line count leaves out the empty lines it skips.
    fn line(text: &'a str, record: &csv::StringRecord) -> Line<'a> {
        Line {
            text,
            byte: record.position().map_or(0, |p| p.byte() as usize),
        }
    }

    /// The next data row and where it starts, or `None` at the end.
    fn next_row(&mut self) -> Result<Option<(csv::StringRecord, Line<'a>)>, PlotError> {
        for record in self.records.by_ref() {
            let record = record.map_err(|e| data_error(self.origin, e.to_string()))?;
            let line = Self::line(self.text, &record);
            if record.len() == 1 && record[0].is_empty() {
                continue; // a line of blanks
            }
            if record.len() != self.headers.len() {
                return Err(data_error(
                    self.origin,
                    format!(
                        "line {line}: {} fields, the header has {}",
                        record.len(),
                        self.headers.len()
                    ),
                ));
            }
            return Ok(Some((record, line)));
        }
        Ok(None)
    }

    /// The number in column `index` of `record` (at `line`).
    fn number(
        &self,
        record: &csv::StringRecord,
        line: Line,
        index: usize,
    ) -> Result<f64, PlotError> {
        parse_number(&record[index]).map_err(|what| {
            data_error(
                self.origin,
                format!("line {line}, column {:?}: {what}", &self.headers[index]),
            )
        })
    }

    /// `record` (at `line`) as a serde row, its fields matched to the header by name.
    fn deserialize<T: serde::de::DeserializeOwned>(
        &self,
        record: &csv::StringRecord,
        line: Line,
    ) -> Result<T, PlotError> {
        record.deserialize(Some(&self.headers)).map_err(|e| {
            let column = match e.kind() {
                csv::ErrorKind::Deserialize { err, .. } => err.field().map(|i| i as usize),
                _ => None,
            };
            let message = match column.and_then(|i| Some((self.headers.get(i)?, record.get(i)?))) {
                Some((name, text)) => {
                    format!("line {line}, column {name:?}: {text:?} is not a number")
                }
                None => format!("line {line}: {e}"),
            };
            data_error(self.origin, message)
        })
    }
}

impl Trajectory {
    /// Parses a `trajectory.csv` (header `time,x,y,…,e_v,e_theta[,avoiding,range_0,…]`);
    /// `origin` names the file in errors.
    pub fn from_csv(text: &str, origin: &str) -> Result<Self, PlotError> {
        let mut table = Table::new(text, origin)?;
        for name in TRAJECTORY_COLUMNS {
            table.column(name)?;
        }
        let avoiding = table.column("avoiding").ok();
        let mut rays: Vec<(usize, usize)> = table
            .headers
            .iter()
            .enumerate()
            .filter_map(|(i, h)| {
                h.strip_prefix("range_")
                    .and_then(|k| k.parse::<usize>().ok())
                    .map(|k| (k, i))
            })
            .collect();
        rays.sort_unstable();
        if rays.iter().enumerate().any(|(j, (k, _))| j != *k) {
            return Err(data_error(
                origin,
                "the range_i columns are not numbered 0, 1, 2, …".into(),
            ));
        }
        let mut t = Trajectory {
            ranges: vec![Vec::new(); rays.len()],
            ..Trajectory::default()
        };
        while let Some((record, line)) = table.next_row()? {
            let row: TrajectoryRow = table.deserialize(&record, line)?;
            t.time.push(value(row.time));
            t.x.push(value(row.x));
            t.y.push(value(row.y));
            t.x_ref.push(value(row.x_ref));
            t.y_ref.push(value(row.y_ref));
            t.e_v.push(value(row.e_v));
            t.e_theta.push(value(row.e_theta));
            t.u_r.push(value(row.u_r));
            t.u_l.push(value(row.u_l));
            if let Some(a) = avoiding {
                t.avoiding.push(table.number(&record, line, a)?);
            }
            for (j, (_, col)) in rays.iter().enumerate() {
                t.ranges[j].push(table.number(&record, line, *col)?);
            }
        }
        if t.time.is_empty() {
            return Err(data_error(origin, "no data rows".into()));
        }
        Ok(t)
    }

    /// The trajectory from named columns (those of [`crate::trajectory::arrow_columns`] for
    /// a `trajectory.arrow`): the same columns as [`Trajectory::from_csv`] needs, matched by
    /// name; `origin` names the file in errors.
    pub fn from_columns(columns: Vec<(String, Vec<f64>)>, origin: &str) -> Result<Self, PlotError> {
        let mut named: std::collections::HashMap<String, Vec<f64>> = columns.into_iter().collect();
        let mut take = |name: &str| {
            named
                .remove(name)
                .ok_or_else(|| data_error(origin, format!("no column {name:?} in the header")))
        };
        let [time, x, y, x_ref, y_ref, e_v, e_theta, u_r, u_l] = TRAJECTORY_COLUMNS.map(&mut take);
        let mut t = Trajectory {
            time: time?,
            x: x?,
            y: y?,
            x_ref: x_ref?,
            y_ref: y_ref?,
            e_v: e_v?,
            e_theta: e_theta?,
            u_r: u_r?,
            u_l: u_l?,
            avoiding: take("avoiding").unwrap_or_default(),
            ranges: Vec::new(),
        };
        while let Ok(r) = take(&format!("range_{}", t.ranges.len())) {
            t.ranges.push(r);
        }
        if named.keys().any(|k| k.starts_with("range_")) {
            return Err(data_error(
                origin,
                "the range_i columns are not numbered 0, 1, 2, …".into(),
            ));
        }
        if t.time.is_empty() {
            return Err(data_error(origin, "no data rows".into()));
        }
        Ok(t)
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }
}

/// One row of `convergence.csv`: the swarm after an iteration (paper eq. 24–25).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConvergenceRow {
    /// Iteration number (1-based).
    pub iteration: f64,
    /// Global best cost (ISE, eq. 27–28) so far; +∞ while nothing succeeded.
    pub best: f64,
    /// Mean cost of the iteration's completed evaluations; NaN when none completed.
    pub mean: f64,
}

/// The columns of a `convergence.csv` row the plots use (an empty field is `None`).
#[derive(Debug, Deserialize)]
struct ConvergenceRecord {
    iteration: Option<f64>,
    best: Option<f64>,
    mean: Option<f64>,
}

/// A CSV file of numbers (`trajectory.csv`, `convergence.csv`, `signals.csv`) as its header
/// and its rows: each value parses back to the bits it was written from, `inf` is +∞ and an
/// empty field NaN. `origin` names the file in errors.
pub fn numeric_rows(text: &str, origin: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), PlotError> {
    let mut table = Table::new(text, origin)?;
    let header = table.headers.iter().map(str::to_owned).collect();
    let mut rows = Vec::new();
    while let Some((record, line)) = table.next_row()? {
        let row = (0..record.len())
            .map(|i| table.number(&record, line, i))
            .collect::<Result<_, _>>()?;
        rows.push(row);
    }
    Ok((header, rows))
}

/// Every column of a CSV file of numbers ([`numeric_rows`]), in header order, as
/// `(name, values)`.
pub fn numeric_columns(text: &str, origin: &str) -> Result<Vec<(String, Vec<f64>)>, PlotError> {
    let (header, rows) = numeric_rows(text, origin)?;
    Ok(header
        .into_iter()
        .enumerate()
        .map(|(i, name)| (name, rows.iter().map(|row| row[i]).collect()))
        .collect())
}

/// Parses a `convergence.csv` (`iteration,best,mean,…`); `origin` names the file in errors.
pub fn convergence_from_csv(text: &str, origin: &str) -> Result<Vec<ConvergenceRow>, PlotError> {
    let mut table = Table::new(text, origin)?;
    for name in ["iteration", "best", "mean"] {
        table.column(name)?;
    }
    let mut rows = Vec::new();
    while let Some((record, line)) = table.next_row()? {
        let r: ConvergenceRecord = table.deserialize(&record, line)?;
        rows.push(ConvergenceRow {
            iteration: value(r.iteration),
            best: value(r.best),
            mean: value(r.mean),
        });
    }
    if rows.is_empty() {
        return Err(data_error(origin, "no data rows".into()));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trajectory_columns_by_name_with_ranges() {
        let csv = "time,x,y,theta,v,omega,v_ref,theta_ref,x_ref,y_ref,u_v,u_phi,u_r,u_l,e_v,e_theta,avoiding,range_0,range_1\n\
                   0,1,2,0,0,0,0,0,3,4,0,0,5,6,7,8,1,9,10\n\
                   0.5,1.5,2.5,0,0,0,0,0,3,4,0,0,5,6,7,8,0,4,4\n";
        let t = Trajectory::from_csv(csv, "t.csv").unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.x_ref, [3.0, 3.0]);
        assert_eq!(t.u_l, [6.0, 6.0]);
        assert_eq!(t.e_theta, [8.0, 8.0]);
        assert_eq!(t.avoiding, [1.0, 0.0]);
        assert_eq!(t.ranges, vec![vec![9.0, 4.0], vec![10.0, 4.0]]);
    }

    #[test]
    fn numeric_columns_keep_every_column_and_the_bits() {
        // 0.1 + 0.2 is 0.30000000000000004 in f64: its shortest text must read back to it.
        let third = 0.1_f64 + 0.2;
        let csv = format!("iteration,best,mean\n1,inf,\n2,{third},0.5\n");
        let c = numeric_columns(&csv, "c.csv").unwrap();
        assert_eq!(c[0], ("iteration".to_string(), vec![1.0, 2.0]));
        assert_eq!(c[1].1, [f64::INFINITY, third]);
        assert!(c[2].1[0].is_nan() && c[2].1[1] == 0.5);
        let e = numeric_columns("a,b\n1,x\n", "n.csv").unwrap_err();
        assert!(
            e.to_string().contains("n.csv") && e.to_string().contains("\"x\""),
            "{e}"
        );
    }

    #[test]
    fn bad_csv_names_the_problem() {
        let e = Trajectory::from_csv("time,x\n0,1\n", "a.csv").unwrap_err();
        assert!(e.to_string().contains("\"y\""), "{e}");
        let e = convergence_from_csv("iteration,best,mean\n1,x,2\n", "c.csv").unwrap_err();
        assert!(
            e.to_string().contains("line 2") && e.to_string().contains("best"),
            "{e}"
        );
        let header = "time,x,y,x_ref,y_ref,e_v,e_theta,u_r,u_l,avoiding,range_0";
        for (csv, expected) in [
            (String::new(), "empty file"),
            (
                format!("{header}\n0,0,0,0,0,0,0,0,0,0,1\n\n0,0\n"),
                "line 4: 2 fields, the header has 11",
            ),
            (
                format!("{header}\n0,0,0,0,0,0,0,0,0,0,far\n"),
                "line 2, column \"range_0\": \"far\" is not a number",
            ),
            (
                format!("{header}\n0,0,0,0,0,0,0,0,?,0,1\n"),
                "line 2, column \"u_l\": \"?\" is not a number",
            ),
        ] {
            let e = Trajectory::from_csv(&csv, "t.csv").unwrap_err();
            assert!(e.to_string().contains(expected), "{e}");
        }
        let rows = convergence_from_csv("iteration,best,mean,pruned\n1,inf,,0\n", "c").unwrap();
        assert!(rows[0].best.is_infinite() && rows[0].mean.is_nan());
    }
}
