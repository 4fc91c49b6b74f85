//! The sensed map and the hits of a noisy sensor: the model follows the sensor's spec
//! (`LogOdds::for_sensors`, `HitFilter::for_sensors`). With Gaussian noise a reading within
//! 5σ of the maximum range is no return; with spurious returns a cell takes a second hit to
//! be believed occupied, a single hit is freed by any ray through its cell, and a return
//! from inside the chassis is no hit. Checked on hand-placed rays and on scans of the rapier
//! world's own sensors, whose exact ranges tell which returns were spurious.

use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, PI};

use fopid_navigation::grid::{GridGeometry, HitFilter, OccupancyGrid};
use fopid_navigation::{CellState, LogOdds, SensedGrid};
use rapier_world::{Arena, Chassis, Obstacle, Pose, SensorParams, World, WorldDescription};

use super::rect;

#[test]
fn the_sensor_spec_sets_the_model() {
    let exact = SensorParams::default();
    assert_eq!(LogOdds::for_sensors(&exact), LogOdds::default());
    assert_eq!(LogOdds::default().occupied_above, 0.0);
    assert_eq!(LogOdds::default().no_return_margin, 0.0);
    // Dropouts are free rays: the default model.
    let dropouts = SensorParams {
        dropout: 0.2,
        ..exact
    };
    assert_eq!(LogOdds::for_sensors(&dropouts), LogOdds::default());
    // Gaussian noise: 5σ below the maximum range is no return.
    let gaussian = LogOdds::for_sensors(&SensorParams {
        noise_std: 0.03,
        ..exact
    });
    assert!((gaussian.no_return_margin - 0.15).abs() < 1e-15);
    assert_eq!(gaussian.occupied_above, 0.0);
    // Spurious returns: a second hit confirms.
    let spurious = SensorParams {
        spurious: 0.01,
        ..exact
    };
    assert_eq!(
        LogOdds::for_sensors(&spurious),
        LogOdds {
            occupied_above: 0.85,
            ..LogOdds::default()
        }
    );
    // Returns from inside the chassis are dropped only for a sensor that makes spurious
    // returns.
    let disc = Chassis::Disc { radius: 0.42 };
    assert_eq!(HitFilter::for_sensors(&exact, disc), HitFilter::default());
    assert_eq!(HitFilter::for_sensors(&dropouts, disc).body, None);
    assert_eq!(HitFilter::for_sensors(&spurious, disc).body, Some(disc));
}

/// A return at `range` along `angle` from the heading is inside a disc of 0.42 m below that
/// range, inside a 0.5 × 0.4 m box when |range·cos| < 0.25 and |range·sin| < 0.2. The box's
/// corner direction atan(0.2/0.25) splits its side (limit 0.2/sin a) from its front
/// (0.25/cos a). Readings at the max range are never hits; without a body every other is.
#[test]
fn returns_from_inside_the_chassis_are_not_hits() {
    let disc = HitFilter {
        body: Some(Chassis::Disc { radius: 0.42 }),
    };
    assert!(!disc.is_hit(1.0, 0.41, 4.0));
    assert!(
        disc.is_hit(1.0, 0.42, 4.0),
        "on the outline: an obstacle can touch it"
    );
    assert!(disc.is_hit(-2.0, 3.99, 4.0));
    assert!(!disc.is_hit(0.0, 4.0, 4.0));
    let b = HitFilter {
        body: Some(Chassis::Box {
            half_length: 0.25,
            half_width: 0.2,
        }),
    };
    let corner = (0.2f64).atan2(0.25);
    for a in [0.0, 0.3, corner - 0.01, PI] {
        let front = 0.25 / a.cos().abs();
        assert!(!b.is_hit(a, front - 1e-3, 4.0), "{a}");
        assert!(b.is_hit(a, front + 1e-3, 4.0), "{a}");
    }
    for a in [corner + 0.01, FRAC_PI_2, -FRAC_PI_2, 2.2] {
        let side = 0.2 / a.sin().abs();
        assert!(!b.is_hit(a, side - 1e-3, 4.0), "{a}");
        assert!(b.is_hit(a, side + 1e-3, 4.0), "{a}");
    }
    let none = HitFilter::default();
    assert!(none.is_hit(0.0, 0.0, 4.0) && none.is_hit(0.0, 0.1, 4.0));
    assert!(!none.is_hit(0.0, 4.0, 4.0));
}

