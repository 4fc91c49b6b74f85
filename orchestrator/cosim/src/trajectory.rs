//! `trajectory.csv` (or `trajectory.arrow`), written by `fopid simulate` and read by `fopid
//! plot`: one row per recorded step of the closed loop (paper eq. 5, 14, 16–19).
//!
//! Formats ([`TrajectoryFormat`]): CSV, or the Arrow IPC file format (Feather v2: one Float64
//! column per CSV column, `avoiding` Boolean, record batches of [`ARROW_BATCH_ROWS`] rows),
//! which pyarrow, polars, pandas (`read_feather`) and DuckDB read without parsing text. Both
//! hold the same values, bit for bit.
//!
//! Columns: [`CSV_HEADER`], and for a plant with range sensors `avoiding,range_0,…,range_{N−1}`
//! (1 when the avoidance layer turned away; the readings in m, ray i at the angle of
//! `rapier_world::SensorParams::ray_angles`). Numbers are written with Rust's `Display` for
//! `f64`: the shortest text that reads back to the same bits (`0.00001`, not `1e-5`).
use std::fmt::Write as _;
use std::io;

use crate::master::StepRecord;
use fopid_robot::plant::Plant;

/// The CSV header; one row per recorded step.
pub const CSV_HEADER: &str =
    "time,x,y,theta,v,omega,v_ref,theta_ref,x_ref,y_ref,u_v,u_phi,u_r,u_l,e_v,e_theta";

/// The CSV header for a plant with `rays` range sensors (0: [`CSV_HEADER`]).
pub fn csv_header(rays: usize) -> String {
    let mut h = CSV_HEADER.to_string();
    if rays > 0 {
        h.push_str(",avoiding");
        for i in 0..rays {
            h.push_str(&format!(",range_{i}"));
        }
    }
    h
}

/// The largest trajectory file read back (the replay page, MCAP export, `fopid plot`):
/// 512 MiB. Reading holds the file and its columns, about 2.7 times its size: a 10⁷-step run
/// recorded every 10 ms (10⁶ rows, 186 MB of CSV) peaked at 0.50 GB while its replay page was
/// written, so the limit keeps that near 1.4 GB.
pub const MAX_TRAJECTORY_BYTES: u64 = 512 << 20;

/// A trajectory file over [`MAX_TRAJECTORY_BYTES`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{}: {bytes} bytes, more than the limit of {MAX_TRAJECTORY_BYTES} bytes (512 MiB, about 2.9 \
     million CSV rows) a run is read back with; record fewer rows (fopid simulate \
     --output-interval)",
    path.display()
)]
pub struct TooLarge {
    /// The trajectory file.
    pub path: std::path::PathBuf,
    /// Its size, bytes.
    pub bytes: u64,
}

/// `Err` when the file at `path` is over [`MAX_TRAJECTORY_BYTES`] (checked before it is read;
/// a missing file passes, for the reader to report).
pub fn check_size(path: &std::path::Path) -> Result<(), TooLarge> {
    match std::fs::metadata(path) {
        Ok(meta) if meta.len() > MAX_TRAJECTORY_BYTES => Err(TooLarge {
            path: path.into(),
            bytes: meta.len(),
        }),
        _ => Ok(()),
    }
}

/// Writes a `trajectory.csv`: the header on creation, then one row per [`StepRecord`].
pub struct TrajectoryWriter<W: io::Write> {
    csv: csv::Writer<W>,
    record: csv::ByteRecord,
    field: String,
}

impl<W: io::Write> TrajectoryWriter<W> {
    /// Start a trajectory for a plant with `rays` range sensors: writes the header.
    pub fn new(out: W, rays: usize) -> io::Result<Self> {
        let mut csv = csv::Writer::from_writer(out);
        csv.write_record(csv_header(rays).split(','))?;
        Ok(TrajectoryWriter {
            csv,
            record: csv::ByteRecord::new(),
            field: String::new(),
        })
    }

    fn push(&mut self, value: impl std::fmt::Display) {
        self.field.clear();
        write!(self.field, "{value}").expect("writing to a String cannot fail");
        self.record.push_field(self.field.as_bytes());
    }

    /// A number in its shortest round-trip digits ([`fopid_output::csv_number`]).
    fn push_number(&mut self, value: f64) {
        self.field.clear();
        fopid_output::csv_number(&mut self.field, value);
        self.record.push_field(self.field.as_bytes());
    }

