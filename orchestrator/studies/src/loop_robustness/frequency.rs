//! The loops' frequency responses as pictures and a table: per loop a Bode diagram
//! (`bode_velocity.svg`, `bode_azimuth.svg`) and a Nyquist plot (`nyquist_velocity.svg`,
//! `nyquist_azimuth.svg`) of the sampled loop response L(e^{jωTs}) ([`super::sampled`], the
//! controller's discrete operators on the zero-order-hold plant), with the continuous-time
//! L(jω) ([`super::margins`]) drawn beside it, and `frequency_response.csv` with the sampled
//! numbers.
//!
//! The frequencies run from ω_low to the Nyquist limit π/Ts inclusive, [`POINTS_PER_DECADE`]
//! per decade, ω_low a power of ten at least a decade below every marked margin's frequency,
//! within [10⁻⁴, 10⁻²] rad/s. The marks are the sampled margins
//! ([`super::sampled::sampled_margins`]).
//!
//! `frequency_response.csv` has one row per loop and frequency: `omega` (rad/s), `loop`
//! (`velocity`, `azimuth`), `re_L`, `im_L` (L(e^{jωTs})), `mag_L_db` (20 log10 |L|),
//! `phase_L_deg` (arg L in degrees, unwrapped along ω from its value in (−270°, 90°] at
//! ω_low: [`fopid_cosim::plot::unwrapped_phase_deg`]),
//! `mag_S` = |1/(1 + L)| and `mag_T` = |L/(1 + L)|, every number with the digits that read
//! back to the same f64.
use std::path::{Path, PathBuf};

use nalgebra::Complex;

use fopid_cosim::plot::{LoopResponse, MarginMarks, Mark, ReIm};
use fopid_fmu::core::Parameters;
use rapier_world::RobotParameters;

use super::RobustnessError;
use super::margins::{LinearPlant, Loop, controller_response};
use super::sampled::{SampledLoop, SampledMargins, frequency_grid, sampled_margins};

type C64 = Complex<f64>;

/// The table of the sampled frequency responses of both loops (module docs).
pub const FREQUENCY_CSV: &str = "frequency_response.csv";
/// Frequencies per decade of the pictures and the table.
pub const POINTS_PER_DECADE: usize = 100;
/// Highest and lowest ω_low of the pictures, rad/s (module docs).
const OMEGA_LOW_RANGE: (f64, f64) = (1e-4, 1e-2);

/// The loop's name in file names and the table.
fn loop_name(which: Loop) -> &'static str {
    match which {
        Loop::Velocity => "velocity",
        Loop::Azimuth => "azimuth",
    }
}

/// `bode_velocity.svg` or `bode_azimuth.svg`.
pub fn bode_file(which: Loop) -> String {
    format!("bode_{}.svg", loop_name(which))
}

/// `nyquist_velocity.svg` or `nyquist_azimuth.svg`.
pub fn nyquist_file(which: Loop) -> String {
    format!("nyquist_{}.svg", loop_name(which))
}

/// Every file [`FrequencyPictures::write`] writes, in that order.
pub fn frequency_files() -> Vec<String> {
    let mut files: Vec<String> = [Loop::Velocity, Loop::Azimuth]
        .into_iter()
        .flat_map(|w| [bode_file(w), nyquist_file(w)])
        .collect();
    files.push(FREQUENCY_CSV.to_owned());
    files
}

/// One loop's frequency response on the pictures' grid.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopFrequencyResponse {
    /// Which loop.
    pub which: Loop,
    /// Frequencies, rad/s, from ω_low to π/Ts.
    pub omega: Vec<f64>,
    /// L(e^{jωTs}), the sampled loop.
    pub sampled: Vec<C64>,
    /// L(jω), continuous time (no sampling).
    pub continuous: Vec<C64>,
    /// The sampled loop's margins.
    pub margins: SampledMargins,
}

impl LoopFrequencyResponse {
    /// `which` loop of `plant` with controller `c` (module docs).
    pub fn new(plant: &LinearPlant, which: Loop, c: &Parameters) -> Self {
        let margins = sampled_margins(plant, which, c);
        let sampled = SampledLoop::new(plant, which, c);
        let nyquist = sampled.nyquist_frequency();
        let lowest_mark = [
            margins.crossings.phase_crossover,
            margins.crossings.lower_phase_crossover,
            margins.crossings.gain_crossover,
            Some(margins.sensitivity_peak_frequency),
        ]
        .into_iter()
        .flatten()
        .fold(f64::INFINITY, f64::min);
        let low = 10f64
            .powf((0.1 * lowest_mark).log10().floor())
            .clamp(OMEGA_LOW_RANGE.0, OMEGA_LOW_RANGE.1);
        let mut omega = frequency_grid(low, nyquist, POINTS_PER_DECADE);
        *omega.last_mut().expect("a grid has two points at least") = nyquist;
        LoopFrequencyResponse {
            which,
            sampled: omega.iter().map(|&w| sampled.response(w)).collect(),
            continuous: omega
                .iter()
                .map(|&w| controller_response(c, w) * plant.response(which, w))
                .collect(),
            omega,
            margins,
        }
    }

