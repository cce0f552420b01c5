"""Shared fixtures: the packaged FMUs (built by `cargo run --release -p build_fmu`, which the
README's test command runs first) unzipped once per session, and their binaries loaded."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
from fmi2_capi import Library, unpack  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "target" / "fmu"
FMUS = {
    "RlvPlant": FMU_DIR / "RlvPlant.fmu",
    "RlvGuidance": FMU_DIR / "RlvGuidance.fmu",
    "RlvControl": FMU_DIR / "RlvControl.fmu",
    "Oscillator": FMU_DIR / "test" / "Oscillator.fmu",
}


def twenty_run_campaign(spec: dict, tmp_path: Path, runs: int = 20) -> list[dict]:
    """examples/campaign.py on a spec (a dict, written to tmp_path), `runs` runs on 2 workers:
    it must exit 0 and fly every run once; returns the runs.csv rows."""
    import csv
    import json
    path = tmp_path / f"{spec['name']}.json"
    path.write_text(json.dumps(spec))
    out = tmp_path / "campaign"
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "campaign.py"), str(path), "--out", str(out), "--runs", str(runs),
                        "--workers", "2", "--fmu-dir", str(FMU_DIR)], capture_output=True, text=True, timeout=1800, cwd=ROOT)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    with open(out / "runs.csv", newline="") as f:
        got = list(csv.DictReader(f))
    assert sorted(int(row["run"]) for row in got) == list(range(runs))
    return got


def fly(scenario: Path, out: Path, *extra: str) -> dict:
    """examples/run_mission.py on a scenario file: it must exit 0 (landed within the DESIGN.md §8
    criteria) and write its outputs; returns the report."""
    import json
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "run_mission.py"), str(scenario), "--out", str(out), *extra],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-1500:] + r.stderr[-1500:]
    assert (out / "history.csv").exists() and (out / "trajectory.png").exists()
    assert "logSolver" in (out / "fmu.log").read_text()
    return json.loads((out / "report.json").read_text())


def scenario_with(name: str, parameters: dict, tmp_path: Path) -> Path:
    """examples/scenarios/<name>.json with some parameters changed, written under tmp_path."""
    import json
    sc = json.loads((ROOT / "examples" / "scenarios" / f"{name}.json").read_text())
    sc["parameters"].update(parameters)
    stem = f"{name}_{'_'.join(f'{k}={v}' for k, v in parameters.items())}"
    if len(stem) > 200:  # a file name has at most 255 bytes: shorten with a digest of the rest
        import hashlib
        stem = f"{stem[:150]}_{hashlib.sha1(stem.encode()).hexdigest()[:12]}"
    path = tmp_path / f"{stem}.json"
    path.write_text(json.dumps(sc))
    return path


def recovery_burns(history: Path) -> tuple[list[tuple[float, float]], list[float]]:
    """The recovery phase's burns from a history, as the plant's engine delivered them (its
    `thrust` output, the truth, not the guidance's command): (ignition, cut-off) times of each run
    of non-zero delivered thrust (a burn still lit at the end of the history ends there), and the
    delivered thrusts while lit."""
    import csv
    with open(history, newline="") as f:
        rows = [r for r in csv.DictReader(f) if int(float(r["guidance.phase"])) == 6]
    t = [float(r["time"]) for r in rows]
    thrust = [float(r["plant.thrust"]) for r in rows]
    burns, start = [], None
    for i, x in enumerate(thrust):
        if x > 0 and start is None:
            start = t[i]
        elif x == 0 and start is not None:
            burns.append((start, t[i]))
            start = None
    if start is not None:
        burns.append((start, t[-1]))
    return burns, [x for x in thrust if x > 0]


# The terminal descent (fmu_guidance descendo::terminal::terminal_acceleration) takes over from the
# plan 20 m up or 2 s before t_f and sinks on v_td + h/τ (τ = 1 s): from 20 m that is
# τ ln(20.5 / 0.5) ≈ 3.7 s to the last half metre, then ≈ 1 s at v_td, against the plan's 2 s.
TERMINAL_DESCENT_AFTER_T_F_S = 5.0


def assert_touches_down_after_t_f(td: dict, t_f: float):
    """Touchdown at t_f or within the terminal descent's extra time after it (never before)."""
    assert t_f - 0.5 <= td["time_s"] <= t_f + TERMINAL_DESCENT_AFTER_T_F_S, (td["time_s"], t_f)


def assert_within_the_touchdown_criteria(td: dict | None):
    """DESIGN.md §8, written here independently of run_mission.py's own check: miss ≤ 1 m,
    |v_z| ≤ 1 m/s, |v_h| ≤ 0.5 m/s, tilt ≤ 2°, propellant left > 0 and no flame-out before
    touchdown (the plant clamps the propellant at 0, so "≥ 0" alone could not fail)."""
    assert td is not None, "no touchdown"
    assert td["miss_m"] <= 1.0, td
    assert abs(td["vz_m_s"]) <= 1.0, td
    assert td["vh_m_s"] <= 0.5, td
    assert td["tilt_deg"] <= 2.0, td
    assert td["propellant_left_kg"] > 0.0, td
    assert td["flame_out_s"] is None, td


def assert_same_touchdown(a: dict, b: dict | None):
    """DESIGN.md §7: results must not change materially with the communication step. Stated
    tolerance: touchdown time within 0.1 s, miss within 0.2 m, speeds within 0.1 m/s, propellant
    within 5 kg."""
    assert b is not None, "no touchdown"
    assert b["time_s"] == pytest.approx(a["time_s"], abs=0.1)
    assert b["miss_m"] == pytest.approx(a["miss_m"], abs=0.2)
    assert b["vz_m_s"] == pytest.approx(a["vz_m_s"], abs=0.1)
    assert b["vh_m_s"] == pytest.approx(a["vh_m_s"], abs=0.1)
    assert b["propellant_left_kg"] == pytest.approx(a["propellant_left_kg"], abs=5.0)


def pytest_sessionstart(session):
    missing = [str(p) for p in FMUS.values() if not p.exists()]
    if missing:
        # Running pytest directly: build them (the README's `make test` has done this already).
        subprocess.run(["cargo", "run", "--release", "-q", "-p", "build_fmu"], cwd=ROOT, check=True)


@pytest.fixture(scope="session")
def fmu_paths():
    return FMUS


@pytest.fixture(scope="session")
def unpacked(tmp_path_factory):
    return {k: unpack(p, tmp_path_factory.mktemp(k)) for k, p in FMUS.items()}


@pytest.fixture(scope="session")
def osc(unpacked):
    return unpacked["Oscillator"]


@pytest.fixture(scope="session")
def osc_lib(osc):
    return Library(osc.binary)


@pytest.fixture(scope="session")
def libs(unpacked):
    return {k: Library(u.binary) for k, u in unpacked.items()}
