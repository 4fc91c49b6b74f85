//! The navigator's recovery from a stall or a failed plan: rotate once on the spot to rescan,
//! back off straight, wait at rest for fresh scans, clear the weak cells and replan.
use super::{BACKOFF_SPEED, Command, MIN_TURN_RATE, Navigator, distance};
use crate::signals::{PlantOutputs, ReferenceSample, wrap_angle};

/// Longest a back-off may take, s.
const BACKOFF_TIME: f64 = 6.0;
/// How long a recovery waits at rest for fresh scans before it clears and replans, s.
const SETTLE_TIME: f64 = 1.0;

/// The phase of a recovery.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Recovery {
    Rotate {
        start_theta: f64,
    },
    BackOff {
        since: f64,
        from: [f64; 2],
        heading: f64,
    },
    Settle {
        until: f64,
    },
}

impl Navigator {
    pub(super) fn start_recovery(&mut self, time: f64, o: &PlantOutputs) {
        self.begin_recovery(if self.rescan_by_rotating {
            Recovery::Rotate {
                start_theta: o.theta,
            }
        } else {
            Recovery::BackOff {
                since: time,
                from: [o.x, o.y],
                heading: o.theta,
            }
        });
    }

    /// A recovery that only waits at rest for `wait` s, then clears the weak cells and
    /// replans: for a goal a mover may be standing on, where backing off brings nothing.
    pub(super) fn start_wait(&mut self, time: f64, wait: f64) {
        self.begin_recovery(Recovery::Settle { until: time + wait });
    }

    /// Leave the path and start a recovery at `phase`.
    fn begin_recovery(&mut self, phase: Recovery) {
        self.recoveries += 1;
        self.path = None;
        self.turning_in_place = false;
        self.recovery = Some(phase);
    }

    fn finish_recovery(&mut self, o: &PlantOutputs) {
        self.recovery = None;
        self.clear_weak_cells([o.x, o.y]);
        self.replan = Some("recovery");
        self.last_plan = f64::NEG_INFINITY;
    }
    /// The recovery's current phase.
    pub(super) fn recover(
        &mut self,
        time: f64,
        phase: Recovery,
        base: &ReferenceSample,
        o: &PlantOutputs,
    ) -> Command {
        match phase {
            Recovery::Rotate { start_theta } => {
                let turned = o.theta - start_theta;
                // A spin the admissibility check would veto is skipped, not waited on.
                let blocked = self.spec.safety_check
                    && self.stopping_sweep_meets(o, 0.0, o.omega.abs().max(MIN_TURN_RATE));
                if turned.abs() >= std::f64::consts::TAU || blocked {
                    self.recovery = Some(Recovery::BackOff {
                        since: time,
                        from: [o.x, o.y],
                        heading: o.theta,
                    });
                    return self.stop(base, o);
                }
                // Keep the heading set point a quarter turn ahead: a steady spin.
                self.turn_to(base, o, std::f64::consts::FRAC_PI_2)
            }
            Recovery::BackOff {
                since,
                from,
                heading,
            } => {
                let moved = distance(from, [o.x, o.y]);
                let settle = Recovery::Settle {
                    until: time + SETTLE_TIME,
                };
                if moved >= self.spec.backoff_distance
                    || time - since > BACKOFF_TIME
                    || self.spec.backoff_distance == 0.0
                {
                    self.recovery = Some(settle);
                    return self.stop(base, o);
                }
                // Straight back on the heading held from the start of the back-off: the
                // robot reverses the way it came in, without turning (a turn in place near
                // obstacles is only made where a plan checked it).
                if self.behind_blocked(o) {
                    self.recovery = Some(settle);
                    return self.stop(base, o);
                }
                Command {
                    sample: ReferenceSample {
                        v_d: -BACKOFF_SPEED,
                        theta_d: o.theta + wrap_angle(heading - o.theta),
                        ..*base
                    },
                    steering: true,
                }
            }
            Recovery::Settle { until } => {
                if time >= until {
                    self.finish_recovery(o);
                }
                self.stop(base, o)
            }
        }
    }
}
