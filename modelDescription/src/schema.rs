//! The modelDescription.xml of FMI 2.0 Co-Simulation as typed Rust, written and read with
//! serde + quick-xml. Element order follows the XSD (fmi2ModelDescription.xsd); optional lists
//! that are present are non-empty. Attribute fields are `@name`, child choice is `$value`.

use serde::{Deserialize, Serialize};

fn is_false(b: &bool) -> bool {
    !*b
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct FmiModelDescription {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    #[serde(rename = "@guid")]
    pub guid: String,
    #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(rename = "@author", default, skip_serializing_if = "Option::is_none")]
    pub author: Option<String>,
    #[serde(rename = "@version", default, skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
    #[serde(rename = "@copyright", default, skip_serializing_if = "Option::is_none")]
    pub copyright: Option<String>,
    #[serde(rename = "@license", default, skip_serializing_if = "Option::is_none")]
    pub license: Option<String>,
    #[serde(rename = "@generationTool", default, skip_serializing_if = "Option::is_none")]
    pub generation_tool: Option<String>,
    #[serde(rename = "@variableNamingConvention", default, skip_serializing_if = "Option::is_none")]
    pub variable_naming_convention: Option<String>,
    #[serde(rename = "CoSimulation")]
    pub co_simulation: CoSimulation,
    #[serde(rename = "UnitDefinitions", default, skip_serializing_if = "Option::is_none")]
    pub unit_definitions: Option<UnitDefinitions>,
    #[serde(rename = "TypeDefinitions", default, skip_serializing_if = "Option::is_none")]
    pub type_definitions: Option<TypeDefinitions>,
    #[serde(rename = "LogCategories", default, skip_serializing_if = "Option::is_none")]
    pub log_categories: Option<LogCategories>,
    #[serde(rename = "DefaultExperiment", default, skip_serializing_if = "Option::is_none")]
    pub default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(rename = "@needsExecutionTool", default, skip_serializing_if = "is_false")]
    pub needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default, skip_serializing_if = "is_false")]
    pub can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@canInterpolateInputs", default, skip_serializing_if = "is_false")]
    pub can_interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder", default, skip_serializing_if = "Option::is_none")]
    pub max_output_derivative_order: Option<u32>,
    #[serde(rename = "@canRunAsynchronuously", default, skip_serializing_if = "is_false")]
    pub can_run_asynchronuously: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default, skip_serializing_if = "is_false")]
    pub can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions", default, skip_serializing_if = "is_false")]
    pub can_not_use_memory_management_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate", default, skip_serializing_if = "is_false")]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate", default, skip_serializing_if = "is_false")]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative", default, skip_serializing_if = "is_false")]
    pub provides_directional_derivative: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitDefinitions {
    #[serde(rename = "Unit")]
    pub units: Vec<Unit>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "BaseUnit", default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<BaseUnitXml>,
    #[serde(rename = "DisplayUnit", default, skip_serializing_if = "Vec::is_empty")]
    pub display_units: Vec<DisplayUnitXml>,
}

