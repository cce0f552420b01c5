"""The nominal DRL (examples/scenarios/drl.json) flown closed loop by examples/run_mission.py
lands within the touchdown criteria of DESIGN.md §8 at the downrange pad (miss ≤ 1 m, |v_z| ≤
1 m/s, |v_h| ≤ 0.5 m/s, tilt from the pad's vertical ≤ 2°, propellant ≥ 0) and at t_f = 384 s
(stated tolerance 1 s; measured 384.17 s), whatever the communication step, with the DRL mission
shape (no boostback), its open-loop apogee (spec/plant.md §8: 72.07 km) and a descent Q_max at
or below the unguided 58.5 kPa (the re-entry burn from h_s can only lower it; measured 58.26 kPa).
Not covered: DRL with a 60 kN minimum thrust lands within the criteria at t_f = 380 s only (at 378,
382 and 384 s it does not; issue #5)."""
from __future__ import annotations

import pytest

from conftest import ROOT, assert_same_touchdown, assert_within_the_touchdown_criteria, fly


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    return fly(ROOT / "examples" / "scenarios" / "drl.json", tmp_path_factory.mktemp("drl"))


def test_drl_lands_within_the_touchdown_criteria(report):
    assert_within_the_touchdown_criteria(report["touchdown"])
    assert report["criteria_failures"] == []


def test_drl_touches_down_at_t_f(report):
    td = report["touchdown"]
    assert td["t_f_s"] == 384.0
    assert td["time_s"] == pytest.approx(td["t_f_s"], abs=1.0)


def test_drl_mission_shape_and_figures(report):
    phases = [e["phase"] for e in report["events"]]
    assert "boostback" not in phases and phases[-2:] == ["recovery burn", "touchdown"]
    assert report["apogee"]["altitude_m"] / 1e3 == pytest.approx(72.07, abs=0.1)
    assert 57.0 <= report["descent"]["max_dynamic_pressure_Pa"] / 1e3 <= 58.5 + 0.1
    assert report["events"][-2]["time_s"] == pytest.approx(283.9, abs=0.2)   # recovery from h_s
    assert report["propellant"]["boostback_kg"] is None


@pytest.mark.parametrize("step", [0.005, 0.02])
def test_drl_touchdown_does_not_depend_on_the_communication_step(report, tmp_path, step):
    """DESIGN.md §7, as for the RTLS (measured: 384.17 / 384.17 / 384.18 s, 6389 / 6389 / 6390 kg)."""
    assert_same_touchdown(report["touchdown"], fly(ROOT / "examples" / "scenarios" / "drl.json", tmp_path, "--step", str(step))["touchdown"])
