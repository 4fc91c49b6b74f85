//! The signals that flow between the plant, the navigator and the two loops: what a plant
//! reports ([`PlantOutputs`], eq. 5 and 14; [`Sensing`], the range scan of §3C;
//! [`ContactSummary`]) and what the reference layer asks of the loops ([`ReferenceSample`],
//! v_d and θ_d of eq. 18–19).

/// Wrap an angle to (−π, π] (the controller core's [`fopid_fmu::core::wrap_to_pi`], so the
/// master's e_θ is the azimuth controller's error bit for bit).
pub fn wrap_angle(x: f64) -> f64 {
    fopid_fmu::core::wrap_to_pi(x)
}

/// What the reference asks for at one time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceSample {
    /// Desired velocity v_d, m/s (eq. 18).
    pub v_d: f64,
    /// Desired azimuth θ_d, rad (eq. 19), continuous.
    pub theta_d: f64,
    /// Reference position x (ideal robot or current target), m.
    pub x_ref: f64,
    /// Reference position y, m.
    pub y_ref: f64,
}

/// What a plant with range sensors sees (paper §3C): the readings of the last scan, held
/// between scans, and where the robot was when the scan was cast.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensing<'a> {
    /// Range readings, m (at most `max_range`), in the order of `ray_angles`, measured from
    /// `scan_pose`.
    pub ranges: &'a [f64],
    /// Ray directions relative to the heading at `scan_pose`, rad (counter-clockwise
    /// positive).
    pub ray_angles: &'a [f64],
    /// The robot's pose when the scan was cast (centre, continuous heading): ray i left
    /// (x, y) at θ + `ray_angles[i]`.
    pub scan_pose: rapier_world::Pose,
    /// Index of the scan (0 for the one cast when the plant was built); it changes exactly
    /// when a new scan is cast.
    pub scan_index: u64,
    /// A reading of `max_range` means "nothing seen", m.
    pub max_range: f64,
    /// Radius of a disc around the ray origin (the robot's centre) that contains the whole
    /// chassis, m.
    pub body_radius: f64,
}

/// Collision bookkeeping of a plant with obstacles.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSummary {
    /// Number of collision-start events so far (chassis starts touching an obstacle).
    pub collisions: u64,
    /// How many of them were passive: a moving obstacle touched the robot while it stood
    /// still ([`rapier_world::PASSIVE_SPEED`]); `None` in a world without moving obstacles.
    pub passive_collisions: Option<u64>,
    /// The first collision: (time in s, obstacle name).
    pub first_collision: Option<(f64, String)>,
    /// Smallest chassis–obstacle distance seen so far (start included), m; ∞ with no
    /// obstacle at all.
    pub min_clearance: f64,
}

/// What a plant reports at the current time (the master reads it at the start of a step).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantOutputs {
    /// Linear velocity v of the robot, m/s (eq. 10, 14 row 1).
    pub v: f64,
    /// Azimuth θ (the paper's φ in eq. 9, 14), rad, continuous (not wrapped).
    pub theta: f64,
    /// Azimuth rate ω = θ̇, rad/s (eq. 5).
    pub omega: f64,
    /// Position x of the robot's reference point, m (eq. 5).
    pub x: f64,
    /// Position y of the robot's reference point, m (eq. 5).
    pub y: f64,
}

impl PlantOutputs {
    /// True when every output is finite.
    pub fn is_finite(&self) -> bool {
        self.v.is_finite()
            && self.theta.is_finite()
            && self.omega.is_finite()
            && self.x.is_finite()
            && self.y.is_finite()
    }
}