    /// Write the row of one recorded step; the range columns come from `plant`'s sensors.
    pub fn write(&mut self, r: &StepRecord, plant: &dyn Plant) -> io::Result<()> {
        let (p, q) = (&r.plant, &r.reference);
        self.record.clear();
        for v in [
            r.time, p.x, p.y, p.theta, p.v, p.omega, q.v_d, q.theta_d, q.x_ref, q.y_ref, r.u_v,
            r.u_phi, r.u_r, r.u_l, r.e_v, r.e_theta,
        ] {
            self.push_number(v);
        }
        if let Some(s) = plant.sensing() {
            self.push(u8::from(r.avoiding));
            for d in s.ranges {
                self.push_number(*d);
            }
        }
        Ok(self.csv.write_byte_record(&self.record)?)
    }

    /// Flush the CSV writer and hand back the output.
    pub fn into_inner(self) -> io::Result<W> {
        self.csv.into_inner().map_err(|e| e.into_error())
    }
}

/// The file format of the recorded trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TrajectoryFormat {
    /// `trajectory.csv`: text, one row per recorded step.
    #[default]
    Csv,
    /// `trajectory.arrow`: the Arrow IPC file format (Feather v2), columnar binary.
    Arrow,
}

impl TrajectoryFormat {
    /// The file the trajectory is written to in the output directory.
    pub fn file_name(self) -> &'static str {
        match self {
            TrajectoryFormat::Csv => "trajectory.csv",
            TrajectoryFormat::Arrow => "trajectory.arrow",
        }
    }
}

/// Rows per Arrow record batch: 8192 rows of the 17 + 72 columns of a 72-ray run are 5.8 MB.
pub const ARROW_BATCH_ROWS: usize = 8192;

/// Writes a `trajectory.arrow`: the columns of [`csv_header`], buffered and written as one
/// record batch every [`ARROW_BATCH_ROWS`] rows; [`ArrowTrajectoryWriter::finish`] writes the
/// last batch and the file footer.
pub struct ArrowTrajectoryWriter<W: io::Write> {
    writer: arrow_ipc::writer::FileWriter<W>,
    schema: std::sync::Arc<arrow_schema::Schema>,
    /// The Float64 columns in header order, `avoiding` excluded.
    numbers: Vec<Vec<f64>>,
    avoiding: Option<Vec<bool>>,
    rows: usize,
}

fn arrow_error(e: arrow_schema::ArrowError) -> io::Error {
    io::Error::other(format!("Arrow IPC: {e}"))
}

impl<W: io::Write> ArrowTrajectoryWriter<W> {
    /// Start a trajectory for a plant with `rays` range sensors: writes the schema.
    pub fn new(out: W, rays: usize) -> io::Result<Self> {
        use arrow_schema::{DataType, Field, Schema};
        let header = csv_header(rays);
        let fields: Vec<Field> = header
            .split(',')
            .map(|name| {
                let kind = if name == "avoiding" {
                    DataType::Boolean
                } else {
                    DataType::Float64
                };
                Field::new(name, kind, false)
            })
            .collect();
        let numbers = fields.len() - usize::from(rays > 0);
        let schema = std::sync::Arc::new(Schema::new(fields));
        let writer = arrow_ipc::writer::FileWriter::try_new(out, &schema).map_err(arrow_error)?;
        Ok(ArrowTrajectoryWriter {
            writer,
            schema,
            numbers: vec![Vec::with_capacity(ARROW_BATCH_ROWS); numbers],
            avoiding: (rays > 0).then(|| Vec::with_capacity(ARROW_BATCH_ROWS)),
            rows: 0,
        })
    }

    /// Add the row of one recorded step; the range columns come from `plant`'s sensors.
    pub fn write(&mut self, r: &StepRecord, plant: &dyn Plant) -> io::Result<()> {
        let (p, q) = (&r.plant, &r.reference);
        let fixed = [
            r.time, p.x, p.y, p.theta, p.v, p.omega, q.v_d, q.theta_d, q.x_ref, q.y_ref, r.u_v,
            r.u_phi, r.u_r, r.u_l, r.e_v, r.e_theta,
        ];
        for (column, v) in self.numbers.iter_mut().zip(fixed) {
            column.push(v);
        }
        if let Some(avoiding) = &mut self.avoiding {
            let ranges = plant.sensing().map(|s| s.ranges).unwrap_or(&[]);
            if ranges.len() != self.numbers.len() - fixed.len() {
                return Err(io::Error::other(format!(
                    "the plant gave {} range readings for {} range columns",
                    ranges.len(),
                    self.numbers.len() - fixed.len()
                )));
            }
            avoiding.push(r.avoiding);
            for (column, &d) in self.numbers[fixed.len()..].iter_mut().zip(ranges) {
                column.push(d);
            }
        }
        self.rows += 1;
        if self.rows == ARROW_BATCH_ROWS {
            self.flush_batch()?;
        }
        Ok(())
    }

