//! Optimiser settings (paper Table 1) and the search space (bounds, fixed coordinates).

use serde::{Deserialize, Serialize};

use super::PsoError;

/// What happens to a coordinate that leaves `[lower, upper]` after the position update (eq. 25).
///
/// Only the position is changed; the velocity is kept as computed by eq. 24 (as in pyswarms
/// 1.3.0's `BoundaryHandler`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Boundary {
    /// Wrap around, as if the interval were a circle of circumference `upper − lower`:
    /// `x < lower → upper − ((lower − x) mod L)`, `x > upper → lower + ((x − upper) mod L)`
    /// (pyswarms 1.3.0 `periodic`, the setting of the pyswarms reference medians measured by
    /// `benches/pyswarms_compare.py`).
    #[default]
    Periodic,
    /// Mirror at the violated bound, repeatedly (a triangle wave of period 2L), so any overshoot
    /// lands inside the interval.
    Reflect,
    /// Put the coordinate on the violated bound (pyswarms `nearest`).
    Clamp,
}

/// How initial velocities are drawn (every free coordinate independently).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum VelocityInit {
    /// All zero: the first move is pure attraction to pbest (= the start) and gbest.
    Zero,
    /// Uniform in `[−f·(upper − lower), f·(upper − lower))` for a fraction `f` ≥ 0.
    Range {
        /// The fraction `f` of the coordinate's range.
        fraction: f64,
    },
    /// Uniform in `[0, 1)` whatever the range: what pyswarms 1.3.0's `generate_velocity` does when
    /// no velocity clamp is given (its default). Offered for comparisons with pyswarms.
    Pyswarms,
}

impl Default for VelocityInit {
    /// Symmetric, scaled to the range: `Range { fraction: 0.1 }`.
    fn default() -> Self {
        VelocityInit::Range { fraction: 0.1 }
    }
}

/// The inertia weight w of eq. 24, varied linearly over the run (paper Table 1: 0.9 → 0.3).
///
/// A run of T iterations evaluates the swarm T times and moves it T − 1 times (between
/// evaluations). Move u = 0..T−2 uses `w_u = start + (end − start)·u/(T − 2)` so that the first
/// move uses `start` and the last one `end` exactly (with T ≤ 2: `start`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Inertia {
    /// w of the first move.
    pub start: f64,
    /// w of the last move.
    pub end: f64,
}

impl Default for Inertia {
    /// Paper Table 1: 0.9 → 0.3.
    fn default() -> Self {
        Inertia {
            start: 0.9,
            end: 0.3,
        }
    }
}

impl Inertia {
    /// The inertia weight of move `u` (0-based) in a run of `iterations` evaluations.
    pub fn weight(&self, u: usize, iterations: usize) -> f64 {
        if iterations <= 2 {
            return self.start;
        }
        let span = (iterations - 2) as f64;
        self.start + (self.end - self.start) * (u as f64 / span)
    }
}

/// Every setting of the optimiser. [`Default`] is the paper's Table 1 with periodic boundaries.
///
/// `seed`, `particles`, `iterations`, the coefficients, `inertia`, `boundary`, `velocity_clamp`
/// and `velocity_init` determine the result; `threads` and `prune` do not (the result is
/// bit-identical for any thread count and with pruning on or off), so a checkpoint may be resumed
/// with other values of those two.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PsoConfig {
    /// Swarm size (Table 1: 40).
    pub particles: usize,
    /// Number of swarm evaluations (Table 1: 60); the run costs `particles × iterations`
    /// objective evaluations.
    pub iterations: usize,
    /// Cognitive acceleration c1 of eq. 24 (Table 1: 1).
    pub c1: f64,
    /// Social acceleration c2 of eq. 24 (Table 1: 1.3).
    pub c2: f64,
    /// Inertia weight schedule (Table 1: linear 0.9 → 0.3).
    pub inertia: Inertia,
    /// Boundary handling after eq. 25.
    pub boundary: Boundary,
    /// Optional velocity clamp as a fraction of each coordinate's range: after eq. 24,
    /// `|v_d| ≤ fraction·(upper_d − lower_d)`; `None` = no clamp (pyswarms' default).
    /// Default `Some(0.5)`: measured over 200–300 seeds (docs/pso.md) it lowers the Sphere and
    /// Rosenbrock medians 3–5× against no clamp, for a Rastrigin median of 11.1 instead of 10.2.
    pub velocity_clamp: Option<f64>,
    /// How initial velocities are drawn.
    pub velocity_init: VelocityInit,
    /// Seed of the per-particle random streams.
    pub seed: u64,
    /// Worker threads for the evaluations; 0 = one per available core.
    pub threads: usize,
    /// Pass each particle's personal-best cost to the objective as `prune_above` (exact pruning).
    pub prune: bool,
}

