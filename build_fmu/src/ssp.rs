//! SSP 1.0 system files (DESIGN.md §3): `rtls.ssp` and `drl.ssp`, each a ZIP with
//! SystemStructure.ssd at the root and both FMUs (and, where the scenario sets parameters, an
//! .ssv parameter set) under resources/. The connections are name to name: every guidance output
//! that is a plant input, and every plant output that is a guidance input.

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

/// (from component, to component, variable, type) for every name-to-name connection.
pub fn connections<'a>(plant: &'a Description, guidance: &'a Description) -> Vec<(&'static str, &'static str, &'a str, BaseType)> {
    let mut out = Vec::new();
    for (src, dst, a, b) in [("guidance", "plant", guidance, plant), ("plant", "guidance", plant, guidance)] {
        for v in a.variables.iter().filter(|v| v.causality == Causality::Output) {
            if let Some(w) = b.by_name(&v.name) {
                if w.causality == Causality::Input && w.base_type == v.base_type {
                    out.push((src, dst, v.name.as_str(), v.base_type));
                }
            }
        }
    }
    out
}

/// The SystemStructure.ssd text; `ssv` names each component's parameter file.
pub fn ssd(plant: &Description, guidance: &Description, sc: &Scenario, ssv: &dyn Fn(&str) -> String) -> String {
    let cons = connections(plant, guidance);
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" version=\"1.0\" name=\"{}\">\n",
        escape(&sc.name)
    ));
    x.push_str("  <ssd:System name=\"root\">\n    <ssd:Elements>\n");
    for (comp, d) in [("plant", plant), ("guidance", guidance)] {
        x.push_str(&format!(
            "      <ssd:Component name=\"{comp}\" source=\"resources/{}.fmu\" type=\"application/x-fmu-sharedlibrary\">\n        <ssd:Connectors>\n",
            d.info.model_identifier
        ));
        for (src, dst, name, t) in &cons {
            let kind = if *src == comp { "output" } else if *dst == comp { "input" } else { continue };
            x.push_str(&format!("          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:{}/></ssd:Connector>\n", escape(name), ssc_type(*t)));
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

/// Write `<out>/<file>.ssp` with both FMUs taken from `fmu_dir`.
pub fn write_ssp(out: &Path, file: &str, plant: &Description, guidance: &Description, sc: &Scenario, fmu_dir: &Path) -> Result<PathBuf, String> {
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
    add("SystemStructure.ssd", ssd(plant, guidance, sc, &ssv_name).as_bytes())?;
    for (comp, d, other) in [("plant", plant, guidance), ("guidance", guidance, plant)] {
        let params = sc.for_component(d, &[other])?;
        add(&format!("resources/{}", ssv_name(comp)), ssv(sc, &params).as_bytes())?;
    }
    for d in [plant, guidance] {
        let fmu = fmu_dir.join(format!("{}.fmu", d.info.model_identifier));
        let bytes = std::fs::read(&fmu).map_err(|e| format!("reading {}: {e}", fmu.display()))?;
        add(&format!("resources/{}.fmu", d.info.model_identifier), &bytes)?;
    }
    z.finish().map_err(|e| e.to_string())?;
    Ok(path)
}
