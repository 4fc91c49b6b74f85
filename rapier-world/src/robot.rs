//! The robot's physical parameters, the seven of the paper's eq. 9–11 (§7, after Altamiro
//! 2004), and an optional DC motor per wheel: one type for the paper's linear model (eq. 14)
//! and for this crate's world.
use serde::{Deserialize, Serialize};

/// A robot parameter outside its accepted range; names it as in the `[robot]` table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("robot parameter {name} = {value} is out of range: {expected}")]
pub struct ParameterError {
    /// Parameter name (`M`, `Iv`, `Iw`, `l`, `r`, `c`, `k`, or `motor.KEY` of `[robot.motor]`).
    pub name: &'static str,
    /// The rejected value.
    pub value: f64,
    /// What is accepted.
    pub expected: &'static str,
}

/// Physical parameters of the robot (paper eq. 9–11, §7); the scenario table `[robot]` with
/// the keys `M`, `Iv`, `Iw`, `l`, `r`, `c`, `k` (every key optional, unknown keys rejected) and
/// the optional table `[robot.motor]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotParameters {
    /// Robot mass M, kg (eq. 10). Paper: 24.
    #[serde(rename = "M")]
    pub mass: f64,
    /// Yaw moment of inertia about the centre of gravity Iv, kg m² (eq. 9). Paper: 0.4732.
    #[serde(rename = "Iv")]
    pub inertia_v: f64,
    /// Moment of inertia of one wheel about its axle Iw, kg m² (eq. 11). Paper: 0.0198.
    #[serde(rename = "Iw")]
    pub inertia_w: f64,
    /// Lever arm l of the wheel forces in eq. 9, m: the **half-track** (each wheel sits at
    /// distance l from the centre; see the crate docs for the derivation). Paper: 0.36.
    pub l: f64,
    /// Wheel radius r, m (eq. 11). Paper: 0.057.
    pub r: f64,
    /// Viscous friction factor c of a wheel, kg m²/s (eq. 11: c φ̇ is a torque, so that
    /// a1 = −2c/(Mr² + 2Iw) is in 1/s). Paper: 0.15833.
    pub c: f64,
    /// Driving gain factor k (eq. 11): wheel torque per unit input, N m. Paper: 1.7. Not
    /// used when `motor` is present (the motor's G k_t / R takes its place).
    pub k: f64,
    /// A geared DC motor per wheel (`[robot.motor]`, [`crate::DcMotor`]): the wheel inputs
    /// become terminal voltages. Absent: the paper's ideal torque source k u (eq. 11).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor: Option<crate::DcMotor>,
}

/// The range a robot parameter must lie in (besides being finite).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// > 0 (M, Iv, l, r).
    Positive,
    /// ≥ 0 (Iw, c; not both 0).
    NonNegative,
    /// ≠ 0 (k).
    NonZero,
}

/// One of the seven parameters of eq. 9–11 by its name in the `[robot]` table (also the
/// RobotWorld FMU's variable name): how to read and write it, and its range.
#[derive(Debug, Clone, Copy)]
pub struct RobotField {
    /// The `[robot]` key: `M`, `Iv`, `Iw`, `l`, `r`, `c` or `k`.
    pub name: &'static str,
    /// The value in a parameter set.
    pub get: fn(&RobotParameters) -> f64,
    /// The place of the value in a parameter set.
    pub slot: fn(&mut RobotParameters) -> &mut f64,
    /// The accepted range ([`RobotParameters::validate`]).
    pub range: Range,
}

/// The [`RobotField`] of the `[robot]` key `$name` stored in the field `$field`, accepted in
/// `$range` (the field is named once, so the read and the write cannot point at two fields).
macro_rules! robot_field {
    ($name:literal, $field:ident, $range:ident) => {
        RobotField {
            name: $name,
            get: |p| p.$field,
            slot: |p| &mut p.$field,
            range: Range::$range,
        }
    };
}

