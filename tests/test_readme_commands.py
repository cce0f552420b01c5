"""Each command the README shows runs (issue #26), in a short form: the ones the rest of the suite
does not already run."""
from __future__ import annotations

import math
import subprocess
import sys

from conftest import ROOT


def test_descendo_cvxpy_runs_at_the_smallest_node_count():
    """`examples/descendo_cvxpy.py` (README "Benchmarks") at N = 25, one run: it exited 1 before
    issue #26 (the coast-arc dump's burn schedule [(0, 1), (24, 25)] had no landing burn of two
    nodes)."""
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "descendo_cvxpy.py"), "--nodes", "25", "--runs", "1"],
                       capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "step: SOCP 1 + 3 x SOCP 2" in r.stdout


def cargo_example(package: str, example: str, *args: str, timeout: int = 900) -> subprocess.CompletedProcess:
    return subprocess.run(["cargo", "run", "-q", "--release", "-p", package, "--example", example, "--", *args],
                          capture_output=True, text=True, timeout=timeout, cwd=ROOT)


def test_profile_socp_compares_the_clarabel_settings_on_one_problem():
    """README "Benchmarks": `cargo run --release -p fmu_guidance --example profile_socp`: on each
    problem (the RTLS h_s SOCP 1 and SOCP 2) every settings variant solves, to the same optimum
    within 1e-4 relative (measured: within 3e-8 but for "no equil", 1.7e-5 off on SOCP 2, a
    less well scaled problem stopping at the same tolerances)."""
    r = cargo_example("fmu_guidance", "profile_socp")
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    problems: dict[str, list[float]] = {}
    for line in r.stdout.splitlines():
        if line.startswith("socp"):
            name = line.split(":")[0]
            problems[name] = []
        elif " obj " in line:
            assert "Solved" in line, line
            problems[name].append(float(line.split(" obj ")[1].split()[0]))
    assert sorted(problems) == ["socp1", "socp2"] and all(len(v) >= 3 for v in problems.values()), r.stdout[-2000:]
    for name, objectives in problems.items():
        assert max(objectives) - min(objectives) < 1e-4 * abs(objectives[0]), (name, objectives)


def test_ignition_study_places_the_burns_of_the_60_kN_drl():
    """README "Benchmarks": `cargo run --release -p fmu_guidance --example ignition_study`: the
    burn schedules on the 60 kN DRL state at h_s, the two-burn schedule of `burn_schedule` with no
    virtual control."""
    r = cargo_example("fmu_guidance", "ignition_study")
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    two = [line for line in r.stdout.splitlines() if line.startswith("burn_schedule")]
    assert two and "Σ|ν| 0.000 m/s" in two[0], r.stdout[-2000:]


def test_control_design_prints_the_margins_at_every_scheduling_point():
    """README "Six degrees of freedom": `cargo run --release -p fmu_control --example
    control_design`: the tables of bandwidths and loop margins, a finite phase margin [°] and
    gain margin [dB] at each of the eleven scheduling points per table."""
    r = cargo_example("fmu_control", "control_design")
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    # the tables by their headings: the design tables (… | PM [°] | GM [dB] |) and the dispersed
    # margins' (issue #28: the worst over the dispersed extremes, and whether the floor is met)
    tables, header = {}, None
    for line in r.stdout.splitlines():
        if line.startswith("| point"):
            header = line
            tables.setdefault(header, [])
        elif line.startswith("| ") and header:
            tables[header].append([c.strip() for c in line.strip("|").split("|")])
    design = [rows for h, rows in tables.items() if h.rstrip(" |").endswith("GM [dB]")]
    dispersed = [rows for h, rows in tables.items() if "meets 30° / 6 dB" in h]
    assert design and dispersed, r.stdout[-2000:]
    rows = [row for t in design for row in t]
    assert len(rows) >= 11, r.stdout[-2000:]
    for row in rows:
        pm, gm = float(row[-2]), float(row[-1])
        assert 0.0 < pm < 180.0 and 0.0 < gm < 100.0, row
    for row in (row for t in dispersed for row in t):
        assert math.isfinite(float(row[2])) and row[-1] in ("yes", "no"), row


def test_build_fmu_packages_one_fmu_with_a_binary_built_elsewhere(tmp_path):
    """README "Building": `build_fmu --only RlvPlant` and `--binary RlvPlant=win64:…` (into a
    directory of its own, not to disturb target/fmu; the cdylibs as `make fmus` built them). The
    foreign binary is a placeholder file here: build_fmu packages it without loading it."""
    dll = tmp_path / "RlvPlant.dll"
    dll.write_bytes(b"MZ placeholder for a win64 build")
    out = tmp_path / "fmu"
    r = subprocess.run(["cargo", "run", "-q", "--release", "-p", "build_fmu", "--", "--out", str(out), "--only", "RlvPlant",
                        "--binary", f"RlvPlant=win64:{dll}", "--no-build"], capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert sorted(p.name for p in out.glob("*.fmu")) == ["RlvPlant.fmu"]
    import zipfile
    with zipfile.ZipFile(out / "RlvPlant.fmu") as z:
        names = set(z.namelist())
        assert {"modelDescription.xml", "binaries/linux64/RlvPlant.so", "binaries/win64/RlvPlant.dll"} <= names, sorted(names)
        assert z.read("binaries/win64/RlvPlant.dll") == dll.read_bytes()


def test_campaign_runs_on_an_existing_scheduler(tmp_path):
    """README "Campaigns": `campaign.py … --scheduler ADDRESS`, here the address of a LocalCluster
    started for the test (a user's cluster is the same client call); two runs of the shipped
    rtls_recovery spec, the same rows as the default LocalCluster gives (tests/test_campaign.py's
    determinism: a run is a function of spec, seed and index)."""
    from dask.distributed import LocalCluster
    spec = ROOT / "examples" / "campaigns" / "rtls_recovery.json"
    clock = {"wall_s", "dostep_s", "solve_median_ms", "solve_max_ms", "step_times_ms"}
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        r = subprocess.run([sys.executable, str(ROOT / "examples" / "campaign.py"), str(spec), "--out", str(tmp_path / "remote"),
                            "--runs", "2", "--scheduler", cluster.scheduler_address], capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "campaign.py"), str(spec), "--out", str(tmp_path / "local"),
                        "--runs", "2", "--workers", "1"], capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    import csv
    def rows(d):
        with open(tmp_path / d / "runs.csv", newline="") as f:
            return sorted(({k: v for k, v in row.items() if k not in clock} for row in csv.DictReader(f)), key=lambda x: int(x["run"]))
    remote, local = rows("remote"), rows("local")
    assert len(remote) == 2 and remote == local
