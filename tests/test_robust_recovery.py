"""Robust recovery (issue #12), through the FMUs as a user flies them: the closed-loop boostback
(fmu_guidance/src/phases/boostback.rs) from lift-off, nominal and in the full Kourou mean wind,
the landing when no plan reaches the pad (descendo::terminal, the terminal descent law), the DRL
correction burn, a mismatched onboard lateral-force model, and 20 runs of the shipped
rtls_recovery campaign."""
from __future__ import annotations

import copy
import json
import re
import sys

import pytest

from conftest import FMU_DIR, ROOT, assert_within_the_touchdown_criteria, twenty_run_campaign

sys.path.insert(0, str(ROOT / "examples"))
from campaign_spec import start_from_row  # noqa: E402
from run_mission import REPORT_COLUMNS, fly, report  # noqa: E402

BASE = json.loads((ROOT / "examples" / "scenarios" / "rtls.json").read_text())


def flown(scenario: dict, tmp_path) -> tuple[dict, str]:
    log = tmp_path / "fmu.log"
    with open(log, "w") as f:
        flight = fly(scenario, FMU_DIR, log=f, progress=False)
    return report(flight.rows, flight.wall_s, scenario, flight.pads), log.read_text()


def with_parameters(**parameters) -> dict:
    sc = copy.deepcopy(BASE)
    sc["parameters"].update(parameters)
    return sc


@pytest.fixture(scope="module")
def closed_loop_boostback(tmp_path_factory):
    return flown(with_parameters(**{"boostback.closed_loop": True}), tmp_path_factory.mktemp("bb"))


def test_closed_loop_boostback_cuts_off_on_the_pad_and_lands(closed_loop_boostback):
    """The cut-off is logged with the drag-only impact point it reached; within the 0.1 m/s cut-off
    threshold times the ≈ 220 s fall (22 m) of the pad, and the stage lands within DESIGN.md §8.
    Measured: cut-off at 157.67 s, impact point (22, 0) m, 222.5 s of fall; touchdown 0.00 m."""
    rep, log = closed_loop_boostback
    cut = re.search(r"boostback cut-off: drag-only impact point \((-?\d+), (-?\d+)\) m from the pad, ([\d.]+) s of fall", log)
    assert cut, "no closed-loop cut-off logged"
    x, y, fall = float(cut.group(1)), float(cut.group(2)), float(cut.group(3))
    assert (x * x + y * y) ** 0.5 <= 0.1 * fall + 5.0, cut.group(0)
    phases = [e["phase"] for e in rep["events"]]
    assert phases[:5] == ["ascent", "coast to separation", "flip", "boostback", "second flip"]
    assert_within_the_touchdown_criteria(rep["touchdown"])


def test_kourou_wind_rtls_from_lift_off_lands_with_the_closed_loop_boostback(tmp_path):
    """In the full Kourou mean wind (wind.model 2) the open-loop ascent and the paper's fixed
    boostback put the stage km cross-range at h_s (with the wind estimate it lands softly 1.9 km
    off); the closed-loop boostback nulls the impact point's cross-range at cut-off, and the
    recovery lands within DESIGN.md §8. Measured: 0.06 m, −0.49 m/s, 0.01 m/s, 0.23°, 401.85 s."""
    rep, _ = flown(with_parameters(**{"wind.model": 2, "boostback.closed_loop": True}), tmp_path)
    assert_within_the_touchdown_criteria(rep["touchdown"])


