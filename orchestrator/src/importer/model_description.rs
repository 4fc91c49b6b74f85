//! `modelDescription.xml` of an FMI 2.0 FMU (FMI 2.0 standard, section 2.2), parsed leniently
//! with quick-xml + serde: elements and attributes this importer does not use (vendor
//! annotations, unit definitions, type definitions, tool-specific attributes) are ignored, so
//! real third-party FMUs load. A malformed file gives [`ImportError::Xml`] with line, column and
//! byte offset; an attribute with a value the standard forbids gives
//! [`ImportError::InvalidModelDescription`] naming the variable and attribute.

use std::path::Path;

use serde::Deserialize;

use super::error::ImportError;

/// The parsed model description (the parts a co-simulation master uses).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    /// `fmiVersion` (checked to be "2.0" by [`super::Fmu::open`]).
    pub fmi_version: String,
    /// `modelName`.
    pub model_name: String,
    /// `guid`, passed to `fmi2Instantiate`.
    pub guid: String,
    /// `description`.
    pub description: Option<String>,
    /// `author`.
    pub author: Option<String>,
    /// `version` (of the model).
    pub version: Option<String>,
    /// `generationTool`.
    pub generation_tool: Option<String>,
    /// `variableNamingConvention` (`flat` by default).
    pub variable_naming_convention: String,
    /// `numberOfEventIndicators`.
    pub number_of_event_indicators: u32,
    /// The `<CoSimulation>` element, if any.
    pub co_simulation: Option<CoSimulation>,
    /// The `modelIdentifier` of the `<ModelExchange>` element, if any (not run by this importer).
    pub model_exchange_identifier: Option<String>,
    /// `<LogCategories>`.
    pub log_categories: Vec<LogCategory>,
    /// `<DefaultExperiment>`, if any.
    pub default_experiment: Option<DefaultExperiment>,
    /// `<ModelVariables>` in document order (the 1-based `index` of `<ModelStructure>` refers
    /// to this order).
    pub model_variables: Vec<ScalarVariable>,
    /// `<ModelStructure>`.
    pub model_structure: ModelStructure,
}

/// The `<CoSimulation>` capabilities (FMI 2.0 section 4.3.1).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CoSimulation {
    /// `modelIdentifier`: the shared library is `binaries/<platform>/<modelIdentifier>.so`.
    pub model_identifier: String,
    /// `needsExecutionTool`.
    pub needs_execution_tool: bool,
    /// `canHandleVariableCommunicationStepSize`.
    pub can_handle_variable_communication_step_size: bool,
    /// `canInterpolateInputs`.
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`.
    pub max_output_derivative_order: u32,
    /// `canRunAsynchronuously` (sic, the standard's spelling).
    pub can_run_asynchronuously: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub can_be_instantiated_only_once_per_process: bool,
    /// `canNotUseMemoryManagementFunctions`.
    pub can_not_use_memory_management_functions: bool,
    /// `canGetAndSetFMUstate`.
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate`.
    pub can_serialize_fmu_state: bool,
    /// `providesDirectionalDerivative`.
    pub provides_directional_derivative: bool,
}

/// One `<Category>` of `<LogCategories>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogCategory {
    /// `name`, e.g. `logEvents`.
    pub name: String,
    /// `description`.
    pub description: Option<String>,
}

/// `<DefaultExperiment>`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefaultExperiment {
    /// `startTime`, s.
    pub start_time: Option<f64>,
    /// `stopTime`, s.
    pub stop_time: Option<f64>,
    /// `tolerance`.
    pub tolerance: Option<f64>,
    /// `stepSize`, s.
    pub step_size: Option<f64>,
}

/// `causality` of a variable (FMI 2.0 section 2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    /// `parameter`.
    Parameter,
    /// `calculatedParameter`.
    CalculatedParameter,
    /// `input`.
    Input,
    /// `output`.
    Output,
    /// `local` (the default).
    Local,
    /// `independent`.
    Independent,
}

