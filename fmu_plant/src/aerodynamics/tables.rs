//! The aerodynamic data files of resources/aero/, read at instantiation and validated: a
//! malformed table is a clear instantiation error naming the file and line.

use std::path::Path;

/// A 1-D table y(x), linear interpolation, end values held.
#[derive(Debug, Clone, PartialEq)]
pub struct Table1 {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

impl Table1 {
    pub fn new(x: Vec<f64>, y: Vec<f64>, what: &str) -> Result<Table1, String> {
        if x.len() < 2 || x.len() != y.len() {
            return Err(format!("{what}: needs at least two rows of equal length"));
        }
        if x.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(format!("{what}: the abscissa must increase strictly"));
        }
        if x.iter().chain(&y).any(|v| !v.is_finite()) {
            return Err(format!("{what}: non-finite value"));
        }
        Ok(Table1 { x, y })
    }

    /// Linear interpolation with the end values held.
    pub fn eval(&self, x: f64) -> f64 {
        if x.is_nan() {
            return f64::NAN; // reported by the caller's finiteness check, never a panic
        }
        let n = self.x.len();
        if x <= self.x[0] {
            return self.y[0];
        }
        if x >= self.x[n - 1] {
            return self.y[n - 1];
        }
        let i = self.x.partition_point(|v| *v <= x) - 1;
        let t = (x - self.x[i]) / (self.x[i + 1] - self.x[i]);
        self.y[i] + t * (self.y[i + 1] - self.y[i])
    }
}

/// Parse a CSV with '#' comments and a header; returns the header and the numeric rows.
pub fn parse_csv(text: &str, file: &str, columns: &[&str]) -> Result<Vec<Vec<f64>>, String> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines.next().ok_or_else(|| format!("{file}: empty"))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    if names != columns {
        return Err(format!("{file}: header is '{header}', expected '{}'", columns.join(",")));
    }
    let mut rows = Vec::new();
    for (ln, line) in lines {
        let vals: Result<Vec<f64>, _> = line.split(',').map(|v| v.trim().parse::<f64>()).collect();
        match vals {
            Ok(v) if v.len() == columns.len() && v.iter().all(|x| x.is_finite()) => rows.push(v),
            _ => return Err(format!("{file} line {}: expected {} finite numbers, got '{line}'", ln + 1, columns.len())),
        }
    }
    Ok(rows)
}

