//! The sensed map: a log-odds occupancy grid built from range rays with an inverse sensor
//! model ([`LogOdds`]), and which readings count as hits ([`HitFilter`]).
use super::{GridGeometry, OCCUPIED_PASS_FRACTION, OccupancyGrid, point_segment_distance};
use rapier_world::{Chassis, Pose, SensorParams};

/// The inverse sensor model's log-odds constants. The defaults are the textbook values of
/// occupancy grid mapping (Thrun, Burgard and Fox, *Probabilistic Robotics*, ch. 9): a hit
/// adds `l_occ = 0.85` (p ≈ 0.7), a pass adds `l_free = −0.4` (p ≈ 0.4); the prior is 0
/// (p = 0.5) and the sum is clamped to ±3.5 (p ≈ 0.03 … 0.97) so the map can still change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogOdds {
    /// A cell is believed occupied when its log-odds exceed this: for planning
    /// ([`SensedGrid::occupancy`]) and for the rule that only a ray near its centre frees it
    /// ([`SensedGrid::integrate_scan`]). 0 by default: one hit suffices.
    pub occupied_above: f64,
    /// A reading within this of the sensor's maximum range is taken as no return, m: the ray
    /// is free up to `max_range − no_return_margin` and marks no hit. 0 by default.
    pub no_return_margin: f64,
    /// Added to the cell where a ray ends on an obstacle.
    pub l_occ: f64,
    /// Added to each cell a ray passes through.
    pub l_free: f64,
    /// Lower clamp.
    pub l_min: f64,
    /// Upper clamp.
    pub l_max: f64,
    /// Half-width of the stretch of a ray around a hit reading in which the surface it saw
    /// may lie, m: [`RANGE_WINDOW_SIGMAS`]·σ for Gaussian range noise σ, 0 for exact readings
    /// ([`SensedGrid::credited_cell`]). 0 by default.
    pub range_window: f64,
}

impl Default for LogOdds {
    /// `l_occ = 0.85`, `l_free = −0.4`, clamp ±3.5; a cell is occupied above 0, a reading
    /// below `max_range` is a hit.
    fn default() -> Self {
        LogOdds {
            occupied_above: 0.0,
            no_return_margin: 0.0,
            l_occ: 0.85,
            l_free: -0.4,
            l_min: -3.5,
            l_max: 3.5,
            range_window: 0.0,
        }
    }
}

/// Standard deviations of Gaussian range noise within which a reading may lie off the surface
/// it saw ([`LogOdds::range_window`]): farther off with probability 0.27 %.
pub const RANGE_WINDOW_SIGMAS: f64 = 3.0;

/// The half-width of the stretch of a ray around a reading in which its surface may lie for
/// the sensor `sensors`, m: [`RANGE_WINDOW_SIGMAS`]·σ (0 for exact readings).
pub fn range_window(sensors: &SensorParams) -> f64 {
    RANGE_WINDOW_SIGMAS * sensors.noise_std
}

/// Standard deviations of the range noise within which a reading near the maximum range is
/// taken as no return ([`LogOdds::for_sensors`]).
pub const NO_RETURN_SIGMAS: f64 = 5.0;

impl LogOdds {
    /// The model for a range sensor's spec (the default for exact sensors):
    /// - with Gaussian noise σ (`noise_std > 0`) a ray that hits nothing reads max_range + σz,
    ///   clamped, so half of those readings fall below max_range and would be hits on a ring
    ///   around the robot; a reading within [`NO_RETURN_SIGMAS`] σ of max_range is taken as no
    ///   return (`no_return_margin = 5σ`; a miss reads below that with probability 3·10⁻⁷);
    /// - with spurious returns (`spurious > 0`: a reading anywhere short of the true range) a
    ///   cell is believed occupied only above one hit's evidence (`occupied_above = l_occ`),
    ///   so it takes a second hit that no free ray has cancelled. A spurious return lands in
    ///   a free cell along its ray; before a second one lands in the same cell, rays passing
    ///   anywhere through it free it again, as they free an unknown cell (the near-centre
    ///   rule guards believed cells only). A real surface is hit again by the next scan.
    ///   A reading lies σz off its surface, so the cells in front of a surface take the hits
    ///   of short readings and the map grows towards the sensor, closing gaps a robot fits
    ///   through. A hit is therefore credited to the cell where that surface's readings pile
    ///   up: of the cells the ray crosses within `range_window = 3σ` of the reading, the one
    ///   already believed hit that took the most hits ([`SensedGrid::credited_cell`]).
    ///
    /// Dropouts keep the default: a dropout is a free ray, and it lowers a confirmed cell by
    /// one `l_free` only.
    pub fn for_sensors(sensors: &SensorParams) -> LogOdds {
        let model = LogOdds::default();
        LogOdds {
            no_return_margin: NO_RETURN_SIGMAS * sensors.noise_std,
            range_window: range_window(sensors),
            occupied_above: if sensors.spurious > 0.0 {
                model.l_occ
            } else {
                model.occupied_above
            },
            ..model
        }
    }
}