/// `variability` of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variability {
    /// `constant`.
    Constant,
    /// `fixed`.
    Fixed,
    /// `tunable`.
    Tunable,
    /// `discrete`.
    Discrete,
    /// `continuous` (the default).
    Continuous,
}

/// `initial` of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Initial {
    /// `exact`.
    Exact,
    /// `approx`.
    Approx,
    /// `calculated`.
    Calculated,
}

/// The type element of a `<ScalarVariable>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VariableType {
    /// `<Real>` (`fmi2Real`, f64).
    Real,
    /// `<Integer>` (`fmi2Integer`, i32).
    Integer,
    /// `<Boolean>` (`fmi2Boolean`).
    Boolean,
    /// `<String>` (`fmi2String`).
    String,
    /// `<Enumeration>` (accessed as `fmi2Integer`).
    Enumeration,
}

/// A `start` value, typed like its variable.
#[derive(Debug, Clone, PartialEq)]
pub enum StartValue {
    /// Of a Real.
    Real(f64),
    /// Of an Integer or Enumeration.
    Integer(i32),
    /// Of a Boolean.
    Boolean(bool),
    /// Of a String.
    String(String),
}

/// One `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    /// `name`.
    pub name: String,
    /// `valueReference`.
    pub value_reference: u32,
    /// `description`.
    pub description: Option<String>,
    /// `causality`.
    pub causality: Causality,
    /// `variability`.
    pub variability: Variability,
    /// `initial`, when given.
    pub initial: Option<Initial>,
    /// Which type element it has.
    pub variable_type: VariableType,
    /// `start`, when given.
    pub start: Option<StartValue>,
    /// `declaredType`, when given.
    pub declared_type: Option<String>,
    /// `unit` (Real only).
    pub unit: Option<String>,
    /// `min` (Real, Integer, Enumeration; as f64).
    pub min: Option<f64>,
    /// `max` (Real, Integer, Enumeration; as f64).
    pub max: Option<f64>,
}

/// One `<Unknown>` of `<ModelStructure>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unknown {
    /// 1-based index into [`ModelDescription::model_variables`].
    pub index: usize,
    /// `dependencies` (1-based indices); `None` when the attribute is absent (= depends on
    /// everything, per the standard).
    pub dependencies: Option<Vec<usize>>,
}

/// `<ModelStructure>`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ModelStructure {
    /// `<Outputs>`.
    pub outputs: Vec<Unknown>,
    /// `<Derivatives>`.
    pub derivatives: Vec<Unknown>,
    /// `<InitialUnknowns>`.
    pub initial_unknowns: Vec<Unknown>,
}

impl ModelDescription {
    /// Parses the text of a `modelDescription.xml`; `path` is only used in error messages.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ImportError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut deserializer = quick_xml::de::Deserializer::from_str(text);
        let raw = match RawModelDescription::deserialize(&mut deserializer) {
            Ok(raw) => raw,
            Err(error) => {
                let reader = deserializer.get_ref().get_ref();
                let offset = match error {
                    quick_xml::DeError::InvalidXml(_) => reader.error_position(),
                    _ => reader.buffer_position(),
                };
                return Err(xml_error(text, path, offset, describe_de_error(&error)));
            }
        };
        raw.convert(path)
    }

    /// Reads and parses `modelDescription.xml` from a file.
    pub fn from_file(path: &Path) -> Result<Self, ImportError> {
        let bytes = std::fs::read(path).map_err(|source| ImportError::Io {
            action: "cannot read",
            path: path.to_path_buf(),
            source,
        })?;
        let text = String::from_utf8(bytes).map_err(|e| {
            let offset = e.utf8_error().valid_up_to();
            let text = String::from_utf8_lossy(&e.as_bytes()[..offset]).into_owned();
            xml_error(
                &text,
                path,
                offset as u64,
                "the file is not valid UTF-8 (FMI 2.0 requires UTF-8)".to_string(),
            )
        })?;
        Self::parse(&text, path)
    }

    /// The variable with this name, if any.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.model_variables.iter().find(|v| v.name == name)
    }
}

