//! FMU importer: loads FMI 2.0 Co-Simulation FMUs through their real C ABI (libloading) and
//! offers a safe API over them. Its `ffi` and `instance` submodules and the FMU's own ABI shell
//! are the only places of the project with `unsafe` code (the crate denies it elsewhere).
//!
//! ```no_run
//! # use std::path::Path;
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use fopid_importer::Fmu;
//! let fmu = Fmu::open(Path::new("FopidController.fmu"))?;
//! let mut c = fmu.instantiate("velocity", false)?;
//! let (sp, u) = (c.value_reference("setpoint")?, c.value_reference("u")?);
//! c.setup_experiment(None, 0.0, None)?;
//! c.enter_initialization_mode()?;
//! c.exit_initialization_mode()?;
//! c.set_real(&[sp], &[1.0])?;
//! let mut out = [0.0];
//! c.get_real(&[u], &mut out)?;
//! c.do_step(0.0, 1e-3, true)?;
//! # Ok(()) }
//! ```
//!
//! What [`Fmu::open`] does, in order:
//! 1. an `.fmu` file is unpacked into a private temporary directory (removed when the last
//!    [`Instance`] and the [`Fmu`] are gone); entries escaping it (absolute names, `..`,
//!    symbolic links, special files) are refused with an error naming the entry, and so are
//!    archives over [`OpenOptions::max_unpacked_size`] (2 GiB by default). A directory is used
//!    as it is.
//! 2. `modelDescription.xml` is parsed leniently ([`model_description`]); `fmiVersion` must be
//!    `2.0` and `<CoSimulation>` present.
//! 3. `binaries/linux64/<modelIdentifier>.so` must exist; it is loaded with
//!    `RTLD_NOW | RTLD_LOCAL`, so an unresolvable dependency is an error now, not an abort at
//!    the first call. All 34 common + co-simulation `fmi2*` functions are resolved at once; a
//!    missing one is [`ImportError::MissingSymbol`] naming it. `fmi2GetVersion` must say `2.0`
//!    and `fmi2GetTypesPlatform` `default`.
//!
//! FMUs made by pythonfmu call into libpython without linking it: load
//! `libpython3.X.so` with [`preload_global`] first (`RTLD_GLOBAL`), else loading fails with
//! `undefined symbol: _Py_NoneStruct` (the error says so).
//!
//! Messages the FMU logs reach the [`log`] crate at `debug` level with target `fmu` (the CLI's
//! `-vv`), are kept per instance ([`Instance::take_log`]) and are attached to the
//! [`FmiError`] of the call during which they were logged.
#![deny(unsafe_code)] // only the `ffi` and `instance` modules allow it

mod archive;
pub mod error;
#[allow(unsafe_code)] // the C ABI of loaded FMUs: types, symbol table, logger callback
mod ffi;
#[allow(unsafe_code)] // calls through the resolved fmi2* function pointers
mod instance;
pub mod model_description;

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

pub use archive::file_uri;
pub use error::{FmiError, ImportError, LogRecord, Status};
pub use ffi::SYMBOLS;
pub use instance::Instance;
pub use model_description::{
    Causality, CoSimulation, DefaultExperiment, Initial, LogCategory, ModelDescription,
    ModelStructure, ScalarVariable, StartValue, Unknown, Variability, VariableType,
};

/// The platform directory under `binaries/` this importer loads from.
pub const PLATFORM: &str = "linux64";

/// Options of [`Fmu::open_with`].
#[derive(Debug, Clone)]
pub struct OpenOptions {
    /// Where the private unpack directory of an `.fmu` is created (default: the system's
    /// temporary directory).
    pub unpack_parent: Option<PathBuf>,
    /// Largest total uncompressed size of an archive, bytes (default 2 GiB).
    pub max_unpacked_size: u64,
    /// Largest number of archive entries (default 100 000).
    pub max_entries: usize,
    /// Largest ratio of an entry's uncompressed to compressed size for an entry over 1 MiB
    /// (default 100: a shared library deflates about 3:1, a 2 GB zip bomb of zeros 1000:1).
    pub max_ratio: u64,
}