/// A 20 × 20 m arena (walls beyond the 4 m range) with one pillar 2 m ahead, the robot at
/// rest at its centre, 72 rays, σ = 0.03 m, 20 scans. A ray that hits nothing reads
/// clamp(4 + σz) < 4 with probability 1/2: on the default map those are hits on a ring 4 m
/// around the robot. With the sensor's model a reading within 5σ of the range is no return,
/// and a miss reads below that with probability Φ(−5) = 2.9·10⁻⁷ (about 1300 misses here: the
/// chance of even one is below 10⁻³): no believed cell lies more than 0.5 m from the pillar,
/// and the pillar is still mapped: the rays lie at odd multiples of 2.5° from the heading, so
/// four of them (±2.5°, ±7.5°) are within asin(0.3/2) = 8.6° of the pillar's bearing, and
/// each maps at least the cell its readings pile up in.
/// `count` rays over `fov` reaching 4 m with Gaussian noise σ = 0.03 m (seed `seed`), a scan
/// every step of 1 ms.
fn gaussian_sensors(count: usize, fov: f64, seed: u64) -> SensorParams {
    SensorParams {
        count,
        fov,
        max_range: 4.0,
        noise_std: 0.03,
        seed,
        rate: 1000.0,
        ..SensorParams::default()
    }
}

#[test]
fn a_noisy_miss_is_no_return() {
    let desc = WorldDescription {
        arena: Some(Arena {
            x_min: -10.0,
            y_min: -10.0,
            x_max: 10.0,
            y_max: 10.0,
            wall_thickness: 0.1,
        }),
        obstacles: vec![Obstacle::circle([2.0, 0.0], 0.3)],
        sensors: gaussian_sensors(72, std::f64::consts::TAU * 71.0 / 72.0, 4),
        ..WorldDescription::default()
    };
    let g = GridGeometry::new(rect(-5.0, -5.0, 5.0, 5.0), 0.05).unwrap();
    let mut default = SensedGrid::new(g, LogOdds::default());
    let mut model = SensedGrid::new(g, LogOdds::for_sensors(&desc.sensors));
    let mut w = World::new(&desc).unwrap();
    for _ in 0..20 {
        let pose = w.scan_pose();
        default.integrate_scan(pose, w.ray_angles(), w.ranges(), 4.0);
        model.integrate_scan(pose, w.ray_angles(), w.ranges(), 4.0);
        w.step(0.0, 0.0, 1e-3).unwrap();
    }
    let believed_far = |m: &SensedGrid| {
        (0..g.ny)
            .flat_map(|j| (0..g.nx).map(move |i| (i, j)))
            .filter(|&(i, j)| {
                let c = g.center(i, j);
                m.state(i, j) == CellState::Occupied && (c[0] - 2.0).hypot(c[1]) > 0.8
            })
            .count()
    };
    let ring = believed_far(&default);
    assert!(ring >= 50, "{ring} ring cells on the default map");
    assert_eq!(believed_far(&model), 0);
    let pillar = (0..g.ny)
        .flat_map(|j| (0..g.nx).map(move |i| (i, j)))
        .filter(|&(i, j)| model.state(i, j) == CellState::Occupied)
        .count();
    assert!(pillar >= 4, "{pillar} pillar cells");
}

/// 0.1 m cells; a ray along row 5 from (0.05, 0.55) ending at 0.5 m hits cell (5, 5).
/// Default: one hit believes it. Confirming: one hit leaves it unknown (0.85, not above
/// 0.85), a second believes it (1.7). A ray that clips the hit cell 0.045 m from its centre
/// (more than 0.35 of a cell) frees a single hit on the confirming map (0.85 − 0.4), leaves
/// a confirmed cell and the default map's believed cell as they were.
#[test]
fn a_second_hit_confirms_a_cell_and_a_single_one_is_freed_by_any_ray() {
    let g = GridGeometry::new(rect(0.0, 0.0, 1.0, 1.0), 0.1).unwrap();
    let confirming = LogOdds {
        occupied_above: 0.85,
        ..LogOdds::default()
    };
    let pose = Pose {
        x: 0.05,
        y: 0.55,
        theta: 0.0,
    };
    let hit = |m: &mut SensedGrid| m.integrate_scan(pose, &[0.0], &[0.5], 4.0);
    // From (0.05, 0.505) along +x to max range: through row 5, 0.045 m below the centres.
    let clip = |m: &mut SensedGrid| {
        let low = Pose { y: 0.505, ..pose };
        m.integrate_scan(low, &[0.0], &[0.9], 0.9);
    };
    let mut default = SensedGrid::new(g, LogOdds::default());
    hit(&mut default);
    assert_eq!(default.state(5, 5), CellState::Occupied);
    clip(&mut default);
    assert_eq!(default.log_odds(5, 5), 0.85, "a believed cell is kept");

    let mut once = SensedGrid::new(g, confirming);
    hit(&mut once);
    assert_eq!(once.log_odds(5, 5), 0.85);
    assert_eq!(once.state(5, 5), CellState::Unknown);
    assert!(!once.occupancy().is_occupied(5, 5));
    clip(&mut once);
    assert!(
        (once.log_odds(5, 5) - 0.45).abs() < 1e-12,
        "a single hit is freed"
    );

    let mut twice = SensedGrid::new(g, confirming);
    hit(&mut twice);
    hit(&mut twice);
    assert_eq!(twice.log_odds(5, 5), 1.7);
    assert_eq!(twice.state(5, 5), CellState::Occupied);
    assert!(twice.occupancy().is_occupied(5, 5));
    clip(&mut twice);
    assert_eq!(twice.log_odds(5, 5), 1.7, "a confirmed cell is kept");
}

