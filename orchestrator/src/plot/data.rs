//! The data the plots read: `trajectory.csv` of `fopid simulate` and `convergence.csv` of
//! `fopid tune`, parsed by column name (so a CSV with extra or reordered columns still works).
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

fn column(header: &[&str], name: &str, origin: &str) -> Result<usize, PlotError> {
    header
        .iter()
        .position(|h| h.trim() == name)
        .ok_or_else(|| PlotError::Data {
            origin: origin.to_owned(),
            message: format!("no column {name:?} in the header"),
        })
}

fn parse_number(field: &str, origin: &str, line: usize, name: &str) -> Result<f64, PlotError> {
    let f = field.trim();
    if f.is_empty() {
        return Ok(f64::NAN);
    }
    f.parse::<f64>().map_err(|_| PlotError::Data {
        origin: origin.to_owned(),
        message: format!("line {line}, column {name:?}: {f:?} is not a number"),
    })
}

impl Trajectory {
    /// Parses a `trajectory.csv` (header `time,x,y,…,e_v,e_theta[,avoiding,range_0,…]`);
    /// `origin` names the file in errors.
    pub fn from_csv(text: &str, origin: &str) -> Result<Self, PlotError> {
        let mut lines = text.lines().enumerate();
        let (_, header) = lines.next().ok_or_else(|| PlotError::Data {
            origin: origin.to_owned(),
            message: "empty file (no header)".into(),
        })?;
        let header: Vec<&str> = header.split(',').collect();
        let names = [
            "time", "x", "y", "x_ref", "y_ref", "e_v", "e_theta", "u_r", "u_l",
        ];
        let mut index = Vec::with_capacity(names.len());
        for n in names {
            index.push(column(&header, n, origin)?);
        }
        let avoiding = header.iter().position(|h| h.trim() == "avoiding");
        let mut rays: Vec<(usize, usize)> = header
            .iter()
            .enumerate()
            .filter_map(|(i, h)| {
                h.trim()
                    .strip_prefix("range_")
                    .and_then(|k| k.parse::<usize>().ok())
                    .map(|k| (k, i))
            })
            .collect();
        rays.sort_unstable();
        if rays.iter().enumerate().any(|(j, (k, _))| j != *k) {
            return Err(PlotError::Data {
                origin: origin.to_owned(),
                message: "the range_i columns are not numbered 0, 1, 2, …".into(),
            });
        }
        let mut t = Trajectory {
            ranges: vec![Vec::new(); rays.len()],
            ..Trajectory::default()
        };
        for (no, line) in lines {
            if line.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != header.len() {
                return Err(PlotError::Data {
                    origin: origin.to_owned(),
                    message: format!(
                        "line {}: {} fields, the header has {}",
                        no + 1,
                        fields.len(),
                        header.len()
                    ),
                });
            }
            let get = |k: usize| parse_number(fields[index[k]], origin, no + 1, names[k]);
            t.time.push(get(0)?);
            t.x.push(get(1)?);
            t.y.push(get(2)?);
            t.x_ref.push(get(3)?);
            t.y_ref.push(get(4)?);
            t.e_v.push(get(5)?);
            t.e_theta.push(get(6)?);
            t.u_r.push(get(7)?);
            t.u_l.push(get(8)?);
            if let Some(a) = avoiding {
                t.avoiding
                    .push(parse_number(fields[a], origin, no + 1, "avoiding")?);
            }
            for (j, (_, col)) in rays.iter().enumerate() {
                t.ranges[j].push(parse_number(fields[*col], origin, no + 1, "range")?);
            }
        }
        if t.time.is_empty() {
            return Err(PlotError::Data {
                origin: origin.to_owned(),
                message: "no data rows".into(),
            });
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

/// Parses a `convergence.csv` (`iteration,best,mean,…`); `origin` names the file in errors.
pub fn convergence_from_csv(text: &str, origin: &str) -> Result<Vec<ConvergenceRow>, PlotError> {
    let mut lines = text.lines().enumerate();
    let (_, header) = lines.next().ok_or_else(|| PlotError::Data {
        origin: origin.to_owned(),
        message: "empty file (no header)".into(),
    })?;
    let header: Vec<&str> = header.split(',').collect();
    let (i, b, m) = (
        column(&header, "iteration", origin)?,
        column(&header, "best", origin)?,
        column(&header, "mean", origin)?,
    );
    let mut rows = Vec::new();
    for (no, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != header.len() {
            return Err(PlotError::Data {
                origin: origin.to_owned(),
                message: format!(
                    "line {}: {} fields, the header has {}",
                    no + 1,
                    f.len(),
                    header.len()
                ),
            });
        }
        rows.push(ConvergenceRow {
            iteration: parse_number(f[i], origin, no + 1, "iteration")?,
            best: parse_number(f[b], origin, no + 1, "best")?,
            mean: parse_number(f[m], origin, no + 1, "mean")?,
        });
    }
    if rows.is_empty() {
        return Err(PlotError::Data {
            origin: origin.to_owned(),
            message: "no data rows".into(),
        });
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
    fn bad_csv_names_the_problem() {
        let e = Trajectory::from_csv("time,x\n0,1\n", "a.csv").unwrap_err();
        assert!(e.to_string().contains("\"y\""), "{e}");
        let e = convergence_from_csv("iteration,best,mean\n1,x,2\n", "c.csv").unwrap_err();
        assert!(
            e.to_string().contains("line 2") && e.to_string().contains("best"),
            "{e}"
        );
        let rows = convergence_from_csv("iteration,best,mean,pruned\n1,inf,,0\n", "c").unwrap();
        assert!(rows[0].best.is_infinite() && rows[0].mean.is_nan());
    }
}
