//! The XML schema of `modelDescription.xml` as parsed: a serde mirror of the elements the
//! importer reads, every attribute an optional string (checked and typed by the conversion in
//! `convert`). Unknown elements and attributes are ignored.

use serde::Deserialize;

/// The root `<fmiModelDescription>` element.
#[derive(Debug, Deserialize)]
pub(super) struct RawModelDescription {
    #[serde(rename = "@fmiVersion")]
    pub(super) fmi_version: String,
    #[serde(rename = "@modelName")]
    pub(super) model_name: String,
    #[serde(rename = "@guid")]
    pub(super) guid: String,
    #[serde(rename = "@description")]
    pub(super) description: Option<String>,
    #[serde(rename = "@author")]
    pub(super) author: Option<String>,
    #[serde(rename = "@version")]
    pub(super) version: Option<String>,
    #[serde(rename = "@generationTool")]
    pub(super) generation_tool: Option<String>,
    #[serde(rename = "@variableNamingConvention")]
    pub(super) variable_naming_convention: Option<String>,
    #[serde(rename = "@numberOfEventIndicators")]
    pub(super) number_of_event_indicators: Option<String>,
    #[serde(rename = "CoSimulation")]
    pub(super) co_simulation: Option<RawCoSimulation>,
    #[serde(rename = "ModelExchange")]
    pub(super) model_exchange: Option<RawModelExchange>,
    #[serde(rename = "LogCategories")]
    pub(super) log_categories: Option<RawLogCategories>,
    #[serde(rename = "DefaultExperiment")]
    pub(super) default_experiment: Option<RawDefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    pub(super) model_variables: Option<RawModelVariables>,
    #[serde(rename = "ModelStructure")]
    pub(super) model_structure: Option<RawModelStructure>,
}

/// `<CoSimulation>`.
#[derive(Debug, Deserialize)]
pub(super) struct RawCoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub(super) model_identifier: Option<String>,
    #[serde(rename = "@needsExecutionTool")]
    pub(super) needs_execution_tool: Option<String>,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    pub(super) can_handle_variable_communication_step_size: Option<String>,
    #[serde(rename = "@canInterpolateInputs")]
    pub(super) can_interpolate_inputs: Option<String>,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    pub(super) max_output_derivative_order: Option<String>,
    #[serde(rename = "@canRunAsynchronuously")]
    pub(super) can_run_asynchronuously: Option<String>,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    pub(super) can_be_instantiated_only_once_per_process: Option<String>,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    pub(super) can_not_use_memory_management_functions: Option<String>,
    #[serde(rename = "@canGetAndSetFMUstate")]
    pub(super) can_get_and_set_fmu_state: Option<String>,
    #[serde(rename = "@canSerializeFMUstate")]
    pub(super) can_serialize_fmu_state: Option<String>,
    #[serde(rename = "@providesDirectionalDerivative")]
    pub(super) provides_directional_derivative: Option<String>,
}

/// `<ModelExchange>` (only its model identifier is read).
#[derive(Debug, Deserialize)]
pub(super) struct RawModelExchange {
    #[serde(rename = "@modelIdentifier")]
    pub(super) model_identifier: Option<String>,
}

/// `<LogCategories>`.
#[derive(Debug, Deserialize)]
pub(super) struct RawLogCategories {
    #[serde(rename = "Category", default)]
    pub(super) categories: Vec<RawCategory>,
}

/// One `<Category>`.
#[derive(Debug, Deserialize)]
pub(super) struct RawCategory {
    #[serde(rename = "@name")]
    pub(super) name: Option<String>,
    #[serde(rename = "@description")]
    pub(super) description: Option<String>,
}

/// `<DefaultExperiment>`.
#[derive(Debug, Deserialize)]
pub(super) struct RawDefaultExperiment {
    #[serde(rename = "@startTime")]
    pub(super) start_time: Option<String>,
    #[serde(rename = "@stopTime")]
    pub(super) stop_time: Option<String>,
    #[serde(rename = "@tolerance")]
    pub(super) tolerance: Option<String>,
    #[serde(rename = "@stepSize")]
    pub(super) step_size: Option<String>,
}

/// `<ModelVariables>`.
#[derive(Debug, Deserialize)]
pub(super) struct RawModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    pub(super) variables: Vec<RawScalarVariable>,
}

/// One `<ScalarVariable>`.
#[derive(Debug, Deserialize)]
pub(super) struct RawScalarVariable {
    #[serde(rename = "@name")]
    pub(super) name: Option<String>,
    #[serde(rename = "@valueReference")]
    pub(super) value_reference: Option<String>,
    #[serde(rename = "@description")]
    pub(super) description: Option<String>,
    #[serde(rename = "@causality")]
    pub(super) causality: Option<String>,
    #[serde(rename = "@variability")]
    pub(super) variability: Option<String>,
    #[serde(rename = "@initial")]
    pub(super) initial: Option<String>,
    #[serde(rename = "Real")]
    pub(super) real: Option<RawTypeElement>,
    #[serde(rename = "Integer")]
    pub(super) integer: Option<RawTypeElement>,
    #[serde(rename = "Boolean")]
    pub(super) boolean: Option<RawTypeElement>,
    #[serde(rename = "String")]
    pub(super) string: Option<RawTypeElement>,
    #[serde(rename = "Enumeration")]
    pub(super) enumeration: Option<RawTypeElement>,
}

/// The type element (`<Real>`, `<Integer>`, ...) of a `<ScalarVariable>`.
#[derive(Debug, Deserialize)]
pub(super) struct RawTypeElement {
    #[serde(rename = "@start")]
    pub(super) start: Option<String>,
    #[serde(rename = "@declaredType")]
    pub(super) declared_type: Option<String>,
    #[serde(rename = "@unit")]
    pub(super) unit: Option<String>,
    #[serde(rename = "@min")]
    pub(super) min: Option<String>,
    #[serde(rename = "@max")]
    pub(super) max: Option<String>,
}

/// `<ModelStructure>`.
#[derive(Debug, Deserialize)]
pub(super) struct RawModelStructure {
    #[serde(rename = "Outputs")]
    pub(super) outputs: Option<RawUnknowns>,
    #[serde(rename = "Derivatives")]
    pub(super) derivatives: Option<RawUnknowns>,
    #[serde(rename = "InitialUnknowns")]
    pub(super) initial_unknowns: Option<RawUnknowns>,
}

/// A list of `<Unknown>` (`<Outputs>`, `<Derivatives>`, `<InitialUnknowns>`).
#[derive(Debug, Deserialize)]
pub(super) struct RawUnknowns {
    #[serde(rename = "Unknown", default)]
    pub(super) unknowns: Vec<RawUnknown>,
}

/// One `<Unknown>`.
#[derive(Debug, Deserialize)]
pub(super) struct RawUnknown {
    #[serde(rename = "@index")]
    pub(super) index: Option<String>,
    #[serde(rename = "@dependencies")]
    pub(super) dependencies: Option<String>,
}
