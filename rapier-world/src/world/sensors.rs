//! The range sensors: the scan schedule and the ray casts with their measurement noise.
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rapier2d_f64::prelude::*;

use super::World;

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
            let noisy = if self.sensors.noise_std > 0.0 {
                (d + self.sensors.noise_std * standard_normal(&mut self.rng)).clamp(0.0, max)
            } else {
                d
            };
            self.ranges.push(noisy);
        }
    }
}