    fn flush_batch(&mut self) -> io::Result<()> {
        use arrow_array::{ArrayRef, BooleanArray, Float64Array, RecordBatch};
        if self.rows == 0 {
            return Ok(());
        }
        let mut columns: Vec<ArrayRef> = Vec::with_capacity(self.schema.fields().len());
        let fixed = CSV_HEADER.split(',').count();
        for (i, column) in self.numbers.iter_mut().enumerate() {
            if i == fixed
                && let Some(avoiding) = &mut self.avoiding
            {
                columns.push(std::sync::Arc::new(BooleanArray::from(std::mem::take(
                    avoiding,
                ))));
            }
            columns.push(std::sync::Arc::new(Float64Array::from(std::mem::take(
                column,
            ))));
        }
        let batch = RecordBatch::try_new(self.schema.clone(), columns).map_err(arrow_error)?;
        self.writer.write(&batch).map_err(arrow_error)?;
        self.rows = 0;
        Ok(())
    }

    /// Write the last batch and the footer, and hand back the output.
    pub fn finish(mut self) -> io::Result<W> {
        self.flush_batch()?;
        self.writer.finish().map_err(arrow_error)?;
        self.writer.into_inner().map_err(arrow_error)
    }
}

/// A trajectory writer of either format.
pub enum TrajectorySink<W: io::Write> {
    /// `trajectory.csv`.
    Csv(TrajectoryWriter<W>),
    /// `trajectory.arrow`.
    Arrow(ArrowTrajectoryWriter<W>),
}

impl<W: io::Write> TrajectorySink<W> {
    /// Start a trajectory of `format` for a plant with `rays` range sensors.
    pub fn new(format: TrajectoryFormat, out: W, rays: usize) -> io::Result<Self> {
        Ok(match format {
            TrajectoryFormat::Csv => TrajectorySink::Csv(TrajectoryWriter::new(out, rays)?),
            TrajectoryFormat::Arrow => {
                TrajectorySink::Arrow(ArrowTrajectoryWriter::new(out, rays)?)
            }
        })
    }

    /// Write (or buffer) the row of one recorded step.
    pub fn write(&mut self, r: &StepRecord, plant: &dyn Plant) -> io::Result<()> {
        match self {
            TrajectorySink::Csv(w) => w.write(r, plant),
            TrajectorySink::Arrow(w) => w.write(r, plant),
        }
    }

    /// Finish the file and hand back the output.
    pub fn into_inner(self) -> io::Result<W> {
        match self {
            TrajectorySink::Csv(w) => w.into_inner(),
            TrajectorySink::Arrow(w) => w.finish(),
        }
    }
}

