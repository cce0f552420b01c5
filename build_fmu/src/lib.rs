//! build_fmu: package FMI 2.0 CS FMUs.
//!
//! For each registered FMU crate: build its cdylib with cargo, write `modelDescription.xml` and
//! `documentation/index.html` from the same declarations the binary dispatches on, copy the
//! crate's `resources/`, and zip it all as spec/fmi2.md §2.6 requires (store or deflate, version
//! needed to extract 2.0, no ZIP64, no links, forward slashes). Binaries built elsewhere (win64,
//! darwin64) can be added to the same archive.

pub mod ssp;

use model_description::{Description, Model, describe, docs};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// One FMU this workspace can package.
pub struct FmuCrate {
    /// The cargo package of the cdylib (its lib target holds only the exports).
    pub cdylib_package: &'static str,
    /// The cdylib's lib name (`lib<name>.so` in the cargo target directory).
    pub lib_name: &'static str,
    /// resources/ source folder relative to the workspace root, if any.
    pub resources: Option<&'static str>,
    /// Output sub-folder below the output directory ("" for the public FMUs).
    pub out_subdir: &'static str,
    /// The model's description.
    pub describe: fn() -> Result<Description, String>,
}

pub fn description_of<M: Model>() -> Result<Description, String> {
    describe::<M>().map(|d| d.description)
}

/// Every FMU of the workspace. Adding one is a dependency in Cargo.toml and a line here.
pub fn registry() -> Vec<FmuCrate> {
    vec![
        FmuCrate {
            cdylib_package: "rlv_plant_cdylib",
            lib_name: "rlv_plant_fmi",
            resources: Some("fmu_plant/resources"),
            out_subdir: "",
            describe: description_of::<fmu_plant::RlvPlant>,
        },
        FmuCrate {
            cdylib_package: "rlv_guidance_cdylib",
            lib_name: "rlv_guidance_fmi",
            resources: Some("fmu_guidance/resources"),
            out_subdir: "",
            describe: description_of::<fmu_guidance::RlvGuidance>,
        },
        FmuCrate {
            cdylib_package: "rlv_control_cdylib",
            lib_name: "rlv_control_fmi",
            resources: None,
            out_subdir: "",
            describe: description_of::<fmu_control::RlvControl>,
        },
        FmuCrate {
            cdylib_package: "oscillator_cdylib",
            lib_name: "oscillator_fmi",
            resources: Some("tests/oscillator/resources"),
            out_subdir: "test",
            describe: description_of::<fmu_oscillator::Oscillator>,
        },
    ]
}

/// An extra binary for another platform: (`win64`, path to `X.dll`), …
#[derive(Debug, Clone)]
pub struct ExtraBinary {
    pub model_identifier: String,
    pub platform: String,
    pub path: PathBuf,
}

impl ExtraBinary {
    /// Parse `ModelId=platform:path`, e.g. `RlvPlant=win64:out/RlvPlant.dll`.
    pub fn parse(s: &str) -> Result<ExtraBinary, String> {
        let (id, rest) = s.split_once('=').ok_or_else(|| format!("'{s}': expected ModelId=platform:path"))?;
        let (platform, path) = rest.split_once(':').ok_or_else(|| format!("'{s}': expected ModelId=platform:path"))?;
        let ext = match platform {
            "win64" | "win32" => "dll",
            "darwin64" => "dylib",
            "linux64" | "linux32" => "so",
            p => return Err(format!("'{s}': unknown FMI 2.0 platform '{p}' (win64, win32, darwin64, linux64, linux32)")),
        };
        let path = PathBuf::from(path);
        if path.extension().and_then(|e| e.to_str()) != Some(ext) {
            return Err(format!("'{s}': a {platform} binary must end in .{ext}"));
        }
        Ok(ExtraBinary { model_identifier: id.to_string(), platform: platform.to_string(), path })
    }
}

/// The workspace root (this crate lives in `<root>/build_fmu`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| workspace_root().join("target"))
}

/// `cargo build --release` of the given cdylib packages.
pub fn build_cdylibs(packages: &[&str]) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(workspace_root()).args(["build", "--release"]);
    for p in packages {
        cmd.args(["-p", p]);
    }
    let status = cmd.status().map_err(|e| format!("running cargo: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build of {packages:?} failed ({status})"));
    }
    Ok(())
}

