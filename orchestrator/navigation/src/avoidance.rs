//! Reactive obstacle avoidance (paper §3C) in the reference layer: from the range readings,
//! slow down and turn away near an obstacle, then resume the path or the next waypoint.
//!
//! The layer sits between the reference ([`fopid_robot::reference`]) and the two loops: each step it
//! takes the reference's (v_d, θ_d) and the plant's range readings and returns a possibly
//! modified (v_d, θ_d). With nothing in sight it returns the reference **unchanged, bit for
//! bit**, so an obstacle-free scenario runs exactly as without the layer.
//!
//! # Algorithm: the free corridor closest to the goal bearing
//! A forward-looking variant of the vector field histogram (Borenstein & Koren 1991) that
//! works on the geometry of the hit points instead of a polar histogram:
//!
//! 1. **Hit points.** The readings are the plant's last scan, cast from the scan pose
//!    (x_s, y_s, θ_s) and held until the next one (the world scans at `[world.sensors] rate`).
//!    Ray i (direction α_i from the heading, reading r_i) that hit something (r_i < max range)
//!    gives the obstacle point p_i = (x_s − x, y_s − y) + r_i (cos(θ_s + α_i), sin(θ_s + α_i))
//!    relative to the robot's current centre (x, y). For a scan cast at this very step the
//!    offset is zero and is not added, so p_i is computed exactly as r_i (cos, sin)(θ + α_i).
//!    Points farther than `lookahead + w` cannot matter (their free length is at least
//!    |p_i| − w) and are dropped: with an offset d, readings r_i ≥ `lookahead + w + |d|`.
//! 2. **Free length of a heading ψ.** The robot (a disc of radius R around its centre that
//!    contains the chassis) moving along u = (cos ψ, sin ψ) sweeps a corridor of half-width
//!    w = R + `safety_margin` + `buffer`. A point with forward distance f = p·u > 0 and
//!    lateral offset ℓ = |p × u| < w is first touched by the swept disc of radius w after
//!    f − √(w² − ℓ²); the free length F(ψ) is the smallest such distance (∞ if none).
//! 3. **Required length.** L = min(`lookahead`, d_goal), d_goal the distance to the current
//!    target of a waypoint reference (∞ for path tracking): a heading is *admissible* when
//!    F(ψ) ≥ L, i.e. the corridor is clear up to the lookahead or up to the target.
//! 4. **Goal first.** The goal bearing ψ_g is the reference's θ_d (for path planning, eq. 21's
//!    bearing to the current waypoint). If ψ_g is admissible the reference is kept; this is how
//!    the robot *resumes* the path or heads for the next waypoint once past an obstacle.
//! 5. **Otherwise turn away.** Among world-fixed candidate headings ψ_k = k·Δψ (Δψ =
//!    `heading_step_deg`) choose the admissible one minimising
//!    |wrap(ψ − ψ_g)| + `hysteresis`·|wrap(ψ − ψ_prev)|, ψ_prev the heading chosen before
//!    (ψ_g when not avoiding): the free direction closest to the goal, with a bias towards the
//!    side already chosen so that the robot does not dither in front of a symmetric obstacle
//!    (exact ties go to the left). `hysteresis` < 1 guarantees that the goal bearing wins as
//!    soon as it is admissible again. If no heading is admissible (boxed in), the one with the
//!    largest free length is taken. The search runs at the sensor rate: when a scan arrives,
//!    when avoiding starts, and at any step where the heading chosen since the last scan is
//!    no longer admissible; at the other steps that heading is held (a boxed-in fallback
//!    until the next scan). Steps 1, 4 and 6 run every step, so the goal bearing is resumed
//!    and the speed scaled at the step the corridor allows it. The hit points' trigonometry
//!    is computed once per scan.
//! 6. **Speed.** v_d is scaled by the nearest clearance c = min_i r_i − |d| − R (the
//!    triangle inequality makes min_i r_i − |d| a lower bound of the distance from the current
//!    centre to every point the scan saw; d = 0 for a fresh scan),
//!    s = clamp((c − `safety_margin`)/(`slow_distance` − `safety_margin`), `min_speed`, 1), and
//!    while turning away additionally by max(0, cos(ψ* − θ)), so the robot turns on the spot
//!    towards a heading more than 90° away instead of driving on into the obstacle.
//!    θ_d = θ + wrap(ψ* − θ), next to the current heading, so the azimuth loop (with
//!    `wrap_error`) turns the short way.
//!
//! The layer only acts when the reference asks to move forward (v_d > 0); a stopped reference
//! (a waypoint reference that has arrived) or a backward one passes through unchanged.
//!
//! # Limits
//! Purely reactive (no map, no memory of points out of sight): a concave trap deeper than the
//! lookahead (a U-shaped pocket facing the goal) can hold the robot in a limit cycle; the goal
//! then is not reached and the run ends at its time limit with `goal_reached = false` and the
//! reason. A gap is taken only if it is wider than 2w. See `docs/obstacles.md`.
use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::range_check::{OutOfRange, check_range};
use crate::signals::{PlantOutputs, Sensing};
use crate::signals::{ReferenceSample, wrap_angle};

