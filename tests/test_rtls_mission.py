"""The nominal RTLS flown closed loop by examples/run_mission.py (the README's main job) lands
within the touchdown criteria of DESIGN.md §8: miss ≤ 1 m, |v_z| ≤ 1 m/s, |v_h| ≤ 0.5 m/s,
tilt ≤ 2°, propellant ≥ 0. Not yet asserted: touchdown *at* t_f — the recovery guidance's plans are
rejected in the last ≈ 8 s and its terminal descent lands ≈ 11 s after t_f (issue #4)."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT


def fly(scenario: Path, out: Path) -> dict:
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "run_mission.py"), str(scenario), "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    assert (out / "history.csv").exists() and (out / "trajectory.png").exists()
    return json.loads((out / "report.json").read_text())


@pytest.fixture(scope="module")
def nominal_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("rtls")
    fly(ROOT / "examples" / "scenarios" / "rtls.json", out)
    return out


@pytest.fixture(scope="module")
def report(nominal_dir):
    return json.loads((nominal_dir / "report.json").read_text())


def test_rtls_lands_within_the_touchdown_criteria(report):
    td = report["touchdown"]
    assert td is not None, "no touchdown"
    assert td["miss_m"] <= 1.0
    assert abs(td["vz_m_s"]) <= 1.0
    assert td["vh_m_s"] <= 0.5
    assert td["tilt_deg"] <= 2.0
    assert td["propellant_left_kg"] >= 0.0


def test_rtls_ascent_figures(report):
    assert report["max_altitude_m"] / 1e3 == pytest.approx(70.22, abs=0.05)
    assert report["max_dynamic_pressure_Pa"] / 1e3 == pytest.approx(65.4, abs=0.1)


def columns_without_timing(path: Path):
    """Every column of a history as text, except the measured wall-clock solve time."""
    import csv
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    keep = [i for i, name in enumerate(rows[0]) if name != "guidance.socp.solve_time"]
    assert len(keep) == len(rows[0]) - 1
    return [[r[i] for i in keep] for r in rows]


def test_same_scenario_same_seed_is_bit_identical(nominal_dir, tmp_path):
    """DESIGN.md §9: deterministic — a second run of the nominal gives the same history, digit for
    digit in every column (the guidance's measured solve time, a wall-clock figure, left out)."""
    fly(ROOT / "examples" / "scenarios" / "rtls.json", tmp_path)
    a, b = columns_without_timing(tmp_path / "history.csv"), columns_without_timing(nominal_dir / "history.csv")
    assert len(a) == len(b) and a == b


def test_rtls_lands_in_moderate_dryden_turbulence(tmp_path):
    """Moderate Dryden turbulence (MIL-F-8785C, frozen altitude field, wind.seed = 3)."""
    sc = json.loads((ROOT / "examples" / "scenarios" / "rtls.json").read_text())
    sc["parameters"].update({"wind.turbulence": 2, "wind.seed": 3})
    path = tmp_path / "rtls_dryden.json"
    path.write_text(json.dumps(sc))
    td = fly(path, tmp_path / "out")["touchdown"]
    assert td is not None
    assert td["miss_m"] <= 1.0 and abs(td["vz_m_s"]) <= 1.0 and td["vh_m_s"] <= 0.5 and td["tilt_deg"] <= 2.0


@pytest.mark.parametrize("step", [0.005, 0.02])
def test_touchdown_does_not_depend_on_the_communication_step(report, tmp_path, step):
    """DESIGN.md §7: results must not change materially at 0.005 or 0.02 s. Stated tolerance:
    touchdown time within 0.1 s, miss within 0.2 m, speeds within 0.1 m/s, propellant within 5 kg."""
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "run_mission.py"), str(ROOT / "examples" / "scenarios" / "rtls.json"),
                        "--out", str(tmp_path), "--step", str(step)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    a, b = report["touchdown"], json.loads((tmp_path / "report.json").read_text())["touchdown"]
    assert b is not None
    assert b["time_s"] == pytest.approx(a["time_s"], abs=0.1)
    assert b["miss_m"] == pytest.approx(a["miss_m"], abs=0.2)
    assert b["vz_m_s"] == pytest.approx(a["vz_m_s"], abs=0.1)
    assert b["vh_m_s"] == pytest.approx(a["vh_m_s"], abs=0.1)
    assert b["propellant_left_kg"] == pytest.approx(a["propellant_left_kg"], abs=5.0)