def test_an_unreachable_pad_ends_in_a_soft_upright_touchdown_away_from_it(tmp_path):
    """From the calm nominal h_s state moved 8 km cross-range no plan reaches the pad: the stage
    coasts, brakes on the terminal envelope and touches down softly and upright far from the pad
    (spec/plant.md §11's v_z, v_h and tilt met), and the report names the miss, and only the miss,
    among the criteria it failed. Measured: 9.21 km off, −0.46 m/s, 0.08 m/s, 0.77°, 2093 kg left."""
    to_hs = fly(BASE, FMU_DIR, columns=[*REPORT_COLUMNS, "plant.roll"], progress=False, until=lambda r: r["guidance.phase"] >= 6)
    start = start_from_row(to_hs.rows[-1])
    state = dict(start["state"])
    state["init.rp.y"] += 8000.0
    sc = with_parameters(**state, **{"init.mode": 1, "init.separated": True, "init.phase": 6})
    sc["start_time"] = start["time_s"]
    rep, _ = flown(sc, tmp_path)
    td = rep["touchdown"]
    assert td is not None, "no touchdown"
    assert td["miss_m"] > 1000.0, td
    # the report's own criteria lists (run_mission: spec/plant.md §11 success, DESIGN.md §8)
    for failures in (rep["success_failures"], rep["criteria_failures"]):
        assert len(failures) == 1 and failures[0].startswith("miss_m"), failures


DRL = json.loads((ROOT / "examples" / "scenarios" / "drl.json").read_text())


@pytest.mark.parametrize("thrust, direction", [(1.01, "back (θ = 180°)"), (0.99, "forward (θ = 0°)")])
def test_drl_correction_burn_puts_a_dispersed_ascent_back_on_the_pad(tmp_path, thrust, direction):
    """A 1 % thrust error in the open-loop ascent moves the DRL's drag-only impact point 10–20 km
    along the track (the paper's DRL, no burn before h_s, then lands kilometres off: drl_full's
    failures before drl.correction_burn). With the correction burn (phases::boostback) the stage
    flips to the burn's side (back when the impact is beyond the pad, forward when short), cuts
    off on the pad within the 0.1 m/s threshold times the fall, turns to retrograde, and lands
    within DESIGN.md §8. Measured: +1 %: planned 21.8 km beyond, cut-off (14, 19) m, 402 kg,
    touchdown 0.01 m; −1 %: 11.1 km short, cut-off (−22, 0) m, 321 kg, touchdown 0.02 m."""
    sc = copy.deepcopy(DRL)
    sc["parameters"].update({"drl.correction_burn": True, "disp.thrust": thrust})
    rep, log = flown(sc, tmp_path)
    planned = re.search(r"correction burn planned: drag-only impact point \((-?\d+), (-?\d+)\) m from the pad, [\d.]+ s of fall; the burn (.+)$", log, re.M)
    assert planned, "no correction burn planned"
    assert abs(float(planned.group(1))) > 5000.0, planned.group(0)
    assert planned.group(3) == direction, planned.group(0)
    cut = re.search(r"correction burn cut-off: drag-only impact point \((-?\d+), (-?\d+)\) m from the pad, ([\d.]+) s of fall", log)
    assert cut, "no correction-burn cut-off logged"
    x, y, fall = float(cut.group(1)), float(cut.group(2)), float(cut.group(3))
    assert (x * x + y * y) ** 0.5 <= 0.1 * fall + 5.0, cut.group(0)
    phases = [e["phase"] for e in rep["events"]]
    assert phases[:6] == ["ascent", "coast to separation", "flip", "boostback", "second flip", "ballistic coast"], phases
    assert_within_the_touchdown_criteria(rep["touchdown"])


def test_kourou_wind_drl_from_lift_off_lands_with_the_correction_burn(tmp_path):
    """In the full Kourou mean wind the paper's DRL (no burn before h_s) lands softly 2.2 km off:
    the ascent's wind drift is beyond DESCENDO's divert from h_s. With the correction burn the
    impact point is back on the pad before the coast and the recovery lands within DESIGN.md §8.
    Measured: 0.04 m, −0.49 m/s, 0.02 m/s, 0.12°, 387.46 s, 6575 kg left."""
    sc = copy.deepcopy(DRL)
    sc["parameters"].update({"wind.model": 2, "drl.correction_burn": True})
    rep, log = flown(sc, tmp_path)
    assert "correction burn cut-off" in log
    assert_within_the_touchdown_criteria(rep["touchdown"])