/// A 6 × 6 m arena with two pillars; the robot at (x, 0), 72 rays all round, 4 m, 20 %
/// spurious returns.
fn world_at(x: f64, seed: u64) -> WorldDescription {
    WorldDescription {
        arena: Some(Arena {
            x_min: -3.0,
            y_min: -3.0,
            x_max: 3.0,
            y_max: 3.0,
            wall_thickness: 0.1,
        }),
        obstacles: vec![
            Obstacle::circle([0.0, 1.3], 0.5),
            Obstacle::circle([1.0, -1.2], 0.4),
        ],
        sensors: SensorParams {
            count: 72,
            fov: std::f64::consts::TAU * 71.0 / 72.0,
            max_range: 4.0,
            spurious: 0.2,
            seed,
            ..SensorParams::default()
        },
        start: Pose {
            x,
            y: 0.0,
            theta: 0.3,
        },
        ..WorldDescription::default()
    }
}

/// The rapier world's sensors give the readings and, from their exact ranges, which were
/// spurious (read short, with no Gaussian noise and no dropouts). A cell that no obstacle or
/// wall overlaps (known free) gains log-odds only from spurious end points, so:
/// - on the default map such cells are believed occupied after one spurious end point, and
///   only a ray passing near a cell's centre frees it again: some phantoms stay (the case
///   the confirmation is for; the test needs one);
/// - on the confirming map a known-free cell is believed only with two spurious end points in
///   it: every phantom is one of the cells with two or more, counted here from the readings;
/// - the obstacles are still mapped: of the known-occupied cells with at least 3 true end
///   points, at least 95 % are believed (a surface cell takes a hit at each scan that sees it;
///   the ones lost are face cells that rays clip more often than they end in).
#[test]
fn spurious_returns_leave_no_single_hit_phantom_on_a_confirming_map() {
    let known = OccupancyGrid::from_world(&world_at(0.0, 0), None, 0.05).unwrap();
    let g = *known.geometry();
    let confirming = LogOdds::for_sensors(&world_at(0.0, 0).sensors);
    let mut default = SensedGrid::new(g, LogOdds::default());
    let mut confirmed = SensedGrid::new(g, confirming);
    let mut spurious_ends: HashMap<(usize, usize), usize> = HashMap::new();
    let mut true_ends: HashMap<(usize, usize), usize> = HashMap::new();
    let mut spurious = 0;
    // Along y = 0 from x = −2.5 to 2.3, a scan every 5 cm (1 m/s at 20 Hz).
    for k in 0..97 {
        let x = -2.5 + 0.05 * k as f64;
        let w = World::new(&world_at(x, 100 + k)).unwrap();
        let pose = w.scan_pose();
        let angles = w.ray_angles();
        for ((&a, &r), &d) in angles.iter().zip(w.ranges()).zip(w.exact_ranges()) {
            let (s, c) = (pose.theta + a).sin_cos();
            // As the map does: the cell a millionth of a cell beyond the end point.
            let end = |t: f64| g.cell_of([pose.x + c * (t + 5e-8), pose.y + s * (t + 5e-8)]);
            if r < d {
                spurious += 1;
                if let Some(cell) = end(r) {
                    *spurious_ends.entry(cell).or_default() += 1;
                }
            } else if d < 4.0
                && let Some(cell) = end(d)
            {
                *true_ends.entry(cell).or_default() += 1;
            }
        }
        default.integrate_scan(pose, angles, w.ranges(), 4.0);
        confirmed.integrate_scan(pose, angles, w.ranges(), 4.0);
    }
    // 97 scans × 72 rays × 20 % ≈ 1397 spurious returns.
    assert!((1200..1600).contains(&spurious), "{spurious}");
    let phantoms = |m: &SensedGrid| -> Vec<(usize, usize)> {
        (0..g.ny)
            .flat_map(|j| (0..g.nx).map(move |i| (i, j)))
            .filter(|&(i, j)| m.state(i, j) == CellState::Occupied && !known.is_occupied(i, j))
            .collect()
    };
    let on_default = phantoms(&default);
    let on_confirmed = phantoms(&confirmed);
    let doubles = spurious_ends.values().filter(|&&n| n >= 2).count();
    println!(
        "{spurious} spurious returns: {} phantom cells on the default map, {} on the \
         confirming map; {doubles} cells with two or more spurious end points",
        on_default.len(),
        on_confirmed.len()
    );
    assert!(!on_default.is_empty());
    for cell in &on_confirmed {
        assert!(
            spurious_ends.get(cell).copied().unwrap_or(0) >= 2,
            "{cell:?}"
        );
    }
    let surface: Vec<&(usize, usize)> = true_ends
        .iter()
        .filter(|&(&(i, j), &n)| n >= 3 && known.is_occupied(i, j))
        .map(|(cell, _)| cell)
        .collect();
    let believed = surface
        .iter()
        .filter(|&&&(i, j)| confirmed.state(i, j) == CellState::Occupied)
        .count();
    assert!(surface.len() > 100, "{}", surface.len());
    assert!(
        believed * 100 >= surface.len() * 95,
        "{believed} of {} surface cells believed",
        surface.len()
    );
}