impl Default for PsoConfig {
    fn default() -> Self {
        PsoConfig {
            particles: 40,
            iterations: 60,
            c1: 1.0,
            c2: 1.3,
            inertia: Inertia::default(),
            boundary: Boundary::Periodic,
            velocity_clamp: Some(0.5),
            velocity_init: VelocityInit::default(),
            seed: 0,
            threads: 0,
            prune: true,
        }
    }
}

impl PsoConfig {
    /// Checks every setting; the error names the offending one.
    pub fn validate(&self) -> Result<(), PsoError> {
        if self.particles == 0 {
            return Err(PsoError::InvalidSetting {
                name: "particles",
                value: "0".into(),
                expected: "at least 1",
            });
        }
        if self.iterations == 0 {
            return Err(PsoError::InvalidSetting {
                name: "iterations",
                value: "0".into(),
                expected: "at least 1",
            });
        }
        let finite_nonneg = |name: &'static str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(PsoError::InvalidSetting {
                    name,
                    value: v.to_string(),
                    expected: "a finite number ≥ 0",
                })
            }
        };
        finite_nonneg("c1", self.c1)?;
        finite_nonneg("c2", self.c2)?;
        finite_nonneg("inertia.start", self.inertia.start)?;
        finite_nonneg("inertia.end", self.inertia.end)?;
        if let Some(f) = self.velocity_clamp
            && !(f.is_finite() && f > 0.0)
        {
            return Err(PsoError::InvalidSetting {
                name: "velocity_clamp",
                value: f.to_string(),
                expected: "a finite fraction of the range > 0 (or none)",
            });
        }
        if let VelocityInit::Range { fraction } = self.velocity_init {
            finite_nonneg("velocity_init.fraction", fraction)?;
        }
        Ok(())
    }
}

/// One coordinate of the search space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coordinate {
    /// Name used in messages and reports (e.g. `kp_v`).
    pub name: String,
    /// Lower bound (inclusive).
    pub lower: f64,
    /// Upper bound (inclusive), > `lower`.
    pub upper: f64,
    /// When set, the coordinate does not move: it always has this value and draws no random
    /// numbers (e.g. λ = μ = 1 in integer-PID mode).
    pub fixed: Option<f64>,
}

/// Bounds per coordinate plus optional fixed coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchSpace {
    coordinates: Vec<Coordinate>,
}

impl SearchSpace {
    /// A space with the given bounds, coordinates named `x0, x1, …`; checks the bounds.
    pub fn new(lower: &[f64], upper: &[f64]) -> Result<Self, PsoError> {
        if lower.len() != upper.len() {
            return Err(PsoError::DimensionMismatch {
                what: "upper bounds",
                expected: lower.len(),
                found: upper.len(),
            });
        }
        let coordinates = lower
            .iter()
            .zip(upper)
            .enumerate()
            .map(|(i, (&lower, &upper))| Coordinate {
                name: format!("x{i}"),
                lower,
                upper,
                fixed: None,
            })
            .collect();
        Self::from_coordinates(coordinates)
    }

    /// `dimension` coordinates, all with bounds `[lower, upper]`.
    pub fn uniform(dimension: usize, lower: f64, upper: f64) -> Result<Self, PsoError> {
        Self::new(&vec![lower; dimension], &vec![upper; dimension])
    }

    /// A space from explicit coordinates; checks names, bounds and fixed values.
    pub fn from_coordinates(coordinates: Vec<Coordinate>) -> Result<Self, PsoError> {
        if coordinates.is_empty() {
            return Err(PsoError::InvalidSetting {
                name: "search space",
                value: "0 coordinates".into(),
                expected: "at least one coordinate",
            });
        }
        for (index, c) in coordinates.iter().enumerate() {
            if !(c.lower.is_finite() && c.upper.is_finite() && c.lower < c.upper) {
                return Err(PsoError::InvalidBounds {
                    index,
                    name: c.name.clone(),
                    lower: c.lower,
                    upper: c.upper,
                });
            }
            if let Some(v) = c.fixed
                && !(v.is_finite() && c.lower <= v && v <= c.upper)
            {
                return Err(PsoError::InvalidFixed {
                    index,
                    name: c.name.clone(),
                    value: v,
                    lower: c.lower,
                    upper: c.upper,
                });
            }
        }
        Ok(SearchSpace { coordinates })
    }

