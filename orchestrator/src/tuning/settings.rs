//! The scenario's `[pso]` table, typed: every key optional, unknown keys and coordinates
//! refused when the scenario is read (with the line, like every scenario error).
//!
//! ```toml
//! [pso]
//! particles = 40          # Table 1
//! iterations = 60         # Table 1
//! seed = 0
//! c1 = 1.0                # eq. 24
//! c2 = 1.3
//! inertia_start = 0.9     # linear inertia schedule
//! inertia_end = 0.3
//! boundary = "periodic"   # or "reflect", "clamp"
//! velocity_clamp = 0.5    # fraction of each range; 0 = no clamp
//! method = 4              # FMU `method` code used while tuning
//! [pso.bounds]            # [lower, upper] per coordinate (defaults: DEFAULT_LOWER/UPPER)
//! kp_v = [0.0, 10000.0]
//! ```
use std::collections::BTreeMap;

use serde::{Deserialize, Deserializer, Serialize};

use crate::gains::GAIN_LAYOUT;
use crate::pso::Boundary;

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
    /// Boundary rule after eq. 25.
    pub boundary: Option<Boundary>,
    /// Velocity clamp as a fraction of each range; 0 = no clamp.
    pub velocity_clamp: Option<f64>,
    /// FMU `method` code used while tuning.
    pub method: Option<i32>,
    /// `[lower, upper]` per coordinate name ([`GAIN_LAYOUT`]).
    #[serde(
        default,
        skip_serializing_if = "BTreeMap::is_empty",
        deserialize_with = "known_coordinates"
    )]
    pub bounds: BTreeMap<String, [f64; 2]>,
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
