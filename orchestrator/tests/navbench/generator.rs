//! The generator: reproducible worlds, other seeds other worlds, and every tier of its
//! documented shape.

use fopid_navigation::PlanError;
use fopid_navigation::grid::Rect;
use fopid_studies::navbench::generate::PILLAR_RADIUS;
use fopid_studies::navbench::{self, GeneratedWorld, NavbenchRequest, RobotClass, Tier};
use rapier_world::{Arena, Obstacle, Pose};

use super::{P, Solid, distance_to, solid, worlds};

fn geometry(w: &GeneratedWorld) -> (Arena, Vec<Obstacle>, Pose, P) {
    (w.arena, w.obstacles.clone(), w.start, w.goal)
}

/// The same seed gives the same worlds whatever the thread count and whatever else is
/// generated; another seed gives other worlds.
#[test]
fn generation_is_reproducible_and_seeds_differ() {
    let base = NavbenchRequest {
        worlds_per_tier: 2,
        seed: 31,
        threads: 1,
        ..NavbenchRequest::default()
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
        }
    }
}
