//! The scenario's `[pso]` table, typed: every key optional, unknown keys and coordinates
//! refused when the scenario is read (with the line, like every scenario error).
//!
//! ```toml
//! [pso]
//! particles = 80          # DEFAULT_PARTICLES (Table 1: 40)
//! iterations = 30         # DEFAULT_ITERATIONS (Table 1: 60)
//! seed = 0
//! c1 = 1.0                # eq. 24
//! c2 = 1.3
//! inertia_start = 0.9     # linear inertia schedule
//! inertia_end = 0.3
//! boundary = "clamp"      # DEFAULT_BOUNDARY; or "periodic" (the paper's), "reflect"
//! velocity_clamp = 0.5    # fraction of each range; 0 = no clamp
//! method = 4              # FMU `method` code used while tuning
//! cost = "ise"            # or "iae", "itae", "itse" (crate::cost); the paper's: ise
//! effort_weight = 0.0     # weight of ∫(u_r² + u_l²) dt
//! rate_weight = 0.0       # weight of ∫(u̇_r² + u̇_l²) dt
//! max_abs_u = 24.0        # constraints (each optional): peak wheel input,
//! max_overshoot = 0.1     #   overshoot of either loop (fraction of its initial error),
//! max_settling_time = 5.0 #   settling time of either loop, s (band: settling_band = 0.02)
//! constraints = "penalty" # or "reject"; penalty_weight = 100 per unit relative violation
//! require_goal = true     # a completed run that misses the scenario's goal fails
//! allow_contacts = false  # a run that touches an obstacle fails
//! [pso.bounds]            # [lower, upper] per coordinate (defaults: DEFAULT_LOWER/UPPER)
//! kp_v = [0.0, 10000.0]
//! [pso.robustness]        # specs on the sampled loops, checked before each run (RobustnessSpecs)
//! pm_min = 45.0           # phase margin, degrees
//! ms_max = 1.4            # sensitivity peak
//! ```
use std::collections::BTreeMap;

use serde::{Deserialize, Deserializer, Serialize};

use crate::gains::GAIN_LAYOUT;
use fopid_pso::Boundary;

/// Default lower bounds, in [`GAIN_LAYOUT`] order `[Kp, Ki, λ, Kd, μ]` × (velocity, azimuth).
///
/// Chosen so that the paper's Table 2 gains lie inside (Kp1 = 5789 needs `kp_v` up to 10⁴) and
/// the orders stay inside the core's open interval (0, 2).
pub const DEFAULT_LOWER: [f64; 10] = [0.0, 0.0, 0.1, 0.0, 0.1, 0.0, 0.0, 0.1, 0.0, 0.1];

/// Default upper bounds (see [`DEFAULT_LOWER`]): Kp ≤ 10⁴ (velocity) and 10³ (azimuth),
/// Ki ≤ 10³, λ, μ ≤ 1.9, Kd ≤ 100.
pub const DEFAULT_UPPER: [f64; 10] = [
    10000.0, 1000.0, 1.9, 100.0, 1.9, 1000.0, 1000.0, 1.9, 100.0, 1.9,
];

/// The boundary rule of a tuning whose `[pso]` table names none: clamp (a coordinate that
/// leaves the box stays on the face it crossed). The optima of the paper's experiments lie on
/// faces of the default box, where the paper's periodic rule cannot settle: with it the
/// median of 5 seeds at Table 1's budget was 19–22 % above the best known cost on three of the
/// five experiments, with clamp within 0.5 % on all five (docs/tuning.md, "PSO against
/// optuna"); on the current objective, with the default swarm [`DEFAULT_PARTICLES`], clamp is
/// within 0.1 % on all five (docs/tuning.md, "Third study").
pub const DEFAULT_BOUNDARY: Boundary = Boundary::Clamp;

/// The swarm size of a tuning that names none (request, `[pso]` table): 80 particles, with
/// [`DEFAULT_ITERATIONS`] = 30 iterations, Table 1's budget of 2400 evaluations in a swarm
/// twice as wide and half as long as the paper's 40 × 60. Measured with the clamp boundary
/// over seeds 0–4 (docs/tuning.md, "Third study"): 40 × 60 left 3 of 5 linear seeds in
/// another basin (median 2.9 % above the best known cost), 80 × 30 brought all five of them
/// within 0.12 %; the 80 uniform initial positions sample the box's basins twice as densely.
pub const DEFAULT_PARTICLES: usize = 80;

/// The iterations of a tuning that names none (see [`DEFAULT_PARTICLES`]).
pub const DEFAULT_ITERATIONS: usize = 30;

