//! `cargo run --release -p build_fmu [-- OPTIONS]`: build and package every FMU of the workspace.
//!
//! Options:
//!   --out DIR                        output directory (default: <target>/fmu)
//!   --only ID[,ID…]                  package only these model identifiers
//!   --binary ID=PLATFORM:PATH        add a binary built elsewhere (e.g. RlvPlant=win64:RlvPlant.dll)
//!   --no-build                       do not run cargo build (use the cdylibs already built)

use build_fmu::*;
use std::path::PathBuf;
use std::process::ExitCode;

fn run() -> Result<(), String> {
    let mut out = target_dir().join("fmu");
    let mut only: Option<Vec<String>> = None;
    let mut extra = Vec::new();
    let mut build = true;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a directory")?),
            "--only" => only = Some(args.next().ok_or("--only needs identifiers")?.split(',').map(String::from).collect()),
            "--binary" => extra.push(ExtraBinary::parse(&args.next().ok_or("--binary needs ID=PLATFORM:PATH")?)?),
            "--no-build" => build = false,
            "-h" | "--help" => {
                println!("usage: build_fmu [--out DIR] [--only ID,…] [--binary ID=PLATFORM:PATH]… [--no-build]");
                return Ok(());
            }
            other => return Err(format!("unknown argument '{other}' (try --help)")),
        }
    }
    let mut fmus = Vec::new();
    for f in registry() {
        let d = (f.describe)()?;
        if only.as_ref().is_none_or(|o| o.iter().any(|i| i == d.info.model_identifier)) {
            fmus.push((f, d));
        }
    }
    if fmus.is_empty() {
        return Err("no FMU matches --only".into());
    }
    if build {
        build_cdylibs(&fmus.iter().map(|(f, _)| f.cdylib_package).collect::<Vec<_>>())?;
    }
    let root = workspace_root();
    for (f, d) in &fmus {
        let so = target_dir().join("release").join(format!("lib{}.so", f.lib_name));
        let res = f.resources.map(|r| root.join(r));
        let dir = if f.out_subdir.is_empty() { out.clone() } else { out.join(f.out_subdir) };
        let path = package(d, &so, res.as_deref(), &extra, &dir)?;
        println!("wrote {} (GUID {}, {} variables)", path.display(), d.guid, d.variables.len());
    }
    if only.is_none() {
        write_systems(&out)?;
    }
    Ok(())
}

/// The systems of DESIGN.md §3: RTLS and DRL with plant and guidance, and in closed attitude
/// with RlvControl too; the values of examples/scenarios/<file>.json.
fn write_systems(out: &std::path::Path) -> Result<(), String> {
    let plant = description_of::<fmu_plant::RlvPlant>()?;
    let guidance = description_of::<fmu_guidance::RlvGuidance>()?;
    let control = description_of::<fmu_control::RlvControl>()?;
    let two = [("plant", &plant), ("guidance", &guidance)];
    let three = [("plant", &plant), ("guidance", &guidance), ("control", &control)];
    for (file, components) in [("rtls", &two[..]), ("drl", &two[..]), ("rtls_6dof", &three[..]), ("drl_6dof", &three[..])] {
        let sc = ssp::Scenario::read(&workspace_root().join("examples/scenarios").join(format!("{file}.json")))?;
        let p = ssp::write_ssp(out, file, components, &sc, out)?;
        println!("wrote {}", p.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("build_fmu: {e}");
            ExitCode::FAILURE
        }
    }
}