/// Turns a quick-xml/serde message into one that speaks of XML attributes and elements.
fn describe_de_error(error: &quick_xml::DeError) -> String {
    let text = error.to_string();
    // serde says "missing field `@guid`"; attributes are spelled with a leading '@'.
    if let Some(rest) = text.strip_prefix("missing field `@") {
        let name = rest.trim_end_matches('`');
        return format!("required attribute '{name}' is missing");
    }
    if let Some(rest) = text.strip_prefix("missing field `") {
        let name = rest.trim_end_matches('`');
        return format!("required element <{name}> is missing");
    }
    format!("malformed XML: {}", without_internal_names(&text))
}

/// serde names the Rust type it expected ("expected struct RawScalarVariable"); say "an XML
/// element" instead, the user knows no Rust types.
fn without_internal_names(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find("struct Raw") {
        out.push_str(&rest[..at]);
        rest = &rest[at + "struct Raw".len()..];
        let end = rest
            .find(|c: char| !c.is_ascii_alphanumeric())
            .unwrap_or(rest.len());
        let name = &rest[..end];
        if name == "ModelDescription" {
            out.push_str("the <fmiModelDescription> element");
        } else {
            out.push_str("an XML element");
        }
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// An [`ImportError::Xml`] at a byte offset of `text`, with 1-based line and column.
fn xml_error(text: &str, path: &Path, offset: u64, message: String) -> ImportError {
    let mut end = (offset as usize).min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    ImportError::Xml {
        path: path.to_path_buf(),
        line,
        column,
        offset,
        message,
    }
}

// ---- raw serde mirror of the XML (every attribute as an optional string) ----

#[derive(Debug, Deserialize)]
struct RawModelDescription {
    #[serde(rename = "@fmiVersion")]
    fmi_version: String,
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "@author")]
    author: Option<String>,
    #[serde(rename = "@version")]
    version: Option<String>,
    #[serde(rename = "@generationTool")]
    generation_tool: Option<String>,
    #[serde(rename = "@variableNamingConvention")]
    variable_naming_convention: Option<String>,
    #[serde(rename = "@numberOfEventIndicators")]
    number_of_event_indicators: Option<String>,
    #[serde(rename = "CoSimulation")]
    co_simulation: Option<RawCoSimulation>,
    #[serde(rename = "ModelExchange")]
    model_exchange: Option<RawModelExchange>,
    #[serde(rename = "LogCategories")]
    log_categories: Option<RawLogCategories>,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: Option<RawDefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    model_variables: Option<RawModelVariables>,
    #[serde(rename = "ModelStructure")]
    model_structure: Option<RawModelStructure>,
}

#[derive(Debug, Deserialize)]
struct RawCoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: Option<String>,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: Option<String>,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    can_handle_variable_communication_step_size: Option<String>,
    #[serde(rename = "@canInterpolateInputs")]
    can_interpolate_inputs: Option<String>,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: Option<String>,
    #[serde(rename = "@canRunAsynchronuously")]
    can_run_asynchronuously: Option<String>,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    can_be_instantiated_only_once_per_process: Option<String>,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    can_not_use_memory_management_functions: Option<String>,
    #[serde(rename = "@canGetAndSetFMUstate")]
    can_get_and_set_fmu_state: Option<String>,
    #[serde(rename = "@canSerializeFMUstate")]
    can_serialize_fmu_state: Option<String>,
    #[serde(rename = "@providesDirectionalDerivative")]
    provides_directional_derivative: Option<String>,
}

#[derive(Debug, Deserialize)]
struct RawModelExchange {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: Option<String>,
}

#[derive(Debug, Deserialize)]
struct RawLogCategories {
    #[serde(rename = "Category", default)]
    categories: Vec<RawCategory>,
}