/// The scenario's optional `[pso]` table (see the module docs); `None` = the default (and not
/// written: TOML has no null).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PsoSettings {
    /// Swarm size.
    pub particles: Option<usize>,
    /// Swarm evaluations.
    pub iterations: Option<usize>,
    /// Seed.
    pub seed: Option<u64>,
    /// c1 of eq. 24.
    pub c1: Option<f64>,
    /// c2 of eq. 24.
    pub c2: Option<f64>,
    /// Inertia weight of the first move.
    pub inertia_start: Option<f64>,
    /// Inertia weight of the last move.
    pub inertia_end: Option<f64>,
    /// Boundary rule after eq. 25 (default [`DEFAULT_BOUNDARY`]).
    pub boundary: Option<Boundary>,
    /// Velocity clamp as a fraction of each range; 0 = no clamp.
    pub velocity_clamp: Option<f64>,
    /// FMU `method` code used while tuning.
    pub method: Option<i32>,
    /// The tracking criterion ([`crate::cost::Criterion`]; default ISE, eq. 27).
    pub cost: Option<crate::cost::Criterion>,
    /// Weight of ∫(u_r² + u_l²) dt (default 0).
    pub effort_weight: Option<f64>,
    /// Weight of ∫(u̇_r² + u̇_l²) dt (default 0).
    pub rate_weight: Option<f64>,
    /// Largest allowed max |u_r|, |u_l|.
    pub max_abs_u: Option<f64>,
    /// Largest allowed overshoot of either loop, fraction of its initial error.
    pub max_overshoot: Option<f64>,
    /// Largest allowed settling time of either loop, s.
    pub max_settling_time: Option<f64>,
    /// Settling band, fraction of the initial error (default 0.02).
    pub settling_band: Option<f64>,
    /// Penalty (default) or rejection of a violated constraint.
    pub constraints: Option<crate::cost::ConstraintHandling>,
    /// Penalty per unit of relative violation (default 100).
    pub penalty_weight: Option<f64>,
    /// With a goal in the scenario: a completed run that ends outside the goal's tolerance
    /// fails its evaluation (default true).
    pub require_goal: Option<bool>,
    /// Whether a run that touches an obstacle (a collision-start event, or a chassis
    /// clearance of 0) may still be scored (default false: it fails its evaluation).
    pub allow_contacts: Option<bool>,
    /// `[lower, upper]` per coordinate name ([`GAIN_LAYOUT`]).
    #[serde(
        default,
        skip_serializing_if = "BTreeMap::is_empty",
        deserialize_with = "known_coordinates"
    )]
    pub bounds: BTreeMap<String, [f64; 2]>,
    /// Robustness specs of the sampled loops, checked before each run (`[pso.robustness]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robustness: Option<RobustnessSpecs>,
}

/// `[pso.robustness]`: specs on the sampled loops' robustness (fopid_studies'
/// `loop_robustness::sampled`), each optional, checked for a candidate before its run; handled
/// like the time-domain constraints (`constraints = "penalty"` or `"reject"`, `penalty_weight`).
/// A sampled loop that is unstable violates the table whatever its keys.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobustnessSpecs {
    /// Smallest upward gain margin, dB.
    pub gm_min: Option<f64>,
    /// Smallest phase margin, degrees.
    pub pm_min: Option<f64>,
    /// Largest sensitivity peak Ms.
    pub ms_max: Option<f64>,
    /// Largest complementary sensitivity peak Mt.
    pub mt_max: Option<f64>,
    /// Refuse a conditionally stable loop (one with a lower gain margin).
    pub no_conditional_stability: Option<bool>,
    /// Largest |dφ/d ln ω| at the gain crossover, rad (flat phase, iso-damping).
    pub flat_phase_tolerance: Option<f64>,
    /// Lowest gain crossover ω_c, rad/s.
    pub crossover_min: Option<f64>,
    /// Highest gain crossover ω_c, rad/s.
    pub crossover_max: Option<f64>,
    /// The loops the specs apply to (default both).
    pub loops: Option<Vec<SpecLoop>>,
}

/// A loop named in `[pso.robustness] loops`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SpecLoop {
    /// The velocity loop (u_v → v).
    Velocity,
    /// The azimuth loop (u_φ → φ).
    Azimuth,
}

/// `[pso.bounds]`, refusing a name that is not a coordinate.
fn known_coordinates<'de, D: Deserializer<'de>>(
    d: D,
) -> Result<BTreeMap<String, [f64; 2]>, D::Error> {
    let bounds = BTreeMap::<String, [f64; 2]>::deserialize(d)?;
    for name in bounds.keys() {
        if !GAIN_LAYOUT.iter().any(|c| c.name == name) {
            let names: Vec<&str> = GAIN_LAYOUT.iter().map(|c| c.name).collect();
            return Err(serde::de::Error::custom(format!(
                "[pso.bounds] has unknown coordinate {name:?}; the coordinates are {}",
                names.join(", ")
            )));
        }
    }
    Ok(bounds)
}

impl PsoSettings {
    /// The cost function of these settings ([`crate::cost`]): the paper's ISE unless the table
    /// says otherwise.
    pub fn cost_function(&self) -> crate::cost::CostFunction {
        use crate::cost::{
            Constraints, CostFunction, DEFAULT_PENALTY_WEIGHT, DEFAULT_SETTLING_BAND,
        };
        CostFunction {
            criterion: self.cost.unwrap_or_default(),
            effort_weight: self.effort_weight.unwrap_or(0.0),
            rate_weight: self.rate_weight.unwrap_or(0.0),
            constraints: Constraints {
                max_abs_u: self.max_abs_u,
                max_overshoot: self.max_overshoot,
                max_settling_time: self.max_settling_time,
                settling_band: self.settling_band.unwrap_or(DEFAULT_SETTLING_BAND),
                handling: self.constraints.unwrap_or_default(),
                penalty_weight: self.penalty_weight.unwrap_or(DEFAULT_PENALTY_WEIGHT),
            },
        }
    }

    /// Lower and upper bounds: the defaults overridden by `[pso.bounds]`.
    pub fn bounds(&self) -> ([f64; 10], [f64; 10]) {
        let (mut lower, mut upper) = (DEFAULT_LOWER, DEFAULT_UPPER);
        for (i, c) in GAIN_LAYOUT.iter().enumerate() {
            if let Some([lo, hi]) = self.bounds.get(c.name) {
                lower[i] = *lo;
                upper[i] = *hi;
            }
        }
        (lower, upper)
    }
}