/// Which readings of a range sensor the navigator takes as obstacle hits (the points its
/// checks and its tracker see): a reading below the maximum range, and for a sensor that
/// makes spurious returns not one that ends inside the robot's own chassis. The rays leave
/// the chassis' centre, and no obstacle can be inside the rigid chassis, so such a reading is
/// a spurious return (dust, a reflection): left in, it would stop the robot at once, its
/// footprint already overlapping the point. Exact sensors take every reading below the
/// maximum range, as before.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HitFilter {
    /// The chassis whose inside returns are dropped (`None`: none are).
    pub body: Option<Chassis>,
}

impl HitFilter {
    /// The filter for a sensor's spec on the robot `chassis`: its body's returns are dropped
    /// when the sensor makes spurious returns (`spurious > 0`).
    pub fn for_sensors(sensors: &SensorParams, chassis: Chassis) -> HitFilter {
        HitFilter {
            body: (sensors.spurious > 0.0).then_some(chassis),
        }
    }

    /// Whether the reading `range` of the ray at `angle` from the heading (rad) is a hit:
    /// below `max_range`, and not strictly inside the body.
    pub fn is_hit(&self, angle: f64, range: f64, max_range: f64) -> bool {
        range < max_range && !self.body.is_some_and(|b| inside_chassis(&b, angle, range))
    }
}

/// Whether the point `range` from the chassis' centre at `angle` from its heading lies
/// strictly inside the chassis.
fn inside_chassis(chassis: &Chassis, angle: f64, range: f64) -> bool {
    match *chassis {
        Chassis::Disc { radius } => range < radius,
        Chassis::Box {
            half_length,
            half_width,
        } => {
            let (s, c) = angle.sin_cos();
            (range * c).abs() < half_length && (range * s).abs() < half_width
        }
    }
}

/// What a sensed cell is believed to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellState {
    /// Never observed, or hit but not yet believed occupied (log-odds in
    /// [0, [`LogOdds::occupied_above`]]; exactly 0 with the default model).
    Unknown,
    /// Log-odds below 0.
    Free,
    /// Log-odds above [`LogOdds::occupied_above`].
    Occupied,
}

/// A log-odds occupancy map updated from range rays.
#[derive(Debug, Clone, PartialEq)]
pub struct SensedGrid {
    geometry: GridGeometry,
    log_odds: Vec<f64>,
    /// Hit readings that ended in each cell since it was last forgotten.
    hits: Vec<u32>,
    model: LogOdds,
}

impl SensedGrid {
    /// An all-unknown map.
    pub fn new(geometry: GridGeometry, model: LogOdds) -> Self {
        SensedGrid {
            geometry,
            log_odds: vec![0.0; geometry.len()],
            hits: vec![0; geometry.len()],
            model,
        }
    }

    /// The cell layout.
    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// The inverse sensor model.
    pub fn model(&self) -> &LogOdds {
        &self.model
    }