    /// The margins to mark on the pictures.
    fn marks(&self) -> MarginMarks {
        let m = &self.margins;
        let x = &m.crossings;
        let mark = |omega: Option<f64>, value: Option<f64>| {
            omega.zip(value).map(|(omega, value)| Mark { omega, value })
        };
        MarginMarks {
            gain_margin: mark(x.phase_crossover, Some(x.gain_margin)),
            lower_gain_margin: mark(x.lower_phase_crossover, x.lower_gain_margin),
            phase_margin: mark(x.gain_crossover, x.phase_margin_deg),
            sensitivity_peak: mark(Some(m.sensitivity_peak_frequency), Some(m.sensitivity_peak)),
        }
    }
}

/// Both loops' frequency responses of a gain set, to write as pictures and a table.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyPictures {
    /// The scenario's name (in the captions).
    pub scenario: String,
    /// The velocity and the azimuth loop.
    pub loops: [LoopFrequencyResponse; 2],
}

impl FrequencyPictures {
    /// The loops of the paper's linear plant for `robot` (with its motor, if any) with these
    /// two controllers.
    pub fn new(
        scenario: &str,
        robot: &RobotParameters,
        velocity: &Parameters,
        azimuth: &Parameters,
    ) -> Self {
        let plant = LinearPlant::new(robot);
        FrequencyPictures {
            scenario: scenario.to_owned(),
            loops: [
                LoopFrequencyResponse::new(&plant, Loop::Velocity, velocity),
                LoopFrequencyResponse::new(&plant, Loop::Azimuth, azimuth),
            ],
        }
    }

    /// [`FREQUENCY_CSV`]'s text (module docs).
    pub fn csv(&self) -> String {
        let mut csv = String::from("omega,loop,re_L,im_L,mag_L_db,phase_L_deg,mag_S,mag_T\n");
        for l in &self.loops {
            let re_im: Vec<ReIm> = l.sampled.iter().map(|z| (z.re, z.im)).collect();
            let phase = fopid_cosim::plot::unwrapped_phase_deg(&re_im);
            for ((w, z), p) in l.omega.iter().zip(&l.sampled).zip(phase) {
                let one_plus = C64::new(1.0, 0.0) + z;
                csv += &format!(
                    "{w},{},{},{},{},{p},{},{}\n",
                    loop_name(l.which),
                    z.re,
                    z.im,
                    20.0 * z.norm().log10(),
                    1.0 / one_plus.norm(),
                    z.norm() / one_plus.norm()
                );
            }
        }
        csv
    }

    /// Write the pictures and the table ([`frequency_files`]) into `out` (which must exist),
    /// each atomically; returns their paths.
    pub fn write(&self, out: &Path) -> Result<Vec<PathBuf>, RobustnessError> {
        let mut written = Vec::new();
        let mut write = |name: String, text: String| {
            let path = out.join(&name);
            fopid_output::write_atomic(&path, text).map_err(|source| RobustnessError::Write {
                path: path.display().to_string(),
                source,
            })?;
            written.push(path);
            Ok::<(), RobustnessError>(())
        };
        for l in &self.loops {
            let sampled: Vec<ReIm> = l.sampled.iter().map(|z| (z.re, z.im)).collect();
            let continuous: Vec<ReIm> = l.continuous.iter().map(|z| (z.re, z.im)).collect();
            let name = format!("{} loop - {}", loop_name(l.which), self.scenario);
            let response = LoopResponse {
                name: &name,
                omega: &l.omega,
                sampled: &sampled,
                continuous: Some(&continuous),
                nyquist_limit: l.margins.nyquist_frequency,
                marks: l.marks(),
            };
            write(bode_file(l.which), fopid_cosim::plot::bode_svg(&response)?)?;
            write(
                nyquist_file(l.which),
                fopid_cosim::plot::nyquist_svg(&response)?,
            )?;
        }
        write(FREQUENCY_CSV.to_owned(), self.csv())?;
        Ok(written)
    }
}
