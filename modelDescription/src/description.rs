//! From declarations to a complete model description: ModelStructure derived (never written by
//! hand), units collected, log categories, the GUID as a fingerprint of the XML.

use crate::schema::*;
use crate::units;
use crate::variables::{BaseType, Causality, Initial, Start, Variable};

/// The standard log categories the adapter itself logs to (FMI 2.0 §2.2.4).
pub const STANDARD_CATEGORIES: &[(&str, &str)] = &[
    ("logEvents", "Events: mode changes, phase changes, discontinuities"),
    ("logStatusWarning", "Calls that returned fmi2Warning"),
    ("logStatusDiscard", "Calls that returned fmi2Discard"),
    ("logStatusError", "Calls that returned fmi2Error"),
    ("logStatusFatal", "Calls that returned fmi2Fatal"),
    ("logAll", "Everything, including debug messages"),
];

/// Static facts about a model that are not variables.
#[derive(Debug, Clone)]
pub struct ModelInfo {
    /// C identifier; also the shared-library base name.
    pub model_identifier: &'static str,
    pub model_name: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    pub version: &'static str,
    /// Preferred communication step [s] (DefaultExperiment stepSize).
    pub step_size: f64,
    pub start_time: f64,
    pub stop_time: f64,
    pub can_handle_variable_communication_step_size: bool,
    /// Model-specific log categories, beyond [`STANDARD_CATEGORIES`].
    pub log_categories: &'static [(&'static str, &'static str)],
    /// HTML fragment for documentation/index.html: what it models, sources, assumptions. A
    /// function, called only when the page is written (build_fmu), so a page with computed
    /// figures costs a running FMU nothing.
    pub documentation: fn() -> String,
}

/// A complete, validated model description.
#[derive(Debug, Clone)]
pub struct Description {
    pub info: ModelInfo,
    pub variables: Vec<Variable>,
    pub guid: String,
    pub xml: String,
    pub categories: Vec<String>,
    /// Per base type, how many slots the value store needs.
    pub slot_counts: [usize; 4],
    vr_index: Vec<Option<usize>>,
}

const GUID_PLACEHOLDER: &str = "{00000000-0000-0000-0000-000000000000}";

impl Description {
    /// Build and validate the description of a declared model.
    pub fn new(info: ModelInfo, variables: Vec<Variable>) -> Result<Self, String> {
        if !is_c_identifier(info.model_identifier) {
            return Err(format!("modelIdentifier '{}' is not a C identifier", info.model_identifier));
        }
        // negated so that a NaN fails the check
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let bad_experiment = !(info.step_size > 0.0) || !(info.stop_time > info.start_time);
        if bad_experiment {
            return Err("DefaultExperiment needs stepSize > 0 and stopTime > startTime".into());
        }
        let mut categories: Vec<String> = STANDARD_CATEGORIES.iter().map(|(n, _)| n.to_string()).collect();
        for (n, _) in info.log_categories {
            if categories.iter().any(|c| c == n) {
                return Err(format!("log category '{n}' declared twice"));
            }
            categories.push(n.to_string());
        }
        let mut slot_counts = [0usize; 4];
        let mut max_vr = 0;
        for v in &variables {
            slot_counts[v.base_type as usize] = slot_counts[v.base_type as usize].max(v.slot + 1);
            max_vr = max_vr.max(v.value_reference as usize);
            if let Some(u) = &v.unit
                && units::lookup(u).is_none()
            {
                return Err(format!("variable '{}': unit '{u}' is not in units::KNOWN_UNITS", v.name));
            }
        }
        let mut vr_index = vec![None; max_vr + 1];
        for (i, v) in variables.iter().enumerate() {
            if vr_index[v.value_reference as usize].replace(i).is_some() {
                return Err(format!("value reference {} used twice", v.value_reference));
            }
        }
        let mut md = to_schema(&info, &variables, &categories);
        md.guid = GUID_PLACEHOLDER.to_string();
        let unsigned = md.to_xml().map_err(|e| e.to_string())?;
        let guid = fingerprint_guid(unsigned.as_bytes());
        md.guid = guid.clone();
        let xml = md.to_xml().map_err(|e| e.to_string())?;
        Ok(Description { info, variables, guid, xml, categories, slot_counts, vr_index })
    }