    /// Integrate one scan: rays from `pose` (position, heading) at `angles` relative to the
    /// heading with `ranges`. Each ray's cells before its end point get `l_free` (for a hit,
    /// only the cells up to one cell length before the hit point); the end cell gets `l_occ`
    /// if the reading is below `max_range` (a hit), else `l_free` (a reading ≥ `max_range` saw
    /// nothing up to `max_range`); with a [`LogOdds::no_return_margin`] m the ray ends at
    /// `max_range` less the margin, and only a reading below that is a hit. A cell believed
    /// occupied (above
    /// [`LogOdds::occupied_above`]) is freed only by a ray passing within
    /// [`OCCUPIED_PASS_FRACTION`] of a cell from its centre. Parts outside the grid are
    /// ignored; non-finite or negative readings are skipped.
    pub fn integrate_scan(&mut self, pose: Pose, angles: &[f64], ranges: &[f64], max_range: f64) {
        // Exactly max_range with the default margin of 0.
        let reach = max_range - self.model.no_return_margin;
        for (&angle, &range) in angles.iter().zip(ranges) {
            if !(range.is_finite() && range >= 0.0) {
                continue;
            }
            let hit = range < reach;
            let length = range.min(reach);
            let (s, c) = (pose.theta + angle).sin_cos();
            let from = [pose.x, pose.y];
            let credit = if hit {
                let credit = self.credited(from, [c, s], length);
                if let Some((i, j)) = credit.own {
                    let k = self.geometry.index(i, j);
                    self.hits[k] = self.hits[k].saturating_add(1);
                }
                credit
            } else {
                let to = [pose.x + c * length, pose.y + s * length];
                let end = self.geometry.cell_of(to);
                Credit {
                    own: end,
                    credited: end,
                    along: length,
                }
            };
            let end = credit.credited;
            // A reading credited to a surface beyond its own cell ended short of it by noise:
            // its ray passed its own cell to that surface, so that cell is freed, whatever
            // it was believed (the cells in front of a surface took the first readings before
            // the surface's cell had taken the most, and a ray near their centres may never
            // come to free them).
            if let (Some((i, j)), true) = (credit.own, end != credit.own && credit.along > length) {
                self.add(i, j, self.model.l_free);
            }
            // A hit ray frees its cells only up to one cell before the hit: a ray grazing a wall
            // at a shallow angle runs through the cells of the wall's face just before it ends
            // on it, and freeing them would carve holes into a face seen from the side (the
            // obstacle thickness of the inverse sensor model). A hit credited to a cell nearer
            // than the reading (noise) frees up to a cell before that cell.
            let free_length = if hit {
                (length.min(credit.along) - self.geometry.resolution).max(0.0)
            } else {
                length
            };
            let free_to = [pose.x + c * free_length, pose.y + s * free_length];
            // A cell believed occupied is freed only by a ray passing near its middle (within
            // 0.35 of a cell from its centre): a ray clipping the corner of a cell that an
            // obstacle fills in part says little about it, and grazing rays would otherwise
            // erase a wall's face cell by cell. Other cells are freed by every ray through them.
            let near = OCCUPIED_PASS_FRACTION * self.geometry.resolution;
            for (i, j) in self.geometry.segment_cells(from, free_to, 0.0) {
                if Some((i, j)) == end {
                    continue;
                }
                if self.log_odds(i, j) > self.model.occupied_above
                    && point_segment_distance(self.geometry.center(i, j), from, free_to) > near
                {
                    continue;
                }
                self.add(i, j, self.model.l_free);
            }
            if let Some((i, j)) = end {
                let l = if hit {
                    self.model.l_occ
                } else {
                    self.model.l_free
                };
                self.add(i, j, l);
            }
        }
    }

    /// The cell a hit `range` along the ray from `from` in direction `dir` (a unit vector) is
    /// credited to, as [`SensedGrid::integrate_scan`] credits it (`None` off the map).
    ///
    /// - The reading's own cell: the point lies on the obstacle's surface, and when that
    ///   surface is a cell boundary rounding could put it in the free cell in front, so the
    ///   cell just beyond it along the ray (by a millionth of a cell) is the one the obstacle
    ///   overlaps.
    /// - With range noise ([`LogOdds::range_window`] > 0), the cell among those the ray
    ///   crosses within the window around the reading, with positive log-odds, that more hit
    ///   readings ended in than in the reading's own cell: the readings of one surface
    ///   scatter by σ about it and most end in the cell it lies in (ties go to the own cell,
    ///   then to the cell nearest the reading). Readings are counted in their own cells, not
    ///   where they were credited, so the counts are the readings' histogram and the first
    ///   few readings do not lock it in.
    pub fn credited_cell(
        &self,
        from: [f64; 2],
        dir: [f64; 2],
        range: f64,
    ) -> Option<(usize, usize)> {
        self.credited(from, dir, range).credited
    }

