//! How robust a gain set is: the loops' stability margins on the paper's linear plant as they
//! are sampled ([`sampled`]: the controller's discrete operators on the zero-order-hold plant,
//! the loop as it runs) and in continuous time ([`margins`]), and a Monte-Carlo test in the
//! rapier world with the robot's physical parameters varied ([`monte_carlo`]).
//! `fopid robustness` runs both.
pub mod frequency;
pub mod margins;
pub mod monte_carlo;
mod report_table;
pub mod sampled;

pub use frequency::{FREQUENCY_CSV, FrequencyPictures, frequency_files};
pub use margins::{LinearPlant, Loop, Margins, loop_margins};
pub use monte_carlo::{Draw, MonteCarlo, MonteCarloReport, Outcome, Spread};
pub use sampled::{
    SampledLoop, SampledMargins, frequency_grid, loop_sampled_margins, sampled_loop_response,
    sampled_margins,
};

use std::path::Path;

use serde::Serialize;

use report_table::significant;

use fopid_robot::scenario::ResolvedScenario;

/// The files of a robustness study in its output directory.
pub const REPORT_JSON: &str = "robustness.json";
/// The table of [`RobustnessReport::table`].
pub const REPORT_MD: &str = "robustness.md";
/// One row per Monte-Carlo draw.
pub const DRAWS_CSV: &str = "draws.csv";
/// The plot: the draws' ISE distribution against the nominal ISE.
pub const PLOT_SVG: &str = "robustness.svg";

/// Both parts of a robustness study of one gain set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustnessReport {
    /// The scenario's name.
    pub scenario: String,
    /// Margins of the velocity and azimuth loops as they are sampled (the loop as it runs,
    /// [`sampled`]), with the warnings about the continuous figures.
    pub sampled_margins: [SampledMargins; 2],
    /// Margins of the same loops in continuous time (no sampling), as FOMCON reports them
    /// ([`margins`]).
    pub continuous_margins: [Margins; 2],
    /// The Monte-Carlo test in the rapier world.
    pub monte_carlo: MonteCarloReport,
    /// Both loops' frequency responses, for the Bode and Nyquist pictures and
    /// [`FREQUENCY_CSV`] (not part of the JSON).
    #[serde(skip)]
    pub frequency: FrequencyPictures,
}

/// Why a study could not run or be written.
#[derive(Debug, thiserror::Error)]
pub enum RobustnessError {
    /// The Monte-Carlo settings or a draw failed.
    #[error(transparent)]
    MonteCarlo(#[from] monte_carlo::MonteCarloError),
    /// An output file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: String,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] fopid_cosim::plot::PlotError),
}

/// Margins and Monte-Carlo of `resolved` (its gains), with `draws` draws of ±`spread`.
pub fn study(
    resolved: &ResolvedScenario,
    draws: usize,
    spread: f64,
    seed: u64,
) -> Result<RobustnessReport, RobustnessError> {
    let robot = &resolved.scenario.robot;
    let continuous_margins = loop_margins(robot, &resolved.velocity, &resolved.azimuth);
    let mut sampled_margins = loop_sampled_margins(robot, &resolved.velocity, &resolved.azimuth);
    for (s, c) in sampled_margins.iter_mut().zip(&continuous_margins) {
        s.warn_about_continuous(c);
    }
    let monte_carlo = MonteCarlo {
        resolved: resolved.clone(),
        draws,
        spread,
        seed,
    }
    .run_all()?;
    Ok(RobustnessReport {
        scenario: resolved.scenario.name.clone(),
        sampled_margins,
        continuous_margins,
        monte_carlo,
        frequency: FrequencyPictures::new(
            &resolved.scenario.name,
            &resolved.scenario.robot,
            &resolved.velocity,
            &resolved.azimuth,
        ),
    })
}

impl RobustnessReport {
    /// The margins and spread as a Markdown table.
    pub fn table(&self) -> String {
        let mut t = report_table::margins_table(&self.sampled_margins, &self.continuous_margins);
        let mc = &self.monte_carlo;
        t += &format!(
            "\nMonte-Carlo, rapier world, {} draws of ±{:.0} % (seed {}): nominal ISE {:.6}, \
             {} failed ({} control, {} navigation)",
            mc.draws.len(),
            100.0 * mc.relative_spread,
            mc.seed,
            mc.nominal_ise,
            mc.failures,
            mc.control_failures,
            mc.navigation_failures
        );
        if let Some(s) = &mc.spread {
            t += &format!(
                "; ISE of the passing draws: min {:.6}, median {:.6}, p90 {:.6}, max {:.6} \
                 ({:.3}× nominal)",
                s.min, s.median, s.p90, s.max, s.max_over_nominal
            );
        }
        t + "\n"
    }

    /// Write [`REPORT_JSON`], [`REPORT_MD`], [`DRAWS_CSV`], [`PLOT_SVG`] and the frequency
    /// pictures and table ([`frequency_files`]) into `out` (which must exist), each
    /// atomically.
    pub fn write(&self, out: &Path) -> Result<(), RobustnessError> {
        let write = |name: &str, text: String| {
            let path = out.join(name);
            fopid_output::write_atomic(&path, text).map_err(|source| RobustnessError::Write {
                path: path.display().to_string(),
                source,
            })
        };
        write(
            REPORT_JSON,
            serde_json::to_string_pretty(self).expect("a report serialises to JSON"),
        )?;
        write(
            REPORT_MD,
            format!("# Robustness of {}\n\n{}", self.scenario, self.table()),
        )?;
        let mut csv = format!(
            "draw,{},ise,collisions,outcome\n",
            monte_carlo::VARIED.join(",")
        );
        for d in &self.monte_carlo.draws {
            let factors: Vec<String> = d.factors.iter().map(|f| f.to_string()).collect();
            let outcome = d.outcome.csv_field();
            csv += &format!(
                "{},{},{},{},{}\n",
                d.index,
                factors.join(","),
                d.ise,
                d.collisions,
                outcome
            );
        }
        write(DRAWS_CSV, csv)?;
        let points: Vec<(f64, bool)> = self
            .monte_carlo
            .draws
            .iter()
            .map(|d| (d.ise, d.outcome == Outcome::Passed))
            .collect();
        let caption = format!(
            "{}: ISE over {} draws of ±{:.0} % (sampled GM {} / {}, PM {} / {})",
            self.scenario,
            points.len(),
            100.0 * self.monte_carlo.relative_spread,
            significant(self.sampled_margins[0].crossings.gain_margin),
            significant(self.sampled_margins[1].crossings.gain_margin),
            self.sampled_margins[0]
                .crossings
                .phase_margin_deg
                .map_or("—".into(), |p| format!("{p:.0}°")),
            self.sampled_margins[1]
                .crossings
                .phase_margin_deg
                .map_or("—".into(), |p| format!("{p:.0}°")),
        );
        write(
            PLOT_SVG,
            fopid_cosim::plot::robustness_svg(&points, self.monte_carlo.nominal_ise, &caption)?,
        )?;
        self.frequency.write(out)?;
        Ok(())
    }
}
