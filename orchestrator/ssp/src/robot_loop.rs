//! The closed loop of a scenario as an SSP 1.0 system of FMUs alone (`fopid ssp`):
//!
//! ```text
//! world (RobotWorld.fmu) ──x, y, θ, v, ω, ranges, scan──▶ navigator (Navigator.fmu)
//!   ▲                                                       │ v_d          │ θ_d
//!   │ u_v                  ┌── velocity (FopidController) ◀─┘ setpoint      │
//!   └──────────────────────┤        measurement ◀── world.v                  │
//!     u_φ (eq. 16–17)      └── azimuth (FopidController) ◀──────────────────┘ setpoint
//!                                   measurement ◀── world.θ
//! ```
//!
//! The world and the navigator read the scenario packaged in their `resources/`; the two
//! controllers get the scenario's parameter tables as inline parameter bindings (every FMU
//! parameter, valued by [`fmu_parameters`], as the native master sets them). The default
//! experiment is the scenario's duration with its communication step as the OSP
//! `FixedStepAlgorithm` annotation (libcosim reads it). The plant is always the rapier world:
//! compare with the native run `fopid simulate --scenario NAME --plant rapier`.
use std::path::{Path, PathBuf};

use fopid_fmu::fmi2::description::VarType;
use fopid_fmu::variables::Value;

use super::ssd::{
    Component, Connection, Connector, ConnectorKind, ParameterValue, SystemStructure,
};
use crate::package::{self, ArchiveEntry, FmuBinary, PackageError};
use fopid_robot::fmu_models::signals::WorldSignal;
use fopid_robot::gains::fmu_parameters;
use fopid_robot::scenario::{PlantKind, ResolvedScenario};

/// The world's outputs the navigator reads, by the same name on both sides, with their FMI
/// types: the signals of [`WorldSignal::ALL`], then `range_0` … `range_{rays-1}`.
pub fn world_to_navigator(rays: usize) -> Vec<(String, VarType)> {
    WorldSignal::ALL
        .iter()
        .map(|s| (s.name().to_string(), s.var_type()))
        .chain((0..rays).map(|i| (format!("range_{i}"), VarType::Real)))
        .collect()
}

/// Component names of the loop.
pub const WORLD: &str = "world";
/// See [`WORLD`].
pub const NAVIGATOR: &str = "navigator";
/// See [`WORLD`].
pub const VELOCITY: &str = "velocity";
/// See [`WORLD`].
pub const AZIMUTH: &str = "azimuth";

fn typed_connector(name: &str, kind: ConnectorKind, var_type: VarType) -> Connector {
    Connector {
        name: name.to_string(),
        kind,
        type_name: var_type.as_str().to_string(),
    }
}

fn connector(name: &str, kind: ConnectorKind) -> Connector {
    typed_connector(name, kind, VarType::Real)
}

fn link(from: (&str, &str), to: (&str, &str)) -> Connection {
    Connection {
        start_element: from.0.to_string(),
        start_connector: from.1.to_string(),
        end_element: to.0.to_string(),
        end_connector: to.1.to_string(),
    }
}

fn controller(name: &str, params: &fopid_fmu::core::Parameters) -> Component {
    Component {
        name: name.to_string(),
        source: "resources/FopidController.fmu".into(),
        connectors: vec![
            connector("setpoint", ConnectorKind::Input),
            connector("measurement", ConnectorKind::Input),
            connector("u", ConnectorKind::Output),
        ],
        parameters: fmu_parameters(params)
            .map(|(v, x)| {
                let value = match x {
                    Value::Real(r) => ParameterValue::Real(r),
                    Value::Integer(n) => ParameterValue::Integer(n),
                    Value::Boolean(b) => ParameterValue::Boolean(b),
                };
                (v.name.to_string(), value)
            })
            .collect(),
    }
}

