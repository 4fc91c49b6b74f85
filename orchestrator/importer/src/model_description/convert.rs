//! Conversion of the parsed XML ([`super::raw`]) into the importer's [`ModelDescription`],
//! checking every attribute against the FMI 2.0 standard with messages that name the element
//! and attribute.

use std::path::Path;

use super::raw::{RawModelDescription, RawScalarVariable, RawUnknowns};
use super::{
    Causality, CoSimulation, DefaultExperiment, Initial, LogCategory, ModelDescription,
    ModelStructure, ScalarVariable, StartValue, Unknown, Variability, VariableType,
};
use crate::error::ImportError;

/// Reads the attributes of one `modelDescription.xml` into typed values; its errors name the
/// file, the element and the attribute.
struct AttributeReader<'a> {
    path: &'a Path,
}

impl AttributeReader<'_> {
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

    /// An attribute with one of the values of `table` (`None` when absent); any other value is
    /// an error `unknown <name>="<value>"`.
    fn keyword_attr<T: Copy>(
        &self,
        context: &str,
        name: &str,
        value: &Option<String>,
        table: &[(&str, T)],
    ) -> Result<Option<T>, ImportError> {
        let Some(text) = value.as_deref().map(str::trim) else {
            return Ok(None);
        };
        match table.iter().find(|(keyword, _)| *keyword == text) {
            Some(&(_, parsed)) => Ok(Some(parsed)),
            None => Err(self.error(context, format!("unknown {name}=\"{text}\""))),
        }
    }

    /// An attribute `parse` reads (`None` when absent); text it refuses is an error
    /// `attribute <name>="<text>" is not <what>`.
    fn parsed_attr<T>(
        &self,
        context: &str,
        name: &str,
        value: &Option<String>,
        what: &str,
        parse: impl FnOnce(&str) -> Option<T>,
    ) -> Result<Option<T>, ImportError> {
        match value.as_deref().map(str::trim) {
            None => Ok(None),
            Some(text) => parse(text).map(Some).ok_or_else(|| {
                self.error(
                    context,
                    format!("attribute {name}=\"{text}\" is not {what}"),
                )
            }),
        }
    }

    fn f64_attr(
        &self,
        context: &str,
        name: &str,
        value: &Option<String>,
    ) -> Result<Option<f64>, ImportError> {
        self.parsed_attr(context, name, value, "a real number", parse_xs_double)
    }

    fn int_attr<T: std::str::FromStr>(
        &self,
        context: &str,
        name: &str,
        value: &Option<String>,
        what: &str,
    ) -> Result<Option<T>, ImportError> {
        self.parsed_attr(context, name, value, what, |text| text.parse::<T>().ok())
    }
}

/// Parses an `xs:double` (which spells infinities `INF`/`-INF` and allows `NaN`).
pub(super) fn parse_xs_double(text: &str) -> Option<f64> {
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
    /// The importer's model of this description, every attribute checked.
    pub(super) fn convert(self, path: &Path) -> Result<ModelDescription, ImportError> {
        let ctx = AttributeReader { path };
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

/// The `causality` keywords (FMI 2.0 section 2.2.7).
const CAUSALITIES: &[(&str, Causality)] = &[
    ("local", Causality::Local),
    ("parameter", Causality::Parameter),
    ("calculatedParameter", Causality::CalculatedParameter),
    ("input", Causality::Input),
    ("output", Causality::Output),
    ("independent", Causality::Independent),
];

/// The `variability` keywords.
const VARIABILITIES: &[(&str, Variability)] = &[
    ("continuous", Variability::Continuous),
    ("constant", Variability::Constant),
    ("fixed", Variability::Fixed),
    ("tunable", Variability::Tunable),
    ("discrete", Variability::Discrete),
];

/// The `initial` keywords.
const INITIALS: &[(&str, Initial)] = &[
    ("exact", Initial::Exact),
    ("approx", Initial::Approx),
    ("calculated", Initial::Calculated),
];

impl RawScalarVariable {
    /// The variable at `position` (0-based) of `<ModelVariables>`.
    fn convert(
        self,
        ctx: &AttributeReader<'_>,
        position: usize,
    ) -> Result<ScalarVariable, ImportError> {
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
        let causality = ctx
            .keyword_attr(&c, "causality", &self.causality, CAUSALITIES)?
            .unwrap_or(Causality::Local);
        let variability = ctx
            .keyword_attr(&c, "variability", &self.variability, VARIABILITIES)?
            .unwrap_or(Variability::Continuous);
        let initial = ctx.keyword_attr(&c, "initial", &self.initial, INITIALS)?;
        // The type elements given, in the standard's order.
        let mut types: Vec<_> = [
            (VariableType::Real, self.real),
            (VariableType::Integer, self.integer),
            (VariableType::Boolean, self.boolean),
            (VariableType::String, self.string),
            (VariableType::Enumeration, self.enumeration),
        ]
        .into_iter()
        .filter_map(|(ty, element)| element.map(|e| (ty, e)))
        .collect();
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
    ctx: &AttributeReader<'_>,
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
