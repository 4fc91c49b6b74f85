//! The units of `RobotWorld.fmu` and `Navigator.fmu` (`<UnitDefinitions>`, FMI 2.0 §2.2.2),
//! defined once; each model lists the ones its variables use.
use fopid_fmu::fmi2::description::Unit;

/// `1`: a dimensionless quantity (the loop outputs u_v, u_φ and the wheel inputs).
pub const DIMENSIONLESS: Unit = Unit::named("1");
/// `m`.
pub const METRE: Unit = Unit {
    m: 1,
    ..Unit::named("m")
};
/// `rad`.
pub const RADIAN: Unit = Unit {
    rad: 1,
    ..Unit::named("rad")
};
/// `m/s`.
pub const METRE_PER_SECOND: Unit = Unit {
    m: 1,
    s: -1,
    ..Unit::named("m/s")
};
/// `rad/s`.
pub const RADIAN_PER_SECOND: Unit = Unit {
    rad: 1,
    s: -1,
    ..Unit::named("rad/s")
};
/// `kg` (the mass M, eq. 10).
pub const KILOGRAM: Unit = Unit {
    kg: 1,
    ..Unit::named("kg")
};
/// `kg.m2` (the moments of inertia Iv, Iw, eq. 9 and 11).
pub const KILOGRAM_METRE2: Unit = Unit {
    kg: 1,
    m: 2,
    ..Unit::named("kg.m2")
};
/// `kg.m2/s` (the viscous friction c, eq. 11).
pub const KILOGRAM_METRE2_PER_SECOND: Unit = Unit {
    kg: 1,
    m: 2,
    s: -1,
    ..Unit::named("kg.m2/s")
};
/// `N.m` (the torque per unit input k, eq. 11).
pub const NEWTON_METRE: Unit = Unit {
    kg: 1,
    m: 2,
    s: -2,
    ..Unit::named("N.m")
};
