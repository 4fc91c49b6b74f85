//! `modelDescription.xml` of an FMI 2.0 FMU (FMI 2.0 standard, section 2.2), parsed leniently
//! with quick-xml + serde: elements and attributes this importer does not use (vendor
//! annotations, unit definitions, type definitions, tool-specific attributes) are ignored, so
//! real third-party FMUs load. A malformed file gives [`ImportError::Xml`] with line, column and
//! byte offset; an attribute with a value the standard forbids gives
//! [`ImportError::InvalidModelDescription`] naming the variable and attribute.
//!
//! The types here are the importer's model; `raw` is the XML schema as parsed and `convert`
//! checks it and turns it into this model.

use std::path::Path;

use serde::Deserialize;

use super::error::ImportError;
use raw::RawModelDescription;

mod convert;
mod raw;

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

#[cfg(test)]
mod tests {
    use super::convert::parse_xs_double;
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
