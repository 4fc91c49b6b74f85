//! The navigator's map upkeep: the known map, or the sensed log-odds map each new scan is
//! integrated into; the list of occupied cells; whether a newly occupied cell blocks the
//! path being followed, and whether the straight segment to the waypoint is clear.
use super::{ActivePath, Navigator, distance};
use crate::grid::{GridGeometry, OccupancyGrid, SensedGrid, point_segment_distance};
use crate::signals::Sensing;
use crate::tracking::{Evidence, ScanHit, TrackerScan};
use rapier_world::{Chassis, Pose};
use std::f64::consts::FRAC_1_SQRT_2;

/// How far beyond the footprint's reach a recovery forgets weakly believed cells, m.
const WEAK_CELL_SLACK: f64 = 0.5;

/// The map the navigator plans on.
#[derive(Debug, Clone)]
pub(super) enum Map {
    /// The world rasterised at the start.
    Known(OccupancyGrid),
    /// The log-odds grid built from the scans, and its planning occupancy.
    Sensed(SensedGrid, OccupancyGrid),
}

impl Map {
    /// The planning occupancy (unknown cells are free).
    pub(super) fn occupancy(&self) -> &OccupancyGrid {
        match self {
            Map::Known(g) | Map::Sensed(_, g) => g,
        }
    }

    /// How the tracker reads this map's belief: log-odds on the sensed map (seen free: three
    /// free rays' worth, `3·l_free`), and on the known map ±[`KNOWN_BELIEF`].
    pub(super) fn evidence(&self) -> Evidence {
        match self {
            Map::Known(_) => Evidence {
                free_below: -KNOWN_BELIEF,
                occupied_above: 0.0,
            },
            Map::Sensed(s, _) => Evidence {
                free_below: 3.0 * s.model().l_free,
                occupied_above: 0.0,
            },
        }
    }

    /// The belief about the cell of index `k`: its log-odds, or ±[`KNOWN_BELIEF`].
    fn belief(&self, k: usize) -> f64 {
        match self {
            Map::Known(g) => {
                if g.cells()[k] {
                    KNOWN_BELIEF
                } else {
                    -KNOWN_BELIEF
                }
            }
            Map::Sensed(s, _) => {
                let (i, j) = s.geometry().cell(k);
                s.log_odds(i, j)
            }
        }
    }
}

/// The belief the tracker reads from a known map's cells: occupied +this, free −this.
const KNOWN_BELIEF: f64 = 10.0;

/// The index of the cell a hit at `point` on a ray of direction (c, s) lies in: a point on a
/// cell boundary counts to the cell beyond it, as [`SensedGrid::integrate_scan`] counts it.
fn hit_cell(g: &GridGeometry, point: [f64; 2], c: f64, s: f64) -> Option<usize> {
    let nudge = 1e-6 * g.resolution;
    g.cell_of([point[0] + c * nudge, point[1] + s * nudge])
        .map(|(i, j)| g.index(i, j))
}

/// The indices of the occupied cells, row-major.
pub(super) fn occupied_indices(grid: &OccupancyGrid) -> Vec<usize> {
    grid.cells()
        .iter()
        .enumerate()
        .filter_map(|(k, &o)| o.then_some(k))
        .collect()
}

impl Navigator {
    /// Integrate a new scan (sensed map), keep its hit points for the safety check, and flag
    /// a replan when a newly occupied cell blocks the remaining path.
    pub(super) fn take_scan(&mut self, time: f64, sensing: &Sensing<'_>) {
        let pose: Pose = sensing.scan_pose;
        self.hits.clear();
        let geometry = *self.map.occupancy().geometry();
        let w = self.range_window;
        let mut scan_hits = Vec::new();
        let mut window_cells = Vec::new();
        for (ray, (&r, &a)) in sensing.ranges.iter().zip(sensing.ray_angles).enumerate() {
            if self.hit_filter.is_hit(a, r, sensing.max_range) {
                let (s, c) = (pose.theta + a).sin_cos();
                let point = [pose.x + r * c, pose.y + r * s];
                self.hits.push(point);
                let cell = match &self.map {
                    Map::Sensed(grid, _) if w > 0.0 => grid
                        .credited_cell([pose.x, pose.y], [c, s], r)
                        .map(|(i, j)| geometry.index(i, j)),
                    _ => hit_cell(&geometry, point, c, s),
                };
                let start = window_cells.len();
                if w > 0.0 {
                    let at = |t: f64| [pose.x + c * t, pose.y + s * t];
                    let crossed = geometry.segment_cells(at((r - w).max(0.0)), at(r + w), 0.0);
                    window_cells.extend(crossed.into_iter().map(|(i, j)| geometry.index(i, j)));
                    window_cells.extend(cell);
                }
                scan_hits.push(ScanHit {
                    point,
                    ray,
                    cell,
                    window: (start, window_cells.len()),
                });
            }
        }
        let scan = TrackerScan {
            window_cells: &window_cells,
            ..TrackerScan::of_sensing(time, sensing, &scan_hits)
        };
        let map = &self.map;
        let verdict = self.tracker.update(&scan, |k| map.belief(k));
        if let Map::Sensed(grid, occupancy) = &mut self.map {
            if verdict.restore.is_empty() && !verdict.moving.contains(&true) {
                grid.integrate_scan(pose, sensing.ray_angles, sensing.ranges, sensing.max_range);
            } else {
                integrate_without_movers(grid, sensing, &scan_hits, &verdict);
            }
            *occupancy = grid.occupancy();
            self.occupied = occupied_indices(occupancy);
            if let Some(path) = &self.path
                && self.replan.is_none()
                && Self::blocks(self.footprint, self.margin, occupancy, &self.occupied, path)
            {
                self.replan = Some("blocked");
            }
        }
    }