impl RobotParameters {
    /// The seven parameters of eq. 9–11 in the `[robot]` table's order: M, Iv, Iw, l, r, c, k.
    pub const FIELDS: [RobotField; 7] = [
        robot_field!("M", mass, Positive),
        robot_field!("Iv", inertia_v, Positive),
        robot_field!("Iw", inertia_w, NonNegative),
        robot_field!("l", l, Positive),
        robot_field!("r", r, Positive),
        robot_field!("c", c, NonNegative),
        robot_field!("k", k, NonZero),
    ];

    /// The parameter named `name` in the `[robot]` table, if it is one of the seven.
    pub fn field(name: &str) -> Option<&'static RobotField> {
        Self::FIELDS.iter().find(|f| f.name == name)
    }
}

impl Default for RobotParameters {
    /// The paper's values (§7, after Altamiro 2004).
    fn default() -> Self {
        RobotParameters {
            mass: 24.0,
            inertia_v: 0.4732,
            inertia_w: 0.0198,
            l: 0.36,
            r: 0.057,
            c: 0.15833,
            k: 1.7,
            motor: None,
        }
    }
}

impl RobotParameters {
    /// Check every parameter; the error names the first bad one.
    ///
    /// Every value must be finite; M, Iv, l, r > 0; Iw ≥ 0 and c ≥ 0 with Iw + c > 0; k ≠ 0.
    /// The paper's exact discretisation of eq. 14 needs only M r² + 2Iw > 0 and
    /// Iv r² + 2Iw l² > 0, which M, Iv, r > 0 give even for massless, frictionless wheels.
    /// The world's trapezoidal step of eq. 11 divides by Iw/dt + c/2, so a wheel needs inertia
    /// or friction (Iw + c > 0). k = 0 (and l = 0 for the azimuth) would leave the robot
    /// uncontrollable (b1 = b2 = 0).
    pub fn validate(&self) -> Result<(), ParameterError> {
        for range in [Range::Positive, Range::NonNegative] {
            for field in Self::FIELDS.iter().filter(|f| f.range == range) {
                let value = (field.get)(self);
                let (ok, expected) = match range {
                    Range::Positive => (value > 0.0, "a finite number > 0"),
                    Range::NonNegative => (value >= 0.0, "a finite number >= 0"),
                    Range::NonZero => continue,
                };
                if !(value.is_finite() && ok) {
                    return Err(ParameterError {
                        name: field.name,
                        value,
                        expected,
                    });
                }
            }
        }
        if self.inertia_w == 0.0 && self.c == 0.0 {
            return Err(ParameterError {
                name: "c",
                value: self.c,
                expected: "> 0 when Iw = 0 (a wheel needs inertia or friction)",
            });
        }
        for field in Self::FIELDS.iter().filter(|f| f.range == Range::NonZero) {
            let value = (field.get)(self);
            if !(value.is_finite() && value != 0.0) {
                return Err(ParameterError {
                    name: field.name,
                    value,
                    expected: "a finite non-zero number",
                });
            }
        }
        if let Some(motor) = &self.motor {
            motor.validate()?;
        }
        Ok(())
    }

    /// a1 = −2c/(Mr² + 2Iw) (eq. 14), 1/s.
    pub fn a1(&self) -> f64 {
        -2.0 * self.c / (self.mass * self.r * self.r + 2.0 * self.inertia_w)
    }

    /// a2 = −2cl²/(Iv r² + 2Iw l²) (eq. 14), 1/s.
    pub fn a2(&self) -> f64 {
        let l2 = self.l * self.l;
        -2.0 * self.c * l2 / (self.inertia_v * self.r * self.r + 2.0 * self.inertia_w * l2)
    }

    /// b1 = kr/(Mr² + 2Iw) (eq. 14), m/s² per unit input.
    pub fn b1(&self) -> f64 {
        self.k * self.r / (self.mass * self.r * self.r + 2.0 * self.inertia_w)
    }

    /// b2 = +krl/(Iv r² + 2Iw l²) (eq. 14), rad/s² per unit input, with the sign that makes
    /// eq. 9 hold (the paper prints a minus sign; u_r > u_l must turn the robot
    /// counter-clockwise).
    pub fn b2(&self) -> f64 {
        let l2 = self.l * self.l;
        self.k * self.r * self.l / (self.inertia_v * self.r * self.r + 2.0 * self.inertia_w * l2)
    }
}