/// Every aerodynamic constant and table of spec/plant.md §5.
#[derive(Debug, Clone, PartialEq)]
pub struct AeroData {
    pub ca_full: Table1,
    pub ca_stage: Table1,
    pub cdc: Table1,
    pub full: FullConfig,
    pub stage: StageConfig,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullConfig {
    pub planform_ratio: f64,
    pub eta: f64,
    pub x_potential: f64,
    pub x_planform: f64,
    pub max_incidence: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageConfig {
    pub planform_ratio: f64,
    pub eta: f64,
    pub x_potential_top_first: f64,
    pub x_potential_base_first: f64,
    pub x_planform: f64,
}

pub const AXIAL_FILE: &str = "aero/axial_force.csv";
pub const CROSSFLOW_FILE: &str = "aero/crossflow_drag.csv";
pub const CONFIG_FILE: &str = "aero/configuration.csv";

impl AeroData {
    /// Read resources/aero/*.csv.
    pub fn load(resources: &Path) -> Result<AeroData, String> {
        let read = |f: &str| {
            std::fs::read_to_string(resources.join(f)).map_err(|e| format!("cannot read {}: {e}", resources.join(f).display()))
        };
        AeroData::parse(&read(AXIAL_FILE)?, &read(CROSSFLOW_FILE)?, &read(CONFIG_FILE)?)
    }

    pub fn parse(axial: &str, crossflow: &str, config: &str) -> Result<AeroData, String> {
        let a = parse_csv(axial, AXIAL_FILE, &["mach", "ca_full", "ca_stage"])?;
        let col = |rows: &Vec<Vec<f64>>, i: usize| rows.iter().map(|r| r[i]).collect::<Vec<_>>();
        let ca_full = Table1::new(col(&a, 0), col(&a, 1), AXIAL_FILE)?;
        let ca_stage = Table1::new(col(&a, 0), col(&a, 2), AXIAL_FILE)?;
        let c = parse_csv(crossflow, CROSSFLOW_FILE, &["mach_c", "cdc"])?;
        let cdc = Table1::new(col(&c, 0), col(&c, 1), CROSSFLOW_FILE)?;
        if ca_full.y.iter().chain(&ca_stage.y).chain(&cdc.y).any(|v| *v < 0.0) {
            return Err("aerodynamic coefficients must be non-negative".into());
        }
        let mut kv = std::collections::HashMap::new();
        let mut lines = config.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        match lines.next() {
            Some((_, h)) if h.trim() == "key,value" => {}
            _ => return Err(format!("{CONFIG_FILE}: header must be 'key,value'")),
        }
        for (ln, line) in lines {
            let (k, v) = line.split_once(',').ok_or_else(|| format!("{CONFIG_FILE} line {}: '{line}'", ln + 1))?;
            let v: f64 = v.trim().parse().ok().filter(|x: &f64| x.is_finite()).ok_or_else(|| format!("{CONFIG_FILE} line {}: '{line}' is not a number", ln + 1))?;
            if kv.insert(k.trim().to_string(), v).is_some() {
                return Err(format!("{CONFIG_FILE}: key '{}' given twice", k.trim()));
            }
        }
        let mut get = |k: &str| kv.remove(k).ok_or_else(|| format!("{CONFIG_FILE}: key '{k}' missing"));
        let full = FullConfig {
            planform_ratio: get("full.planform_ratio")?,
            eta: get("full.eta")?,
            x_potential: get("full.x_potential")?,
            x_planform: get("full.x_planform")?,
            max_incidence: get("full.max_incidence_deg")?.to_radians(),
        };
        let stage = StageConfig {
            planform_ratio: get("stage.planform_ratio")?,
            eta: get("stage.eta")?,
            x_potential_top_first: get("stage.x_potential_top_first")?,
            x_potential_base_first: get("stage.x_potential_base_first")?,
            x_planform: get("stage.x_planform")?,
        };
        if let Some(k) = kv.keys().next() {
            return Err(format!("{CONFIG_FILE}: unknown key '{k}'"));
        }
        if !(full.max_incidence > 0.0) || full.planform_ratio <= 0.0 || stage.planform_ratio <= 0.0 {
            return Err(format!("{CONFIG_FILE}: planform ratios and the incidence limit must be positive"));
        }
        Ok(AeroData { ca_full, ca_stage, cdc, full, stage })
    }

    /// The shipped data (compiled in as well, for tests and tools that have no resources/).
    pub fn shipped() -> AeroData {
        AeroData::parse(
            include_str!("../../resources/aero/axial_force.csv"),
            include_str!("../../resources/aero/crossflow_drag.csv"),
            include_str!("../../resources/aero/configuration.csv"),
        )
        .expect("shipped aero tables are valid")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_and_holds() {
        let t = Table1::new(vec![0.0, 1.0, 3.0], vec![1.0, 2.0, 0.0], "t").unwrap();
        assert_eq!((t.eval(-1.0), t.eval(0.5), t.eval(2.0), t.eval(9.0)), (1.0, 1.5, 1.0, 0.0));
    }

    #[test]
    fn malformed_tables_are_refused_with_the_file_and_line() {
        let ax = include_str!("../../resources/aero/axial_force.csv");
        let cf = include_str!("../../resources/aero/crossflow_drag.csv");
        let cfg = include_str!("../../resources/aero/configuration.csv");
        let e = AeroData::parse(&ax.replace("1.5,0.55,1.45", "1.5,abc,1.45"), cf, cfg).unwrap_err();
        assert!(e.contains("axial_force.csv line") && e.contains("abc"), "{e}");
        assert!(AeroData::parse(&ax.replace("mach,ca_full", "M,ca_full"), cf, cfg).unwrap_err().contains("header"));
        assert!(AeroData::parse(ax, &cf.replace("0.8,1.5", "0.3,1.5"), cfg).unwrap_err().contains("increase"));
        assert!(AeroData::parse(ax, cf, &cfg.replace("full.eta,0.70\n", "")).unwrap_err().contains("full.eta"));
        assert!(AeroData::parse(ax, cf, &format!("{cfg}bogus,1\n")).unwrap_err().contains("bogus"));
        assert!(AeroData::load(Path::new("/nonexistent")).unwrap_err().contains("cannot read"));
    }
}
