//! `trajectory.csv`, written by `fopid simulate` and read by `fopid plot`: one row per recorded
//! step of the closed loop (paper eq. 5, 14, 16–19).
//!
//! Columns: [`CSV_HEADER`], and for a plant with range sensors `avoiding,range_0,…,range_{N−1}`
//! (1 when the avoidance layer turned away; the readings in m, ray i at the angle of
//! `rapier_world::SensorParams::ray_angles`). Numbers are written with Rust's `Display` for
//! `f64`: the shortest text that reads back to the same bits (`0.00001`, not `1e-5`).
use std::fmt::Write as _;
use std::io;

use crate::master::StepRecord;
use crate::plant::Plant;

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

    /// Write the row of one recorded step; the range columns come from `plant`'s sensors.
    pub fn write(&mut self, r: &StepRecord, plant: &dyn Plant) -> io::Result<()> {
        let (p, q) = (&r.plant, &r.reference);
        self.record.clear();
        for v in [
            r.time, p.x, p.y, p.theta, p.v, p.omega, q.v_d, q.theta_d, q.x_ref, q.y_ref, r.u_v,
            r.u_phi, r.u_r, r.u_l, r.e_v, r.e_theta,
        ] {
            self.push(v);
        }
        if let Some(s) = plant.sensing() {
            self.push(u8::from(r.avoiding));
            for d in s.ranges {
                self.push(d);
            }
        }
        Ok(self.csv.write_byte_record(&self.record)?)
    }

    /// Flush the CSV writer and hand back the output.
    pub fn into_inner(self) -> io::Result<W> {
        self.csv.into_inner().map_err(|e| e.into_error())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{InitialState, PaperRobot, RobotParameters};

    /// Every number is written with `Display` (shortest round trip, no exponent), unquoted.
    #[test]
    fn rows_are_display_formatted_numbers() {
        let plant = PaperRobot::new(RobotParameters::default(), InitialState::default()).unwrap();
        let mut r = StepRecord {
            time: 0.00001,
            u_v: f64::NAN,
            u_phi: f64::NEG_INFINITY,
            e_v: -0.0,
            e_theta: 1e21,
            ..StepRecord::default()
        };
        r.plant.x = 0.1 + 0.2;
        let mut w = TrajectoryWriter::new(Vec::new(), 0).unwrap();
        w.write(&r, &plant).unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(
            text,
            format!(
                "{CSV_HEADER}\n0.00001,0.30000000000000004,0,0,0,0,0,0,0,0,NaN,-inf,0,0,-0,\
                 1000000000000000000000\n"
            )
        );
    }
}
