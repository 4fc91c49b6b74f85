//! The wheels' grip as a bound on the two loops' outputs, in the rapier world.
//!
//! # Derivation
//! Each wheel carries half the weight, N = M g / 2, and its ground force D_i is limited to μ N
//! (the rapier world's friction limit, `WorldDescription::max_wheel_force`). Without slip the
//! world follows eq. 14, so M v̇ = D_r + D_l and I_v ω̇ = l (D_r − D_l) (eq. 9–10) give, with
//! u_r = u_v + u_φ and u_l = u_v − u_φ (eq. 16–17), for a robot at rest (v = ω = 0)
//!
//! ```text
//! D_r = M b1 u_v + (I_v/l) b2 u_φ = (k/r) (α_v u_v + α_φ u_φ),  D_l likewise with −u_φ,
//! α_v = M r² / (M r² + 2 I_w),   α_φ = I_v r² / (I_v r² + 2 I_w l²)
//! ```
//!
//! (the rest of the torque k u_i spins the wheel itself). Neither wheel slips when
//!
//! ```text
//! α_v a_v + α_φ a_φ ≤ u_grip = μ M g r / (2 k)        (a = a loop's limit, max(|u_min|, u_max))
//! ```
//!
//! A heading loop whose table sets no limit gets its share of the grip: the rest, (u_grip −
//! α_v a_v)/α_φ, when `[velocity]` sets a_v, else half, a_φ = u_grip/(2 α_φ). Without a limit a
//! turn in place asks more than the grip, the wheels slip, and the heading loop spins a light
//! robot: the box robot of `pillar_field_box` (M = 17 kg, r = 0.098 m, l = 0.185 m,
//! I_v = 0.63 kg m², the paper's I_w, k) has u_grip = 3.85, α_φ = 0.817, a_φ = 2.35, where the
//! unlimited template gains asked |u| ≈ 200 and spun it at 17–22 rad/s. The paper's robot,
//! whose wheels hold most of its yaw inertia (α_φ = 0.231), gets a_φ = 6.85.
//!
//! In a static world the velocity loop keeps its table's limit (none by default): a saturated
//! velocity loop asks both wheels alike, so when they slide they slide together and the robot
//! does not turn; limiting it to its half of the grip (a_v = 2.38 for the paper's robot) slowed
//! the box robot in the navigation benchmark's pillar fields (median time ratio 1.52 against
//! 1.18, sensed map, seed 0) for no fewer contacts.
//!
//! In a world with moving obstacles a velocity loop whose table sets no limit gets the rest of
//! the grip, a_v = (u_grip − α_φ a_φ)/α_v ([`GripShare::velocity`]). A mover can push the
//! robot: while it does, the speed error of a robot told to stand is the mover's speed, the
//! unlimited loop's fractional integral winds up far beyond what the wheels can pass to the
//! ground, and once the push ends it unwinds along its power-law memory, so the robot "at
//! rest" creeps at centimetres per second for seconds, moving when the next mover arrives.
//! Bounded at the grip, the controllers' conditional integration holds the integral while
//! the output is saturated. Limits a scenario sets that ask more than the grip together,
//! α_v a_v + α_φ a_φ > u_grip, are warned about, naming the keys.
//!
//! The bound is exact at rest. Moving at v, ω the viscous terms of eq. 14 add
//! (M a1 v ± (I_v/l) a2 ω)/2 to D_r, D_l (for the paper's robot at 0.5 m/s, 16 N of its
//! μN = 94 N): braking from speed against the limit can still slide a wheel briefly.
//!
//! With `[robot.motor]` the outputs are voltages and the motor bounds them (±V_max); the grip
//! then bounds the torque, G k_t min(V_max/R, i_max) against μ N r, which a warning reports
//! (the driver's `current_limit` is the knob).
//!
//! The paper's model (eq. 14) has no friction limit: there the outputs stay unlimited.
use rapier_world::WorldDescription;

/// The grip's share of the heading loop, and the warnings that the scenario's limits ask
/// more than the grip.
#[derive(Debug, Clone, PartialEq)]
pub struct GripShare {
    /// Default |u| limit of the azimuth loop (used where `[azimuth]` sets no `u_min`/`u_max`).
    pub azimuth: f64,
    /// The rest of the grip a velocity loop gets in a world with moving obstacles where
    /// `[velocity]` sets no `u_min`/`u_max`, (u_grip − α_φ a_φ)/α_v; `None` when the velocity
    /// table sets a limit or the heading loop leaves no grip.
    pub velocity: Option<f64>,
    /// What the scenario asks beyond the grip, naming the keys; empty when it fits.
    pub warnings: Vec<String>,
}

