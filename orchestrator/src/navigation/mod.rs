//! Navigation on occupancy grids: maps ([`grid`]: the known map of a world description, or a
//! log-odds map built from range rays) and footprint-aware shortest paths ([`planner`]: a disc
//! or a box robot, A*, shortcut smoothing). A library layer only: the closed loop does not use
//! it yet.
pub mod grid;
pub mod planner;
pub mod spec;

pub use grid::{
    CellState, DEFAULT_RESOLUTION, GridError, GridGeometry, LogOdds, OccupancyGrid, Rect,
    SensedGrid, Shape,
};
pub use planner::{BoxPlanner, BoxShape, ClearanceCost, DiscPlanner, Path, PlanError};
pub use spec::{MapSource, NavigationError, NavigationSpec, NavigationSummary, PlanRecord};
