//! The range sensors: the scan schedule and the ray casts with their measurement noise.
//!
//! **Noise model.** Each ray of a scan with true range d (the exact cast, `max_range` when it
//! hits nothing) reads
//! - a spurious return, uniform in [0, d), with probability `spurious` (dust, a reflection:
//!   an early return that comes before the true surface, whether or not that would return);
//! - else nothing, `max_range`, with probability `dropout` (so a dropout reading has
//!   probability dropout · (1 − spurious));
//! - else d + σ z, z standard normal, clamped to [0, max_range] (σ = `noise_std`).
//!
//! The draws come from the world's one ChaCha8 stream (seeded by `seed`), ray by ray in
//! order, and only for the parts that are on: z when σ > 0 (Box–Muller, two uniforms), then
//! one uniform for the dropout when its rate is > 0, then one for the spurious return when its
//! rate is > 0 and a second one for its value when it fires. A world with only `noise_std`
//! draws exactly what it drew before the other two existed, so its readings are unchanged.
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rapier2d_f64::prelude::*;
use serde::ser::{Serialize, SerializeStruct, Serializer};

use super::World;
use crate::SensorParams;

/// Slack of the scan schedule, s: scan k is due at the first step ending at
/// t ≥ k/rate − `SCAN_TOLERANCE`, so that a step ending at k/rate up to the rounding of the
/// time sum casts it (1 ms steps at 20 Hz scan every 50th step).
pub const SCAN_TOLERANCE: f64 = 1e-9;

/// A standard normal sample (Box–Muller).
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

impl World {
    /// When scan `k` is due: k / rate less the schedule's slack, s (a division of the integer
    /// index, not a running sum, so the schedule does not drift).
    pub(super) fn scan_due_time(&self, k: u64) -> f64 {
        k as f64 / self.sensors.rate - SCAN_TOLERANCE
    }

    /// Cast a scan now and schedule the next one: the first index whose time is still ahead.
    /// Every scan time up to now is covered by this one (with rate > 1/dt several fall in one
    /// step; the float estimate skips them at once, the integer loop makes the choice exact).
    pub(super) fn scan(&mut self) {
        self.update_ranges();
        self.scan_pose = self.pose();
        self.scan_time = self.time;
        self.scans += 1;
        let estimate = ((self.time + SCAN_TOLERANCE) * self.sensors.rate).floor() as u64;
        let mut k = estimate.max(self.next_scan.saturating_add(1));
        while k < u64::MAX && self.scan_due_time(k) <= self.time {
            k += 1;
        }
        self.next_scan = k;
    }

    fn update_ranges(&mut self) {
        let body = &self.physics.bodies[self.chassis];
        let origin = body.translation();
        let theta = body.rotation().angle();
        let filter = QueryFilter::default().exclude_rigid_body(self.chassis);
        let query = self.physics.query_pipeline_with_filter(filter);
        let max = self.sensors.max_range;
        self.exact_ranges.clear();
        for &a in &self.ray_angles {
            let (s, c) = (theta + a).sin_cos();
            let ray = Ray::new(origin, Vector::new(c, s));
            let d = query
                .cast_ray(&ray, max, true)
                .map(|(_, toi)| toi.min(max))
                .unwrap_or(max);
            self.exact_ranges.push(d);
        }
        self.ranges.clear();
        for &d in &self.exact_ranges {
            let reading = noisy_reading(&self.sensors, d, &mut self.rng);
            self.ranges.push(reading);
        }
    }
}

/// One ray's reading for the true range `d` under the sensors' noise model (module doc):
/// draws from `rng` only for the parts whose rate or σ is > 0.
fn noisy_reading(sensors: &SensorParams, d: f64, rng: &mut ChaCha8Rng) -> f64 {
    let max = sensors.max_range;
    let gaussian = if sensors.noise_std > 0.0 {
        (d + sensors.noise_std * standard_normal(rng)).clamp(0.0, max)
    } else {
        d
    };
    let dropped = sensors.dropout > 0.0 && rng.random::<f64>() < sensors.dropout;
    if sensors.spurious > 0.0 && rng.random::<f64>() < sensors.spurious {
        // u ≤ 1 − 2⁻⁵³, so the rounded u·d is below d for every d > 0 (d − d·2⁻⁵³ lies
        // within half a spacing above the float next below d only when d is a power of two,
        // where it is that float exactly).
        return rng.random::<f64>() * d;
    }
    if dropped { max } else { gaussian }
}

impl Serialize for SensorParams {
    /// The fields in their declared order (what the derived `Deserialize` reads from a
    /// sequence); a human-readable format skips zero `dropout` and `spurious` rates (a
    /// binary one, whose structs are sequences, cannot skip a field).
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let readable = serializer.is_human_readable();
        let rates = [("dropout", self.dropout), ("spurious", self.spurious)];
        let written = rates.iter().filter(|r| !readable || r.1 != 0.0).count();
        let mut s = serializer.serialize_struct("SensorParams", 6 + written)?;
        s.serialize_field("count", &self.count)?;
        s.serialize_field("fov", &self.fov)?;
        s.serialize_field("max_range", &self.max_range)?;
        s.serialize_field("noise_std", &self.noise_std)?;
        for (key, rate) in rates {
            if readable && rate == 0.0 {
                s.skip_field(key)?;
            } else {
                s.serialize_field(key, &rate)?;
            }
        }
        s.serialize_field("seed", &self.seed)?;
        s.serialize_field("rate", &self.rate)?;
        s.end()
    }
}
