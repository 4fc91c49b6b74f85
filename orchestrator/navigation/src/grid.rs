//! Occupancy grids over an axis-aligned world rectangle.
//!
//! - [`OccupancyGrid`]: a binary map. [`OccupancyGrid::from_world`] rasterises a
//!   [`WorldDescription`] exactly: a cell is occupied iff an obstacle or an arena wall overlaps
//!   the cell's square with positive area (an exact shape-versus-square test, not a test of the
//!   centre): a circle by its distance to the square, a box or convex polygon by separating
//!   axes. A shape that only touches a cell's edge or corner (to within 1 nm,
//!   [`OVERLAP_TOLERANCE`]) leaves it free.
//! - [`SensedGrid`]: log-odds occupancy built from range rays (occupancy grid mapping with an
//!   inverse sensor model: cells a ray passes through get `l_free`, the cell of its end point
//!   `l_occ`, clamped). Unknown cells count as free in [`SensedGrid::occupancy`] ("optimistic"
//!   planning). A cell is believed occupied above [`LogOdds::occupied_above`]: one hit for
//!   an exact sensor, a second, confirming hit for one that makes spurious returns
//!   ([`LogOdds::for_sensors`]).
use rapier_world::{Arena, Obstacle, WorldDescription};
use thiserror::Error;

mod sensed;
pub use sensed::{
    CellState, HitFilter, LogOdds, NO_RETURN_SIGMAS, RANGE_WINDOW_SIGMAS, SensedGrid, range_window,
};

/// A ray frees a believed-occupied cell it passes through only within this fraction of a cell
/// from the cell's centre ([`SensedGrid::integrate_scan`]).
pub const OCCUPIED_PASS_FRACTION: f64 = 0.35;

/// Distance from `p` to the segment `a → b`, m.
pub fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let u = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - u * dx).hypot(p[1] - a[1] - u * dy)
}

/// The default cell size, m.
pub const DEFAULT_RESOLUTION: f64 = 0.05;

/// An axis-aligned rectangle, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge.
    pub x_min: f64,
    /// Bottom edge.
    pub y_min: f64,
    /// Right edge.
    pub x_max: f64,
    /// Top edge.
    pub y_max: f64,
}

impl Rect {
    /// The smallest rectangle holding every point (an empty, inverted rectangle for none).
    pub fn bounding(points: impl IntoIterator<Item = [f64; 2]>) -> Rect {
        points.into_iter().fold(
            Rect {
                x_min: f64::INFINITY,
                y_min: f64::INFINITY,
                x_max: f64::NEG_INFINITY,
                y_max: f64::NEG_INFINITY,
            },
            |r, p| Rect {
                x_min: r.x_min.min(p[0]),
                y_min: r.y_min.min(p[1]),
                x_max: r.x_max.max(p[0]),
                y_max: r.y_max.max(p[1]),
            },
        )
    }

    /// The smallest rectangle holding both.
    pub fn union(self, other: Rect) -> Rect {
        Rect {
            x_min: self.x_min.min(other.x_min),
            y_min: self.y_min.min(other.y_min),
            x_max: self.x_max.max(other.x_max),
            y_max: self.y_max.max(other.y_max),
        }
    }

    /// The arena's inner rectangle grown by its wall thickness: the walls lie inside.
    pub fn of_arena(a: &Arena) -> Rect {
        Rect {
            x_min: a.x_min - a.wall_thickness,
            y_min: a.y_min - a.wall_thickness,
            x_max: a.x_max + a.wall_thickness,
            y_max: a.y_max + a.wall_thickness,
        }
    }
}

/// The most cells a map grid may have: 2·10⁷, a 45 m square arena at 1 cm or a 220 m one at
/// the default 5 cm. A known map whose first plan searched every cell (an unreachable goal)
/// peaked at 1.8 GB on a 10⁸-cell grid, 18 bytes a cell, after 80 s of planning; the limit
/// keeps such a navigator near 0.4 GB and its plans to seconds.
pub const MAX_CELLS: usize = 20_000_000;

/// Why a grid cannot be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GridError {
    /// The resolution is not a finite positive number.
    #[error("grid resolution must be finite and positive, got {0}")]
    BadResolution(f64),
    /// The rectangle is empty or not finite.
    #[error("grid rectangle must be finite with x_max > x_min and y_max > y_min, got {0:?}")]
    BadRect(Rect),
    /// The world has no arena and no rectangle was given.
    #[error("the world has no arena: give the grid rectangle")]
    NoBounds,
    /// The grid would have more than [`MAX_CELLS`] cells.
    #[error(
        "a grid of {nx} × {ny} cells of {resolution} m (a {width:.1} m × {height:.1} m map) \
         is more than the limit of {MAX_CELLS} cells: raise [navigation] resolution or make \
         the arena smaller"
    )]
    TooLarge {
        /// Columns.
        nx: f64,
        /// Rows.
        ny: f64,
        /// The cell size, m.
        resolution: f64,
        /// The map's width, m.
        width: f64,
        /// The map's height, m.
        height: f64,
    },
}

