//! What the XY plot draws besides the trajectory: obstacles, arena walls, start, goal, the
//! planned path, and the contact points found from the trajectory by geometry.
use fopid_navigation::grid::point_segment_distance;
use rapier_world::{Arena, Obstacle};

use fopid_robot::reference::ReferenceSpec;
use fopid_robot::scenario::{PlantKind, Scenario};

/// The scenario's geometry, as the plots need it.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Scenario name (plot titles).
    pub name: String,
    /// The plant that closed the loop (plot titles).
    pub plant: PlantKind,
    /// Obstacles (rapier plant only; empty for the paper's model).
    pub obstacles: Vec<Obstacle>,
    /// Arena walls, if any.
    pub arena: Option<Arena>,
    /// Radius of the disc that contains the chassis, m (contact detection).
    pub chassis_radius: f64,
    /// Whether the chassis is that disc (a box chassis is only enclosed by it).
    pub chassis_is_disc: bool,
    /// Radius of the largest circle about the chassis centre inside the chassis, m: the
    /// radius for a disc, half the shorter side for a box.
    pub chassis_inscribed_radius: f64,
    /// What the wheel inputs u_r, u_l (eq. 16–17) are.
    pub wheel_input: WheelInput,
    /// Start position, m.
    pub start: [f64; 2],
    /// Goal position and tolerance, m.
    pub goal: Option<([f64; 2], f64)>,
    /// Waypoints of a path-planning reference (the planned path is start → waypoints).
    pub waypoints: Option<Vec<[f64; 2]>>,
    /// Ray directions of the range sensors relative to the heading, rad.
    pub ray_angles: Vec<f64>,
    /// A range reading of this means "nothing seen", m.
    pub max_range: f64,
    /// The avoidance layer's safety margin (clearance criterion), m.
    pub safety_margin: Option<f64>,
}

/// What the loops' outputs u_r, u_l (eq. 16–17) drive at the wheels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WheelInput {
    /// Wheel torques, N·m (either plant without `[robot.motor]`).
    Torque,
    /// DC-motor terminal voltages, V (either plant with `[robot.motor]`).
    Voltage,
}

impl Scene {
    /// The geometry of `s` (obstacles and walls only when the plant is the rapier world).
    pub fn from_scenario(s: &Scenario) -> Self {
        let desc = s.world_description();
        let rapier = s.plant == PlantKind::Rapier;
        let chassis_radius = desc.chassis.bounding_radius();
        let waypoints = match &s.reference {
            ReferenceSpec::Waypoints { waypoints, .. } => Some(waypoints.clone()),
            _ => None,
        };
        Scene {
            name: s.name.clone(),
            plant: s.plant,
            obstacles: if rapier { desc.obstacles } else { Vec::new() },
            arena: if rapier { desc.arena } else { None },
            chassis_radius,
            chassis_is_disc: matches!(desc.chassis, rapier_world::Chassis::Disc { .. }),
            chassis_inscribed_radius: match desc.chassis {
                rapier_world::Chassis::Disc { radius } => radius,
                rapier_world::Chassis::Box {
                    half_length,
                    half_width,
                } => half_length.min(half_width),
            },
            wheel_input: if desc.robot.motor.is_some() {
                WheelInput::Voltage
            } else {
                WheelInput::Torque
            },
            start: [s.initial.x, s.initial.y],
            goal: s.goal_point(),
            waypoints,
            ray_angles: if rapier {
                desc.sensors.ray_angles()
            } else {
                Vec::new()
            },
            max_range: desc.sensors.max_range,
            safety_margin: s.avoidance.map(|a| a.safety_margin),
        }
    }

    /// Distance from point `p` to the nearest obstacle or arena wall (negative inside one), m;
    /// +∞ when there is none.
    pub fn distance_to_obstacles(&self, p: [f64; 2]) -> f64 {
        let mut d = f64::INFINITY;
        for o in &self.obstacles {
            d = d.min(obstacle_distance(o, p));
        }
        if let Some(a) = &self.arena {
            let walls = (p[0] - a.x_min)
                .min(a.x_max - p[0])
                .min(p[1] - a.y_min)
                .min(a.y_max - p[1]);
            d = d.min(walls);
        }
        d
    }

    /// The contact points of a trajectory: the first sample of every run of samples where the
    /// chassis disc touches an obstacle or wall (centre distance ≤ radius + `tolerance`).
    /// The chassis is taken as its enclosing disc, so for a box chassis this over-reports.
    pub fn contact_points(&self, x: &[f64], y: &[f64], tolerance: f64) -> Vec<[f64; 2]> {
        let mut points = Vec::new();
        let mut touching = false;
        for (&px, &py) in x.iter().zip(y) {
            let now = px.is_finite()
                && py.is_finite()
                && self.distance_to_obstacles([px, py]) <= self.chassis_radius + tolerance;
            if now && !touching {
                points.push([px, py]);
            }
            touching = now;
        }
        points
    }
}

