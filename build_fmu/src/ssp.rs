//! SSP 1.0 system files (DESIGN.md §3): `rtls.ssp` and `drl.ssp` (plant and guidance),
//! `rtls_6dof.ssp` and `drl_6dof.ssp` (plus RlvControl), each a ZIP with SystemStructure.ssd at the
//! root and the FMUs (and each component's .ssv parameter set) under resources/. The connections
//! are name to name: every output of one component that is an input of the same name of another.

use model_description::{BaseType, Causality, Description, docs::escape};
use std::io::Write;
use std::path::{Path, PathBuf};

/// A scenario file of examples/scenarios/ (the one source of the scenario values).
pub struct Scenario {
    pub name: String,
    /// (name, value) in the file's order.
    pub parameters: Vec<(String, serde_json::Value)>,
    pub step_size: f64,
    pub stop_time: f64,
}

impl Scenario {
    pub fn read(path: &Path) -> Result<Scenario, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("reading {}: {e}", path.display()))?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let num = |k: &str| v.get(k).and_then(|x| x.as_f64()).ok_or_else(|| format!("{}: '{k}' missing or not a number", path.display()));
        let params = v.get("parameters").and_then(|p| p.as_object()).ok_or_else(|| format!("{}: 'parameters' must be an object", path.display()))?;
        Ok(Scenario {
            name: v.get("name").and_then(|x| x.as_str()).unwrap_or("scenario").to_string(),
            parameters: params.iter().map(|(k, x)| (k.clone(), x.clone())).collect(),
            step_size: num("step_size")?,
            stop_time: num("stop_time")?,
        })
    }

    /// The parameters one FMU declares, typed by its declaration; unknown names are an error.
    fn for_component(&self, d: &Description, others: &[&Description]) -> Result<Vec<(String, String, BaseType)>, String> {
        let mut out = Vec::new();
        for (n, v) in &self.parameters {
            match d.by_name(n) {
                Some(var) if var.causality == Causality::Parameter => {
                    let text = match (var.base_type, v) {
                        (BaseType::Boolean, serde_json::Value::Bool(b)) => b.to_string(),
                        (BaseType::Integer, x) if x.as_i64().is_some() => x.as_i64().unwrap().to_string(),
                        (BaseType::Real, x) if x.as_f64().is_some() => x.as_f64().unwrap().to_string(),
                        _ => return Err(format!("scenario '{}': {n} = {v} does not fit {}'s {}", self.name, d.info.model_identifier, var.base_type.as_str())),
                    };
                    out.push((n.clone(), text, var.base_type));
                }
                Some(_) => return Err(format!("scenario '{}': {n} is not a parameter of {}", self.name, d.info.model_identifier)),
                None if others.iter().any(|o| o.by_name(n).is_some()) => {}
                None => return Err(format!("scenario '{}': no FMU declares {n}", self.name)),
            }
        }
        Ok(out)
    }
}

fn ssc_type(t: BaseType) -> &'static str {
    match t {
        BaseType::Real => "Real",
        BaseType::Integer => "Integer",
        BaseType::Boolean => "Boolean",
        BaseType::String => "String",
    }
}

/// A component of a system: its instance name and its FMU's description.
pub type Component<'a> = (&'static str, &'a Description);

/// (from component, to component, variable, type) for every name-to-name connection.
pub fn connections<'a>(components: &[Component<'a>]) -> Vec<(&'static str, &'static str, &'a str, BaseType)> {
    let mut out = Vec::new();
    for &(src, a) in components {
        for &(dst, b) in components.iter().filter(|(n, _)| *n != src) {
            for v in a.variables.iter().filter(|v| v.causality == Causality::Output) {
                if let Some(w) = b.by_name(&v.name) {
                    if w.causality == Causality::Input && w.base_type == v.base_type {
                        out.push((src, dst, v.name.as_str(), v.base_type));
                    }
                }
            }
        }
    }
    out
}