/// The cell layout: origin, cell size and the number of columns and rows. Cell `(i, j)`
/// covers `[x_min + i·res, x_min + (i+1)·res) × [y_min + j·res, y_min + (j+1)·res)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridGeometry {
    /// Left edge of column 0, m.
    pub x_min: f64,
    /// Bottom edge of row 0, m.
    pub y_min: f64,
    /// Cell size, m.
    pub resolution: f64,
    /// Number of columns.
    pub nx: usize,
    /// Number of rows.
    pub ny: usize,
}

impl GridGeometry {
    /// The layout covering `rect` (the last column and row may reach past it).
    pub fn new(rect: Rect, resolution: f64) -> Result<Self, GridError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(GridError::BadResolution(resolution));
        }
        let finite = [rect.x_min, rect.y_min, rect.x_max, rect.y_max]
            .iter()
            .all(|v| v.is_finite());
        if !finite || rect.x_max <= rect.x_min || rect.y_max <= rect.y_min {
            return Err(GridError::BadRect(rect));
        }
        // The 1e-9 keeps a side that is a whole number of cells from gaining a sliver column.
        let count = |len: f64| ((len / resolution) - 1e-9).ceil().max(1.0);
        let (fx, fy) = (
            count(rect.x_max - rect.x_min),
            count(rect.y_max - rect.y_min),
        );
        if fx * fy > MAX_CELLS as f64 {
            return Err(GridError::TooLarge {
                nx: fx,
                ny: fy,
                resolution,
                width: rect.x_max - rect.x_min,
                height: rect.y_max - rect.y_min,
            });
        }
        Ok(GridGeometry {
            x_min: rect.x_min,
            y_min: rect.y_min,
            resolution,
            nx: fx as usize,
            ny: fy as usize,
        })
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether the grid has no cells (never, for a grid built by [`GridGeometry::new`]).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The flat index of cell `(i, j)` (row-major).
    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }

    /// The cell `(i, j)` of a flat index.
    pub fn cell(&self, index: usize) -> (usize, usize) {
        (index % self.nx, index / self.nx)
    }

    /// The cell containing point `p`, or `None` outside the grid.
    pub fn cell_of(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        let (fi, fj) = (
            ((p[0] - self.x_min) / self.resolution).floor(),
            ((p[1] - self.y_min) / self.resolution).floor(),
        );
        (fi >= 0.0 && fj >= 0.0 && fi < self.nx as f64 && fj < self.ny as f64)
            .then_some((fi as usize, fj as usize))
    }

    /// Whether the signed cell `(i, j)` is inside the grid.
    pub fn contains(&self, i: i64, j: i64) -> bool {
        i >= 0 && j >= 0 && (i as usize) < self.nx && (j as usize) < self.ny
    }

    /// The centre of cell `(i, j)`, m.
    pub fn center(&self, i: usize, j: usize) -> [f64; 2] {
        [
            self.x_min + (i as f64 + 0.5) * self.resolution,
            self.y_min + (j as f64 + 0.5) * self.resolution,
        ]
    }

    /// The square of cell `(i, j)`.
    pub fn cell_rect(&self, i: usize, j: usize) -> Rect {
        let (x, y) = (
            self.x_min + i as f64 * self.resolution,
            self.y_min + j as f64 * self.resolution,
        );
        Rect {
            x_min: x,
            y_min: y,
            x_max: x + self.resolution,
            y_max: y + self.resolution,
        }
    }

    /// The cells whose squares the segment `a → b` passes through, column by column (the set
    /// an Amanatides–Woo traversal visits), in no particular order. `pad` (m) widens each
    /// column's row range: `pad > 0` also returns cells the segment only touches at an edge or
    /// a corner (a conservative set for collision checks). Cells outside the grid are left out.
    pub fn segment_cells(&self, a: [f64; 2], b: [f64; 2], pad: f64) -> Vec<(usize, usize)> {
        let res = self.resolution;
        let (ax, ay) = ((a[0] - self.x_min) / res, (a[1] - self.y_min) / res);
        let (bx, by) = ((b[0] - self.x_min) / res, (b[1] - self.y_min) / res);
        let pad = pad / res;
        let (x_lo, x_hi) = (ax.min(bx), ax.max(bx));
        let y_at = |x: f64| {
            if bx == ax {
                ay
            } else {
                ay + (by - ay) * (x - ax) / (bx - ax)
            }
        };
        let mut cells = Vec::new();
        let i_lo = (x_lo - pad).floor().max(0.0) as i64;
        let i_hi = ((x_hi + pad).floor() as i64).min(self.nx as i64 - 1);
        for i in i_lo..=i_hi {
            let (cx0, cx1) = ((i as f64).max(x_lo), (i as f64 + 1.0).min(x_hi));
            let (y0, y1) = if bx == ax {
                (ay, by)
            } else if cx0 > cx1 {
                // Only within pad of this column: the nearer end's row range.
                let x = if (i as f64) > x_hi { x_hi } else { x_lo };
                (y_at(x), y_at(x))
            } else {
                (y_at(cx0), y_at(cx1))
            };
            let (lo, hi) = (y0.min(y1) - pad, y0.max(y1) + pad);
            let j_lo = lo.floor().max(0.0) as i64;
            let j_hi = (hi.floor() as i64).min(self.ny as i64 - 1);
            for j in j_lo..=j_hi {
                if i >= 0 {
                    cells.push((i as usize, j as usize));
                }
            }
        }
        cells
    }
}