/// The four arena walls as (lower-left, upper-right) corners: each wall's inner face on the
/// arena's rectangle, `wall_thickness` thick, the corners covered.
pub fn arena_walls(a: &Arena) -> [[(f64, f64); 2]; 4] {
    let t = a.wall_thickness;
    [
        [(a.x_min - t, a.y_min - t), (a.x_max + t, a.y_min)],
        [(a.x_min - t, a.y_max), (a.x_max + t, a.y_max + t)],
        [(a.x_min - t, a.y_min - t), (a.x_min, a.y_max + t)],
        [(a.x_max, a.y_min - t), (a.x_max + t, a.y_max + t)],
    ]
}

/// Corners of a box obstacle, counter-clockwise.
pub fn box_corners(center: [f64; 2], half_extents: [f64; 2], angle: f64) -> Vec<[f64; 2]> {
    let (s, c) = angle.sin_cos();
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|(a, b)| {
            let (u, v) = (a * half_extents[0], b * half_extents[1]);
            [center[0] + c * u - s * v, center[1] + s * u + c * v]
        })
        .collect()
}

/// The outline of an obstacle as a closed polygon (a circle as a 64-gon).
pub fn outline(o: &Obstacle) -> Vec<[f64; 2]> {
    match o {
        Obstacle::Box {
            center,
            half_extents,
            angle,
            ..
        } => box_corners(*center, *half_extents, *angle),
        Obstacle::Circle { center, radius, .. } => (0..64)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 64.0;
                [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
            })
            .collect(),
        Obstacle::Polygon { vertices, .. } => vertices.clone(),
    }
}

/// Signed distance from `p` to a convex polygon (negative inside), m.
fn polygon_distance(p: [f64; 2], v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    let mut edge = f64::INFINITY;
    let (mut pos, mut neg) = (false, false);
    for i in 0..n {
        let (a, b) = (v[i], v[(i + 1) % n]);
        edge = edge.min(point_segment_distance(p, a, b));
        let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        pos |= cross > 0.0;
        neg |= cross < 0.0;
    }
    if pos && neg { edge } else { -edge }
}

/// Signed distance from `p` to obstacle `o` (negative inside), m.
pub fn obstacle_distance(o: &Obstacle, p: [f64; 2]) -> f64 {
    match o {
        Obstacle::Circle { center, radius, .. } => {
            (p[0] - center[0]).hypot(p[1] - center[1]) - radius
        }
        Obstacle::Box {
            center,
            half_extents,
            angle,
            ..
        } => polygon_distance(p, &box_corners(*center, *half_extents, *angle)),
        Obstacle::Polygon { vertices, .. } => polygon_distance(p, vertices),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_match_hand_geometry() {
        let c = Obstacle::Circle {
            name: None,
            center: [1.0, 1.0],
            radius: 0.5,
            motion: None,
        };
        assert!((obstacle_distance(&c, [4.0, 5.0]) - 4.5).abs() < 1e-12);
        // A unit square rotated by 45°: its corner is at distance √2/2 from the centre on x.
        let b = Obstacle::Box {
            name: None,
            center: [0.0, 0.0],
            half_extents: [0.5, 0.5],
            angle: std::f64::consts::FRAC_PI_4,
            motion: None,
        };
        let corner = 0.5 * std::f64::consts::SQRT_2;
        assert!((obstacle_distance(&b, [2.0, 0.0]) - (2.0 - corner)).abs() < 1e-12);
        assert!(obstacle_distance(&b, [0.1, 0.0]) < 0.0);
        let t = Obstacle::Polygon {
            name: None,
            vertices: vec![[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]],
            motion: None,
        };
        // Nearest point of the hypotenuse x + y = 2 from (2, 2): distance √2.
        assert!((obstacle_distance(&t, [2.0, 2.0]) - std::f64::consts::SQRT_2).abs() < 1e-12);
    }

    #[test]
    fn contact_points_mark_each_touch_once() {
        let scene = Scene {
            name: "t".into(),
            plant: PlantKind::Rapier,
            obstacles: vec![Obstacle::Circle {
                name: None,
                center: [0.0, 0.0],
                radius: 1.0,
                motion: None,
            }],
            arena: None,
            chassis_radius: 0.5,
            chassis_is_disc: true,
            chassis_inscribed_radius: 0.5,
            wheel_input: WheelInput::Torque,
            start: [3.0, 0.0],
            goal: None,
            waypoints: None,
            ray_angles: Vec::new(),
            max_range: 4.0,
            safety_margin: None,
        };
        // In to 1.5 (touching), out, in again: two contacts.
        let x = [3.0, 2.0, 1.5, 1.5, 2.0, 1.4, 3.0];
        let y = [0.0; 7];
        let p = scene.contact_points(&x, &y, 1e-3);
        assert_eq!(p, vec![[1.5, 0.0], [1.4, 0.0]]);
    }
}
