//! The units of `RobotWorld.fmu` and `Navigator.fmu` (`<UnitDefinitions>`, FMI 2.0 §2.2.2),
//! defined once; each model lists the ones its variables use.
use fopid_fmu::fmi2::description::Unit;

/// The unit `name` = kg^`kg` · m^`m` · s^`s` · rad^`rad` (its `<BaseUnit>` exponents).
const fn unit(name: &'static str, kg: i32, m: i32, s: i32, rad: i32) -> Unit {
    Unit {
        kg,
        m,
        s,
        rad,
        ..Unit::named(name)
    }
}

/// `1`: a dimensionless quantity (the loop outputs u_v, u_φ and the wheel inputs).
pub const DIMENSIONLESS: Unit = unit("1", 0, 0, 0, 0);
/// `m`.
pub const METRE: Unit = unit("m", 0, 1, 0, 0);
/// `rad`.
pub const RADIAN: Unit = unit("rad", 0, 0, 0, 1);
/// `m/s`.
pub const METRE_PER_SECOND: Unit = unit("m/s", 0, 1, -1, 0);
/// `rad/s`.
pub const RADIAN_PER_SECOND: Unit = unit("rad/s", 0, 0, -1, 1);
/// `kg` (the mass M, eq. 10).
pub const KILOGRAM: Unit = unit("kg", 1, 0, 0, 0);
/// `kg.m2` (the moments of inertia Iv, Iw, eq. 9 and 11).
pub const KILOGRAM_METRE2: Unit = unit("kg.m2", 1, 2, 0, 0);
/// `kg.m2/s` (the viscous friction c, eq. 11).
pub const KILOGRAM_METRE2_PER_SECOND: Unit = unit("kg.m2/s", 1, 2, -1, 0);
/// `N.m` (the torque per unit input k, eq. 11).
pub const NEWTON_METRE: Unit = unit("N.m", 1, 2, -2, 0);