/// Parameters of the avoidance layer; scenario table `[avoidance]` (its presence turns the
/// layer on).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AvoidanceParams {
    /// Clearance the robot must keep from every obstacle, m (also the scenario's pass
    /// criterion: the run's minimum clearance must stay above it). Default 0.1.
    pub safety_margin: f64,
    /// Extra width of the swept corridor beyond the safety margin, m: room for the heading
    /// loop's lag while turning. Default 0.1.
    pub buffer: f64,
    /// Length the corridor must be clear for a heading to be admissible, m. Default 1.5.
    pub lookahead: f64,
    /// Clearance below which the robot slows down, m (above `safety_margin`). Default 0.6.
    pub slow_distance: f64,
    /// Smallest speed factor when slowing down near an obstacle, in (0, 1]. Default 0.3.
    pub min_speed: f64,
    /// Spacing of the candidate headings, degrees. Default 2.
    pub heading_step_deg: f64,
    /// Weight of the previous heading in the choice, in [0, 1). Default 0.5.
    pub hysteresis: f64,
}

impl Default for AvoidanceParams {
    fn default() -> Self {
        AvoidanceParams {
            safety_margin: 0.1,
            buffer: 0.1,
            lookahead: 1.5,
            slow_distance: 0.6,
            min_speed: 0.3,
            heading_step_deg: 2.0,
            hysteresis: 0.5,
        }
    }
}

/// A bad `[avoidance]` value (section `avoidance`); the message names the key.
pub type AvoidanceError = OutOfRange;

impl AvoidanceParams {
    /// Check every parameter.
    pub fn validate(&self) -> Result<(), AvoidanceError> {
        let check = |name, value, ok, expected| check_range("avoidance", name, value, ok, expected);
        let p = self;
        check(
            "safety_margin",
            p.safety_margin,
            p.safety_margin >= 0.0,
            "≥ 0 m",
        )?;
        check("buffer", p.buffer, p.buffer >= 0.0, "≥ 0 m")?;
        check("lookahead", p.lookahead, p.lookahead > 0.0, "> 0 m")?;
        check(
            "slow_distance",
            p.slow_distance,
            p.slow_distance > p.safety_margin,
            "greater than safety_margin",
        )?;
        check(
            "min_speed",
            p.min_speed,
            p.min_speed > 0.0 && p.min_speed <= 1.0,
            "in (0, 1]",
        )?;
        check(
            "heading_step_deg",
            p.heading_step_deg,
            p.heading_step_deg >= 0.1 && p.heading_step_deg <= 45.0,
            "in [0.1, 45] degrees",
        )?;
        check(
            "hysteresis",
            p.hysteresis,
            (0.0..1.0).contains(&p.hysteresis),
            "in [0, 1)",
        )
    }
}

/// The avoidance layer in use: parameters, the candidate headings and what it remembers
/// between steps (the heading chosen last).
#[derive(Debug, Clone)]
pub struct Avoidance {
    params: AvoidanceParams,
    /// The reference's (x_ref, y_ref) is a target to reach (waypoints), not an ideal robot.
    target_reference: bool,
    /// (ψ_k, cos ψ_k, sin ψ_k) of the world-fixed candidate headings.
    candidates: Vec<(f64, f64, f64)>,
    /// Index of the scan `scan_hits` holds.
    scan_index: Option<u64>,
    /// The held scan's readings below the max range: (r_i, r_i cos(θ_s + α_i),
    /// r_i sin(θ_s + α_i)), computed once per scan.
    scan_hits: Vec<[f64; 3]>,
    /// Smallest reading of the held scan, m.
    scan_nearest: f64,
    /// Hit points of the held scan, relative to the robot's current centre (reused buffer).
    hits: Vec<[f64; 2]>,
    /// Heading chosen while avoiding, and whether it was admissible when chosen.
    previous: Option<(f64, bool)>,
}