#[derive(Debug, Deserialize)]
struct RawCategory {
    #[serde(rename = "@name")]
    name: Option<String>,
    #[serde(rename = "@description")]
    description: Option<String>,
}

#[derive(Debug, Deserialize)]
struct RawDefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: Option<String>,
    #[serde(rename = "@stopTime")]
    stop_time: Option<String>,
    #[serde(rename = "@tolerance")]
    tolerance: Option<String>,
    #[serde(rename = "@stepSize")]
    step_size: Option<String>,
}

#[derive(Debug, Deserialize)]
struct RawModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    variables: Vec<RawScalarVariable>,
}

#[derive(Debug, Deserialize)]
struct RawScalarVariable {
    #[serde(rename = "@name")]
    name: Option<String>,
    #[serde(rename = "@valueReference")]
    value_reference: Option<String>,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "@causality")]
    causality: Option<String>,
    #[serde(rename = "@variability")]
    variability: Option<String>,
    #[serde(rename = "@initial")]
    initial: Option<String>,
    #[serde(rename = "Real")]
    real: Option<RawTypeElement>,
    #[serde(rename = "Integer")]
    integer: Option<RawTypeElement>,
    #[serde(rename = "Boolean")]
    boolean: Option<RawTypeElement>,
    #[serde(rename = "String")]
    string: Option<RawTypeElement>,
    #[serde(rename = "Enumeration")]
    enumeration: Option<RawTypeElement>,
}

#[derive(Debug, Deserialize)]
struct RawTypeElement {
    #[serde(rename = "@start")]
    start: Option<String>,
    #[serde(rename = "@declaredType")]
    declared_type: Option<String>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
    #[serde(rename = "@min")]
    min: Option<String>,
    #[serde(rename = "@max")]
    max: Option<String>,
}

#[derive(Debug, Deserialize)]
struct RawModelStructure {
    #[serde(rename = "Outputs")]
    outputs: Option<RawUnknowns>,
    #[serde(rename = "Derivatives")]
    derivatives: Option<RawUnknowns>,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: Option<RawUnknowns>,
}

#[derive(Debug, Deserialize)]
struct RawUnknowns {
    #[serde(rename = "Unknown", default)]
    unknowns: Vec<RawUnknown>,
}

#[derive(Debug, Deserialize)]
struct RawUnknown {
    #[serde(rename = "@index")]
    index: Option<String>,
    #[serde(rename = "@dependencies")]
    dependencies: Option<String>,
}

// ---- conversion with messages that name the element and attribute ----

/// Context for conversion errors.
struct Ctx<'a> {
    path: &'a Path,
}

impl Ctx<'_> {
    fn error(&self, context: impl Into<String>, message: impl Into<String>) -> ImportError {
        ImportError::InvalidModelDescription {
            path: self.path.to_path_buf(),
            context: context.into(),
            message: message.into(),
        }
    }

    fn bool_attr(
        &self,
        context: &str,
        name: &str,
        value: &Option<String>,
    ) -> Result<bool, ImportError> {
        match value.as_deref().map(str::trim) {
            None => Ok(false),
            Some("true") | Some("1") => Ok(true),
            Some("false") | Some("0") => Ok(false),
            Some(other) => Err(self.error(
                context,
                format!("attribute {name}=\"{other}\" is not a boolean (true/false)"),
            )),
        }
    }

    fn f64_attr(
        &self,
        context: &str,
        name: &str,
        value: &Option<String>,
    ) -> Result<Option<f64>, ImportError> {
        match value.as_deref().map(str::trim) {
            None => Ok(None),
            Some(text) => parse_xs_double(text).map(Some).ok_or_else(|| {
                self.error(
                    context,
                    format!("attribute {name}=\"{text}\" is not a real number"),
                )
            }),
        }
    }

    fn int_attr<T: std::str::FromStr>(
        &self,
        context: &str,
        name: &str,
        value: &Option<String>,
        what: &str,
    ) -> Result<Option<T>, ImportError> {
        match value.as_deref().map(str::trim) {
            None => Ok(None),
            Some(text) => text.parse::<T>().map(Some).map_err(|_| {
                self.error(
                    context,
                    format!("attribute {name}=\"{text}\" is not {what}"),
                )
            }),
        }
    }
}

