//! When a completed closed-loop run still fails its evaluation: the navigation rules of a
//! tuning (`[pso] require_goal`, `[pso] allow_contacts`).
//!
//! A run that stops early already fails (diverged, goal found unreachable) or is pruned. A run
//! that completes scores its cost, except, by default:
//! - in a scenario with a goal, when it ends outside the goal's tolerance at the time limit
//!   (a robot that stands still has a small ISE: it must not look like a good controller);
//! - when it touches an obstacle: a collision-start event, or a chassis clearance of 0 m (a
//!   touch fails a run, as in every navigation benchmark; docs/navbench.md).
//!
//! The failure reasons carry no numbers, so equal kinds are counted together in a summary's
//! `failures`.
use fopid_cosim::master::RunSummary;
use fopid_robot::pso_settings::PsoSettings;
use serde::Serialize;

/// The failure reason of a completed run that ends outside its goal.
pub const GOAL_MISSED: &str = "goal missed at the time limit";

/// The failure reason of a run that touched an obstacle.
pub const CONTACT: &str = "touched an obstacle";

/// Which completed runs fail their evaluation (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct RunRules {
    /// A completed run must end within the goal's tolerance (scenarios with a goal only).
    pub require_goal: bool,
    /// A run may touch an obstacle and still be scored.
    pub allow_contacts: bool,
}

impl Default for RunRules {
    /// The defaults: the goal is required and a touch fails.
    fn default() -> Self {
        RunRules {
            require_goal: true,
            allow_contacts: false,
        }
    }
}

impl RunRules {
    /// Rules that never fail a completed run (what an objective without rules does).
    pub const PERMISSIVE: RunRules = RunRules {
        require_goal: false,
        allow_contacts: true,
    };

    /// The rules of a `[pso]` table (each key defaults as [`RunRules::default`]).
    pub fn from_settings(s: &PsoSettings) -> Self {
        let d = RunRules::default();
        RunRules {
            require_goal: s.require_goal.unwrap_or(d.require_goal),
            allow_contacts: s.allow_contacts.unwrap_or(d.allow_contacts),
        }
    }

    /// Why a completed run fails these rules ([`CONTACT`], [`GOAL_MISSED`]); `None` when it
    /// passes. A touch is named before a missed goal.
    pub fn violation(&self, run: &RunSummary) -> Option<&'static str> {
        if !self.allow_contacts && touched(run) {
            return Some(CONTACT);
        }
        if self.require_goal && run.goal.as_ref().is_some_and(|g| !g.reached) {
            return Some(GOAL_MISSED);
        }
        None
    }
}

/// The run touched an obstacle: a collision-start event, or a minimum chassis clearance of
/// 0 m or less.
pub fn touched(run: &RunSummary) -> bool {
    run.contacts
        .as_ref()
        .is_some_and(|c| c.collisions > 0 || c.min_clearance <= 0.0)
}