    /// Whether a cell occupied now but free when the path was planned lies within the
    /// footprint's reach of the remaining path: half the width plus the margin from a
    /// segment, the circumscribed radius plus the margin from a sharp vertex (a turn in
    /// place), plus half a cell diagonal for the cell's extent.
    fn blocks(
        footprint: Chassis,
        margin: f64,
        occupancy: &OccupancyGrid,
        occupied: &[usize],
        path: &ActivePath,
    ) -> bool {
        let g = occupancy.geometry();
        let pad = g.resolution * std::f64::consts::FRAC_1_SQRT_2;
        let along = footprint.half_width() + margin + pad;
        let turning = footprint.bounding_radius() + margin + pad;
        let rest = &path.points[path.segment..];
        occupied.iter().any(|&k| {
            if path.planned_on[k] {
                return false;
            }
            let (i, j) = g.cell(k);
            let c = g.center(i, j);
            rest.windows(2)
                .any(|w| point_segment_distance(c, w[0], w[1]) < along)
                || rest
                    .iter()
                    .enumerate()
                    .any(|(n, v)| path.sharp[path.segment + n] && distance(c, *v) < turning)
        })
    }

    /// Whether the straight segment from `from` to `to` keeps every occupied cell farther than
    /// the circumscribed radius plus the margin (plus half a cell diagonal).
    pub(super) fn direct_clear(&self, from: [f64; 2], to: [f64; 2]) -> bool {
        let g = self.map.occupancy().geometry();
        let reach = self.cell_reach();
        self.occupied.iter().all(|&k| {
            let (i, j) = g.cell(k);
            point_segment_distance(g.center(i, j), from, to) >= reach
        })
    }

    /// How far a cell's centre must lie from where the robot may stand or turn for the cell
    /// to leave it free: the circumscribed radius plus the margin plus half a cell diagonal
    /// (the cell's extent), m.
    fn cell_reach(&self) -> f64 {
        let resolution = self.map.occupancy().geometry().resolution;
        self.footprint.bounding_radius() + self.margin + resolution * FRAC_1_SQRT_2
    }

    /// Clear the weakly believed occupied cells that may hold the robot at `here`: within its
    /// circumscribed radius + margin + [`WEAK_CELL_SLACK`] (sensed map only). Farther cells
    /// stay: a wall face seen only at grazing angles is weak too, and forgetting it in the
    /// whole sensor range would let the next plan run through it again, round after round.
    pub(super) fn clear_weak_cells(&mut self, here: [f64; 2]) {
        let reach = self.footprint.bounding_radius() + self.margin + WEAK_CELL_SLACK;
        self.clear_weak_cells_within(here, reach);
    }

    /// Clear every weakly believed occupied cell of the sensed map (below three hits, as
    /// [`Navigator::clear_weak_cells`]), wherever it lies: the trail a mover leaves before it
    /// is told apart from static structure, or after it is lost.
    pub(super) fn clear_weak_cells_everywhere(&mut self) {
        self.clear_weak_cells_within([0.0, 0.0], f64::INFINITY);
    }

    /// Clear the occupied cells of the sensed map that keep the footprint off `goal` (within
    /// the circumscribed radius + margin + half a cell diagonal) and that no hit of the latest
    /// scan lies near, however strongly believed. For a goal found in collision in a world with
    /// movers (`planning`): a mover that lingered there marks cells as strongly as a wall
    /// does. A fixed obstacle in view keeps its hit cells and the goal stays in collision; one
    /// out of view is seen again as the robot drives nearer.
    pub(super) fn clear_unseen_goal_cells(&mut self, goal: [f64; 2]) {
        let reach = self.cell_reach();
        if let Map::Sensed(grid, occupancy) = &mut self.map {
            let g = *grid.geometry();
            // A hit within a cell diagonal of a cell's centre sees it (a noisy reading may
            // credit the cell next to the one its point lies in).
            let near = g.resolution * std::f64::consts::SQRT_2;
            for &k in &self.occupied {
                let (i, j) = g.cell(k);
                let c = g.center(i, j);
                if distance(c, goal) <= reach && self.hits.iter().all(|&p| distance(p, c) > near) {
                    grid.set_log_odds(i, j, 0.0);
                }
            }
            *occupancy = grid.occupancy();
            self.occupied = occupied_indices(occupancy);
        }
    }