/// The grip of a robot at rest in the loops' units (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grip {
    /// u_grip = μ M g r / (2 k): the wheel input whose whole torque k u_i would reach the
    /// ground at the friction limit μ N.
    pub u_grip: f64,
    /// α_v = M r² / (M r² + 2 I_w): the share of a velocity input that reaches the ground.
    pub alpha_v: f64,
    /// α_φ = I_v r² / (I_v r² + 2 I_w l²): the share of an azimuth input that does.
    pub alpha_phi: f64,
}

impl Grip {
    /// The grip of the robot of `world` on its ground (μ, g).
    pub fn new(world: &WorldDescription) -> Self {
        let robot = &world.robot;
        let (m, r, l, iv, iw) = (
            robot.mass,
            robot.r,
            robot.l,
            robot.inertia_v,
            robot.inertia_w,
        );
        Grip {
            u_grip: world.max_wheel_force() * r / robot.k.abs(),
            alpha_v: m * r * r / (m * r * r + 2.0 * iw),
            alpha_phi: iv * r * r / (iv * r * r + 2.0 * iw * l * l),
        }
    }
}

/// The magnitude a table's `u_min`/`u_max` allow: max(|u_min|, |u_max|), `None` when it sets
/// neither.
fn table_limit(u_min: Option<f64>, u_max: Option<f64>) -> Option<f64> {
    match (u_min, u_max) {
        (None, None) => None,
        (a, b) => Some(a.unwrap_or(0.0).abs().max(b.unwrap_or(0.0).abs())),
    }
}

/// The heading loop's share of the grip (see the module docs): `velocity` and `azimuth` are
/// each table's (`u_min`, `u_max`) as written; `derivation` spells u_grip out for the warnings.
pub fn share(
    grip: Grip,
    velocity: (Option<f64>, Option<f64>),
    azimuth: (Option<f64>, Option<f64>),
    derivation: &str,
) -> GripShare {
    let Grip {
        u_grip,
        alpha_v,
        alpha_phi,
    } = grip;
    let (a_v, a_phi) = (
        table_limit(velocity.0, velocity.1),
        table_limit(azimuth.0, azimuth.1),
    );
    let mut warnings = Vec::new();
    let used = alpha_v * a_v.unwrap_or(0.0) + alpha_phi * a_phi.unwrap_or(0.0);
    if used > u_grip * (1.0 + 1e-9) {
        let asked = match (a_v, a_phi) {
            (Some(v), Some(phi)) => format!("[velocity] and [azimuth] u_min/u_max (±{v}, ±{phi})"),
            (Some(v), None) => format!("[velocity] u_min/u_max (±{v})"),
            (None, Some(phi)) => format!("[azimuth] u_min/u_max (±{phi})"),
            (None, None) => unreachable!("nothing is used without a limit"),
        };
        warnings.push(format!(
            "{asked} ask a wheel at rest for α_v·a_v + α_φ·a_φ = {used:.4} (α_v = {alpha_v:.3}, \
             α_φ = {alpha_phi:.3}), more than its grip u_grip = {derivation} = {u_grip:.4}: the \
             wheels slip"
        ));
    }
    // The heading loop without a limit gets the rest of the grip, or half of it when the
    // velocity loop has none (or already asks for all of it: the warning above says so).
    let left = u_grip - alpha_v * a_v.unwrap_or(0.0);
    let azimuth = match (a_v, a_phi) {
        (_, Some(phi)) => phi,
        (Some(_), None) if left > 0.5 * u_grip => left / alpha_phi,
        _ => u_grip / (2.0 * alpha_phi),
    };
    let rest = u_grip - alpha_phi * azimuth;
    let velocity = (a_v.is_none() && rest > 0.0).then(|| rest / alpha_v);
    GripShare {
        azimuth,
        velocity,
        warnings,
    }
}