    /// The variable with this value reference, if any.
    pub fn variable(&self, vr: u32) -> Option<&Variable> {
        self.vr_index.get(vr as usize).copied().flatten().map(|i| &self.variables[i])
    }

    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    pub fn category_index(&self, name: &str) -> Option<usize> {
        self.categories.iter().position(|c| c == name)
    }

    /// The typed model of the XML (parsed back from the text, so it is exactly what is shipped).
    pub fn schema(&self) -> FmiModelDescription {
        FmiModelDescription::from_xml(&self.xml).expect("own XML parses")
    }
}

fn is_c_identifier(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_ascii_alphabetic() || ch == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

/// A 128-bit FNV-1a fingerprint formatted as a GUID. Any change to the description changes it.
pub fn fingerprint_guid(bytes: &[u8]) -> String {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    let mut h = OFFSET;
    for b in bytes {
        h ^= *b as u128;
        h = h.wrapping_mul(PRIME);
    }
    let x = format!("{h:032x}");
    format!("{{{}-{}-{}-{}-{}}}", &x[0..8], &x[8..12], &x[12..16], &x[16..20], &x[20..32])
}

fn to_schema(info: &ModelInfo, vars: &[Variable], categories: &[String]) -> FmiModelDescription {
    let model_variables = vars.iter().map(scalar_variable).collect();
    // Outputs: every output exactly once, with its direct-feedthrough inputs (FMI 2.0 §2.2.8).
    let index_of = |name: &str| vars.iter().position(|v| v.name == name).map(|i| i + 1).unwrap();
    let outputs: Vec<Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| {
            let mut deps: Vec<usize> = v.depends_on.iter().map(|d| index_of(d)).collect();
            deps.sort_unstable();
            let kinds = vec!["dependent"; deps.len()].join(" ");
            Unknown {
                index: i as u32 + 1,
                dependencies: Some(deps.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(" ")),
                dependencies_kind: Some(kinds),
            }
        })
        .collect();
    // InitialUnknowns: outputs with initial approx/calculated and all calculated parameters,
    // sorted by index. Dependencies omitted = may depend on all knowns (conservative, truthful).
    let initial_unknowns: Vec<Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output
                && matches!(v.effective_initial(), Some(Initial::Approx | Initial::Calculated)))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(i, _)| Unknown { index: i as u32 + 1, dependencies: None, dependencies_kind: None })
        .collect();
    let mut used_units: Vec<&str> = vars.iter().filter_map(|v| v.unit.as_deref()).collect();
    used_units.sort_unstable();
    used_units.dedup();
    let unit_definitions = (!used_units.is_empty()).then(|| UnitDefinitions {
        units: used_units
            .iter()
            .map(|u| {
                let b = units::lookup(u).unwrap();
                Unit {
                    name: u.to_string(),
                    base_unit: Some(BaseUnitXml {
                        kg: b.kg,
                        m: b.m,
                        s: b.s,
                        a: b.a,
                        k: b.k,
                        mol: b.mol,
                        cd: b.cd,
                        rad: b.rad,
                        factor: b.factor,
                        offset: None,
                    }),
                    display_units: vec![],
                }
            })
            .collect(),
    });
    let describe = |n: &str| {
        STANDARD_CATEGORIES
            .iter()
            .chain(info.log_categories.iter())
            .find(|(c, _)| *c == n)
            .map(|(_, d)| d.to_string())
    };
    FmiModelDescription {
        fmi_version: "2.0".into(),
        model_name: info.model_name.into(),
        guid: String::new(),
        description: Some(info.description.into()),
        author: Some(info.author.into()),
        version: Some(info.version.into()),
        copyright: None,
        license: Some("BSD-2-Clause".into()),
        generation_tool: Some(concat!("build_fmu / model_description ", env!("CARGO_PKG_VERSION")).into()),
        variable_naming_convention: Some("flat".into()),
        co_simulation: CoSimulation {
            model_identifier: info.model_identifier.into(),
            can_handle_variable_communication_step_size: info.can_handle_variable_communication_step_size,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            ..Default::default()
        },
        unit_definitions,
        type_definitions: None,
        log_categories: Some(LogCategories {
            categories: categories.iter().map(|c| Category { name: c.clone(), description: describe(c) }).collect(),
        }),
        default_experiment: Some(DefaultExperiment {
            start_time: Some(info.start_time),
            stop_time: Some(info.stop_time),
            tolerance: None,
            step_size: Some(info.step_size),
        }),
        model_variables: ModelVariables { variables: model_variables },
        model_structure: ModelStructure {
            outputs: (!outputs.is_empty()).then_some(UnknownList { unknowns: outputs }),
            derivatives: None,
            initial_unknowns: (!initial_unknowns.is_empty()).then_some(UnknownList { unknowns: initial_unknowns }),
        },
    }
}

