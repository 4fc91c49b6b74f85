//! The generator: reproducible worlds, other seeds other worlds, and every tier of its
//! documented shape.

use fopid_navigation::PlanError;
use fopid_navigation::grid::Rect;
use fopid_navigation::grid::point_segment_distance;
use fopid_studies::navbench::generate::PILLAR_RADIUS;
use fopid_studies::navbench::{self, GeneratedWorld, NavbenchRequest, RobotClass, Tier};
use rapier_world::{Arena, Chassis, Motion, Obstacle, Pose};

use super::{P, Solid, distance_to, solid, worlds};

fn geometry(w: &GeneratedWorld) -> (Arena, Vec<Obstacle>, Pose, P) {
    (w.arena, w.all_obstacles(), w.start, w.goal)
}

/// The same seed gives the same worlds whatever the thread count and whatever else is
/// generated; another seed gives other worlds.
#[test]
fn generation_is_reproducible_and_seeds_differ() {
    let base = NavbenchRequest {
        threads: 1,
        ..super::request(&RobotClass::ALL, 31, 2)
    };
    let a = navbench::generate_worlds(&base, &|_| {}).unwrap();
    let b = navbench::generate_worlds(
        &NavbenchRequest {
            threads: 2,
            ..base.clone()
        },
        &|_| {},
    )
    .unwrap();
    assert_eq!(a, b);
    let subset = navbench::generate_worlds(
        &NavbenchRequest {
            classes: vec![RobotClass::Box],
            tiers: vec![Tier::Trap],
            ..base.clone()
        },
        &|_| {},
    )
    .unwrap();
    let same: Vec<&GeneratedWorld> = a
        .iter()
        .filter(|w| w.class == RobotClass::Box && w.tier == Tier::Trap)
        .collect();
    assert_eq!(subset.iter().collect::<Vec<_>>(), same);
    let c = navbench::generate_worlds(&NavbenchRequest { seed: 32, ..base }, &|_| {}).unwrap();
    for (x, y) in a.iter().zip(&c) {
        assert_eq!(x.id, y.id);
        assert_ne!(geometry(x), geometry(y), "{}", x.id);
    }
    // Worlds of one request differ from each other too.
    for (k, x) in a.iter().enumerate() {
        for y in &a[..k] {
            assert_ne!(geometry(x), geometry(y), "{} and {}", x.id, y.id);
        }
    }
}

fn bounds(o: &Obstacle) -> Rect {
    let pts = match solid(o) {
        Solid::Poly(v) => v,
        Solid::Disc(c, r) => vec![[c[0] - r, c[1] - r], [c[0] + r, c[1] + r]],
    };
    Rect::bounding(pts)
}

/// Whether the straight segment start → goal passes through an obstacle (samples every mm).
fn line_hits(w: &GeneratedWorld, pred: impl Fn(&Obstacle) -> bool) -> bool {
    let (a, b) = ([w.start.x, w.start.y], w.goal);
    let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / 0.001).ceil() as usize;
    (0..=n).any(|s| {
        let f = s as f64 / n as f64;
        let p = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
        w.obstacles
            .iter()
            .filter(|o| pred(o))
            .any(|o| distance_to(o, p) == 0.0)
    })
}

/// Every obstacle of `w` is a pillar of radius 0.075 m on one 0.15 m lattice (its offsets
/// from the first pillar are whole multiples of the spacing).
fn assert_pillar_lattice(w: &GeneratedWorld) {
    let Some(Obstacle::Circle { center: c0, .. }) = w.obstacles.first() else {
        panic!("{}: no pillar first", w.id)
    };
    for o in &w.obstacles {
        let Obstacle::Circle { center, radius, .. } = o else {
            panic!("{}: {o:?}", w.id)
        };
        assert_eq!(*radius, PILLAR_RADIUS);
        for d in [center[0] - c0[0], center[1] - c0[1]] {
            let cells = d / (2.0 * PILLAR_RADIUS);
            assert!((cells - cells.round()).abs() < 1e-6, "{}: {d}", w.id);
        }
    }
}