/// What the layer did at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    /// The (possibly modified) reference.
    pub sample: ReferenceSample,
    /// True when the goal bearing was not admissible and the layer turned away.
    pub avoiding: bool,
}

impl Avoidance {
    /// The layer (checks the parameters); `target_reference` is true when the reference is a
    /// waypoint path whose targets the layer may skip past (the scenario's
    /// `[reference.waypoints]`), false for a time-indexed path-tracking reference.
    pub fn new(params: AvoidanceParams, target_reference: bool) -> Result<Self, AvoidanceError> {
        params.validate()?;
        let n = (360.0 / params.heading_step_deg).round().max(8.0) as usize;
        let candidates = (0..n)
            .map(|k| {
                let psi = TAU * k as f64 / n as f64;
                let (s, c) = psi.sin_cos();
                (psi, c, s)
            })
            .collect();
        Ok(Avoidance {
            params,
            target_reference,
            candidates,
            scan_index: None,
            scan_hits: Vec::with_capacity(64),
            scan_nearest: f64::INFINITY,
            hits: Vec::with_capacity(64),
            previous: None,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &AvoidanceParams {
        &self.params
    }

    /// Free length F(ψ) of the corridor of half-width `w` along (c, s), but only as far as
    /// needed: returns as soon as it is known to be below `limit` (then some value < limit).
    fn free_length(&self, c: f64, s: f64, w: f64, limit: f64) -> f64 {
        let mut free = f64::INFINITY;
        for p in &self.hits {
            let forward = p[0] * c + p[1] * s;
            if forward <= 0.0 {
                continue;
            }
            let lateral = (p[0] * s - p[1] * c).abs();
            if lateral < w {
                let d = (forward - (w * w - lateral * lateral).sqrt()).max(0.0);
                if d < free {
                    free = d;
                    if free < limit {
                        return free;
                    }
                }
            }
        }
        free
    }

    /// The candidate heading of step 5 (module docs) for the goal bearing `psi_g`, corridor
    /// half-width `w` and required length `need`, and whether it is admissible (false: the
    /// widest fallback).
    fn search(&self, psi_g: f64, w: f64, need: f64) -> (f64, bool) {
        let p = self.params;
        let psi_prev = self.previous.map_or(psi_g, |(psi, _)| psi);
        let mut best: Option<(f64, f64)> = None; // (cost, ψ)
        let mut widest = (f64::NEG_INFINITY, psi_g, f64::INFINITY); // (free, ψ, cost)
        for &(psi, c, s) in &self.candidates {
            let off_goal = wrap_angle(psi - psi_g);
            // Exact ties go to the left (positive offset).
            let cost =
                off_goal.abs() + p.hysteresis * wrap_angle(psi - psi_prev).abs() - 1e-9 * off_goal;
            let free = self.free_length(c, s, w, need);
            if free >= need {
                if best.is_none_or(|(b, _)| cost < b) {
                    best = Some((cost, psi));
                }
            } else if best.is_none() && (free > widest.0 || (free == widest.0 && cost < widest.2)) {
                widest = (free, psi, cost);
            }
        }
        best.map_or((widest.1, false), |(_, psi)| (psi, true))
    }

    /// Apply the layer to the reference `base` for a robot with outputs `out` and the range
    /// scan `sensing`, cast from `sensing.scan_pose` (see the module docs).
    pub fn apply(
        &mut self,
        base: &ReferenceSample,
        out: &PlantOutputs,
        sensing: &Sensing<'_>,
    ) -> Decision {
        let unchanged = Decision {
            sample: *base,
            avoiding: false,
        };
        if base.v_d.is_nan() || base.v_d <= 0.0 {
            self.previous = None;
            return unchanged;
        }
        let p = self.params;
        let radius = sensing.body_radius;
        let w = radius + p.safety_margin + p.buffer;
        let reach = p.lookahead + w;
        // Where the robot has moved since the scan was cast: zero for a scan of this step,
        // then the hit points are exactly r (cos, sin)(θ + α) as for a scan from here.
        let scan = sensing.scan_pose;
        let offset = [scan.x - out.x, scan.y - out.y];
        let moved = offset[0] != 0.0 || offset[1] != 0.0;
        let shift = if moved {
            offset[0].hypot(offset[1])
        } else {
            0.0
        };
        let new_scan = self.scan_index != Some(sensing.scan_index);
        if new_scan {
            self.scan_index = Some(sensing.scan_index);
            self.scan_hits.clear();
            self.scan_nearest = f64::INFINITY;
            for (&r, &a) in sensing.ranges.iter().zip(sensing.ray_angles) {
                self.scan_nearest = self.scan_nearest.min(r);
                if r < sensing.max_range {
                    let (s, c) = (scan.theta + a).sin_cos();
                    self.scan_hits.push([r, r * c, r * s]);
                }
            }
        }
        let nearest = self.scan_nearest;
        self.hits.clear();
        for &[r, x, y] in &self.scan_hits {
            if r < reach + shift {
                self.hits.push(if moved {
                    [x + offset[0], y + offset[1]]
                } else {
                    [x, y]
                });
            }
        }
        // Nearest reading less the distance moved: no seen point is closer to the robot now.
        let nearest_now = if moved { nearest - shift } else { nearest };
        let clearance = nearest_now - radius;
        let slow = ((clearance - p.safety_margin) / (p.slow_distance - p.safety_margin))
            .clamp(p.min_speed, 1.0);
        let d_goal = if self.target_reference {
            (base.x_ref - out.x).hypot(base.y_ref - out.y)
        } else {
            f64::INFINITY
        };
        let need = p.lookahead.min(d_goal);
        let psi_g = base.theta_d;
        let (sg, cg) = psi_g.sin_cos();
        if self.hits.is_empty() || self.free_length(cg, sg, w, need) >= need {
            self.previous = None;
            if slow >= 1.0 {
                return unchanged;
            }
            let mut sample = *base;
            sample.v_d *= slow;
            return Decision {
                sample,
                avoiding: false,
            };
        }
        // The candidate search runs when a scan arrives, when avoiding starts, and when the
        // heading held since then is no longer admissible (a fallback heading is held until
        // the next scan); in between the held heading stands.
        let held = self.previous.filter(|&(psi, admissible)| {
            !new_scan
                && (!admissible || {
                    let (s, c) = psi.sin_cos();
                    self.free_length(c, s, w, need) >= need
                })
        });
        let psi = match held {
            Some((psi, _)) => psi,
            None => {
                let chosen = self.search(psi_g, w, need);
                self.previous = Some(chosen);
                chosen.0
            }
        };
        let turn = wrap_angle(psi - out.theta);
        let mut sample = *base;
        sample.theta_d = out.theta + turn;
        sample.v_d = base.v_d * slow * turn.cos().max(0.0);
        Decision {
            sample,
            avoiding: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> ReferenceSample {
        ReferenceSample {
            v_d: 0.25,
            theta_d: 0.0,
            x_ref: 10.0,
            y_ref: 0.0,
        }
    }

    /// Rays every 10° over 350°, all reading `max` except those given.
    fn scan(max: f64, hits: &[(usize, f64)]) -> (Vec<f64>, Vec<f64>) {
        let angles: Vec<f64> = (0..36)
            .map(|i| (-175.0 + 10.0 * i as f64).to_radians())
            .collect();
        let mut ranges = vec![max; 36];
        for &(i, r) in hits {
            ranges[i] = r;
        }
        (ranges, angles)
    }

    /// A scan of the 4 m sensors of a 0.42 m disc robot, cast at the origin facing +x (the
    /// pose of `PlantOutputs::default()`: a scan of this step).
    fn sensing<'a>(ranges: &'a [f64], angles: &'a [f64]) -> Sensing<'a> {
        Sensing {
            ranges,
            ray_angles: angles,
            scan_pose: rapier_world::Pose::default(),
            scan_index: 0,
            max_range: 4.0,
            body_radius: 0.42,
        }
    }

    /// Between scans the heading chosen at the last search is held, although the goal
    /// bearing moved (a search would now pick another heading); a new scan searches again,
    /// and so does a step at which the held heading's corridor is blocked (the robot moved
    /// so that a seen point lies in it). The truth is step 2's geometry: the heading a search
    /// picks is the one of a fresh layer given the same inputs.
    #[test]
    fn headings_are_searched_per_scan_and_held_between() {
        let p = AvoidanceParams::default();
        let (ranges, angles) = scan(4.0, &[(17, 1.0), (18, 1.0)]);
        let s0 = sensing(&ranges, &angles);
        let here = PlantOutputs::default();
        let mut a = Avoidance::new(p, true).unwrap();
        let first = a.apply(&base(), &here, &s0).sample.theta_d;
        // The goal bearing turns 30° right, still blocked: a search (hysteresis towards the
        // held heading included) now passes the points on the right, the held heading stays.
        let turned = ReferenceSample {
            theta_d: -30f64.to_radians(),
            ..base()
        };
        let searched = {
            let mut fresh = a.clone();
            fresh.scan_index = None;
            fresh.apply(&turned, &here, &s0).sample.theta_d
        };
        assert_ne!(
            searched, first,
            "the test needs a search that moves the heading"
        );
        assert_eq!(a.apply(&turned, &here, &s0).sample.theta_d, first);
        // The next scan (same readings, index 1): searched again.
        let s1 = Sensing {
            scan_index: 1,
            ..sensing(&ranges, &angles)
        };
        assert_eq!(a.apply(&turned, &here, &s1).sample.theta_d, searched);
        // Same scan, the robot moved 0.5 m left: the held corridor (heading `searched`) now
        // runs into the seen points, so the layer searches at once.
        let moved = PlantOutputs {
            y: 0.5,
            ..PlantOutputs::default()
        };
        let held = a.previous.unwrap().0;
        let (sn, cs) = held.sin_cos();
        let w = 0.42 + p.safety_margin + p.buffer;
        let mut probe = a.clone();
        probe.hits = vec![
            [(5f64.to_radians()).cos(), (5f64.to_radians()).sin() - 0.5],
            [(5f64.to_radians()).cos(), -(5f64.to_radians()).sin() - 0.5],
        ];
        assert!(probe.free_length(cs, sn, w, p.lookahead) < p.lookahead);
        let after = a.apply(&turned, &moved, &s1).sample.theta_d;
        let mut fresh = a.clone();
        fresh.scan_index = None;
        fresh.previous = Some((held, true));
        assert_eq!(after, fresh.apply(&turned, &moved, &s1).sample.theta_d);
        assert_ne!(a.previous.unwrap().0, held, "a new heading was chosen");
    }

    #[test]
    fn nothing_in_sight_passes_the_reference_through_bit_for_bit() {
        let mut a = Avoidance::new(AvoidanceParams::default(), true).unwrap();
        let (ranges, angles) = scan(4.0, &[]);
        let s = sensing(&ranges, &angles);
        let d = a.apply(&base(), &PlantOutputs::default(), &s);
        assert_eq!(d.sample, base());
        assert!(!d.avoiding);
    }

    /// Checks that `d` avoids two points 1 m ahead at ±5° by the closest heading on the left
    /// whose corridor clears them: clearing the +5° point needs ψ − 5° ≥ asin(w / 1 m) (the
    /// point is at 1 m, so the corridor clears it once its lateral offset reaches w), within
    /// one heading step. Returns the chosen heading, degrees.
    fn assert_passes_the_points_at_5_degrees_on_the_left(p: &AvoidanceParams, d: &Decision) -> f64 {
        assert!(d.avoiding);
        let w = 0.42 + p.safety_margin + p.buffer;
        let needed = 5.0 + (w / 1.0_f64).asin().to_degrees();
        let chosen = d.sample.theta_d.to_degrees();
        assert!(
            chosen >= needed && chosen < needed + p.heading_step_deg + 1e-9,
            "{chosen} vs {needed}"
        );
        chosen
    }

    /// A wall point straight ahead at 1 m: the straight corridor is blocked; the chosen
    /// heading is the closest one whose corridor clears the point, i.e. the smallest ψ with
    /// lateral offset sin ψ · 1 m ≥ w (geometry of step 2), on the left (tie rule).
    #[test]
    fn a_point_ahead_is_passed_on_the_left_at_the_geometric_angle() {
        let p = AvoidanceParams::default();
        let mut a = Avoidance::new(p, true).unwrap();
        // Ray 17 points at −5°, ray 18 at +5°: put one point at 1 m, −5°… and one at +5°.
        let (ranges, angles) = scan(4.0, &[(17, 1.0), (18, 1.0)]);
        let s = sensing(&ranges, &angles);
        let d = a.apply(&base(), &PlantOutputs::default(), &s);
        let chosen = assert_passes_the_points_at_5_degrees_on_the_left(&p, &d);
        // Slowed: nearest clearance 1 − 0.42 = 0.58 m < slow_distance, and cos of the turn.
        let slow = (0.58 - 0.1) / (0.6 - 0.1);
        let expect = 0.25 * slow * chosen.to_radians().cos();
        assert!((d.sample.v_d - expect).abs() < 1e-12, "{}", d.sample.v_d);
    }

    /// The same two points (1 m from the robot at ±5°) seen in a scan held from an earlier
    /// pose: cast from (−0.4, 0.3) facing 0.7 rad, rays aimed at the points with the readings
    /// |P − S|. Placed from the scan pose, the points are the ones of the previous test, so
    /// the layer must take the same geometric heading and the same speed (nearest reading
    /// less the distance moved: the clearance bound of step 6).
    #[test]
    fn a_held_scan_is_placed_from_its_scan_pose() {
        let p = AvoidanceParams::default();
        let scan_pose = rapier_world::Pose {
            x: -0.4,
            y: 0.3,
            theta: 0.7,
        };
        let points = [5f64.to_radians(), -5f64.to_radians()].map(|b| [b.cos(), b.sin()]);
        let (mut ranges, mut angles) = (Vec::new(), Vec::new());
        for q in points {
            let (dx, dy) = (q[0] - scan_pose.x, q[1] - scan_pose.y);
            ranges.push(dx.hypot(dy));
            angles.push(dy.atan2(dx) - scan_pose.theta);
        }
        let held = Sensing {
            scan_pose,
            scan_index: 3,
            ..sensing(&ranges, &angles)
        };
        let mut a = Avoidance::new(p, true).unwrap();
        let d = a.apply(&base(), &PlantOutputs::default(), &held);
        let chosen = assert_passes_the_points_at_5_degrees_on_the_left(&p, &d);
        let moved = 0.4_f64.hypot(0.3);
        let nearest = ranges.iter().copied().fold(f64::INFINITY, f64::min);
        let slow = ((nearest - moved - 0.42 - 0.1) / (0.6 - 0.1)).clamp(p.min_speed, 1.0);
        let expect = 0.25 * slow * chosen.to_radians().cos();
        assert!((d.sample.v_d - expect).abs() < 1e-12, "{}", d.sample.v_d);
        // Read as if cast from the current pose instead, the points would lie elsewhere and
        // the corridor straight ahead would be free.
        let here = Sensing {
            scan_pose: rapier_world::Pose::default(),
            ..held
        };
        let mut b = Avoidance::new(p, true).unwrap();
        assert!(!b.apply(&base(), &PlantOutputs::default(), &here).avoiding);
    }

    #[test]
    fn a_stopped_reference_is_never_steered() {
        let mut a = Avoidance::new(AvoidanceParams::default(), true).unwrap();
        let (ranges, angles) = scan(4.0, &[(17, 0.5), (18, 0.5)]);
        let s = sensing(&ranges, &angles);
        let stopped = ReferenceSample { v_d: 0.0, ..base() };
        assert_eq!(
            a.apply(&stopped, &PlantOutputs::default(), &s).sample,
            stopped
        );
    }

    #[test]
    fn bad_parameters_are_named() {
        let d = AvoidanceParams::default();
        for (bad, name) in [
            (
                AvoidanceParams {
                    hysteresis: 1.0,
                    ..d
                },
                "hysteresis",
            ),
            (
                AvoidanceParams {
                    slow_distance: 0.05,
                    ..d
                },
                "slow_distance",
            ),
        ] {
            assert_eq!(bad.validate().unwrap_err().name, name);
        }
    }
}
