//! The disc robot's planner: an exact configuration space from the distance transform, A*
//! over the 8 neighbours with the clearance cost, line-of-sight shortcuts (see the module
//! doc of [`crate::planner`]).
use pathfinding::prelude::astar;

use super::{ClearanceCost, Cost, MOVES, PlanError, PlannedPath, Planner, octile, polyline_length};
use super::{disc_footprint, distance_transform};
use crate::grid::{GridGeometry, OccupancyGrid};
use rapier_world::Pose;

/// A disc robot's planner over a fixed map (see the module doc).
#[derive(Debug, Clone)]
pub struct DiscPlanner {
    geometry: GridGeometry,
    distance: Vec<f64>,
    free: Vec<bool>,
    component: Vec<usize>,
    radius: f64,
    cost: ClearanceCost,
}

impl DiscPlanner {
    /// The configuration space of a disc of `radius + margin` on `grid`.
    pub fn new(grid: &OccupancyGrid, radius: f64, margin: f64, cost: ClearanceCost) -> Self {
        let geometry = *grid.geometry();
        let reach = radius + margin;
        let h = 0.5 * geometry.resolution;
        let distance = distance_transform(grid);
        let footprint = disc_footprint(reach, geometry.resolution);
        let free = (0..geometry.len())
            .map(|k| {
                let d = distance[k];
                if d - h < reach {
                    false
                } else if d - h * std::f64::consts::SQRT_2 >= reach {
                    true
                } else {
                    let (i, j) = geometry.cell(k);
                    footprint.iter().all(|&(di, dj)| {
                        let (a, b) = (i as i64 + di, j as i64 + dj);
                        !geometry.contains(a, b) || !grid.is_occupied(a as usize, b as usize)
                    })
                }
            })
            .collect();
        let mut planner = DiscPlanner {
            geometry,
            distance,
            free,
            component: Vec::new(),
            radius: reach,
            cost,
        };
        planner.component = planner.components();
        planner
    }

    /// Connected components of the free cells under the planner's moves (a breadth-first
    /// flood fill from each unlabelled free cell); `usize::MAX` for a blocked cell.
    fn components(&self) -> Vec<usize> {
        let mut label = vec![usize::MAX; self.geometry.len()];
        let mut queue = std::collections::VecDeque::new();
        let mut next = 0;
        for seed in 0..self.geometry.len() {
            if !self.free[seed] || label[seed] != usize::MAX {
                continue;
            }
            label[seed] = next;
            queue.push_back(seed);
            while let Some(k) = queue.pop_front() {
                for (to, _) in self.successors(k) {
                    if label[to] == usize::MAX {
                        label[to] = next;
                        queue.push_back(to);
                    }
                }
            }
            next += 1;
        }
        label
    }

    /// The cell layout.
    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// The inflated radius r + m, m.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The clearance-cost parameters.
    /// Whether the disc at cell `(i, j)`'s centre is clear of every occupied cell.
    pub fn is_free(&self, i: usize, j: usize) -> bool {
        self.free[self.geometry.index(i, j)]
    }

    /// Distance from cell `(i, j)`'s centre to the nearest occupied cell's centre, m.
    pub fn distance(&self, i: usize, j: usize) -> f64 {
        self.distance[self.geometry.index(i, j)]
    }

    fn step_cost(&self, to: usize, length: f64) -> f64 {
        let spare = self.distance[to] - self.radius;
        length * (1.0 + self.cost.weight * (self.cost.preferred - spare).max(0.0))
    }

    /// The free neighbours of cell index `k` with their move costs (the A* graph).
    pub fn successors(&self, k: usize) -> Vec<(usize, f64)> {
        let g = &self.geometry;
        let (i, j) = g.cell(k);
        let free = |a: i64, b: i64| g.contains(a, b) && self.is_free(a as usize, b as usize);
        let mut out = Vec::with_capacity(8);
        for (di, dj) in MOVES {
            let (a, b) = (i as i64 + di, j as i64 + dj);
            if !free(a, b) {
                continue;
            }
            let diagonal = di != 0 && dj != 0;
            if diagonal && !(free(i as i64 + di, j as i64) && free(i as i64, j as i64 + dj)) {
                continue;
            }
            let length = if diagonal {
                std::f64::consts::SQRT_2
            } else {
                1.0
            } * g.resolution;
            let to = g.index(a as usize, b as usize);
            out.push((to, self.step_cost(to, length)));
        }
        out
    }

