"""The nominal RTLS flown closed loop by examples/run_mission.py (the README's main job) lands
within the touchdown criteria of DESIGN.md §8: miss ≤ 1 m, |v_z| ≤ 1 m/s, |v_h| ≤ 0.5 m/s,
tilt ≤ 2°, propellant ≥ 0; and touches down at t_f (§8), stated tolerance 1 s (measured 0.28 s
after it at every communication step: the last plan is tracked to the pad, then the terminal
descent sets it down from a few decimetres)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from conftest import ROOT, assert_same_touchdown, assert_touches_down_after_t_f, assert_within_the_touchdown_criteria, fly, recovery_burns, scenario_with


@pytest.fixture(scope="module")
def nominal_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("rtls")
    fly(ROOT / "examples" / "scenarios" / "rtls.json", out)
    return out


@pytest.fixture(scope="module")
def report(nominal_dir):
    return json.loads((nominal_dir / "report.json").read_text())


def test_rtls_lands_within_the_touchdown_criteria(report):
    assert_within_the_touchdown_criteria(report["touchdown"])


def test_rtls_touches_down_at_t_f(report):
    td = report["touchdown"]
    assert td["t_f_s"] == 390.0 and td["t_f_planned_s"] == 390.0
    assert_touches_down_after_t_f(td, td["t_f_s"])


def test_report_has_the_design_sections(report):
    """DESIGN.md §7: events, separation, apogee, Q and heat flux in ascent and descent, the
    propellant split and margin, solve statistics; and the split adds up."""
    assert [e["phase"] for e in report["events"]] == ["ascent", "coast to separation", "flip", "boostback", "second flip",
                                                      "ballistic coast", "recovery burn", "touchdown"]
    assert report["separation"]["altitude_m"] / 1e3 == pytest.approx(49.81, abs=0.05)
    assert report["separation"]["mach"] == pytest.approx(5.07, abs=0.02)
    p = report["propellant"]
    assert p["launch_pct"] == pytest.approx(90.36, abs=0.02)          # MECO burn, spec/plant.md §8
    total = p["launch_kg"] + p["boostback_kg"] + p["recovery_kg"] + p["margin_kg"]
    assert total == pytest.approx(p["initial_kg"], abs=2.0)          # coasts burn nothing
    assert report["ascent"]["max_dynamic_pressure_Pa"] == report["max_dynamic_pressure_Pa"]
    assert report["descent"]["max_dynamic_pressure_Pa"] < report["ascent"]["max_dynamic_pressure_Pa"]
    g = report["guidance"]
    assert g["steps"] > 100 and g["solves"] >= g["steps"] and 0 < g["median_step_solve_time_s"] <= g["max_step_solve_time_s"]
    assert report["criteria_failures"] == []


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


def fly_to(stop: float, parameters: dict, out: Path) -> Path:
    """The RTLS scenario with some parameters changed, flown to `stop` [s] whether or not it lands
    (exit 0 or 4); returns its history."""
    import subprocess
    sc = json.loads((ROOT / "examples" / "scenarios" / "rtls.json").read_text())
    sc["parameters"].update(parameters)
    sc["stop_time"] = stop
    out.mkdir(parents=True, exist_ok=True)
    (out / "scenario.json").write_text(json.dumps(sc))
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "run_mission.py"), str(out / "scenario.json"), "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode in (0, 4), r.stderr[-2000:]
    return out / "history.csv"


def test_turbulent_windy_flight_is_bit_identical_with_its_seed_and_differs_with_another(tmp_path):
    """DESIGN.md §9 with the seed in use: moderate Dryden turbulence on the Kourou mean wind, flown
    to 300 s (ascent, boostback, coast and 24 s of DESCENDO): the same seed gives the same history
    digit for digit, another seed another history."""
    windy = {"wind.model": 2, "wind.turbulence": 2}
    a = columns_without_timing(fly_to(300.0, {**windy, "wind.seed": 11}, tmp_path / "a"))
    b = columns_without_timing(fly_to(300.0, {**windy, "wind.seed": 11}, tmp_path / "b"))
    c = columns_without_timing(fly_to(300.0, {**windy, "wind.seed": 12}, tmp_path / "c"))
    assert len(a) == len(b) and a == b
    i = a[0].index("plant.alpha")
    assert [r[i] for r in a] != [r[i] for r in c], "the seed must change the gusts the stage flies through"


def test_rtls_lands_with_egm96_gravity(report, tmp_path):
    """gravity.model = 1 (EGM96 to degree and order 12 instead of zonal J2–J4) lands within
    DESIGN.md §8 too; the closed loop absorbs the tesseral terms (recovery starts 0.02 s later), so
    the touchdown differs from the J2–J4 run by at most 0.05 s, 0.1 m, 0.05 m/s and 5 kg
    (measured: same time, 1.3 mm, 0.003 m/s, 0.38 kg)."""
    td = fly(scenario_with("rtls", {"gravity.model": 1}, tmp_path), tmp_path / "out")["touchdown"]
    assert_within_the_touchdown_criteria(td)
    ref = report["touchdown"]
    assert td["time_s"] == pytest.approx(ref["time_s"], abs=0.05)
    assert td["miss_m"] == pytest.approx(ref["miss_m"], abs=0.1)
    assert td["vz_m_s"] == pytest.approx(ref["vz_m_s"], abs=0.05) and td["vh_m_s"] == pytest.approx(ref["vh_m_s"], abs=0.05)
    assert td["propellant_left_kg"] == pytest.approx(ref["propellant_left_kg"], abs=5.0)
    assert td != ref, "the gravity model must make a difference"


def test_rtls_lands_in_moderate_dryden_turbulence(tmp_path):
    """Moderate Dryden turbulence (MIL-F-8785C, frozen altitude field, wind.seed = 3)."""
    path = scenario_with("rtls", {"wind.turbulence": 2, "wind.seed": 3}, tmp_path)
    assert_within_the_touchdown_criteria(fly(path, tmp_path / "out")["touchdown"])


@pytest.mark.parametrize("nodes", [25, 50])
def test_the_60_kN_rtls_lands_on_the_defaults_at_any_node_count(tmp_path, nodes):
    """The ignition logic at the smallest and the default gui.nodes (issue #26): with the FMUs'
    defaults and a 60 kN minimum thrust the RTLS lands within DESIGN.md §8 and the plant's engine
    never delivers less than 60 kN while lit. At N = 25 the relaxed plan burnt at its last node
    only, a landing window the lossless problem refused every step (descendo::ignition::
    burn_schedule now gives the landing burn the last interval); measured before: −1.15 m/s and
    0.84 m/s horizontal after 513 SOCPs; after: 0.01 m, −0.61 m/s, 0.06 m/s (N = 50: 0.04 m,
    −0.75 m/s, 0.15 m/s)."""
    out = tmp_path / "out"
    td = fly(scenario_with("rtls", {"gui.thrust_min": 60e3, "engine.thrust_min": 60e3, "gui.nodes": nodes}, tmp_path), out)["touchdown"]
    assert_within_the_touchdown_criteria(td)
    _, lit = recovery_burns(out / "history.csv")
    assert lit and all(x >= 60e3 for x in lit)


def test_rtls_lands_with_a_60_kN_minimum_thrust_after_coast_arcs(tmp_path):
    """DESIGN.md §6: a realistic minimum thrust (≥ 60 kN) with true coast arcs and ignition logic
    (spec/descendo.md §7) must work too. With gui.thrust_min = 60 kN the engine is off at h_s,
    lights at most twice (descendo::ignition::MAX_RECOVERY_BURNS; the relaxed plan asks for a
    short re-entry burn), never burns below 60 kN, is cut just above the pad (at that thrust the
    stage cannot hover), and the stage lands within the criteria at t_f (tolerance 1 s), after a
    real coast arc (≥ 10 s unpowered before or between the burns). Measured: a burn at h_s
    276.05–279.99 s (the plan removes part of h_s's 1.2 km cross-range with thrust while the air
    is thin: the onboard lift model of the tilted stage, the secant at the 10° steering tilt, gives
    it less aerodynamic steering than CN_α alone did), a 107 s coast, the landing burn from
    386.97 s, touchdown at 390.09 s, 0.05 m, −0.85 m/s, 0.24 m/s, 0.99°. (With CN_α alone: a
    re-entry burn 297.0–306.6 s, landing burn from 386.7 s, 0.02 m, 0.08 m/s.) Flown with the
    paper's guidance switches (examples/scenarios/rtls_paper.json), on which these figures were
    measured: the defaults of issue #26 raise t_f to the earliest touchdown (393 s), see the
    test below."""
    out = tmp_path / "out"
    nominal = json.loads((ROOT / "examples" / "scenarios" / "rtls.json").read_text())["parameters"]
    paper = {k: v for k, v in json.loads((ROOT / "examples" / "scenarios" / "rtls_paper.json").read_text())["parameters"].items() if k not in nominal}
    td = fly(scenario_with("rtls", {**paper, "gui.thrust_min": 60e3, "engine.thrust_min": 60e3}, tmp_path), out)["touchdown"]
    assert_within_the_touchdown_criteria(td)
    assert td["time_s"] == pytest.approx(390.0, abs=1.0)
    burns, lit = recovery_burns(out / "history.csv")
    assert 1 <= len(burns) <= 2, burns
    coasts = [burns[0][0] - 276.0] + [b[0] - a[1] for a, b in zip(burns, burns[1:])]
    assert max(coasts) > 10.0, burns                               # a real coast arc
    assert lit and all(x >= 60e3 for x in lit)   # the plant's engine enforces it: its delivered thrust
    assert td["time_s"] - burns[-1][1] < 0.5, burns              # cut off just above the pad


@pytest.mark.parametrize("step", [0.005, 0.02])
def test_touchdown_does_not_depend_on_the_communication_step(report, tmp_path, step):
    """DESIGN.md §7: results must not change materially at 0.005 or 0.02 s (tolerances in
    conftest.assert_same_touchdown)."""
    assert_same_touchdown(report["touchdown"], fly(ROOT / "examples" / "scenarios" / "rtls.json", tmp_path, "--step", str(step))["touchdown"])


def test_criteria_failures_are_named():
    """run_mission exits with status 4 and names the criteria a touchdown misses."""
    sys.path.insert(0, str(ROOT / "examples"))
    from run_mission import touchdown_failures
    ok = {"miss_m": 0.4, "vz_m_s": -0.5, "vh_m_s": 0.1, "tilt_deg": 0.3, "propellant_left_kg": 10.0}
    assert touchdown_failures(ok) == []
    assert touchdown_failures(None) == ["no touchdown"]
    bad = touchdown_failures({**ok, "vz_m_s": -7.2, "tilt_deg": 3.0, "propellant_left_kg": -1.0})
    assert len(bad) == 3 and bad[0].startswith("vz_m_s = -7.200") and "tilt_deg" in bad[1] and "propellant" in bad[2]


def test_tilt_is_measured_from_the_recovery_pad_vertical():
    """At the launch pad a vertical stage (θ = 90°) has no tilt; at the DRL pad 340 km downrange a
    stage upright there has θ ≈ 90° − 3.05° in LP angles (the Earth's curvature), and no tilt."""
    from run_mission import pad_axes, tilt_from_rp_vertical_deg
    import math
    rtls = {"lp.lat": 5.2, "lp.lon": -52.8, "lp.azimuth": -0.02, "rp.lat": 5.2, "rp.lon": -52.8, "rp.azimuth": -0.02}
    assert tilt_from_rp_vertical_deg(math.pi / 2, 0.0, rtls) == pytest.approx(0.0, abs=1e-6)
    assert tilt_from_rp_vertical_deg(math.radians(88.0), 0.3, rtls) == pytest.approx(2.0, abs=1e-9)
    drl = {**rtls, "rp.lat": 8.274434, "rp.lon": -52.8011}
    lx, ly, lz = pad_axes(5.2, -52.8, -0.02)
    up = pad_axes(8.274434, -52.8011, -0.02)[2]
    b = [sum(up[i] * a[i] for i in range(3)) for a in (lx, ly, lz)]     # RP vertical in LP axes
    pitch, yaw = math.asin(b[2]), math.atan2(b[1], b[0])
    assert 90.0 - math.degrees(pitch) == pytest.approx(3.05, abs=0.05)
    assert tilt_from_rp_vertical_deg(pitch, yaw, drl) == pytest.approx(0.0, abs=1e-6)