fn scalar_variable(v: &Variable) -> ScalarVariable {
    let typed = match v.base_type {
        BaseType::Real => TypedAttributes::Real(RealAttributes {
            unit: v.unit.clone(),
            min: v.min,
            max: v.max,
            start: match v.start {
                Some(Start::Real(x)) => Some(x),
                _ => None,
            },
            ..Default::default()
        }),
        BaseType::Integer => TypedAttributes::Integer(IntegerAttributes {
            min: v.min.map(|x| x as i32),
            max: v.max.map(|x| x as i32),
            start: match v.start {
                Some(Start::Integer(x)) => Some(x),
                _ => None,
            },
            ..Default::default()
        }),
        BaseType::Boolean => TypedAttributes::Boolean(BooleanAttributes {
            declared_type: None,
            start: match v.start {
                Some(Start::Boolean(x)) => Some(x),
                _ => None,
            },
        }),
        BaseType::String => TypedAttributes::String(StringAttributes {
            declared_type: None,
            start: match &v.start {
                Some(Start::String(x)) => Some(x.clone()),
                _ => None,
            },
        }),
    };
    ScalarVariable {
        name: v.name.clone(),
        value_reference: v.value_reference,
        description: (!v.description.is_empty()).then(|| v.description.clone()),
        causality: Some(v.causality.as_str().into()),
        variability: Some(v.variability.as_str().into()),
        initial: v.initial.map(|i| i.as_str().into()),
        typed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::Declarations;

    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "Probe",
            model_name: "Probe",
            description: "test",
            author: "t",
            version: "1",
            step_size: 0.01,
            start_time: 0.0,
            stop_time: 1.0,
            can_handle_variable_communication_step_size: true,
            log_categories: &[("logProbe", "probe")],
            documentation: String::new,
        }
    }

    fn decls() -> Vec<crate::Variable> {
        let mut d = Declarations::new();
        d.add_parameter("k", 2.0, "N", "gain").unwrap();
        d.add_input("u", 0.0, "m", "input").unwrap();
        d.real_var(d.output("y").unit("m").depends_on(&["u"])).unwrap();
        d.add_output("z", "", "no feedthrough").unwrap();
        d.into_variables()
    }

    #[test]
    fn structure_is_derived_and_round_trips() {
        let desc = Description::new(info(), decls()).unwrap();
        let md = desc.schema();
        let outs = md.model_structure.outputs.as_ref().unwrap();
        assert_eq!(outs.unknowns.len(), 2);
        assert_eq!(outs.unknowns[0].index, 3);
        assert_eq!(outs.unknowns[0].dependencies.as_deref(), Some("2"));
        assert_eq!(outs.unknowns[1].dependencies.as_deref(), Some(""));
        let iu = md.model_structure.initial_unknowns.as_ref().unwrap();
        assert_eq!(iu.unknowns.iter().map(|u| u.index).collect::<Vec<_>>(), vec![3, 4]);
        let units: Vec<_> = md.unit_definitions.as_ref().unwrap().units.iter().map(|u| u.name.clone()).collect();
        assert_eq!(units, vec!["N", "m"]);
        // Write → read → write gives the same text.
        assert_eq!(md.to_xml().unwrap(), desc.xml);
        assert!(desc.xml.contains("dependencies=\"\""));
        assert_eq!(md.guid, desc.guid);
    }

    #[test]
    fn guid_is_a_fingerprint() {
        let a = Description::new(info(), decls()).unwrap();
        let b = Description::new(info(), decls()).unwrap();
        assert_eq!(a.guid, b.guid, "deterministic");
        let mut v = decls();
        v[0].description = "changed".into();
        let c = Description::new(info(), v).unwrap();
        assert_ne!(a.guid, c.guid);
        assert_eq!(a.guid.len(), 38);
    }

    #[test]
    fn unknown_unit_is_refused() {
        let mut v = decls();
        v[0].unit = Some("furlong".into());
        assert!(Description::new(info(), v).is_err());
    }
}
