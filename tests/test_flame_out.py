"""A stage that runs out of propellant while thrust is commanded flames out: the plant logs it, the
mission report gives its time, and the touchdown criteria fail on it (the plant clamps the
propellant at 0, so a "propellant ≥ 0" criterion alone could never fail)."""
from __future__ import annotations

import copy
import json
import sys

import pytest

from conftest import FMU_DIR, ROOT

sys.path.insert(0, str(ROOT / "examples"))
from campaign_spec import start_from_row  # noqa: E402
from run_mission import REPORT_COLUMNS, SUCCESS, criteria_failures, fly, report, touchdown_failures  # noqa: E402

ISP, G0, BOOSTBACK_N = 282.0, 9.80665, 600e3   # RlvPlant's engine.isp, eq. (17), boostback.thrust


def test_a_boostback_with_too_little_propellant_flames_out_and_the_report_says_so(tmp_path):
    base = json.loads((ROOT / "examples" / "scenarios" / "rtls.json").read_text())
    # the nominal state where the boostback starts, then the same boostback with 3000 kg aboard
    to_bb = fly(base, FMU_DIR, columns=[*REPORT_COLUMNS, "plant.roll"], progress=False, until=lambda r: r["guidance.phase"] >= 3)
    start = start_from_row(to_bb.rows[-1])
    sc = copy.deepcopy(base)
    sc["start_time"] = start["time_s"]
    # the paper's fixed 600 kN boostback (the default closed-loop one throttles down near its cut-off)
    sc["parameters"].update({**start["state"], "init.mode": 1, "init.separated": True, "init.phase": 3,
                             "init.propellant_mass": 3000.0, "boostback.closed_loop": False})
    with open(tmp_path / "fmu.log", "w") as log:
        f = fly(sc, FMU_DIR, log=log, progress=False)
    r = report(f.rows, f.wall_s, sc, f.pads)
    # 600 kN at Isp 282 s burns 216.96 kg/s: 3000 kg last 13.83 s
    expected = start["time_s"] + 3000.0 / (BOOSTBACK_N / (ISP * G0))
    assert r["flame_out_s"] == pytest.approx(expected, abs=0.011)
    td = r["touchdown"]
    assert td is not None and td["flame_out_s"] == r["flame_out_s"]
    for failures in (r["criteria_failures"], r["success_failures"]):
        assert any(x.startswith(f"flame-out at t = {r['flame_out_s']:.2f} s") for x in failures), failures
    assert f"flame-out at t = {r['flame_out_s']:.2f} s: the engine ran dry" in (tmp_path / "fmu.log").read_text()


def test_propellant_left_must_be_positive_and_a_flame_out_fails_the_criteria():
    ok = {"miss_m": 0.4, "vz_m_s": -0.5, "vh_m_s": 0.1, "tilt_deg": 0.3, "rate_deg_s": 0.1, "propellant_left_kg": 10.0,
          "flame_out_s": None}
    assert touchdown_failures(ok) == [] and criteria_failures(ok, SUCCESS) == []
    assert touchdown_failures({**ok, "propellant_left_kg": 0.0}) == ["propellant left 0.0 kg, not > 0"]
    assert criteria_failures({**ok, "flame_out_s": 385.5}, SUCCESS) == ["flame-out at t = 385.50 s: the engine ran dry before touchdown"]