fn is_zero(v: &i32) -> bool {
    *v == 0
}
fn is_one(v: &f64) -> bool {
    *v == 1.0
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BaseUnitXml {
    #[serde(rename = "@kg", default, skip_serializing_if = "is_zero")]
    pub kg: i32,
    #[serde(rename = "@m", default, skip_serializing_if = "is_zero")]
    pub m: i32,
    #[serde(rename = "@s", default, skip_serializing_if = "is_zero")]
    pub s: i32,
    #[serde(rename = "@A", default, skip_serializing_if = "is_zero")]
    pub a: i32,
    #[serde(rename = "@K", default, skip_serializing_if = "is_zero")]
    pub k: i32,
    #[serde(rename = "@mol", default, skip_serializing_if = "is_zero")]
    pub mol: i32,
    #[serde(rename = "@cd", default, skip_serializing_if = "is_zero")]
    pub cd: i32,
    #[serde(rename = "@rad", default, skip_serializing_if = "is_zero")]
    pub rad: i32,
    #[serde(rename = "@factor", default = "one", skip_serializing_if = "is_one")]
    pub factor: f64,
    #[serde(rename = "@offset", default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DisplayUnitXml {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@factor", default, skip_serializing_if = "Option::is_none")]
    pub factor: Option<f64>,
    #[serde(rename = "@offset", default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TypeDefinitions {
    #[serde(rename = "SimpleType")]
    pub simple_types: Vec<SimpleType>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimpleType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(rename = "$value")]
    pub kind: SimpleTypeKind,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SimpleTypeKind {
    Real(RealAttributes),
    Integer(IntegerAttributes),
    Boolean(BooleanAttributes),
    String(StringAttributes),
    Enumeration(EnumerationAttributes),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogCategories {
    #[serde(rename = "Category")]
    pub categories: Vec<Category>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Category {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DefaultExperiment {
    #[serde(rename = "@startTime", default, skip_serializing_if = "Option::is_none")]
    pub start_time: Option<f64>,
    #[serde(rename = "@stopTime", default, skip_serializing_if = "Option::is_none")]
    pub stop_time: Option<f64>,
    #[serde(rename = "@tolerance", default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    #[serde(rename = "@stepSize", default, skip_serializing_if = "Option::is_none")]
    pub step_size: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScalarVariable {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(rename = "@causality", default, skip_serializing_if = "Option::is_none")]
    pub causality: Option<String>,
    #[serde(rename = "@variability", default, skip_serializing_if = "Option::is_none")]
    pub variability: Option<String>,
    #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<String>,
    #[serde(rename = "$value")]
    pub typed: TypedAttributes,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TypedAttributes {
    Real(RealAttributes),
    Integer(IntegerAttributes),
    Boolean(BooleanAttributes),
    String(StringAttributes),
    Enumeration(EnumerationAttributes),
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RealAttributes {
    #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    #[serde(rename = "@displayUnit", default, skip_serializing_if = "Option::is_none")]
    pub display_unit: Option<String>,
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    #[serde(rename = "@nominal", default, skip_serializing_if = "Option::is_none")]
    pub nominal: Option<f64>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IntegerAttributes {
    #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BooleanAttributes {
    #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<bool>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StringAttributes {
    #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EnumerationAttributes {
    #[serde(rename = "@declaredType")]
    pub declared_type: String,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelStructure {
    #[serde(rename = "Outputs", default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<UnknownList>,
    #[serde(rename = "Derivatives", default, skip_serializing_if = "Option::is_none")]
    pub derivatives: Option<UnknownList>,
    #[serde(rename = "InitialUnknowns", default, skip_serializing_if = "Option::is_none")]
    pub initial_unknowns: Option<UnknownList>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnknownList {
    #[serde(rename = "Unknown")]
    pub unknowns: Vec<Unknown>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unknown {
    /// 1-based index into ModelVariables.
    #[serde(rename = "@index")]
    pub index: u32,
    #[serde(rename = "@dependencies", default, skip_serializing_if = "Option::is_none")]
    pub dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind", default, skip_serializing_if = "Option::is_none")]
    pub dependencies_kind: Option<String>,
}

/// Errors reading or writing the XML.
#[derive(Debug)]
pub struct XmlError(pub String);

impl std::fmt::Display for XmlError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for XmlError {}

impl FmiModelDescription {
    /// Serialise to an indented UTF-8 document with an XML declaration.
    pub fn to_xml(&self) -> Result<String, XmlError> {
        let mut body = String::new();
        let mut ser = quick_xml::se::Serializer::new(&mut body);
        ser.indent(' ', 2);
        self.serialize(ser).map_err(|e| XmlError(format!("writing modelDescription.xml: {e}")))?;
        Ok(format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"))
    }

    /// Parse a modelDescription.xml document.
    pub fn from_xml(text: &str) -> Result<Self, XmlError> {
        quick_xml::de::from_str(text).map_err(|e| XmlError(format!("reading modelDescription.xml: {e}")))
    }
}