/// The SystemStructure.ssd text; `ssv` names each component's parameter file.
pub fn ssd(components: &[Component], sc: &Scenario, ssv: &dyn Fn(&str) -> String) -> String {
    let cons = connections(components);
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" version=\"1.0\" name=\"{}\">\n",
        escape(&sc.name)
    ));
    x.push_str("  <ssd:System name=\"root\">\n    <ssd:Elements>\n");
    for &(comp, d) in components {
        x.push_str(&format!(
            "      <ssd:Component name=\"{comp}\" source=\"resources/{}.fmu\" type=\"application/x-fmu-sharedlibrary\">\n        <ssd:Connectors>\n",
            d.info.model_identifier
        ));
        // each connector once, although an output may feed several components
        let mut seen = std::collections::BTreeSet::new();
        for (src, dst, name, t) in &cons {
            let kind = if *src == comp { "output" } else if *dst == comp { "input" } else { continue };
            if seen.insert(*name) {
                x.push_str(&format!("          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:{}/></ssd:Connector>\n", escape(name), ssc_type(*t)));
            }
        }
        x.push_str("        </ssd:Connectors>\n");
        x.push_str(&format!(
            "        <ssd:ParameterBindings><ssd:ParameterBinding source=\"resources/{}\" type=\"application/x-ssp-parameter-set\"/></ssd:ParameterBindings>\n",
            ssv(comp)
        ));
        x.push_str("      </ssd:Component>\n");
    }
    x.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for (src, dst, name, _) in &cons {
        x.push_str(&format!(
            "      <ssd:Connection startElement=\"{src}\" startConnector=\"{n}\" endElement=\"{dst}\" endConnector=\"{n}\"/>\n",
            n = escape(name)
        ));
    }
    x.push_str("    </ssd:Connections>\n  </ssd:System>\n");
    x.push_str(&format!("  <ssd:DefaultExperiment startTime=\"0\" stopTime=\"{}\"/>\n", sc.stop_time));
    x.push_str("</ssd:SystemStructureDescription>\n");
    x
}

/// One component's .ssv parameter set (names without a component prefix: a binding applies to
/// its own component).
pub fn ssv(sc: &Scenario, params: &[(String, String, BaseType)]) -> String {
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"{}\">\n  <ssv:Parameters>\n",
        escape(&sc.name)
    ));
    for (n, v, t) in params {
        x.push_str(&format!("    <ssv:Parameter name=\"{}\"><ssv:{} value=\"{}\"/></ssv:Parameter>\n", escape(n), ssc_type(*t), escape(v)));
    }
    x.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    x
}

/// Write `<out>/<file>.ssp` with the components' FMUs taken from `fmu_dir`.
pub fn write_ssp(out: &Path, file: &str, components: &[Component], sc: &Scenario, fmu_dir: &Path) -> Result<PathBuf, String> {
    let path = out.join(format!("{file}.ssp"));
    let f = std::fs::File::create(&path).map_err(|e| format!("creating {}: {e}", path.display()))?;
    let mut z = zip::ZipWriter::new(f);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .large_file(false)
        .last_modified_time(zip::DateTime::default());
    let ssv_name = |comp: &str| format!("{file}_{comp}.ssv");
    let mut add = |name: &str, bytes: &[u8]| -> Result<(), String> {
        z.start_file(name, opts).map_err(|e| format!("{name}: {e}"))?;
        z.write_all(bytes).map_err(|e| format!("{name}: {e}"))
    };
    add("SystemStructure.ssd", ssd(components, sc, &ssv_name).as_bytes())?;
    for &(comp, d) in components {
        let others: Vec<&Description> = components.iter().filter(|(n, _)| *n != comp).map(|(_, o)| *o).collect();
        let params = sc.for_component(d, &others)?;
        add(&format!("resources/{}", ssv_name(comp)), ssv(sc, &params).as_bytes())?;
    }
    for &(_, d) in components {
        let fmu = fmu_dir.join(format!("{}.fmu", d.info.model_identifier));
        let bytes = std::fs::read(&fmu).map_err(|e| format!("reading {}: {e}", fmu.display()))?;
        add(&format!("resources/{}.fmu", d.info.model_identifier), &bytes)?;
    }
    z.finish().map_err(|e| e.to_string())?;
    Ok(path)
}