impl Default for OpenOptions {
    fn default() -> Self {
        OpenOptions {
            unpack_parent: None,
            max_unpacked_size: 2 << 30,
            max_entries: 100_000,
            max_ratio: 100,
        }
    }
}

/// A loaded FMU: its unpacked directory, its shared library with the 34 resolved `fmi2*`
/// functions, and its model description. Shared through `Arc` by every [`Instance`], so the
/// library stays loaded and the directory stays on disk while any instance lives.
pub struct Fmu {
    // Field order is drop order: the function pointers and the library go before the unpacked
    // directory is deleted.
    functions: ffi::Functions,
    _library: libloading::Library,
    model_description: ModelDescription,
    variables_by_name: HashMap<String, usize>,
    directory: PathBuf,
    library_path: PathBuf,
    resource_location: String,
    live_instances: AtomicUsize,
    _unpacked: Option<tempfile::TempDir>,
}

impl fmt::Debug for Fmu {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Fmu")
            .field("model_name", &self.model_description.model_name)
            .field("directory", &self.directory)
            .field("library_path", &self.library_path)
            .finish_non_exhaustive()
    }
}

impl Fmu {
    /// Opens an `.fmu` archive or an unpacked FMU directory (see the module docs).
    pub fn open(path: &Path) -> Result<Arc<Fmu>, ImportError> {
        Self::open_with(path, &OpenOptions::default())
    }

    /// [`Fmu::open`] with explicit options.
    pub fn open_with(path: &Path, options: &OpenOptions) -> Result<Arc<Fmu>, ImportError> {
        let metadata = std::fs::metadata(path).map_err(|source| {
            if source.kind() == std::io::ErrorKind::NotFound {
                ImportError::NotFound {
                    path: path.to_path_buf(),
                }
            } else {
                ImportError::Io {
                    action: "cannot access",
                    path: path.to_path_buf(),
                    source,
                }
            }
        })?;
        let (directory, unpacked) = if metadata.is_dir() {
            (path.to_path_buf(), None)
        } else {
            let mut builder = tempfile::Builder::new();
            builder.prefix("fopid-fmu-");
            let temp = match &options.unpack_parent {
                Some(parent) => builder.tempdir_in(parent),
                None => builder.tempdir(),
            }
            .map_err(|source| ImportError::Io {
                action: "cannot create the unpack directory in",
                path: options
                    .unpack_parent
                    .clone()
                    .unwrap_or_else(std::env::temp_dir),
                source,
            })?;
            archive::unpack(
                path,
                temp.path(),
                archive::Limits {
                    max_total_size: options.max_unpacked_size,
                    max_entries: options.max_entries,
                    max_ratio: options.max_ratio,
                },
            )?;
            (temp.path().to_path_buf(), Some(temp))
        };
        let directory = directory.canonicalize().map_err(|source| ImportError::Io {
            action: "cannot resolve",
            path: directory.clone(),
            source,
        })?;

        let md_path = directory.join("modelDescription.xml");
        if !md_path.is_file() {
            return Err(ImportError::NotFound { path: md_path });
        }
        let model_description = ModelDescription::from_file(&md_path)?;
        if model_description.fmi_version != "2.0" {
            return Err(ImportError::UnsupportedFmiVersion {
                path: md_path,
                found: model_description.fmi_version.clone(),
            });
        }
        let Some(co_simulation) = &model_description.co_simulation else {
            return Err(ImportError::NoCoSimulation {
                path: md_path,
                model_name: model_description.model_name.clone(),
                has_model_exchange: model_description.model_exchange_identifier.is_some(),
            });
        };
        for (what, text) in [
            ("guid", &model_description.guid),
            ("modelName", &model_description.model_name),
        ] {
            if text.contains('\0') {
                return Err(ImportError::InvalidModelDescription {
                    path: md_path,
                    context: "fmiModelDescription".into(),
                    message: format!("attribute {what} contains a NUL character"),
                });
            }
        }
        let mut variables_by_name = HashMap::with_capacity(model_description.model_variables.len());
        for (i, variable) in model_description.model_variables.iter().enumerate() {
            if variables_by_name.insert(variable.name.clone(), i).is_some() {
                return Err(ImportError::InvalidModelDescription {
                    path: md_path,
                    context: format!("ScalarVariable '{}'", variable.name),
                    message: "the name is used by more than one variable".into(),
                });
            }
        }

        let relative_library = Path::new("binaries")
            .join(PLATFORM)
            .join(format!("{}.so", co_simulation.model_identifier));
        let library_path = directory.join(&relative_library);
        if !library_path.is_file() {
            return Err(ImportError::MissingBinary {
                expected: relative_library,
                present: present_platforms(&directory.join("binaries")),
            });
        }
        let (library, functions) = ffi::load_fmu_binary(&library_path)?;
        let resource_location = archive::file_uri(&directory.join("resources"));
        log::debug!(
            "loaded FMU '{}' ({}) from {}",
            model_description.model_name,
            model_description
                .generation_tool
                .as_deref()
                .unwrap_or("unknown tool"),
            library_path.display()
        );
        Ok(Arc::new(Fmu {
            functions,
            _library: library,
            model_description,
            variables_by_name,
            directory,
            library_path,
            resource_location,
            live_instances: AtomicUsize::new(0),
            _unpacked: unpacked,
        }))
    }