/// The system of the scenario's loop (see the module docs).
pub fn robot_loop(resolved: &ResolvedScenario) -> SystemStructure {
    let scenario = &resolved.scenario;
    let rays = scenario.world_description().sensors.count;
    let signals = world_to_navigator(rays);
    let mut world_connectors = vec![
        connector("u_v", ConnectorKind::Input),
        connector("u_phi", ConnectorKind::Input),
    ];
    world_connectors.extend(
        signals
            .iter()
            .map(|(s, t)| typed_connector(s, ConnectorKind::Output, *t)),
    );
    let mut navigator_connectors: Vec<Connector> = signals
        .iter()
        .map(|(s, t)| typed_connector(s, ConnectorKind::Input, *t))
        .collect();
    navigator_connectors.push(connector("v_d", ConnectorKind::Output));
    navigator_connectors.push(connector("theta_d", ConnectorKind::Output));
    let mut connections: Vec<Connection> = signals
        .iter()
        .map(|(s, _)| link((WORLD, s), (NAVIGATOR, s)))
        .collect();
    connections.extend([
        link((NAVIGATOR, "v_d"), (VELOCITY, "setpoint")),
        link((WORLD, "v"), (VELOCITY, "measurement")),
        link((NAVIGATOR, "theta_d"), (AZIMUTH, "setpoint")),
        link((WORLD, "theta"), (AZIMUTH, "measurement")),
        link((VELOCITY, "u"), (WORLD, "u_v")),
        link((AZIMUTH, "u"), (WORLD, "u_phi")),
    ]);
    SystemStructure {
        name: scenario.name.clone(),
        components: vec![
            Component {
                name: WORLD.into(),
                source: format!("resources/{}", package::ROBOT_WORLD_FILE_NAME),
                connectors: world_connectors,
                parameters: Vec::new(),
            },
            Component {
                name: NAVIGATOR.into(),
                source: format!("resources/{}", package::NAVIGATOR_FILE_NAME),
                connectors: navigator_connectors,
                parameters: Vec::new(),
            },
            controller(VELOCITY, &resolved.velocity),
            controller(AZIMUTH, &resolved.azimuth),
        ],
        connections,
        start_time: 0.0,
        stop_time: Some(scenario.duration),
        step_size: Some(scenario.communication_step),
    }
}

/// Write `out_dir/NAME.ssp` for the resolved scenario (its plant set to the rapier world): the
/// SSD of [`robot_loop`] and the three FMUs, packaged from the built libraries.
pub fn write_robot_loop_ssp(
    out_dir: &Path,
    resolved: &ResolvedScenario,
) -> Result<PathBuf, PackageError> {
    let mut resolved = resolved.clone();
    resolved.scenario.plant = PlantKind::Rapier;
    let scenario = &resolved.scenario;
    let staging = tempfile::tempdir().map_err(|source| PackageError::Io {
        path: std::env::temp_dir(),
        source,
    })?;
    let controller = package::write_fmu(
        staging.path(),
        &package::locate_library(FmuBinary::Controller)?,
    )?;
    let world = package::write_robot_world_fmu(
        staging.path(),
        &package::locate_library(FmuBinary::RobotWorld)?,
        scenario,
    )?;
    let navigator = package::write_navigator_fmu(
        staging.path(),
        &package::locate_library(FmuBinary::Navigator)?,
        scenario,
    )?;
    let read = |path: &Path| {
        std::fs::read(path).map_err(|source| PackageError::Io {
            path: path.to_path_buf(),
            source,
        })
    };
    let mut entries = vec![ArchiveEntry {
        name: "SystemStructure.ssd".into(),
        bytes: robot_loop(&resolved).to_xml().into_bytes(),
        mode: 0o644,
    }];
    for fmu in [&controller, &world, &navigator] {
        let name = fmu
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        entries.push(ArchiveEntry {
            name: format!("resources/{name}"),
            bytes: read(fmu)?,
            mode: 0o644,
        });
    }
    package::write_archive(out_dir, &format!("{}.ssp", scenario.name), &entries)
}