/// Files of a folder, recursively, as (archive-relative path with '/', absolute path); sorted so
/// the archive is reproducible. Links are refused (an FMU must not contain them).
fn collect_files(root: &Path) -> Result<Vec<(String, PathBuf)>, String> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let entries = fs::read_dir(&dir).map_err(|e| format!("reading {}: {e}", dir.display()))?;
        for e in entries {
            let e = e.map_err(|e| e.to_string())?;
            let p = e.path();
            let ft = fs::symlink_metadata(&p).map_err(|e| e.to_string())?.file_type();
            if ft.is_symlink() {
                return Err(format!("{} is a link; FMUs must not contain links", p.display()));
            } else if ft.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(root).unwrap().components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect::<Vec<_>>().join("/");
                out.push((rel, p));
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Write one .fmu archive. Returns its path.
pub fn package(
    desc: &Description,
    linux_binary: &Path,
    resources: Option<&Path>,
    extra: &[ExtraBinary],
    out_dir: &Path,
) -> Result<PathBuf, String> {
    let id = desc.info.model_identifier;
    fs::create_dir_all(out_dir).map_err(|e| format!("creating {}: {e}", out_dir.display()))?;
    let path = out_dir.join(format!("{id}.fmu"));
    let tmp = out_dir.join(format!(".{id}.fmu.partial"));
    let file = fs::File::create(&tmp).map_err(|e| format!("creating {}: {e}", tmp.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .large_file(false)
        .unix_permissions(0o644)
        .last_modified_time(zip::DateTime::default());
    let add = |name: &str, bytes: &[u8], zip: &mut zip::ZipWriter<fs::File>| -> Result<(), String> {
        debug_assert!(!name.contains('\\'));
        zip.start_file(name, opts).map_err(|e| format!("{name}: {e}"))?;
        zip.write_all(bytes).map_err(|e| format!("{name}: {e}"))
    };
    add("modelDescription.xml", desc.xml.as_bytes(), &mut zip)?;
    add("documentation/index.html", docs::index_html(desc).as_bytes(), &mut zip)?;
    let so = fs::read(linux_binary).map_err(|e| format!("reading {}: {e}", linux_binary.display()))?;
    add(&format!("binaries/linux64/{id}.so"), &so, &mut zip)?;
    for x in extra.iter().filter(|x| x.model_identifier == id) {
        let ext = x.path.extension().unwrap().to_string_lossy();
        let bytes = fs::read(&x.path).map_err(|e| format!("reading {}: {e}", x.path.display()))?;
        add(&format!("binaries/{}/{id}.{ext}", x.platform), &bytes, &mut zip)?;
    }
    if let Some(r) = resources.filter(|r| r.is_dir()) {
        for (rel, abs) in collect_files(r)? {
            let bytes = fs::read(&abs).map_err(|e| format!("reading {}: {e}", abs.display()))?;
            add(&format!("resources/{rel}"), &bytes, &mut zip)?;
        }
    }
    zip.finish().map_err(|e| format!("finishing {}: {e}", tmp.display()))?;
    fs::rename(&tmp, &path).map_err(|e| format!("moving {}: {e}", path.display()))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::{Causality, Start};

    #[test]
    fn every_registered_fmu_describes_itself() {
        for f in registry() {
            let d = (f.describe)().unwrap_or_else(|e| panic!("{}: {e}", f.cdylib_package));
            let back = model_description::schema::FmiModelDescription::from_xml(&d.xml).unwrap();
            assert_eq!(back.to_xml().unwrap(), d.xml, "XML round trip of {}", d.info.model_identifier);
        }
    }

    /// Every generated part of a documentation page is filled in: no marker of a table written by
    /// code (`<!-- ...: written by ... -->`) is left in what goes into the FMU.
    #[test]
    fn every_documentation_page_has_its_generated_tables() {
        for f in registry() {
            let d = (f.describe)().unwrap();
            let doc = (d.info.documentation)();
            assert!(!doc.contains("written by"), "{}: a generated table is missing", d.info.model_identifier);
        }
        let plant = (description_of::<fmu_plant::RlvPlant>().unwrap().info.documentation)();
        assert!(plant.contains("<th>Mach</th>"), "RlvPlant's page lacks its controllability table");
    }

    /// The scenario parameters both FMUs take (DESIGN.md §4) must agree in start, unit and range,
    /// so one scenario file drives both.
    #[test]
    fn shared_parameters_agree_between_plant_and_guidance() {
        let p = description_of::<fmu_plant::RlvPlant>().unwrap();
        let g = description_of::<fmu_guidance::RlvGuidance>().unwrap();
        let mut shared = 0;
        for v in p.variables.iter().filter(|v| v.causality == Causality::Parameter) {
            if let Some(w) = g.by_name(&v.name) {
                shared += 1;
                assert_eq!(w.causality, Causality::Parameter, "{}", v.name);
                assert_eq!((&v.start, &v.unit, v.min, v.max), (&w.start, &w.unit, w.min, w.max), "{}", v.name);
            }
        }
        // mission, lp.* (4), rp.* (4), h_s, t_f
        assert_eq!(shared, 11);
        // Every guidance input is a plant output of the same name and unit (name-to-name wiring).
        for v in g.variables.iter().filter(|v| v.causality == Causality::Input) {
            let w = p.by_name(&v.name).unwrap_or_else(|| panic!("guidance input {} has no plant output", v.name));
            assert_eq!((w.causality, &w.unit, w.base_type), (Causality::Output, &v.unit, v.base_type), "{}", v.name);
        }
        for n in ["thrust_cmd", "roll_cmd", "pitch_cmd", "yaw_cmd", "separation_cmd"] {
            let (a, b) = (g.by_name(n).unwrap(), p.by_name(n).unwrap());
            assert_eq!((a.causality, b.causality), (Causality::Output, Causality::Input));
            assert_eq!((&a.unit, a.base_type), (&b.unit, b.base_type), "{n}");
        }
        assert!(matches!(p.by_name("mission").unwrap().start, Some(Start::Integer(0))));
    }

    /// RlvControl wires name to name too: each of its inputs is a plant or guidance output of the
    /// same name, unit and type; each actuator output a plant input of the same name, unit and
    /// range (so the controller's limits are the plant's).
    #[test]
    fn control_wires_name_to_name_with_the_plant_and_the_guidance() {
        let p = description_of::<fmu_plant::RlvPlant>().unwrap();
        let g = description_of::<fmu_guidance::RlvGuidance>().unwrap();
        let c = description_of::<fmu_control::RlvControl>().unwrap();
        for v in c.variables.iter().filter(|v| v.causality == Causality::Input) {
            let w = p.by_name(&v.name).filter(|w| w.causality == Causality::Output).or_else(|| g.by_name(&v.name).filter(|w| w.causality == Causality::Output));
            let w = w.unwrap_or_else(|| panic!("control input {} is no plant or guidance output", v.name));
            assert_eq!((&w.unit, w.base_type), (&v.unit, v.base_type), "{}", v.name);
        }
        let actuators = ["tvc_y", "tvc_z", "fin_1", "fin_2", "fin_3", "fin_4", "rcs_y", "rcs_z"];
        for n in actuators {
            let (a, b) = (c.by_name(n).unwrap(), p.by_name(n).unwrap());
            assert_eq!((a.causality, b.causality), (Causality::Output, Causality::Input), "{n}");
            assert_eq!((&a.unit, a.base_type), (&b.unit, b.base_type), "{n}");
            assert!((a.min.unwrap() - b.min.unwrap()).abs() < 1e-12 && (a.max.unwrap() - b.max.unwrap()).abs() < 1e-12, "{n}: range");
        }
        // no control output collides with a guidance output (the master connects by name)
        for v in c.variables.iter().filter(|v| v.causality == Causality::Output) {
            assert!(g.by_name(&v.name).is_none_or(|w| w.causality != Causality::Output), "{} is an output of both", v.name);
        }
    }

    /// The controller's onboard vehicle data are the plant's nominal data (spec/plant.md §4).
    #[test]
    fn control_onboard_data_are_the_plants_nominal_data() {
        use fmu_control::onboard as c;
        use fmu_plant::vehicle as p;
        let pairs = [
            (c::X_PIVOT, p::X_PIVOT), (c::TVC_MAX, p::TVC_MAX), (c::TVC_RATE_MAX, p::TVC_RATE_MAX), (c::TVC_OMEGA_N, p::TVC_OMEGA_N),
            (c::TVC_ZETA, p::TVC_ZETA), (c::FIN_C, p::FIN_C_MAX), (c::FIN_AREA, p::FIN_AREA), (c::X_FIN, p::X_FIN), (c::FIN_MAX, p::FIN_MAX),
            (c::FIN_RATE_MAX, p::FIN_RATE_MAX), (c::RCS_THRUST, p::RCS_THRUST), (c::X_RCS, p::X_RCS), (c::S_REF, p::S_REF),
        ];
        for (i, (a, b)) in pairs.iter().enumerate() {
            assert_eq!(a, b, "pair {i}");
        }
    }

    /// The guidance's onboard vehicle data (its own knowledge, the FMU crates may not depend on
    /// each other) are the plant's nominal ones.
    #[test]
    fn guidance_onboard_data_are_the_plants_nominal_data() {
        use fmu_guidance::scenario as g;
        use fmu_plant::vehicle as p;
        assert_eq!(g::UPPER_STAGES_MASS_KG, p::PAYLOAD.mass);
    }

    #[test]
    fn extra_binary_spec() {
        let x = ExtraBinary::parse("RlvPlant=win64:out/RlvPlant.dll").unwrap();
        assert_eq!((x.platform.as_str(), x.model_identifier.as_str()), ("win64", "RlvPlant"));
        assert!(ExtraBinary::parse("RlvPlant=win64:out/RlvPlant.so").is_err());
        assert!(ExtraBinary::parse("RlvPlant=amiga:x.so").is_err());
        assert!(ExtraBinary::parse("nonsense").is_err());
    }
}
