//! documentation/index.html, generated from the same declarations as the XML: what the FMU
//! models (the model's own prose), capabilities, and every variable with unit and meaning.

use crate::description::Description;
use crate::variables::Causality;

pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

pub fn index_html(d: &Description) -> String {
    let i = &d.info;
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">");
    h.push_str(&format!("<title>{} — FMI 2.0 Co-Simulation FMU</title>", escape(i.model_name)));
    h.push_str("<style>body{font-family:sans-serif;max-width:80em;margin:2em auto;padding:0 1em}table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 6px;font-size:90%;vertical-align:top}th{background:#eee}.pending{color:#a40}</style></head><body>\n");
    h.push_str(&format!("<h1>{}</h1>\n<p>{}</p>\n", escape(i.model_name), escape(i.description)));
    h.push_str(&format!(
        "<p>FMI 2.0 Co-Simulation, modelIdentifier <code>{}</code>, GUID <code>{}</code>, version {}.</p>\n",
        escape(i.model_identifier),
        escape(&d.guid),
        escape(i.version)
    ));
    h.push_str(&(i.documentation)());
    h.push_str("\n<h2>Capabilities</h2>\n<ul>");
    h.push_str(&format!(
        "<li>canHandleVariableCommunicationStepSize: {}</li><li>canGetAndSetFMUstate, canSerializeFMUstate: true (versioned, checksummed byte format; restores in another process)</li><li>canNotUseMemoryManagementFunctions: true</li><li>providesDirectionalDerivative, canInterpolateInputs: false</li>",
        i.can_handle_variable_communication_step_size
    ));
    h.push_str(&format!(
        "<li>Default experiment: start {} s, stop {} s, communication step {} s</li></ul>\n",
        i.start_time, i.stop_time, i.step_size
    ));
    h.push_str("<h2>Log categories</h2>\n<ul>");
    for c in &d.categories {
        h.push_str(&format!("<li><code>{}</code></li>", escape(c)));
    }
    h.push_str("</ul>\n<p>Warnings, discards and errors are logged even when loggingOn is false; every message is passed as the argument of a \"%s\" format.</p>\n");
    let groups = [
        (Causality::Input, "Inputs"),
        (Causality::Output, "Outputs"),
        (Causality::Parameter, "Parameters"),
        (Causality::CalculatedParameter, "Calculated parameters"),
        (Causality::Local, "Locals"),
    ];
    for (c, title) in groups {
        let vars: Vec<_> = d.variables.iter().filter(|v| v.causality == c).collect();
        if vars.is_empty() {
            continue;
        }
        h.push_str(&format!("<h2>{title} ({})</h2>\n<table><tr><th>name</th><th>vr</th><th>type</th><th>variability</th><th>start</th><th>unit</th><th>range</th><th>meaning</th></tr>\n", vars.len()));
        for v in vars {
            let range = match (v.min, v.max) {
                (None, None) => String::new(),
                (lo, hi) => format!(
                    "[{}, {}]",
                    lo.map(|x| x.to_string()).unwrap_or("−∞".into()),
                    hi.map(|x| x.to_string()).unwrap_or("∞".into())
                ),
            };
            let mut meaning = escape(&v.description);
            if let Some(p) = &v.pending {
                meaning.push_str(&format!(" <span class=\"pending\">[not computed yet: holds its start value; {}]</span>", escape(p)));
            }
            if !v.depends_on.is_empty() {
                meaning.push_str(&format!(" (direct feedthrough from {})", escape(&v.depends_on.join(", "))));
            }
            h.push_str(&format!(
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                escape(&v.name),
                v.value_reference,
                v.base_type.as_str(),
                v.variability.as_str(),
                v.start.as_ref().map(|s| escape(&s.to_string())).unwrap_or_default(),
                escape(v.unit.as_deref().unwrap_or("")),
                range,
                meaning
            ));
        }
        h.push_str("</table>\n");
    }
    h.push_str("</body></html>\n");
    h
}
