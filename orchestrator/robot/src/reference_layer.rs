//! The reference layer of one run, in one place: the reference ([`crate::reference`]: path
//! tracking by eq. 29–30 or path planning by eq. 20–21), then either the navigator
//! ([`fopid_navigation::navigator`]: map, planner, path follower, safety check) when the
//! scenario navigates, or the paper's §3C obstacle avoidance ([`fopid_navigation::avoidance`]) when the
//! scenario has one and the plant has range readings, else the reference unchanged.
//!
//! The native co-simulation master ([`fopid_cosim::master::Master`]) and `Navigator.fmu`
//! ([`crate::fmu_models::navigator`]) both run [`ReferenceLayer::step`], so the two give the same
//! setpoints (v_d, θ_d) bit for bit for the same plant outputs and scans.
//!
//! [`ReferenceLayer::step`] mutates the layer (the reference's waypoint index, the navigator's
//! maps, plans and timers, the avoidance layer's memory): call it exactly once per
//! communication point, in increasing time.

use crate::plant::{PlantOutputs, Sensing};
use crate::reference::{Reference, ReferenceSample, ReferenceSpec};
use crate::scenario::Scenario;
use fopid_navigation::avoidance::Avoidance;
use fopid_navigation::{NavigationSummary, Navigator};

/// What the layer asks of the two loops at one communication point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerOutput {
    /// The setpoints: v_d for the velocity loop (eq. 18), θ_d for the azimuth loop (eq. 19).
    pub sample: ReferenceSample,
    /// True when the navigator or the avoidance layer changed the reference.
    pub steering: bool,
}

/// Why a reference layer cannot be built from a scenario; the message names the setting.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ReferenceLayerError(pub String);

/// The reference → navigator or avoidance chain of one run (see the module docs).
#[derive(Debug, Clone)]
pub struct ReferenceLayer {
    reference: Reference,
    avoidance: Option<Avoidance>,
    navigator: Option<Navigator>,
}

/// Whether the position in `o` is within the goal's tolerance (the master's goal rule:
/// distance to `goal.0` ≤ `goal.1`).
pub fn goal_reached(goal: ([f64; 2], f64), o: &PlantOutputs) -> bool {
    let ([gx, gy], tolerance) = goal;
    (o.x - gx).hypot(o.y - gy) <= tolerance
}

impl ReferenceLayer {
    /// A layer of given parts (the navigator, when present, replaces the avoidance layer's
    /// steering).
    pub fn new(
        reference: Reference,
        avoidance: Option<Avoidance>,
        navigator: Option<Navigator>,
    ) -> Self {
        ReferenceLayer {
            reference,
            avoidance,
            navigator,
        }
    }

    /// The layer of `scenario` for a plant whose outputs at time 0 are `start`: its reference,
    /// its `[avoidance]` and, when [`Scenario::navigation_spec`] says so and the reference is
    /// a waypoint one, its navigator on [`Scenario::world_description`] (exactly what
    /// [`fopid_cosim::master::from_scenario`] builds).
    pub fn from_scenario(
        scenario: &Scenario,
        start: &PlantOutputs,
    ) -> Result<Self, ReferenceLayerError> {
        let error = |e: &dyn std::fmt::Display| ReferenceLayerError(e.to_string());
        let reference = Reference::new(scenario.reference.clone(), start).map_err(|e| error(&e))?;
        let avoidance = scenario
            .avoidance
            .map(|p| {
                Avoidance::new(
                    p,
                    matches!(scenario.reference, ReferenceSpec::Waypoints { .. }),
                )
            })
            .transpose()
            .map_err(|e| error(&e))?;
        let navigator = match (scenario.navigation_spec(), &scenario.reference) {
            (Some(spec), ReferenceSpec::Waypoints { waypoints, .. }) => Some(
                Navigator::new(
                    spec,
                    scenario.avoidance.unwrap_or_default(),
                    &scenario.world_description(),
                    waypoints,
                )
                .map_err(|e| error(&e))?,
            ),
            _ => None,
        };
        Ok(ReferenceLayer::new(reference, avoidance, navigator))
    }

    /// The parts (reference, avoidance, navigator).
    pub fn into_parts(self) -> (Reference, Option<Avoidance>, Option<Navigator>) {
        (self.reference, self.avoidance, self.navigator)
    }

    /// The setpoints at the communication point `time` for the plant outputs `o` and the
    /// newest range scan (`None` for a plant without range sensors): the reference's sample,
    /// then the navigator's command, or the avoidance layer's decision when there is a scan.
    pub fn step(
        &mut self,
        time: f64,
        o: &PlantOutputs,
        sensing: Option<&Sensing<'_>>,
    ) -> LayerOutput {
        let r = self.reference.sample(time, o);
        if let Some(nav) = &mut self.navigator {
            let c = nav.command(time, &r, o, sensing);
            return LayerOutput {
                sample: c.sample,
                steering: c.steering,
            };
        }
        match (&mut self.avoidance, sensing) {
            (Some(a), Some(sensing)) => {
                let d = a.apply(&r, o, sensing);
                LayerOutput {
                    sample: d.sample,
                    steering: d.avoiding,
                }
            }
            _ => LayerOutput {
                sample: r,
                steering: false,
            },
        }
    }

    /// Why the navigator's map proves the goal unreachable for the robot's footprint, once it
    /// does (`None` without a navigator).
    pub fn unreachable(&self) -> Option<&str> {
        self.navigator.as_ref().and_then(Navigator::unreachable)
    }

    /// The reference's final target at `t_end` ([`Reference::final_target`]).
    pub fn final_target(&mut self, t_end: f64, o: &PlantOutputs) -> (f64, f64) {
        self.reference.final_target(t_end, o)
    }

    /// The reference.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// The navigator, when the scenario navigates.
    pub fn navigator(&self) -> Option<&Navigator> {
        self.navigator.as_ref()
    }

    /// What the navigator did so far (`None` without a navigator).
    pub fn navigation_summary(&self) -> Option<NavigationSummary> {
        self.navigator.as_ref().map(Navigator::summary)
    }
}
