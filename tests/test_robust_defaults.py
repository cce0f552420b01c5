"""Defaults are the product (issue #26, DESIGN.md §4): the FMUs loaded and connected with only the
mission's own parameters set (the pads, `mission`, `t_f`) fly the robust configuration, in calm air,
in the plant's Kourou wind at every Dryden level, and in closed attitude with `attitude_mode` the
only other parameter; the paper's configuration is the scenario file rtls_paper.json; and nothing
the FMUs do depends on the experiment's stop time."""
from __future__ import annotations

import json

import pytest

from conftest import FMU_DIR, ROOT, assert_within_the_touchdown_criteria

import sys

sys.path.insert(0, str(ROOT / "examples"))
from run_mission import fly, report  # noqa: E402

STEP = 0.01
STOP = 450.0
# the mission's own parameters, and nothing else
MISSION = {
    "rtls": {},
    "drl": {"mission": 1, "rp.lat": 8.274434, "rp.lon": -52.8011, "t_f": 384.0},
}


def scenario(mission: str, name: str, **parameters) -> dict:
    return {"name": f"{mission} {name}", "step_size": STEP, "stop_time": STOP,
            "parameters": {**MISSION[mission], **parameters}}


def flown(sc: dict, tmp_path=None) -> tuple[dict, list[dict]]:
    log = None
    if tmp_path is not None:
        log = open(tmp_path / "fmu.log", "w")
    try:
        f = fly(sc, FMU_DIR, log=log, progress=False)
    finally:
        if log:
            log.close()
    return report(f.rows, f.wall_s, sc, f.pads), f.rows


def no_guidance_parameter_set(sc: dict):
    """Only the mission's parameters and the plant's (wind, attitude mode) are set."""
    guidance_only = [k for k in sc["parameters"] if k.split(".")[0] in ("gui", "boostback", "drl", "flip1", "flip2")]
    assert guidance_only == [], guidance_only


@pytest.mark.parametrize("mission", ["rtls", "drl"])
@pytest.mark.parametrize("turbulence", [None, 0, 1, 2, 3])
def test_default_connected_fmus_land_in_calm_air_and_in_the_kourou_wind(mission, turbulence):
    """The plant and the guidance on their start values, the mission's parameters set, in calm air
    and in the Kourou mean wind (wind.model 2) with each Dryden level: DESIGN.md §8. Before issue
    #26 the Kourou RTLS at level 2 ended 907 m from the pad at 450 s without a touchdown (the
    campaigns landed only by switching on what defaulted off)."""
    wind = {} if turbulence is None else {"wind.model": 2, "wind.turbulence": turbulence}
    sc = scenario(mission, "default-connected", **wind)
    no_guidance_parameter_set(sc)
    r, _ = flown(sc)
    assert_within_the_touchdown_criteria(r["touchdown"])


@pytest.mark.parametrize("mission", ["rtls", "drl"])
def test_three_fmus_in_closed_attitude_land_with_the_attitude_mode_the_only_parameter(mission, tmp_path):
    """The plant in closed attitude (attitude_mode 1, nothing else: no sim.dt, no gui.attitude_tau,
    no flip1.direction) with RlvControl connected: spec/plant.md §11's success criteria. The
    guidance sees the closed loop from the measured attitude (it logs when), the plant caps its
    step at 2 ms there. Before issue #26 the RTLS ended 38.7 km from the pad."""
    sc = {**scenario(mission, "closed attitude", **{"attitude_mode": 1}), "fmus": ["plant", "guidance", "control"]}
    no_guidance_parameter_set(sc)
    r, _ = flown(sc, tmp_path)
    assert r["success_failures"] == [], (r["success_failures"], r["touchdown"])
    log = (tmp_path / "fmu.log").read_text()
    assert "closed attitude loop" in log and "flip nose down" in log


def test_perfect_attitude_is_never_taken_for_a_closed_loop(tmp_path):
    """In perfect attitude the plant reports the attitude it was commanded: the guidance never
    sees a closed loop there (its log says nothing of one), through the whole RTLS."""
    flown(scenario("rtls", "perfect attitude"), tmp_path)
    log = (tmp_path / "fmu.log").read_text()
    assert "DESCENDO takes over" in log and "terminated at t = 39" in log
    assert "closed attitude loop" not in log


def without_timing(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k != "guidance.socp.solve_time"} for r in rows]


def test_no_behaviour_depends_on_the_experiments_stop_time():
    """The same RTLS in the Kourou wind (moderate turbulence, t_f later than the planned touchdown
    can be) flown to touchdown with the experiment's stop time 450 s, 2000 s and undefined (what
    fmi2SetupExperiment declares; the master flies to touchdown either way): identical histories.
    Before issue #26 the stop time capped t_f and ended the hover (Settings::mission_end)."""
    base = scenario("rtls", "stop time", **{"wind.model": 2, "wind.turbulence": 2, "t_f": 432.0})
    histories = []
    for declared in (450.0, 2000.0, None):
        sc = {**base, "experiment_stop_time": declared}
        r, rows = flown(sc)
        assert r["touchdown"] is not None
        histories.append(without_timing(rows))
    assert histories[0] == histories[1] == histories[2]


def test_the_papers_configuration_is_a_scenario_file_that_sets_only_guidance_switches():
    """examples/scenarios/rtls_paper.json is the nominal RTLS with the paper's guidance: the same
    mission and plant values as rtls.json, and every parameter it adds one of the guidance's
    robust-recovery switches at its paper value, or the truth as what the guidance flies on
    (nav.source 0: the paper has no navigation model), the FMUs' defaults otherwise."""
    paper = json.loads((ROOT / "examples" / "scenarios" / "rtls_paper.json").read_text())["parameters"]
    nominal = json.loads((ROOT / "examples" / "scenarios" / "rtls.json").read_text())["parameters"]
    assert {k: paper[k] for k in nominal} == nominal
    assert {k: v for k, v in paper.items() if k not in nominal} == {
        "boostback.closed_loop": False, "boostback.aim_drag_scale": 1.0, "drl.correction_burn": False,
        "gui.drag_estimation": False, "gui.lift_estimation": False, "gui.steering_tilt_max": 10.0,
        "gui.cone_lookahead": 0.0, "nav.source": 0}


def test_gui_mode_goes_through_the_documented_modes_on_the_nominal_rtls():
    """`gui.mode` (descendo::modes, the FMU page's codes): 0 (inactive) exactly while the phase is
    before the recovery burn, then follow plan (1) from DESCENDO's first step, and the terminal
    descent (4) at touchdown; every value one of the documented codes; and the terminal modes
    latched: once the terminal law (4, 5) has the stage, no plan mode (1, 2, 3) follows."""
    _, rows = flown(scenario("rtls", "modes"))
    modes = [r["guidance.gui.mode"] for r in rows]
    phases = [r["guidance.phase"] for r in rows]
    assert set(modes) <= set(range(10))
    assert all((m == 0) == (p < 6) for m, p in zip(modes, phases))
    first = phases.index(6)
    assert modes[first] == 1 and modes[-1] == 4
    law = next(k for k, m in enumerate(modes) if m in (4, 5))
    assert not set(modes[law:]) & {1, 2, 3}, "a plan mode after the terminal law took the stage"
    # the recovery burn flies the plan for all but its last seconds
    assert sum(m == 1 for m in modes) * 0.01 > 100.0
