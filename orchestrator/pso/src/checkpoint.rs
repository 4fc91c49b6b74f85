//! Checkpoints: the complete swarm state after an iteration, as JSON, written atomically.
//!
//! A checkpoint holds the configuration, the search space and the [`SwarmState`] (positions,
//! velocities, personal and global bests, iteration, each particle's random-stream position,
//! counters and history). Floats are written by serde_json's shortest round-trip formatting and
//! read back with its `float_roundtrip` parser, so every f64 is restored bit for bit; +∞ costs are
//! written as the string `"inf"` (JSON has no infinities). Resuming therefore continues to the
//! bit-identical result of an uninterrupted run.
//!
//! The file is replaced atomically: written to a temporary file in the same directory, fsync'ed,
//! renamed over the target, and the directory fsync'ed; a reader (or a crash) sees either the
//! old or the new checkpoint, never a partial one.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::swarm::{Pso, SwarmState};
use super::{Observer, ObserverError, Progress, PsoConfig, PsoError, SearchSpace};

/// Value of the `format` field.
pub const FORMAT: &str = "fopid-pso-checkpoint";
/// Version of the layout; bumped on any incompatible change.
/// Version 2 added each personal best's infeasibility (Deb's rule); version 1 files are refused.
pub const VERSION: u32 = 2;

/// A checkpoint as read from a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// The configuration of the run that wrote it.
    pub config: PsoConfig,
    /// Its search space.
    pub space: SearchSpace,
    /// The swarm after `state.iteration` iterations.
    pub state: SwarmState,
    /// Optional description of the problem the run optimises, written by the application
    /// (e.g. `fopid tune`: scenario, plant, controller settings) so that a resume can check
    /// that the objective is the same; the optimiser itself never reads it. Absent in
    /// checkpoints written without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub context: Option<serde_json::Value>,
}

/// Borrowed form for writing without copying the state.
#[derive(Serialize)]
struct CheckpointRef<'a> {
    format: &'a str,
    version: u32,
    config: &'a PsoConfig,
    space: &'a SearchSpace,
    state: &'a SwarmState,
    #[serde(skip_serializing_if = "Option::is_none")]
    context: Option<&'a serde_json::Value>,
}

/// Serialises a checkpoint of `state` to JSON.
pub fn to_json(config: &PsoConfig, space: &SearchSpace, state: &SwarmState) -> String {
    to_json_with_context(config, space, state, None)
}

/// Serialises a checkpoint of `state` to JSON with an application `context` (see
/// [`Checkpoint::context`]).
pub fn to_json_with_context(
    config: &PsoConfig,
    space: &SearchSpace,
    state: &SwarmState,
    context: Option<&serde_json::Value>,
) -> String {
    serde_json::to_string(&CheckpointRef {
        format: FORMAT,
        version: VERSION,
        config,
        space,
        state,
        context,
    })
    .expect("a swarm state with finite floats always serialises")
}

/// Writes `contents` to `path` with [`fopid_output::write_atomic`] (temp file, fsync, rename,
/// fsync of the directory; the usual file mode).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), PsoError> {
    fopid_output::write_atomic(path, contents).map_err(|source| PsoError::CheckpointIo {
        path: path.to_owned(),
        source,
    })
}

impl Checkpoint {
    /// Parses a checkpoint; `path` is only used in messages.
    pub fn from_json(text: &str, path: &Path) -> Result<Self, PsoError> {
        let invalid = |message: String| PsoError::CheckpointInvalid {
            path: path.to_owned(),
            message,
        };
        // Check the header first so that a foreign JSON file gets a clear message.
        #[derive(Deserialize)]
        struct Header {
            format: Option<String>,
            version: Option<u32>,
        }
        let header: Header =
            serde_json::from_str(text).map_err(|e| invalid(format!("not JSON: {e}")))?;
        if header.format.as_deref() != Some(FORMAT) {
            return Err(invalid(format!(
                "format is {:?}, expected {FORMAT:?}",
                header.format
            )));
        }
        if header.version != Some(VERSION) {
            let hint = if header.version == Some(1) {
                " (version 1 predates ranking failed evaluations by infeasibility and cannot \
                 be resumed to the same result: start a new run)"
            } else {
                ""
            };
            return Err(invalid(format!(
                "version is {:?}, this program reads version {VERSION}{hint}",
                header.version
            )));
        }
        serde_json::from_str(text).map_err(|e| invalid(e.to_string()))
    }