/// Parses an `xs:double` (which spells infinities `INF`/`-INF` and allows `NaN`).
fn parse_xs_double(text: &str) -> Option<f64> {
    match text {
        "INF" | "+INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        _ => {
            // Rust also accepts "inf"/"infinity"/"nan", which xs:double does not: refuse those.
            if text
                .chars()
                .any(|c| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
            {
                None
            } else {
                text.parse().ok()
            }
        }
    }
}

impl RawModelDescription {
    fn convert(self, path: &Path) -> Result<ModelDescription, ImportError> {
        let ctx = Ctx { path };
        let root = "fmiModelDescription";
        let co_simulation = match &self.co_simulation {
            None => None,
            Some(cs) => {
                let c = "CoSimulation";
                let model_identifier = cs
                    .model_identifier
                    .clone()
                    .filter(|id| !id.trim().is_empty())
                    .ok_or_else(|| {
                        ctx.error(
                            c,
                            "required attribute 'modelIdentifier' is missing or empty",
                        )
                    })?;
                if model_identifier.contains(['/', '\\', '\0']) || model_identifier.contains("..") {
                    return Err(ctx.error(
                        c,
                        format!("modelIdentifier=\"{model_identifier}\" is not a valid C identifier / file name"),
                    ));
                }
                Some(CoSimulation {
                    model_identifier,
                    needs_execution_tool: ctx.bool_attr(
                        c,
                        "needsExecutionTool",
                        &cs.needs_execution_tool,
                    )?,
                    can_handle_variable_communication_step_size: ctx.bool_attr(
                        c,
                        "canHandleVariableCommunicationStepSize",
                        &cs.can_handle_variable_communication_step_size,
                    )?,
                    can_interpolate_inputs: ctx.bool_attr(
                        c,
                        "canInterpolateInputs",
                        &cs.can_interpolate_inputs,
                    )?,
                    max_output_derivative_order: ctx
                        .int_attr::<u32>(
                            c,
                            "maxOutputDerivativeOrder",
                            &cs.max_output_derivative_order,
                            "a non-negative integer",
                        )?
                        .unwrap_or(0),
                    can_run_asynchronuously: ctx.bool_attr(
                        c,
                        "canRunAsynchronuously",
                        &cs.can_run_asynchronuously,
                    )?,
                    can_be_instantiated_only_once_per_process: ctx.bool_attr(
                        c,
                        "canBeInstantiatedOnlyOncePerProcess",
                        &cs.can_be_instantiated_only_once_per_process,
                    )?,
                    can_not_use_memory_management_functions: ctx.bool_attr(
                        c,
                        "canNotUseMemoryManagementFunctions",
                        &cs.can_not_use_memory_management_functions,
                    )?,
                    can_get_and_set_fmu_state: ctx.bool_attr(
                        c,
                        "canGetAndSetFMUstate",
                        &cs.can_get_and_set_fmu_state,
                    )?,
                    can_serialize_fmu_state: ctx.bool_attr(
                        c,
                        "canSerializeFMUstate",
                        &cs.can_serialize_fmu_state,
                    )?,
                    provides_directional_derivative: ctx.bool_attr(
                        c,
                        "providesDirectionalDerivative",
                        &cs.provides_directional_derivative,
                    )?,
                })
            }
        };
        let log_categories = self
            .log_categories
            .map(|lc| lc.categories)
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .map(|(i, cat)| {
                Ok(LogCategory {
                    name: cat.name.ok_or_else(|| {
                        ctx.error(
                            format!("LogCategories/Category #{}", i + 1),
                            "required attribute 'name' is missing",
                        )
                    })?,
                    description: cat.description,
                })
            })
            .collect::<Result<Vec<_>, ImportError>>()?;
        let default_experiment = match &self.default_experiment {
            None => None,
            Some(de) => {
                let c = "DefaultExperiment";
                Some(DefaultExperiment {
                    start_time: ctx.f64_attr(c, "startTime", &de.start_time)?,
                    stop_time: ctx.f64_attr(c, "stopTime", &de.stop_time)?,
                    tolerance: ctx.f64_attr(c, "tolerance", &de.tolerance)?,
                    step_size: ctx.f64_attr(c, "stepSize", &de.step_size)?,
                })
            }
        };
        let model_variables = self
            .model_variables
            .map(|mv| mv.variables)
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .map(|(i, raw)| raw.convert(&ctx, i))
            .collect::<Result<Vec<_>, ImportError>>()?;
        let n = model_variables.len();
        let model_structure = match self.model_structure {
            None => ModelStructure::default(),
            Some(ms) => ModelStructure {
                outputs: convert_unknowns(&ctx, "ModelStructure/Outputs", ms.outputs, n)?,
                derivatives: convert_unknowns(
                    &ctx,
                    "ModelStructure/Derivatives",
                    ms.derivatives,
                    n,
                )?,
                initial_unknowns: convert_unknowns(
                    &ctx,
                    "ModelStructure/InitialUnknowns",
                    ms.initial_unknowns,
                    n,
                )?,
            },
        };
        Ok(ModelDescription {
            fmi_version: self.fmi_version.trim().to_string(),
            model_name: self.model_name,
            guid: self.guid,
            description: self.description,
            author: self.author,
            version: self.version,
            generation_tool: self.generation_tool,
            variable_naming_convention: self
                .variable_naming_convention
                .unwrap_or_else(|| "flat".into()),
            number_of_event_indicators: ctx
                .int_attr::<u32>(
                    root,
                    "numberOfEventIndicators",
                    &self.number_of_event_indicators,
                    "a non-negative integer",
                )?
                .unwrap_or(0),
            co_simulation,
            model_exchange_identifier: self
                .model_exchange
                .map(|me| me.model_identifier.unwrap_or_default()),
            log_categories,
            default_experiment,
            model_variables,
            model_structure,
        })
    }
}