    /// The reading's own cell and [`SensedGrid::credited_cell`].
    fn credited(&self, from: [f64; 2], dir: [f64; 2], range: f64) -> Credit {
        let g = &self.geometry;
        let at = |t: f64| [from[0] + dir[0] * t, from[1] + dir[1] * t];
        let nudge = 1e-6 * g.resolution;
        let to = at(range);
        let own = g.cell_of([to[0] + dir[0] * nudge, to[1] + dir[1] * nudge]);
        let mut credit = Credit {
            own,
            credited: own,
            along: range,
        };
        let w = self.model.range_window;
        if w <= 0.0 {
            return credit;
        }
        let count = |(i, j): (usize, usize)| self.hits[g.index(i, j)];
        let mut most = own.map_or(0, count);
        for cell in g.segment_cells(at((range - w).max(0.0)), at(range + w), 0.0) {
            if Some(cell) == own || self.log_odds(cell.0, cell.1) <= 0.0 {
                continue;
            }
            let c = g.center(cell.0, cell.1);
            let t = (c[0] - from[0]) * dir[0] + (c[1] - from[1]) * dir[1];
            let n = count(cell);
            let nearer = credit.credited != own && (t - range).abs() < (credit.along - range).abs();
            if n > most || (n == most && nearer) {
                credit.credited = Some(cell);
                credit.along = t;
                most = n;
            }
        }
        credit
    }

    fn add(&mut self, i: usize, j: usize, l: f64) {
        let k = self.geometry.index(i, j);
        self.log_odds[k] = (self.log_odds[k] + l).clamp(self.model.l_min, self.model.l_max);
    }

    /// The log-odds of cell `(i, j)`.
    pub fn log_odds(&self, i: usize, j: usize) -> f64 {
        self.log_odds[self.geometry.index(i, j)]
    }

    /// Set the log-odds of cell `(i, j)` (clamped): a moving obstacle's marks go back to what
    /// the cell was believed before it came.
    pub fn set_log_odds(&mut self, i: usize, j: usize, l: f64) {
        let k = self.geometry.index(i, j);
        self.log_odds[k] = l.clamp(self.model.l_min, self.model.l_max);
        if self.log_odds[k] <= 0.0 {
            self.hits[k] = 0;
        }
    }

    /// The belief about cell `(i, j)`.
    pub fn state(&self, i: usize, j: usize) -> CellState {
        let l = self.log_odds(i, j);
        if l > self.model.occupied_above {
            CellState::Occupied
        } else if l < 0.0 {
            CellState::Free
        } else {
            CellState::Unknown
        }
    }

    /// Forget the weakly believed occupied cells (0 < log-odds < `below`) whose centres lie
    /// within `radius` of `center`: their log-odds go back to the prior 0 (unknown), so a
    /// phantom or stale obstacle seen once or twice is dropped, while a cell confirmed by many
    /// scans stays; a real obstacle is marked again by the next scans. Returns the number of
    /// cells cleared.
    pub fn clear_occupied_within(&mut self, center: [f64; 2], radius: f64, below: f64) -> usize {
        let g = self.geometry;
        let mut cleared = 0;
        for k in 0..g.len() {
            if self.log_odds[k] > 0.0 && self.log_odds[k] < below {
                let (i, j) = g.cell(k);
                let c = g.center(i, j);
                if (c[0] - center[0]).hypot(c[1] - center[1]) <= radius {
                    self.log_odds[k] = 0.0;
                    self.hits[k] = 0;
                    cleared += 1;
                }
            }
        }
        cleared
    }

    /// Number of cells observed at least once and not back at the prior (log-odds ≠ 0).
    pub fn observed_cells(&self) -> usize {
        self.log_odds.iter().filter(|&&l| l != 0.0).count()
    }

    /// The binary map for planning: occupied iff log-odds > [`LogOdds::occupied_above`] (0
    /// by default); unknown cells are free (optimistic).
    pub fn occupancy(&self) -> OccupancyGrid {
        OccupancyGrid {
            geometry: self.geometry,
            occupied: self
                .log_odds
                .iter()
                .map(|&l| l > self.model.occupied_above)
                .collect(),
        }
    }
}

/// Where a ray's reading is credited ([`SensedGrid::credited_cell`]).
struct Credit {
    /// The cell the reading ends in.
    own: Option<(usize, usize)>,
    /// The cell it is credited to.
    credited: Option<(usize, usize)>,
    /// The distance along the ray to the credited cell: the reading's for its own cell, the
    /// projection of the cell's centre otherwise, m.
    along: f64,
}
