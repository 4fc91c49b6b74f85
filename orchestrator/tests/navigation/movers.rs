//! Moving obstacles: the tracker against discs moved analytically and rays cast analytically
//! at them (the truth is the disc's own centre, velocity and radius), static worlds that must
//! never hold a mover, and the navigator's prediction of a mover in its admissibility check.

use std::f64::consts::TAU;

use fopid_navigation::tracking::Track;
use fopid_navigation::{MapSource, Navigator};
use fopid_robot::plant::{PlantOutputs, Sensing};
use fopid_robot::reference::ReferenceSample;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rapier_world::{Pose, WorldDescription};

use super::mapping::{cast, mapping_world, ray_circle, standard_normal};
use super::navigator::navigator;
use super::square_arena;

/// A disc moving at constant velocity.
#[derive(Debug, Clone, Copy)]
struct Disc {
    start: [f64; 2],
    velocity: [f64; 2],
    radius: f64,
}

impl Disc {
    fn at(&self, t: f64) -> [f64; 2] {
        [
            self.start[0] + self.velocity[0] * t,
            self.start[1] + self.velocity[1] * t,
        ]
    }
}

/// The scan period, s (20 Hz, the sensors' default rate).
const PERIOD: f64 = 0.05;

/// The robot's pose at time t.
type Motion = fn(f64) -> Pose;

fn standing(_: f64) -> Pose {
    Pose {
        x: 0.0,
        y: 0.0,
        theta: 0.0,
    }
}

fn driving(t: f64) -> Pose {
    Pose {
        x: -1.0 + 0.25 * t,
        y: 0.0,
        theta: 0.0,
    }
}

/// `rays` rays all round, 4 m range.
fn all_round(world: WorldDescription, rays: usize) -> WorldDescription {
    WorldDescription {
        sensors: rapier_world::SensorParams {
            count: rays,
            fov: TAU * (rays - 1) as f64 / rays as f64,
            ..Default::default()
        },
        ..world
    }
}

/// A navigator driving towards `target` that is handed one scan every [`PERIOD`] for
/// `duration`: rays cast analytically at the world and the discs from the robot's pose
/// (`motion`), with Gaussian noise of `noise` m. Calls `each` after every scan.
#[allow(clippy::too_many_arguments)]
fn scan_run(
    world: &WorldDescription,
    map: MapSource,
    motion: Motion,
    discs: &[Disc],
    duration: f64,
    noise: f64,
    mut each: impl FnMut(f64, &Navigator),
) -> Navigator {
    let target = [4.0, 0.0];
    let mut nav = navigator(world, map, target);
    let angles = world.sensors.ray_angles();
    let max_range = world.sensors.max_range;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let scans = (duration / PERIOD).round() as u64;
    for n in 0..=scans {
        let t = n as f64 * PERIOD;
        let pose = motion(t);
        let o = [pose.x, pose.y];
        let ranges: Vec<f64> = angles
            .iter()
            .map(|&a| {
                let heading = pose.theta + a;
                let d = [heading.cos(), heading.sin()];
                let mut r = cast(world, o, heading, max_range);
                for disc in discs {
                    if let Some(hit) = ray_circle(o, d, disc.at(t), disc.radius) {
                        r = r.min(hit);
                    }
                }
                if noise > 0.0 {
                    r = (r + noise * standard_normal(&mut rng)).clamp(0.0, max_range);
                }
                r
            })
            .collect();
        let sensing = Sensing {
            ranges: &ranges,
            ray_angles: &angles,
            scan_pose: pose,
            scan_index: n,
            max_range,
            body_radius: 0.42,
        };
        let out = PlantOutputs {
            v: 0.0,
            theta: pose.theta,
            omega: 0.0,
            x: pose.x,
            y: pose.y,
        };
        let base = ReferenceSample {
            v_d: 0.25,
            theta_d: 0.0,
            x_ref: target[0],
            y_ref: target[1],
        };
        nav.command(t, &base, &out, Some(&sensing));
        each(t, &nav);
    }
    nav
}

/// The mover track nearest to `p`, if any.
fn mover_near(nav: &Navigator, p: [f64; 2]) -> Option<&Track> {
    nav.tracks().iter().filter(|t| t.is_mover()).min_by(|a, b| {
        let d = |t: &Track| (t.position[0] - p[0]).hypot(t.position[1] - p[1]);
        d(a).total_cmp(&d(b))
    })
}