/// The tiers' documented shapes: the doorway's width in its class's range and the straight
/// line blocked by its wall; the trap's closed end across the straight line; pillars of
/// radius 0.075 m on a 0.15 m lattice; unsolvable worlds with free ends and no path.
#[test]
fn tiers_have_their_documented_shape() {
    for w in worlds(&RobotClass::ALL, 9, 3) {
        let fp = w.class.footprint();
        match w.tier {
            Tier::Doorway => {
                assert_eq!(w.obstacles.len(), 2, "{}", w.id);
                let (p, q) = (bounds(&w.obstacles[0]), bounds(&w.obstacles[1]));
                let gap = (q.x_min - p.x_max)
                    .max(p.x_min - q.x_max)
                    .max(q.y_min - p.y_max)
                    .max(p.y_min - q.y_max);
                let pass = fp.pass_width();
                assert!(
                    gap >= pass + 0.2 - 1e-9 && gap <= pass + 0.5 + 1e-9,
                    "{}: {gap}",
                    w.id
                );
                assert!(
                    line_hits(&w, |_| true),
                    "{}: the doorway is on the line",
                    w.id
                );
            }
            Tier::Trap => {
                let bottom = |o: &Obstacle| o.given_name() == Some("trap_bottom");
                assert!(line_hits(&w, bottom), "{}: the line misses the trap", w.id);
            }
            Tier::Barn => {
                // The 11 × 4.5 m arena of the tier's documentation (in either orientation),
                // the start facing along its long axis, at most 35 % of the 40 × 30 field's
                // lattice points filled, every pillar on the 0.15 m lattice of the field.
                let a = &w.arena;
                let (lx, ly) = (a.x_max - a.x_min, a.y_max - a.y_min);
                let along_x = lx > ly;
                let (long, short) = if along_x { (lx, ly) } else { (ly, lx) };
                assert!(
                    (long - 11.0).abs() < 1e-9 && (short - 4.5).abs() < 1e-9,
                    "{}",
                    w.id
                );
                let (s, c) = w.start.theta.sin_cos();
                let along = if along_x { c.abs() } else { s.abs() };
                assert!(
                    (along - 1.0).abs() < 1e-9,
                    "{}: θ = {}",
                    w.id,
                    w.start.theta
                );
                assert!(w.obstacles.len() as f64 <= 0.35 * 1200.0, "{}", w.id);
                assert_pillar_lattice(&w);
            }
            Tier::Pillars => assert_pillar_lattice(&w),
            Tier::Unsolvable => assert_eq!(w.label.verdict, Some(PlanError::NoPath)),
            Tier::Corridor | Tier::Mixed => assert!(w.label.optimal_path.len() > 2, "{}", w.id),
            Tier::Dynamic => assert_dynamic(&w),
        }
    }
}

/// The circumscribed radius of the footprint (chassis + safety margin): a disc's radius, a
/// box's half-diagonal.
fn footprint_radius(w: &GeneratedWorld) -> f64 {
    match w.class.footprint() {
        Chassis::Disc { radius } => radius,
        Chassis::Box {
            half_length,
            half_width,
        } => half_length.hypot(half_width),
    }
}

/// The centre of an obstacle's circumscribed circle: a circle's or box's centre, a polygon's
/// circumcentre (of its first three vertices; the test below checks that every vertex lies on
/// that circle).
fn bounding_centre(o: &Obstacle) -> P {
    match o {
        Obstacle::Circle { center, .. } | Obstacle::Box { center, .. } => *center,
        Obstacle::Polygon { vertices: v, .. } => {
            let (a, b, c) = (v[0], v[1], v[2]);
            let d = 2.0 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]));
            let n = |p: P| p[0] * p[0] + p[1] * p[1];
            let centre = [
                (n(a) * (b[1] - c[1]) + n(b) * (c[1] - a[1]) + n(c) * (a[1] - b[1])) / d,
                (n(a) * (c[0] - b[0]) + n(b) * (a[0] - c[0]) + n(c) * (b[0] - a[0])) / d,
            ];
            let r = (a[0] - centre[0]).hypot(a[1] - centre[1]);
            for p in v {
                assert!(((p[0] - centre[0]).hypot(p[1] - centre[1]) - r).abs() < 1e-9);
            }
            centre
        }
    }
}

/// Whether segments p–q and r–s cross (strictly, by orientation signs).
fn segments_cross(p: P, q: P, r: P, s: P) -> bool {
    let orient = |a: P, b: P, c: P| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    orient(p, q, r) * orient(p, q, s) < 0.0 && orient(r, s, p) * orient(r, s, q) < 0.0
}