    /// Reads and parses a checkpoint file.
    pub fn load(path: &Path) -> Result<Self, PsoError> {
        let text = std::fs::read_to_string(path).map_err(|source| PsoError::CheckpointIo {
            path: path.to_owned(),
            source,
        })?;
        Self::from_json(&text, path)
    }

    /// The state to resume `pso` from, after checking that the checkpoint was written by a run
    /// with the same result-determining settings (everything but `threads` and `prune`) and the
    /// same search space, and that the state is consistent.
    pub fn into_state_for(self, pso: &Pso) -> Result<SwarmState, PsoError> {
        check_same_run(&self.config, &self.space, pso.config(), pso.space())?;
        pso.check_state(&self.state)
            .map_err(|message| PsoError::CheckpointInvalid {
                path: PathBuf::new(),
                message,
            })?;
        Ok(self.state)
    }
}

/// Compares two configurations field by field; the error names the first difference.
fn check_same_run(
    ck: &PsoConfig,
    ck_space: &SearchSpace,
    cur: &PsoConfig,
    cur_space: &SearchSpace,
) -> Result<(), PsoError> {
    fn cmp<T: PartialEq + std::fmt::Debug>(field: &str, a: &T, b: &T) -> Result<(), PsoError> {
        if a == b {
            Ok(())
        } else {
            Err(PsoError::CheckpointMismatch {
                field: field.to_owned(),
                checkpoint: format!("{a:?}"),
                current: format!("{b:?}"),
            })
        }
    }
    cmp("seed", &ck.seed, &cur.seed)?;
    cmp("particles", &ck.particles, &cur.particles)?;
    cmp("iterations", &ck.iterations, &cur.iterations)?;
    cmp("c1", &ck.c1, &cur.c1)?;
    cmp("c2", &ck.c2, &cur.c2)?;
    cmp("inertia", &ck.inertia, &cur.inertia)?;
    cmp("boundary", &ck.boundary, &cur.boundary)?;
    cmp("velocity_clamp", &ck.velocity_clamp, &cur.velocity_clamp)?;
    cmp("velocity_init", &ck.velocity_init, &cur.velocity_init)?;
    cmp("dimension", &ck_space.dimension(), &cur_space.dimension())?;
    for (i, (a, b)) in ck_space
        .coordinates()
        .iter()
        .zip(cur_space.coordinates())
        .enumerate()
    {
        cmp(&format!("coordinate {i} name"), &a.name, &b.name)?;
        cmp(
            &format!("coordinate {i} ({}) bounds", b.name),
            &(a.lower, a.upper),
            &(b.lower, b.upper),
        )?;
        cmp(
            &format!("coordinate {i} ({}) fixed value", b.name),
            &a.fixed,
            &b.fixed,
        )?;
    }
    Ok(())
}

/// Writes a checkpoint after every iteration.
#[derive(Debug, Clone)]
pub struct CheckpointObserver {
    path: PathBuf,
    context: Option<serde_json::Value>,
}

impl CheckpointObserver {
    /// Checkpoints go to `path` (replaced atomically each time).
    pub fn new(path: impl Into<PathBuf>) -> Self {
        CheckpointObserver {
            path: path.into(),
            context: None,
        }
    }

    /// Also write this application context into every checkpoint ([`Checkpoint::context`]).
    pub fn with_context(mut self, context: serde_json::Value) -> Self {
        self.context = Some(context);
        self
    }

    /// The checkpoint file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Observer for CheckpointObserver {
    fn on_iteration(&mut self, progress: &Progress<'_>) -> Result<(), ObserverError> {
        let json = to_json_with_context(
            progress.config,
            progress.space,
            progress.state,
            self.context.as_ref(),
        );
        write_atomic(&self.path, json.as_bytes())?;
        Ok(())
    }
}
