//! Navigation of the wheeled robot: the [`signals`] between plant, navigator and loops, the
//! paper's §3C reactive obstacle [`avoidance`], and navigation on occupancy grids: maps ([`grid`]: the known map of a world description, or a
//! log-odds map built from range rays) and footprint-aware shortest paths ([`planner`]: a disc
//! or a box robot, A*, shortcut smoothing), moving obstacles tracked in the scans
//! ([`tracking`]), the scenario table ([`spec`]) and the [`navigator`] that turns them into
//! (v_d, θ_d) for the two loops.
pub mod avoidance;
pub mod grid;
pub mod navigator;
pub mod planner;
pub mod range_check;
pub mod signals;
pub mod spec;
pub mod tracking;

pub use grid::{
    CellState, DEFAULT_RESOLUTION, GridError, GridGeometry, LogOdds, OccupancyGrid, Rect,
    SensedGrid, Shape,
};
pub use navigator::{Command, Navigator, NavigatorError, map_rect, planning_margin};
pub use planner::{
    BoxPlanner, BoxShape, ClearanceCost, DiscPlanner, PlanError, PlannedPath, Planner,
};
pub use spec::{
    MapCells, MapSource, NavigationError, NavigationRecord, NavigationSpec, NavigationSummary,
    PlanRecord,
};