/// A `dynamic` world as documented (docs/navbench.md): 2–5 fixed obstacles, one centred on
/// the straight line (its circumscribed circle's centre, 35–65 % of the way); 1–8 discs of radius 0.1–0.25 m at 0.2–0.8 m/s whose motions cycle through
/// constant velocity, waypoints and random walk; every mover starting at least 1 m + its
/// radius + the footprint's from the start and the goal, inside the arena and off every fixed
/// obstacle (exact shapes); a waypoints mover going back and forth once along an axis-aligned
/// segment that crosses the straight line, kept as clear along its whole length.
fn assert_dynamic(w: &GeneratedWorld) {
    let id = &w.id;
    assert!(
        (2..=5).contains(&w.obstacles.len()),
        "{id}: {}",
        w.obstacles.len()
    );
    assert!(w.obstacles.iter().all(|o| o.motion().is_none()), "{id}");
    let start = [w.start.x, w.start.y];
    let on_line = w.obstacles.iter().any(|o| {
        let c = bounding_centre(o);
        let (d, e) = (
            [w.goal[0] - start[0], w.goal[1] - start[1]],
            [c[0] - start[0], c[1] - start[1]],
        );
        let f = (d[0] * e[0] + d[1] * e[1]) / (d[0] * d[0] + d[1] * d[1]);
        point_segment_distance(c, start, w.goal) < 1e-9 && (0.35 - 1e-9..=0.65 + 1e-9).contains(&f)
    });
    assert!(
        on_line,
        "{id}: no fixed obstacle centred on the straight line"
    );
    assert!(
        (1..=8).contains(&w.movers.len()),
        "{id}: {}",
        w.movers.len()
    );
    assert!(w.label.optimal_path.len() > 2, "{id}");
    let kinds = ["constant_velocity", "waypoints", "random_walk"];
    let reach = footprint_radius(w);
    let a = w.arena;
    for (k, m) in w.movers.iter().enumerate() {
        let Obstacle::Circle { center, radius, .. } = m else {
            panic!("{id}: mover {k} is not a disc: {m:?}")
        };
        let (c, r) = (*center, *radius);
        assert!((0.1..=0.25).contains(&r), "{id}: mover {k} radius {r}");
        let motion = m.motion().expect("a mover moves");
        assert_eq!(motion.kind(), kinds[k % 3], "{id}: mover {k}");
        let speed = match motion {
            Motion::ConstantVelocity { velocity } => velocity[0].hypot(velocity[1]),
            Motion::Waypoints { speed, .. } => *speed,
            Motion::RandomWalk { max_speed, .. } => *max_speed,
        };
        assert!(
            (0.2 - 1e-12..=0.8).contains(&speed),
            "{id}: mover {k} speed {speed}"
        );
        // Its path: the segment to the far end and back for waypoints, else its start.
        let far = match motion {
            Motion::Waypoints { points, .. } => {
                assert_eq!(points.len(), 1, "{id}: mover {k}");
                let f = points[0];
                assert!(
                    f[0] == c[0] || f[1] == c[1],
                    "{id}: {c:?} → {f:?} not axis-aligned"
                );
                assert!(
                    segments_cross(c, f, start, w.goal),
                    "{id}: mover {k} does not cross the straight line"
                );
                f
            }
            _ => c,
        };
        let need = 1.0 + r + reach;
        for end in [start, w.goal] {
            let d = point_segment_distance(end, c, far);
            assert!(
                d >= need - 1e-9,
                "{id}: mover {k} {d} m from {end:?} < {need}"
            );
        }
        let n = ((far[0] - c[0]).hypot(far[1] - c[1]) / 0.01)
            .ceil()
            .max(1.0) as usize;
        for s in 0..=n {
            let f = s as f64 / n as f64;
            let p = [c[0] + f * (far[0] - c[0]), c[1] + f * (far[1] - c[1])];
            assert!(
                p[0] - r >= a.x_min
                    && p[0] + r <= a.x_max
                    && p[1] - r >= a.y_min
                    && p[1] + r <= a.y_max,
                "{id}: mover {k} leaves the arena at {p:?}"
            );
            for o in &w.obstacles {
                assert!(
                    distance_to(o, p) >= r,
                    "{id}: mover {k} overlaps {o:?} at {p:?}"
                );
            }
        }
    }
}