/// The five discs every tracking test drives past: crossing the robot's way, coming at it,
/// leaving it, diagonal, and slow (0.2 m/s).
const CASES: [(&str, Disc); 5] = [
    (
        "crossing",
        Disc {
            start: [2.0, -2.0],
            velocity: [0.0, 0.5],
            radius: 0.3,
        },
    ),
    (
        "approaching",
        Disc {
            start: [3.0, 0.8],
            velocity: [-0.5, 0.0],
            radius: 0.3,
        },
    ),
    (
        "leaving",
        Disc {
            start: [1.2, 0.6],
            velocity: [0.4, 0.2],
            radius: 0.25,
        },
    ),
    (
        "diagonal",
        Disc {
            start: [-3.0, -1.0],
            velocity: [0.4, 0.3],
            radius: 0.4,
        },
    ),
    (
        "slow",
        Disc {
            start: [1.5, -1.5],
            velocity: [0.0, 0.2],
            radius: 0.3,
        },
    ),
];

/// A disc at constant velocity, scanned without noise by a robot standing or driving, on both
/// maps: the truth is the disc's own centre, velocity and radius.
/// - It is a confirmed mover within 2.5 s: three scans to confirm (`fopid_navigation::tracking::CONFIRM_HITS`), and the
///   evidence of motion once its points lie on cells seen free before (the slow disc moves its
///   own radius, 0.3 m, in 1.5 s at 0.2 m/s).
/// - From 1 s after it is first a mover: the track's centre within 0.1 m of the disc's (a
///   third of the smallest radius; a scan sees only the near half of the disc, and the cluster
///   is pushed back by half its extent), its disc covering the true disc (the track's radius
///   at least the centre error plus the disc's radius: the check the navigator relies on), and
///   its speed within 0.2 m/s of the truth (the filter's velocity from centres that shift as
///   the visible arc turns with the bearing).
#[test]
fn a_disc_at_constant_velocity_is_tracked_as_a_mover_that_covers_it() {
    let world = all_round(
        WorldDescription {
            arena: Some(square_arena(5.0)),
            ..WorldDescription::default()
        },
        180,
    );
    for (motion, moving) in [(standing as Motion, "standing"), (driving, "driving")] {
        for (name, disc) in CASES {
            for map in [MapSource::Sensed, MapSource::Known] {
                let mut first = None;
                let mut worst = (0.0_f64, 0.0_f64, f64::NEG_INFINITY);
                scan_run(&world, map, motion, &[disc], 6.0, 0.0, |t, nav| {
                    let truth = disc.at(t);
                    let Some(m) = mover_near(nav, truth) else {
                        return;
                    };
                    let since = *first.get_or_insert(t);
                    if t - since < 1.0 {
                        return;
                    }
                    let position = (m.position[0] - truth[0]).hypot(m.position[1] - truth[1]);
                    let velocity =
                        (m.velocity[0] - disc.velocity[0]).hypot(m.velocity[1] - disc.velocity[1]);
                    worst.0 = worst.0.max(position);
                    worst.1 = worst.1.max(velocity);
                    worst.2 = worst.2.max(position + disc.radius - m.radius);
                });
                let case = format!("{name} disc, robot {moving}, {map:?} map");
                let first = first.unwrap_or_else(|| panic!("{case}: never a mover"));
                assert!(first <= 2.5, "{case}: a mover only at {first:.2} s");
                let (position, velocity, uncovered) = worst;
                assert!(position <= 0.1, "{case}: centre {position:.3} m off");
                assert!(velocity <= 0.2, "{case}: velocity {velocity:.3} m/s off");
                assert!(
                    uncovered <= 0.0,
                    "{case}: the track's disc leaves {uncovered:.3} m of the disc uncovered"
                );
            }
        }
    }
}

/// Static structure never becomes a mover: the mapping world (walls, a pillar, a box) driven
/// through for 16 s on a weaving line, exact and with 2 cm of range noise, on both maps. A
/// false mover would keep its hits out of the sensed map and make the robot give way to a
/// wall.
#[test]
fn a_static_world_never_holds_a_mover() {
    let world = all_round(mapping_world(), 180);
    for map in [MapSource::Sensed, MapSource::Known] {
        for noise in [0.0, 0.02] {
            let weaving = |t: f64| Pose {
                x: -2.0 + 0.25 * t,
                y: 0.3 * (t * 0.5).sin(),
                theta: 0.0,
            };
            let mut seen = 0;
            let nav = scan_run(&world, map, weaving, &[], 16.0, noise, |_, nav| {
                seen = seen.max(nav.tracks().iter().filter(|m| m.is_mover()).count());
            });
            assert_eq!(
                (seen, nav.summary().movers),
                (0, 0),
                "{map:?} map, noise {noise} m: a wall or pillar became a mover"
            );
        }
    }
}