impl RawScalarVariable {
    fn convert(self, ctx: &Ctx<'_>, position: usize) -> Result<ScalarVariable, ImportError> {
        let name = self.name.ok_or_else(|| {
            ctx.error(
                format!("ScalarVariable #{} of ModelVariables", position + 1),
                "required attribute 'name' is missing",
            )
        })?;
        let c = format!("ScalarVariable '{name}'");
        let value_reference = ctx
            .int_attr::<u32>(
                &c,
                "valueReference",
                &self.value_reference,
                "an unsigned 32-bit integer",
            )?
            .ok_or_else(|| ctx.error(&c, "required attribute 'valueReference' is missing"))?;
        let causality = match self.causality.as_deref().map(str::trim) {
            None | Some("local") => Causality::Local,
            Some("parameter") => Causality::Parameter,
            Some("calculatedParameter") => Causality::CalculatedParameter,
            Some("input") => Causality::Input,
            Some("output") => Causality::Output,
            Some("independent") => Causality::Independent,
            Some(other) => return Err(ctx.error(&c, format!("unknown causality=\"{other}\""))),
        };
        let variability = match self.variability.as_deref().map(str::trim) {
            None | Some("continuous") => Variability::Continuous,
            Some("constant") => Variability::Constant,
            Some("fixed") => Variability::Fixed,
            Some("tunable") => Variability::Tunable,
            Some("discrete") => Variability::Discrete,
            Some(other) => return Err(ctx.error(&c, format!("unknown variability=\"{other}\""))),
        };
        let initial = match self.initial.as_deref().map(str::trim) {
            None => None,
            Some("exact") => Some(Initial::Exact),
            Some("approx") => Some(Initial::Approx),
            Some("calculated") => Some(Initial::Calculated),
            Some(other) => return Err(ctx.error(&c, format!("unknown initial=\"{other}\""))),
        };
        let mut types = Vec::new();
        if let Some(t) = self.real {
            types.push((VariableType::Real, t));
        }
        if let Some(t) = self.integer {
            types.push((VariableType::Integer, t));
        }
        if let Some(t) = self.boolean {
            types.push((VariableType::Boolean, t));
        }
        if let Some(t) = self.string {
            types.push((VariableType::String, t));
        }
        if let Some(t) = self.enumeration {
            types.push((VariableType::Enumeration, t));
        }
        if types.len() != 1 {
            return Err(ctx.error(
                &c,
                format!(
                    "needs exactly one type element (Real, Integer, Boolean, String or Enumeration), found {}",
                    types.len()
                ),
            ));
        }
        let (variable_type, element) = types.pop().expect("exactly one, checked above");
        let start = match (&element.start, variable_type) {
            (None, _) => None,
            (Some(_), VariableType::Real) => ctx
                .f64_attr(&c, "start", &element.start)?
                .map(StartValue::Real),
            (Some(_), VariableType::Integer | VariableType::Enumeration) => ctx
                .int_attr::<i32>(&c, "start", &element.start, "a 32-bit integer")?
                .map(StartValue::Integer),
            (Some(_), VariableType::Boolean) => Some(StartValue::Boolean(ctx.bool_attr(
                &c,
                "start",
                &element.start,
            )?)),
            (Some(text), VariableType::String) => Some(StartValue::String(text.clone())),
        };
        let (min, max) = match variable_type {
            VariableType::Real => (
                ctx.f64_attr(&c, "min", &element.min)?,
                ctx.f64_attr(&c, "max", &element.max)?,
            ),
            VariableType::Integer | VariableType::Enumeration => (
                ctx.int_attr::<i32>(&c, "min", &element.min, "a 32-bit integer")?
                    .map(f64::from),
                ctx.int_attr::<i32>(&c, "max", &element.max, "a 32-bit integer")?
                    .map(f64::from),
            ),
            VariableType::Boolean | VariableType::String => (None, None),
        };
        Ok(ScalarVariable {
            name,
            value_reference,
            description: self.description,
            causality,
            variability,
            initial,
            variable_type,
            start,
            declared_type: element.declared_type,
            unit: if variable_type == VariableType::Real {
                element.unit
            } else {
                None
            },
            min,
            max,
        })
    }
}

