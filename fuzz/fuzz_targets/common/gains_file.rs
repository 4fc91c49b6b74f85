//! The property of the `gains_file` fuzz target, shared with its regression replay
//! (`tests/tests/fuzz_regressions/`): the gains-file reader (`GainsFile::from_toml`), its
//! tables turned into controller parameters (`ControllerVariables::to_parameters`), and the
//! file laid over the scenarios `square` and the example `square_motor.toml` (with
//! `[robot.motor]`, where output limits are checked against the supply) and resolved.
//!
//! The first input byte selects: bit 0 the text, 0: the rest as is, 1: the rest appended to a
//! gains file of the paper's Table 2; bit 1 the scenario. Property: a `GainsError::Parse`
//! naming the origin, or gains whose tables are parameters of a controller that runs (50
//! samples with outputs inside the limits) or a `GainsError` naming the table; the resolved
//! scenario, or an error. Never a panic.
use fopid_fmu::core::Controller;
use fopid_robot::gains::{GainsError, GainsFile};
use fopid_robot::scenario::{Scenario, builtin};

/// A gains file of the paper's Table 2 (eq. 22's gains and orders of both loops).
pub const PAPER_GAINS: &str = "[velocity]\nKp = 5789.0\nKi = 150.0\nlambda = 0.87\nKd = 56.0\n\
    mu = 0.9\n\n[azimuth]\nKp = 322.3\nKi = 583.0\nlambda = 1.135\nKd = 0.0001\nmu = 0.8\n";

/// The example scenario with `[robot.motor]`.
pub const SQUARE_MOTOR: &str =
    include_str!("../../../orchestrator/scenarios/examples/square_motor.toml");

/// What became of one input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// Not a gains file.
    Refused,
    /// A gains file, some table not valid parameters.
    BadTable,
    /// Gains that make two controllers.
    Accepted,
}

/// Checks the property for one fuzz input (see the module docs); panics when it fails.
pub fn check(data: &[u8]) -> Outcome {
    let Some((&mode, rest)) = data.split_first() else {
        return Outcome::Refused;
    };
    let fuzz = String::from_utf8_lossy(rest);
    let text = if mode & 1 == 1 {
        format!("{PAPER_GAINS}{fuzz}")
    } else {
        fuzz.into_owned()
    };
    let gains = match GainsFile::from_toml(&text, "fuzz-gains.toml") {
        Err(e @ GainsError::Parse { .. }) => {
            assert!(e.to_string().contains("fuzz-gains.toml"), "{e}");
            return Outcome::Refused;
        }
        Err(e) => panic!("not a parse error: {e:?}"),
        Ok(g) => g,
    };
    let mut outcome = Outcome::Accepted;
    for (table, vars, wrap) in [
        ("velocity", &gains.velocity, false),
        ("azimuth", &gains.azimuth, true),
    ] {
        match vars.to_parameters(table, wrap) {
            Err(e) => {
                assert!(e.to_string().contains(&format!("[{table}]")), "{e}");
                outcome = Outcome::BadTable;
            }
            Ok(p) => {
                let mut c = Controller::new(p).expect("validated parameters make a controller");
                let (lo, hi) = (c.params().u_min, c.params().u_max);
                for k in 0..50 {
                    let out = c.commit(1.0, 0.02 * f64::from(k));
                    assert!(
                        !(out.u < lo || out.u > hi),
                        "[{table}] u = {} outside [{lo}, {hi}]",
                        out.u
                    );
                }
            }
        }
    }
    let scenario = if mode & 2 == 0 {
        Scenario::from_toml(builtin("square").expect("built-in").toml, "square")
    } else {
        Scenario::from_toml(SQUARE_MOTOR, "square_motor.toml")
    }
    .expect("the scenario parses");
    if let Err(e) = scenario.with_gains(&gains).resolve("fuzz-gains.toml") {
        assert!(!e.to_string().is_empty());
    }
    outcome
}