/// With `[robot.motor]`: the warning when the motor's stall torque at the wheel,
/// G k_t min(V_max/R, i_max), exceeds the grip torque μ N r (see the module docs).
pub fn motor_warning(world: &WorldDescription) -> Option<String> {
    let motor = world.robot.motor.as_ref()?;
    let stall = motor.stall_torque(motor.v_max);
    let grip = world.max_wheel_force() * world.robot.r;
    (stall > grip * (1.0 + 1e-9)).then(|| {
        format!(
            "[robot.motor] stalls at {stall:.4} N m per wheel (G k_t min(v_max/R, current_limit)), \
             more than the grip torque μ M g r / 2 = {grip:.4} N m: the wheels slip when the \
             loops saturate (a current_limit of at most {:.4} A keeps them gripping)",
            grip / (motor.gear_ratio * motor.torque_constant)
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier_world::RobotParameters;

    /// The default world (μ = 0.8, g = 9.81) with `robot`.
    fn world(robot: RobotParameters) -> WorldDescription {
        WorldDescription {
            robot,
            ..WorldDescription::default()
        }
    }

    fn box_robot() -> RobotParameters {
        RobotParameters {
            mass: 17.0,
            r: 0.098,
            l: 0.185,
            inertia_v: 0.63,
            ..RobotParameters::default()
        }
    }

    /// The box robot of `pillar_field_box` (M = 17, r = 0.098, l = 0.185, I_v = 0.63, the
    /// paper's I_w = 0.0198 and k = 1.7; μ = 0.8, g = 9.81): u_grip = 0.8·17·9.81·0.098/(2·1.7)
    /// = 3.8455 (its scenario file derives 3.85 by hand), α_φ = 0.63·0.098²/(0.63·0.098² +
    /// 2·0.0198·0.185²) = 0.8170; the paper's robot: u_grip = 3.1577, α_φ = 0.2305.
    #[test]
    fn the_grip_is_the_closed_form() {
        let g = Grip::new(&world(box_robot()));
        assert!((g.u_grip - 3.8455).abs() < 1e-4, "{g:?}");
        assert!((g.alpha_phi - 0.8170).abs() < 1e-4, "{g:?}");
        let p = Grip::new(&world(RobotParameters::default()));
        assert!((p.u_grip - 3.1577).abs() < 1e-4, "{p:?}");
        assert!((p.alpha_phi - 0.2305).abs() < 1e-4, "{p:?}");
        assert!(
            (p.alpha_v - 24.0 * 0.057f64.powi(2) / (24.0 * 0.057f64.powi(2) + 0.0396)).abs()
                < 1e-12
        );
    }

    /// The α factors are the ground's share of a wheel torque by eq. 9–10 and 14: the ground
    /// force D_r = M v̇/2 + I_v ω̇/(2 l) for the accelerations eq. 14 gives at rest.
    #[test]
    fn the_alphas_are_the_ground_force_of_eq_14() {
        let p = box_robot();
        let g = Grip::new(&world(p));
        let (u_v, u_phi) = (0.7, -0.4);
        let (vdot, wdot) = (p.b1() * 2.0 * u_v, p.b2() * 2.0 * u_phi);
        let d_r = p.mass * vdot / 2.0 + p.inertia_v * wdot / (2.0 * p.l);
        let d_r_alpha = p.k / p.r * (g.alpha_v * u_v + g.alpha_phi * u_phi);
        assert!((d_r - d_r_alpha).abs() < 1e-12, "{d_r} vs {d_r_alpha}");
    }

    /// The heading loop's default keeps α_v·|u_v| + α_φ·|u_φ| ≤ u_grip when the velocity loop
    /// is limited; limits that ask more are warned about, naming the keys.
    #[test]
    fn the_heading_share_never_asks_more_than_the_grip() {
        let g = Grip {
            u_grip: 4.0,
            alpha_v: 0.5,
            alpha_phi: 0.25,
        };
        let s = share(g, (None, None), (None, None), "g");
        assert_eq!(s.azimuth, 8.0);
        assert!(s.warnings.is_empty());
        let s = share(g, (None, None), (Some(-1.0), Some(4.0)), "g");
        assert_eq!(s.azimuth, 4.0);
        // 0.5·2 + 0.25·12 = 4: the rest of the grip.
        let s = share(g, (Some(-2.0), None), (None, None), "g");
        assert_eq!(s.azimuth, 12.0);
        assert!(s.warnings.is_empty());
        // A velocity loop that takes more than half: the heading loop keeps half its own.
        let s = share(g, (None, Some(9.0)), (None, None), "g");
        assert_eq!(s.azimuth, 8.0);
        assert!(
            s.warnings[0].starts_with("[velocity] u_min/u_max (±9)"),
            "{:?}",
            s.warnings
        );
        let s = share(g, (None, Some(6.0)), (None, Some(5.0)), "g");
        assert!(s.warnings[0].contains("= 4.2500"), "{:?}", s.warnings);
        let s = share(g, (None, Some(4.0)), (Some(-8.0), None), "g");
        assert!(s.warnings.is_empty());
    }
}