    /// The cheapest path from `start` to `goal` (both snapped to their cells' centres). An
    /// unreachable goal is known at once from the free space's connected components, computed
    /// with the configuration space.
    pub fn plan(&self, start: [f64; 2], goal: [f64; 2]) -> Result<PlannedPath, PlanError> {
        let g = &self.geometry;
        let s = g.cell_of(start).ok_or(PlanError::StartOutsideGrid)?;
        let t = g.cell_of(goal).ok_or(PlanError::GoalOutsideGrid)?;
        if !self.is_free(s.0, s.1) {
            return Err(PlanError::StartInCollision);
        }
        if !self.is_free(t.0, t.1) {
            return Err(PlanError::GoalInCollision);
        }
        let goal_index = g.index(t.0, t.1);
        if self.component[g.index(s.0, s.1)] != self.component[goal_index] {
            return Err(PlanError::NoPath);
        }
        let res = g.resolution;
        let (cells, cost) = astar(
            &g.index(s.0, s.1),
            |&k| self.successors(k).into_iter().map(|(to, c)| (to, Cost(c))),
            |&k| Cost(octile(g.cell(k), t) * res),
            |&k| k == goal_index,
        )
        .ok_or(PlanError::NoPath)?;
        let points: Vec<[f64; 2]> = cells
            .iter()
            .map(|&k| {
                let (i, j) = g.cell(k);
                g.center(i, j)
            })
            .collect();
        Ok(PlannedPath {
            length: polyline_length(&points),
            points,
            headings: Vec::new(),
            cost: cost.0,
        })
    }

    /// Whether the straight segment `a → b` stays in free configuration space: every cell it
    /// passes through or touches is free.
    pub fn line_of_sight(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let g = &self.geometry;
        g.cell_of(a).is_some()
            && g.cell_of(b).is_some()
            && g.segment_cells(a, b, 1e-9 * g.resolution)
                .into_iter()
                .all(|(i, j)| self.is_free(i, j))
    }

    /// Shortcut a path: from each kept point, jump to the farthest later point in line of
    /// sight. Never adds a segment that fails [`DiscPlanner::line_of_sight`] (consecutive
    /// points of a planned path always pass it), and never lengthens the path. The cost is
    /// recomputed as the length (the clearance term is not evaluated off the grid).
    pub fn smooth(&self, path: &PlannedPath) -> PlannedPath {
        let pts = &path.points;
        if pts.len() < 3 {
            return path.clone();
        }
        let mut out = vec![pts[0]];
        let mut i = 0;
        while i + 1 < pts.len() {
            let mut next = i + 1;
            for j in (i + 2..pts.len()).rev() {
                if self.line_of_sight(pts[i], pts[j]) {
                    next = j;
                    break;
                }
            }
            out.push(pts[next]);
            i = next;
        }
        let length = polyline_length(&out);
        PlannedPath {
            points: out,
            headings: Vec::new(),
            length,
            cost: length,
        }
    }
}

impl Planner for DiscPlanner {
    fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// [`DiscPlanner::plan`] from the pose's position.
    fn plan_from(&self, start: Pose, goal: [f64; 2]) -> Result<PlannedPath, PlanError> {
        self.plan([start.x, start.y], goal)
    }

    fn smooth_path(&self, path: &PlannedPath) -> PlannedPath {
        self.smooth(path)
    }

    /// [`DiscPlanner::is_free`]: a disc is free at every heading.
    fn is_free_at(&self, i: usize, j: usize, _theta: f64) -> bool {
        self.is_free(i, j)
    }
}