/// How deep, m, a shape must reach into a cell to overlap it: 1 nm, so that a shape whose edge
/// lies on a cell boundary (up to rounding of the boundary's coordinate) leaves that cell free.
pub const OVERLAP_TOLERANCE: f64 = 1e-9;

/// Whether the disc (`center`, `radius`) overlaps the rectangle: the distance from the centre
/// to the rectangle is below the radius by more than [`OVERLAP_TOLERANCE`].
pub fn disc_overlaps_rect(center: [f64; 2], radius: f64, rect: &Rect) -> bool {
    let dx = (rect.x_min - center[0])
        .max(0.0)
        .max(center[0] - rect.x_max);
    let dy = (rect.y_min - center[1])
        .max(0.0)
        .max(center[1] - rect.y_max);
    dx.hypot(dy) < radius - OVERLAP_TOLERANCE
}

/// Whether the convex polygon (vertices in order, either winding) overlaps the rectangle, by
/// separating axes: the rectangle's two axes and every edge normal. Shapes whose projections
/// on some axis overlap by no more than [`OVERLAP_TOLERANCE`] do not overlap.
pub fn convex_polygon_overlaps_rect(poly: &[[f64; 2]], rect: &Rect) -> bool {
    let corners = [
        [rect.x_min, rect.y_min],
        [rect.x_max, rect.y_min],
        [rect.x_max, rect.y_max],
        [rect.x_min, rect.y_max],
    ];
    let separated = |axis: [f64; 2]| {
        let norm = axis[0].hypot(axis[1]);
        let axis = [axis[0] / norm, axis[1] / norm];
        let proj = |pts: &[[f64; 2]]| {
            pts.iter()
                .map(|p| p[0] * axis[0] + p[1] * axis[1])
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                })
        };
        let (a0, a1) = proj(poly);
        let (b0, b1) = proj(&corners);
        a1 <= b0 + OVERLAP_TOLERANCE || b1 <= a0 + OVERLAP_TOLERANCE
    };
    if separated([1.0, 0.0]) || separated([0.0, 1.0]) {
        return false;
    }
    (0..poly.len()).all(|k| {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let normal = [q[1] - p[1], p[0] - q[0]];
        normal == [0.0, 0.0] || !separated(normal)
    })
}

/// The four corners of a rectangle with centre, half-extents along its own axes and rotation.
pub fn box_corners(center: [f64; 2], half_extents: [f64; 2], angle: f64) -> [[f64; 2]; 4] {
    let (s, c) = angle.sin_cos();
    let [hx, hy] = half_extents;
    [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]
        .map(|[u, v]| [center[0] + c * u - s * v, center[1] + s * u + c * v])
}

/// A shape of the world, as the rasteriser sees it.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A disc.
    Disc {
        /// Centre, m.
        center: [f64; 2],
        /// Radius, m.
        radius: f64,
    },
    /// A convex polygon (a box becomes its four corners).
    Convex(Vec<[f64; 2]>),
}

impl Shape {
    /// The shape of an obstacle.
    pub fn of_obstacle(obstacle: &Obstacle) -> Shape {
        match obstacle {
            Obstacle::Box {
                center,
                half_extents,
                angle,
                ..
            } => Shape::Convex(box_corners(*center, *half_extents, *angle).to_vec()),
            Obstacle::Circle { center, radius, .. } => Shape::Disc {
                center: *center,
                radius: *radius,
            },
            Obstacle::Polygon { vertices, .. } => Shape::Convex(vertices.clone()),
        }
    }