/// A wall whose face stands 10 mm beyond a cell boundary (x = 2.01 m, 0.05 m cells), seen
/// from 2 m by 21 rays over ±20° with σ = 0.03 m, 500 scans at rest. Along a ray at α from the
/// wall's normal the boundary lies 0.01/cos α in front of the face, so a reading ends in the
/// cell in front of it with probability p_F = Φ(−0.01/(0.03 cos α)) ≤ Φ(−1/3) = 0.37, and in
/// the face's cell with p_T = Φ(0.04/(0.03 cos α)) − p_F ≥ 0.91 − 0.37 = 0.54.
/// - The textbook model grows the map towards the sensor: the cell in front gains
///   0.37·l_occ = 0.31 a scan from its hits and, once believed, only a ray near its centre
///   frees it, so it is believed in most of the rows the rays end in.
/// - With the sensor's model a reading is credited to the cell most readings of its window
///   (±3σ) ended in: after 500 scans the face's cell leads the cell in front by
///   500·(0.54 − 0.37) = 85 readings, about 4 standard deviations (√(500·0.91) = 21), so no
///   cell wholly in front of the face is believed, and the face's cells are.
#[test]
fn a_noisy_surface_does_not_grow_towards_the_sensor() {
    let face = 2.01;
    let desc = WorldDescription {
        obstacles: vec![Obstacle::rectangle([face + 0.25, 0.0], [0.25, 1.5], 0.0)],
        sensors: gaussian_sensors(21, 40f64.to_radians(), 11),
        ..WorldDescription::default()
    };
    let g = GridGeometry::new(rect(-1.0, -2.0, 3.0, 2.0), 0.05).unwrap();
    let model = LogOdds::for_sensors(&desc.sensors);
    assert!((model.range_window - 0.09).abs() < 1e-15);
    let mut textbook = SensedGrid::new(
        g,
        LogOdds {
            range_window: 0.0,
            ..model
        },
    );
    let mut windowed = SensedGrid::new(g, model);
    let mut w = World::new(&desc).unwrap();
    for _ in 0..500 {
        let pose = w.scan_pose();
        textbook.integrate_scan(pose, w.ray_angles(), w.ranges(), 4.0);
        windowed.integrate_scan(pose, w.ray_angles(), w.ranges(), 4.0);
        w.step(0.0, 0.0, 1e-3).unwrap();
    }
    // The rows the rays end in: y = face·tan α at the face.
    let pose = w.scan_pose();
    let rows: Vec<usize> = w
        .ray_angles()
        .iter()
        .map(|a| g.cell_of([face + 0.001, pose.y + face * (pose.theta + a).tan()]))
        .map(|cell| cell.expect("on the grid").1)
        .collect();
    let (front, at_face) = (
        g.cell_of([face - 0.02, 0.0]).unwrap().0,
        g.cell_of([face, 0.0]).unwrap().0,
    );
    assert_eq!(at_face, front + 1);
    let believed = |m: &SensedGrid, i: usize| {
        rows.iter()
            .filter(|&&j| m.state(i, j) == CellState::Occupied)
            .count()
    };
    let grown = believed(&textbook, front);
    assert!(
        2 * grown > rows.len(),
        "{grown} of {} rows grown on the textbook map",
        rows.len()
    );
    // No cell wholly in front of the face, in any row.
    for j in 0..g.ny {
        for i in 0..=front {
            assert_ne!(windowed.state(i, j), CellState::Occupied, "cell ({i}, {j})");
        }
    }
    assert_eq!(believed(&windowed, at_face), rows.len());
}