/// Every column of a `trajectory.arrow` (any Arrow IPC file of Float64 and Boolean columns),
/// in schema order, as `(name, values)` (Boolean as 0/1; a null is NaN).
pub fn arrow_columns(bytes: &[u8]) -> Result<Vec<(String, Vec<f64>)>, String> {
    use arrow_array::{Array, BooleanArray, Float64Array};
    let bad = |e: arrow_schema::ArrowError| format!("not an Arrow IPC file: {e}");
    let reader =
        arrow_ipc::reader::FileReader::try_new(io::Cursor::new(bytes), None).map_err(bad)?;
    let schema = reader.schema();
    let mut columns: Vec<(String, Vec<f64>)> = schema
        .fields()
        .iter()
        .map(|f| (f.name().clone(), Vec::new()))
        .collect();
    for batch in reader {
        let batch = batch.map_err(bad)?;
        for (i, (name, values)) in columns.iter_mut().enumerate() {
            let column = batch.column(i);
            if let Some(a) = column.as_any().downcast_ref::<Float64Array>() {
                values
                    .extend((0..a.len()).map(|k| if a.is_null(k) { f64::NAN } else { a.value(k) }));
            } else if let Some(a) = column.as_any().downcast_ref::<BooleanArray>() {
                values.extend((0..a.len()).map(|k| {
                    if a.is_null(k) {
                        f64::NAN
                    } else {
                        f64::from(u8::from(a.value(k)))
                    }
                }));
            } else {
                return Err(format!(
                    "column {name:?} is {}, not Float64 or Boolean",
                    column.data_type()
                ));
            }
        }
    }
    Ok(columns)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fopid_robot::plant::{InitialState, PaperRobot, RobotParameters};

    /// Every number is written in its shortest round-trip digits, unquoted: positional from
    /// 10⁻⁵ to 10¹⁶ (`Display`), in exponent form outside (`LowerExp`), so that a tiny value
    /// takes a few characters rather than one per decimal place; each reads back to its bits.
    #[test]
    fn rows_are_shortest_round_trip_numbers() {
        let plant = PaperRobot::new(RobotParameters::default(), InitialState::default()).unwrap();
        let mut r = StepRecord {
            time: 0.00001,
            u_v: f64::NAN,
            u_phi: f64::NEG_INFINITY,
            u_r: 3.5e-19,
            u_l: -1e-300,
            e_v: -0.0,
            e_theta: 1e21,
            ..StepRecord::default()
        };
        r.plant.x = 0.1 + 0.2;
        r.plant.y = 9_007_199_254_740_992.0; // 2⁵³ < 10¹⁶: still positional
        let mut w = TrajectoryWriter::new(Vec::new(), 0).unwrap();
        w.write(&r, &plant).unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(
            text,
            format!(
                "{CSV_HEADER}\n0.00001,0.30000000000000004,9007199254740992,0,0,0,0,0,0,0,NaN,\
                 -inf,3.5e-19,-1e-300,-0,1e21\n"
            )
        );
        let row = text.lines().nth(1).unwrap();
        let want = [
            0.00001,
            0.1 + 0.2,
            9_007_199_254_740_992.0,
            3.5e-19,
            -1e-300,
            1e21,
        ];
        for w in want {
            let mut s = String::new();
            fopid_output::csv_number(&mut s, w);
            assert!(row.split(',').any(|f| f == s), "{s} in {row}");
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), w.to_bits(), "{s}");
        }
    }

    /// An Arrow file read back gives every value's bits (−0, NaN, ±∞, the shortest-text
    /// cases), across a batch boundary; a plant with sensors adds `avoiding` (Boolean) and the
    /// range columns.
    #[test]
    fn arrow_rows_read_back_to_the_same_bits() {
        use fopid_robot::plant::RapierRobot;
        let plant = RapierRobot::new(&rapier_world::WorldDescription::default()).unwrap();
        let rays = plant.sensing().unwrap().ranges.len();
        let mut w = ArrowTrajectoryWriter::new(Vec::new(), rays).unwrap();
        let special = [
            0.1 + 0.2,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-300,
        ];
        let rows = ARROW_BATCH_ROWS + 3;
        for n in 0..rows {
            let r = StepRecord {
                time: n as f64 * 1e-3,
                e_v: special[n % special.len()],
                avoiding: n % 2 == 1,
                ..StepRecord::default()
            };
            w.write(&r, &plant).unwrap();
        }
        let bytes = w.finish().unwrap();
        let columns = arrow_columns(&bytes).unwrap();
        let names: Vec<&str> = columns.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names.join(","), csv_header(rays));
        let get = |name: &str| &columns.iter().find(|(n, _)| n == name).unwrap().1;
        assert_eq!(get("time").len(), rows);
        for n in 0..rows {
            assert_eq!(get("time")[n].to_bits(), (n as f64 * 1e-3).to_bits());
            let want = special[n % special.len()];
            assert!(
                get("e_v")[n].to_bits() == want.to_bits()
                    || (want.is_nan() && get("e_v")[n].is_nan()),
                "row {n}"
            );
            assert_eq!(get("avoiding")[n], (n % 2) as f64);
            assert_eq!(get("range_0")[n], plant.sensing().unwrap().ranges[0]);
        }
        let e = arrow_columns(b"time,x\n0,1\n").unwrap_err();
        assert!(e.contains("not an Arrow IPC file"), "{e}");
    }
}