    /// The parsed `modelDescription.xml`.
    pub fn model_description(&self) -> &ModelDescription {
        &self.model_description
    }

    /// The `<CoSimulation>` element (always present: [`Fmu::open`] checks it).
    pub fn co_simulation(&self) -> &CoSimulation {
        self.model_description
            .co_simulation
            .as_ref()
            .expect("Fmu::open refuses FMUs without CoSimulation")
    }

    /// The FMU's root directory (the unpack directory for an archive).
    pub fn directory(&self) -> &Path {
        &self.directory
    }

    /// The loaded shared library `binaries/linux64/<modelIdentifier>.so`.
    pub fn library_path(&self) -> &Path {
        &self.library_path
    }

    /// The `fmuResourceLocation` passed to `fmi2Instantiate`: the percent-encoded `file://` URI
    /// of the `resources` directory.
    pub fn resource_location(&self) -> &str {
        &self.resource_location
    }

    /// The variable named `name`, if any.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables_by_name
            .get(name)
            .map(|&i| &self.model_description.model_variables[i])
    }

    /// The value reference of the variable named `name`.
    pub fn value_reference(&self, name: &str) -> Result<u32, FmiError> {
        self.variable(name)
            .map(|v| v.value_reference)
            .ok_or_else(|| FmiError::UnknownVariable {
                name: name.to_string(),
                model: self.model_description.model_name.clone(),
            })
    }

    /// Calls `fmi2Instantiate` (co-simulation, not visible) and wraps the instance.
    pub fn instantiate(
        self: &Arc<Self>,
        instance_name: &str,
        logging_on: bool,
    ) -> Result<Instance, FmiError> {
        Instance::new(self, instance_name, logging_on)
    }
}

/// Unpack a zip archive (an `.fmu`, or an `.ssp`) into `target` with the same checks as
/// [`Fmu::open_with`]: no entry may leave `target` (zip-slip) or be a link, and the sizes are
/// limited by `options`.
pub fn unpack_archive(
    archive: &Path,
    target: &Path,
    options: &OpenOptions,
) -> Result<(), ImportError> {
    archive::unpack(
        archive,
        target,
        archive::Limits {
            max_total_size: options.max_unpacked_size,
            max_entries: options.max_entries,
            max_ratio: options.max_ratio,
        },
    )
}

/// The sub-directories of `binaries/` (for the error of a missing platform binary).
fn present_platforms(binaries: &Path) -> Vec<String> {
    let mut platforms: Vec<String> = std::fs::read_dir(binaries)
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .filter(|e| e.path().is_dir())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    platforms.sort();
    platforms
}

/// Loads a shared library with `RTLD_NOW | RTLD_GLOBAL` and keeps it loaded for the rest of the
/// process, so that libraries loaded later (FMU binaries) can use its symbols. pythonfmu FMUs
/// need this for `libpython3.X.so` (its path: `sysconfig.get_config_var("LIBDIR")`).
pub fn preload_global(path: &Path) -> Result<(), ImportError> {
    ffi::open_global_forever(path).map_err(|error| ImportError::Load {
        path: path.to_path_buf(),
        message: error.to_string(),
        hint: String::new(),
    })
}