    /// The arena's four walls: rectangles of the wall thickness outside the inner rectangle
    /// (overlapping at the corners).
    pub fn of_arena(arena: &Arena) -> [Shape; 4] {
        let t = arena.wall_thickness;
        let (x0, y0, x1, y1) = (arena.x_min, arena.y_min, arena.x_max, arena.y_max);
        let rect = |xa: f64, ya: f64, xb: f64, yb: f64| {
            Shape::Convex(vec![[xa, ya], [xb, ya], [xb, yb], [xa, yb]])
        };
        [
            rect(x0 - t, y0 - t, x1 + t, y0),
            rect(x1, y0 - t, x1 + t, y1 + t),
            rect(x0 - t, y1, x1 + t, y1 + t),
            rect(x0 - t, y0 - t, x0, y1 + t),
        ]
    }

    /// The axis-aligned bounding rectangle.
    pub fn bounds(&self) -> Rect {
        match self {
            Shape::Disc { center, radius } => Rect {
                x_min: center[0] - radius,
                y_min: center[1] - radius,
                x_max: center[0] + radius,
                y_max: center[1] + radius,
            },
            Shape::Convex(pts) => Rect::bounding(pts.iter().copied()),
        }
    }

    /// Whether the shape overlaps the rectangle with positive area.
    pub fn overlaps_rect(&self, rect: &Rect) -> bool {
        match self {
            Shape::Disc { center, radius } => disc_overlaps_rect(*center, *radius, rect),
            Shape::Convex(pts) => convex_polygon_overlaps_rect(pts, rect),
        }
    }
}

/// A binary occupancy map: `true` = occupied.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    geometry: GridGeometry,
    occupied: Vec<bool>,
}

impl OccupancyGrid {
    /// An all-free grid.
    pub fn empty(geometry: GridGeometry) -> Self {
        OccupancyGrid {
            geometry,
            occupied: vec![false; geometry.len()],
        }
    }

    /// The known map of a world: its obstacles and arena walls rasterised exactly (see the
    /// module doc). `rect` defaults to the arena's inner rectangle grown by the wall thickness,
    /// so the walls are inside the grid; a world without an arena needs `rect`.
    pub fn from_world(
        world: &WorldDescription,
        rect: Option<Rect>,
        resolution: f64,
    ) -> Result<Self, GridError> {
        let rect = match (rect, world.arena) {
            (Some(r), _) => r,
            (None, Some(a)) => Rect::of_arena(&a),
            (None, None) => return Err(GridError::NoBounds),
        };
        let mut grid = OccupancyGrid::empty(GridGeometry::new(rect, resolution)?);
        for obstacle in &world.obstacles {
            grid.rasterise(&Shape::of_obstacle(obstacle));
        }
        if let Some(arena) = &world.arena {
            for wall in Shape::of_arena(arena) {
                grid.rasterise(&wall);
            }
        }
        Ok(grid)
    }

    /// Mark every cell the shape overlaps (positive area) as occupied.
    pub fn rasterise(&mut self, shape: &Shape) {
        let g = self.geometry;
        let b = shape.bounds();
        let span = |lo: f64, hi: f64, origin: f64, n: usize| {
            let a = ((lo - origin) / g.resolution).floor().max(0.0);
            let z = ((hi - origin) / g.resolution).floor().min(n as f64 - 1.0);
            (a as usize, z)
        };
        let (i0, i1) = span(b.x_min, b.x_max, g.x_min, g.nx);
        let (j0, j1) = span(b.y_min, b.y_max, g.y_min, g.ny);
        if i1 < 0.0 || j1 < 0.0 {
            return;
        }
        for j in j0..=j1 as usize {
            for i in i0..=i1 as usize {
                if shape.overlaps_rect(&g.cell_rect(i, j)) {
                    self.occupied[g.index(i, j)] = true;
                }
            }
        }
    }

    /// The cell layout.
    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// Whether cell `(i, j)` is occupied.
    pub fn is_occupied(&self, i: usize, j: usize) -> bool {
        self.occupied[self.geometry.index(i, j)]
    }

    /// Set cell `(i, j)`.
    pub fn set(&mut self, i: usize, j: usize, occupied: bool) {
        let k = self.geometry.index(i, j);
        self.occupied[k] = occupied;
    }

    /// The cells, row-major (`true` = occupied).
    pub fn cells(&self) -> &[bool] {
        &self.occupied
    }
}