def test_the_drag_met_in_the_ballistic_coast_is_known_when_descendo_takes_over(tmp_path):
    """The DRL from lift-off with 1.3 times the axial force the onboard model has (drl_full's
    setting: correction burn, impact aimed with 1.3 times the drag, drag estimation): the
    accelerometer senses the drag alone in the ballistic coast's descent, so the drag scale at
    DESCENDO's first step is the plant's 1.3 (within 5 %), not the model's prior 1, and the
    recovery lands within DESIGN.md §8. Before the estimate ran in the coast, the first plans
    braked for the model's drag with the scale at 1.0–1.12 (the braking thrust masks the drag), and
    the stage, once the scale reached 1.3, was out of the pad's reach: drl_full run 18
    (C_A 1.28) landed 1.1 km short. Measured: scale 1.288 at 278.26 s; 0.01 m, 7.3 t left."""
    sc = copy.deepcopy(DRL)
    sc["parameters"].update({"drl.correction_burn": True, "boostback.aim_drag_scale": 1.3, "gui.drag_estimation": True, "disp.ca": 1.3})
    rep, log = flown(sc, tmp_path)
    first = re.search(r"logSolver: t = ([\d.]+) s: .*?\[drag scale ([0-9.]+)\]", log)
    assert first, "no drag scale logged at DESCENDO's steps"
    assert abs(float(first.group(2)) - 1.3) <= 0.05 * 1.3, first.group(0)[:300]
    assert_within_the_touchdown_criteria(rep["touchdown"])


def test_a_mismatched_onboard_model_lands_with_the_lateral_force_estimate(tmp_path):
    """Half the plant's normal force (disp.cn = 0.5) leaves the onboard lateral-force model four
    times too strong at 10–15° of tilt (the axial force's part of it does not halve): the plans
    count on steering the stage does not have, and the nominal RTLS from lift-off lands softly
    1.1 km off (15°; 1.4 km at 10°). With gui.lift_estimation the scale settles at its 0.3 bound
    within seconds of the first steering and the recovery lands within DESIGN.md §8. Measured:
    0.01 m, −0.49 m/s, 0.01 m/s, 0.14°, 419.97 s, 1253 kg left."""
    rep, log = flown(with_parameters(**{"disp.cn": 0.5, "gui.steering_tilt_max": 15.0, "gui.lift_estimation": True}), tmp_path)
    scales = [float(s) for s in re.findall(r"\[lift scale ([0-9.]+)\]", log)]
    assert scales and min(scales) < 0.5, scales[:5]
    assert_within_the_touchdown_criteria(rep["touchdown"])


# A campaign seed no change was tuned on (issue #26: not the shipped seed's runs 0-19): the date
# of the commit that set it.
FRESH_SEED = 20261221


def test_twenty_rtls_recovery_runs_all_succeed(tmp_path):
    """The shipped rtls_recovery campaign on a seed no change was tuned on (FRESH_SEED), 20 runs
    on 2 workers, the guidance on the plant's truth (nav.source 0, error-free sensors: the robust
    guidance of issue #26 alone; tests/test_navigation.py flies the shipped spec as it is, on the
    navigation): every run meets spec/plant.md §11's success criterion (within 10 m,
    v_z ∈ [−2, 0] m/s, |v_h| ≤ 1 m/s, tilt ≤ 5°, |ω| ≤ 5°/s, propellant left)."""
    shipped = json.loads((ROOT / "examples" / "campaigns" / "rtls_recovery.json").read_text())
    assert shipped["seed"] != FRESH_SEED
    truth = {**shipped, "seed": FRESH_SEED, "parameters": {**shipped["parameters"], "nav.source": 0, "sensors.errors": 0},
             "dispersions": {k: v for k, v in shipped["dispersions"].items() if not k.startswith("sensors.")}}
    got = twenty_run_campaign(truth, tmp_path)
    failed = [(row["run"], row["miss_m"], row["success_failures"]) for row in got if row["success"] != "1"]
    assert not failed, failed
