"""The nominal RTLS flown closed loop by examples/run_mission.py (the README's main job) lands
within the touchdown criteria of DESIGN.md §8: miss ≤ 1 m, |v_z| ≤ 1 m/s, |v_h| ≤ 0.5 m/s,
tilt ≤ 2°, propellant ≥ 0. Not yet asserted: touchdown *at* t_f — the recovery guidance's plans are
rejected in the last ≈ 8 s and its terminal descent lands ≈ 11 s after t_f (issue #4)."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from conftest import ROOT


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("rtls")
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "run_mission.py"), str(ROOT / "examples" / "scenarios" / "rtls.json"),
                        "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    assert (out / "history.csv").exists() and (out / "trajectory.png").exists()
    return json.loads((out / "report.json").read_text())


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
