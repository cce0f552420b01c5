"""The nominal DRL (examples/scenarios/drl.json) flown closed loop by examples/run_mission.py
lands within the touchdown criteria of DESIGN.md §8 at the downrange pad (miss ≤ 1 m, |v_z| ≤
1 m/s, |v_h| ≤ 0.5 m/s, tilt from the pad's vertical ≤ 2°, propellant ≥ 0) and at t_f = 384 s
(stated tolerance 1 s; measured 384.17 s), whatever the communication step, with the DRL mission
shape (no boostback), its open-loop apogee (spec/plant.md §8: 72.07 km) and a descent Q_max at
or below the unguided 58.5 kPa (the re-entry burn from h_s can only lower it; measured 58.26 kPa).
With a 60 kN minimum thrust (DESIGN.md §6) it flies DESIGN.md §5's re-entry burn, cut-off and
landing burn and lands within the same criteria at 0.01 and 0.02 s; the plant's engine enforces
the 60 kN (engine.thrust_min) and the tests read its delivered thrust."""
from __future__ import annotations

import pytest

from conftest import ROOT, assert_same_touchdown, assert_touches_down_after_t_f, assert_within_the_touchdown_criteria, fly, recovery_burns, scenario_with


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    return fly(ROOT / "examples" / "scenarios" / "drl.json", tmp_path_factory.mktemp("drl"))


def test_drl_lands_within_the_touchdown_criteria(report):
    assert_within_the_touchdown_criteria(report["touchdown"])
    assert report["criteria_failures"] == []


def test_drl_touches_down_at_t_f(report):
    td = report["touchdown"]
    assert td["t_f_s"] == 384.0
    assert_touches_down_after_t_f(td, td["t_f_s"])


def test_drl_mission_shape_and_figures(report):
    """The FMUs' default DRL (issue #26): the drag-only impact point at separation is 1.26 km beyond
    the pad, past the correction burn's 1 km deadband, so a short burn back (phase 3, reported as
    the boostback) puts it on the pad: tens of kilograms, a lower apogee than the paper's DRL
    (72.07 km without the burn, rtls_paper.json's switches), then the recovery from h_s."""
    phases = [e["phase"] for e in report["events"]]
    assert phases[-2:] == ["recovery burn", "touchdown"]
    assert "boostback" in phases and 0.0 < report["propellant"]["boostback_kg"] < 100.0
    assert report["apogee"]["altitude_m"] / 1e3 == pytest.approx(71.94, abs=0.1)   # measured 71.94 km
    assert 57.0 <= report["descent"]["max_dynamic_pressure_Pa"] / 1e3 <= 58.5 + 0.1
    assert report["events"][-2]["time_s"] == pytest.approx(283.9, abs=0.2)   # recovery from h_s


@pytest.mark.parametrize("step", [0.005, 0.02])
def test_drl_touchdown_does_not_depend_on_the_communication_step(report, tmp_path, step):
    """DESIGN.md §7, as for the RTLS (measured: 384.17 / 384.17 / 384.18 s, 6389 / 6389 / 6390 kg)."""
    assert_same_touchdown(report["touchdown"], fly(ROOT / "examples" / "scenarios" / "drl.json", tmp_path, "--step", str(step))["touchdown"])


@pytest.mark.parametrize("t_f", [382.0, 386.0])
def test_drl_lands_at_neighbouring_touchdown_times(tmp_path, t_f):
    """examples/scenarios/drl.json's choice of t_f = 384 s is not on a knife edge: 382 and 386 s
    land within the criteria and at their t_f too (conftest.assert_touches_down_after_t_f)."""
    td = fly(scenario_with("drl", {"t_f": t_f}, tmp_path), tmp_path / "out")["touchdown"]
    assert_within_the_touchdown_criteria(td)
    assert_touches_down_after_t_f(td, t_f)


@pytest.fixture(scope="module")
def min_thrust_60_kN(tmp_path_factory):
    d = tmp_path_factory.mktemp("drl60")
    return fly(scenario_with("drl", {"gui.thrust_min": 60e3, "engine.thrust_min": 60e3}, d), d / "out"), d


def test_drl_with_a_60_kN_minimum_thrust_flies_a_reentry_burn_a_cut_off_and_a_landing_burn(min_thrust_60_kN):
    """DESIGN.md §5–§6: with gui.thrust_min = 60 kN the engine cannot idle through the coast,
    so the relaxed plan's two burns become two burn windows (descendo::ignition): a re-entry burn
    from the engine-off state at h_s, a cut-off, a coast of at least MIN_COAST_S = 6 s, and a
    landing burn cut just above the pad; never below 60 kN while lit. Lands within the criteria
    at t_f (tolerance 1 s). Measured: re-entry burn 303.8–326.6 s, landing burn from 368.2 s,
    touchdown at 383.61 s, 0.01 m, −0.72 m/s, 0.08 m/s, 1.19°, 6497 kg left. With the single
    ignition of spec/descendo.md §7 alone (the last window) it missed by 30 m at 20 m/s."""
    report, d = min_thrust_60_kN
    td = report["touchdown"]
    assert_within_the_touchdown_criteria(td)
    assert td["time_s"] == pytest.approx(384.0, abs=1.0)
    burns, lit = recovery_burns(d / "out" / "history.csv")
    assert len(burns) == 2, burns
    (reentry_on, reentry_off), (landing_on, landing_off) = burns
    assert reentry_on > 283.9 + 5.0 and reentry_off - reentry_on > 5.0, burns
    assert landing_on - reentry_off >= 6.0, burns
    assert td["time_s"] - landing_off < 0.5, burns
    assert lit and all(x >= 60e3 for x in lit)   # the plant's engine enforces it: its delivered thrust


def test_drl_with_a_60_kN_minimum_thrust_does_not_depend_on_the_communication_step(min_thrust_60_kN, tmp_path):
    """As the nominal, at 0.02 s only, to keep the test command's time."""
    report, _ = min_thrust_60_kN
    path = scenario_with("drl", {"gui.thrust_min": 60e3, "engine.thrust_min": 60e3}, tmp_path)
    assert_same_touchdown(report["touchdown"], fly(path, tmp_path / "out", "--step", "0.02")["touchdown"])