    /// Clear the weakly believed occupied cells of the sensed map within `reach` of `centre`.
    fn clear_weak_cells_within(&mut self, centre: [f64; 2], reach: f64) {
        if let Map::Sensed(grid, occupancy) = &mut self.map {
            // Below three hits' worth of evidence counts as weak (l_occ = 0.85 per hit).
            let weak = 3.0 * grid.model().l_occ;
            grid.clear_occupied_within(centre, reach, weak);
            *occupancy = grid.occupancy();
            self.occupied = occupied_indices(occupancy);
        }
    }
}

/// Integrate a scan with the movers kept out: the cells a new mover had marked go back to
/// what they were believed before it, and a ray that ends on a mover frees the cells up to a
/// cell before it without marking its end (it says nothing of what lies behind the mover).
fn integrate_without_movers(
    grid: &mut SensedGrid,
    sensing: &Sensing<'_>,
    hits: &[ScanHit],
    verdict: &crate::tracking::ScanVerdict,
) {
    let g = *grid.geometry();
    for &(k, before) in &verdict.restore {
        let (i, j) = g.cell(k);
        grid.set_log_odds(i, j, before);
    }
    let mut on_mover = vec![false; sensing.ranges.len()];
    for (h, &moving) in hits.iter().zip(&verdict.moving) {
        on_mover[h.ray] = moving;
    }
    let (mut angles, mut ranges) = (Vec::new(), Vec::new());
    for ((&a, &r), &m) in sensing.ray_angles.iter().zip(sensing.ranges).zip(&on_mover) {
        if !m {
            angles.push(a);
            ranges.push(r);
        }
    }
    grid.integrate_scan(sensing.scan_pose, &angles, &ranges, sensing.max_range);
    for ((&a, &r), &m) in sensing.ray_angles.iter().zip(sensing.ranges).zip(&on_mover) {
        if m {
            // A reading at its own maximum range is a free ray of that length.
            let free = (r - g.resolution).max(0.0);
            grid.integrate_scan(sensing.scan_pose, &[a], &[free], free);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::avoidance::AvoidanceParams;
    use crate::spec::NavigationSpec;
    use rapier_world::{Arena, WorldDescription};

    /// The paper's disc robot (radius 0.42 m) in a 10 m × 10 m arena, sensed map.
    fn navigator() -> Navigator {
        let world = WorldDescription {
            arena: Some(Arena {
                x_min: 0.0,
                y_min: 0.0,
                x_max: 10.0,
                y_max: 10.0,
                wall_thickness: 0.1,
            }),
            ..WorldDescription::default()
        };
        let spec = NavigationSpec::default();
        Navigator::new(spec, AvoidanceParams::default(), &world, &[[8.0, 8.0]])
            .expect("the navigator builds")
    }

    /// Mark the cell holding `p` occupied at the log-odds cap.
    fn mark(nav: &mut Navigator, p: [f64; 2]) {
        let Map::Sensed(grid, occupancy) = &mut nav.map else {
            panic!("a sensed map");
        };
        let (i, j) = grid.geometry().cell_of(p).expect("on the map");
        grid.set_log_odds(i, j, f64::INFINITY);
        *occupancy = grid.occupancy();
        nav.occupied = occupied_indices(occupancy);
    }

    fn occupied_at(nav: &Navigator, p: [f64; 2]) -> bool {
        let g = nav.map.occupancy().geometry();
        let (i, j) = g.cell_of(p).expect("on the map");
        nav.map.occupancy().is_occupied(i, j)
    }

    #[test]
    fn a_goal_keeps_only_the_cells_the_latest_scan_hits() {
        let mut nav = navigator();
        let goal = [8.0, 8.0];
        // The footprint's reach around the goal: 0.42 m + the planning margin
        // (0.1 + 0.05/√2) + half a cell diagonal (0.05/√2) = 0.5907 m.
        let res = nav.map.occupancy().geometry().resolution;
        let reach = 0.42 + 0.1 + 2.0 * res * FRAC_1_SQRT_2;
        assert!((reach - 0.590_711).abs() < 1e-6, "{reach}");
        let seen = [8.3, 8.0]; // 0.3 m from the goal, hit by the latest scan
        let stale = [8.0, 8.35]; // 0.35 m, not hit now
        let far = [8.0, 8.75]; // 0.75 m: beyond the reach, left as it is
        for p in [seen, stale, far] {
            mark(&mut nav, p);
        }
        nav.hits = vec![[seen[0] + 0.01, seen[1] - 0.01]];
        nav.clear_unseen_goal_cells(goal);
        assert!(occupied_at(&nav, seen), "a cell the scan hits now stays");
        assert!(
            !occupied_at(&nav, stale),
            "a strong cell no scan hits now goes"
        );
        assert!(
            occupied_at(&nav, far),
            "a cell beyond the footprint's reach stays"
        );
        assert_eq!(nav.occupied.len(), 2);
    }
}