fn convert_unknowns(
    ctx: &Ctx<'_>,
    context: &str,
    raw: Option<RawUnknowns>,
    variable_count: usize,
) -> Result<Vec<Unknown>, ImportError> {
    let check = |text: &str, what: &str| -> Result<usize, ImportError> {
        match text.parse::<usize>() {
            Ok(i) if (1..=variable_count).contains(&i) => Ok(i),
            _ => Err(ctx.error(
                context,
                format!("{what} \"{text}\" is not a ScalarVariable index in 1..={variable_count}"),
            )),
        }
    };
    raw.map(|r| r.unknowns)
        .unwrap_or_default()
        .into_iter()
        .map(|u| {
            let index_text = u
                .index
                .ok_or_else(|| ctx.error(context, "an <Unknown> has no 'index' attribute"))?;
            let index = check(index_text.trim(), "index")?;
            let dependencies = match u.dependencies {
                None => None,
                Some(list) => Some(
                    list.split_whitespace()
                        .map(|d| check(d, "dependency"))
                        .collect::<Result<Vec<_>, _>>()?,
                ),
            };
            Ok(Unknown {
                index,
                dependencies,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{abc}" vendorAttribute="x">
  <CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true"
                canGetAndSetFMUstate="1" canSerializeFMUstate="false" someVendorFlag="true">
    <SourceFiles><File name="m.c"/></SourceFiles>
  </CoSimulation>
  <VendorAnnotations><Tool name="t"><anything deep="1"><x/></anything></Tool></VendorAnnotations>
  <DefaultExperiment startTime="0" stopTime="INF" stepSize="1e-3"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="1" causality="output" initial="calculated">
      <Real unit="1" min="-INF" max="10"/>
      <Annotations><Tool name="t"/></Annotations>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="tunable">
      <Integer start="-3"/>
    </ScalarVariable>
    <ScalarVariable name="b" valueReference="3" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="s" valueReference="4" causality="parameter" variability="fixed">
      <String start="a &amp; b"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1" dependencies="2 3"/></Outputs>
    <InitialUnknowns><Unknown index="1"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

    #[test]
    fn parses_the_fields_and_ignores_unknown_elements_and_attributes() {
        let md = ModelDescription::parse(MINIMAL, Path::new("md.xml")).unwrap();
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.guid, "{abc}");
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "M");
        assert!(cs.can_handle_variable_communication_step_size);
        assert!(cs.can_get_and_set_fmu_state);
        assert!(!cs.can_serialize_fmu_state);
        let de = md.default_experiment.unwrap();
        assert_eq!(de.stop_time, Some(f64::INFINITY));
        assert_eq!(de.step_size, Some(1e-3));
        assert_eq!(md.model_variables.len(), 4);
        let u = &md.model_variables[0];
        assert_eq!(
            (u.causality, u.variability, u.initial),
            (
                Causality::Output,
                Variability::Continuous,
                Some(Initial::Calculated)
            )
        );
        assert_eq!(
            (u.min, u.max, u.unit.as_deref()),
            (Some(f64::NEG_INFINITY), Some(10.0), Some("1"))
        );
        assert_eq!(md.model_variables[1].start, Some(StartValue::Integer(-3)));
        assert_eq!(md.model_variables[2].start, Some(StartValue::Boolean(true)));
        assert_eq!(
            md.model_variables[3].start,
            Some(StartValue::String("a & b".into()))
        );
        assert_eq!(
            md.model_structure.outputs,
            vec![Unknown {
                index: 1,
                dependencies: Some(vec![2, 3])
            }]
        );
        assert_eq!(md.model_structure.initial_unknowns[0].dependencies, None);
    }

    #[test]
    fn a_mismatched_end_tag_is_reported_at_its_line() {
        let text = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"M\" guid=\"g\">\n  <ModelVariables>\n  </ModelVariable>\n</fmiModelDescription>\n";
        let err = ModelDescription::parse(text, Path::new("md.xml")).unwrap_err();
        match &err {
            ImportError::Xml { line, .. } => assert_eq!(*line, 3, "{err}"),
            other => panic!("expected an Xml error, got {other}"),
        }
    }

    #[test]
    fn a_bad_attribute_value_names_variable_and_attribute() {
        let text = MINIMAL.replace("valueReference=\"2\"", "valueReference=\"two\"");
        let err = ModelDescription::parse(&text, Path::new("md.xml"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("ScalarVariable 'k'") && err.contains("valueReference=\"two\""),
            "{err}"
        );
    }

    #[test]
    fn a_missing_guid_is_named() {
        let text = MINIMAL.replace(" guid=\"{abc}\"", "");
        let err = ModelDescription::parse(&text, Path::new("md.xml"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("required attribute 'guid' is missing"),
            "{err}"
        );
    }

    #[test]
    fn text_instead_of_the_root_element_speaks_of_xml_not_rust() {
        let err = ModelDescription::parse("garbage <<< >>>", Path::new("md.xml"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("md.xml:1:"), "{err}");
        assert!(
            err.contains("expected the <fmiModelDescription> element") && !err.contains("Raw"),
            "{err}"
        );
    }

    #[test]
    fn xs_double_spellings() {
        assert_eq!(parse_xs_double("-1.5E-3"), Some(-1.5e-3));
        assert_eq!(parse_xs_double("INF"), Some(f64::INFINITY));
        assert_eq!(parse_xs_double("inf"), None);
        assert_eq!(parse_xs_double("1,5"), None);
    }
}