    /// Renames the coordinates (one name per coordinate).
    pub fn with_names<S: AsRef<str>>(mut self, names: &[S]) -> Result<Self, PsoError> {
        if names.len() != self.coordinates.len() {
            return Err(PsoError::DimensionMismatch {
                what: "coordinate names",
                expected: self.coordinates.len(),
                found: names.len(),
            });
        }
        for (c, n) in self.coordinates.iter_mut().zip(names) {
            c.name = n.as_ref().to_owned();
        }
        Ok(self)
    }

    /// Fixes coordinate `index` at `value` (inside its bounds).
    pub fn fix(mut self, index: usize, value: f64) -> Result<Self, PsoError> {
        let dimension = self.coordinates.len();
        let c = self
            .coordinates
            .get_mut(index)
            .ok_or(PsoError::DimensionMismatch {
                what: "fixed coordinate index (must be < dimension)",
                expected: dimension,
                found: index,
            })?;
        c.fixed = Some(value);
        Self::from_coordinates(self.coordinates)
    }

    /// Number of coordinates (fixed ones included): the length of every position.
    pub fn dimension(&self) -> usize {
        self.coordinates.len()
    }

    /// Number of coordinates that move.
    pub fn free_dimension(&self) -> usize {
        self.coordinates
            .iter()
            .filter(|c| c.fixed.is_none())
            .count()
    }

    /// The coordinates in order.
    pub fn coordinates(&self) -> &[Coordinate] {
        &self.coordinates
    }

    /// Applies the boundary rule to one coordinate value (see [`Boundary`]).
    pub fn confine(&self, index: usize, x: f64, boundary: Boundary) -> f64 {
        let c = &self.coordinates[index];
        confine(x, c.lower, c.upper, boundary)
    }
}

/// Brings `x` into `[lower, upper]` by the rule `boundary` (see [`Boundary`]).
pub fn confine(x: f64, lower: f64, upper: f64, boundary: Boundary) -> f64 {
    if (lower..=upper).contains(&x) {
        return x;
    }
    let range = upper - lower;
    let y = match boundary {
        Boundary::Periodic => {
            if x < lower {
                upper - (lower - x).rem_euclid(range)
            } else {
                lower + (x - upper).rem_euclid(range)
            }
        }
        Boundary::Reflect => {
            // Triangle wave of period 2L: distance from `lower`, folded.
            let t = (x - lower).rem_euclid(2.0 * range);
            if t <= range {
                lower + t
            } else {
                upper - (t - range)
            }
        }
        Boundary::Clamp => x.clamp(lower, upper),
    };
    // Rounding in the lines above may land a hair outside; never return an out-of-bounds value.
    y.clamp(lower, upper)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boundary_rules_by_hand() {
        // [−1, 1], L = 2. Periodic (pyswarms 1.3.0 formula): 1.5 → −1 + (0.5 mod 2).
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(confine(1.5, -1.0, 1.0, Boundary::Periodic), -0.5));
        assert!(close(confine(-1.5, -1.0, 1.0, Boundary::Periodic), 0.5));
        assert!(close(confine(5.3, -1.0, 1.0, Boundary::Periodic), -0.7));
        // Reflect: 1.5 → 0.5; 3.5 → −1.5 (mirror at 1) → −0.5 (mirror at −1).
        assert!(close(confine(1.5, -1.0, 1.0, Boundary::Reflect), 0.5));
        assert!(close(confine(-1.5, -1.0, 1.0, Boundary::Reflect), -0.5));
        assert!(close(confine(3.5, -1.0, 1.0, Boundary::Reflect), -0.5));
        assert_eq!(confine(1.5, -1.0, 1.0, Boundary::Clamp), 1.0);
        assert_eq!(confine(-7.0, -1.0, 1.0, Boundary::Clamp), -1.0);
        // Inside (bounds included) nothing changes.
        for b in [Boundary::Periodic, Boundary::Reflect, Boundary::Clamp] {
            assert_eq!(confine(0.25, -1.0, 1.0, b), 0.25);
            assert_eq!(confine(1.0, -1.0, 1.0, b), 1.0);
            assert_eq!(confine(-1.0, -1.0, 1.0, b), -1.0);
        }
    }

    #[test]
    fn inertia_goes_linearly_from_start_to_end() {
        let w = Inertia::default();
        // 60 evaluations → 59 moves, u = 0..=58.
        assert_eq!(w.weight(0, 60), 0.9);
        assert!((w.weight(58, 60) - 0.3).abs() < 1e-15);
        assert!((w.weight(29, 60) - 0.6).abs() < 1e-15);
        assert_eq!(w.weight(0, 2), 0.9);
    }
}
