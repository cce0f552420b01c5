"""The full 6-DoF loop (issue #13): RlvPlant in closed attitude (attitude_mode 1), RlvGuidance and
RlvControl connected name to name by the mission master (examples/scenarios/{rtls,drl}_6dof.json),
against the same missions in perfect attitude. Also the three-component SSP systems in libcosim."""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "examples"))
from run_mission import fly, report  # noqa: E402
from conftest import ROOT, twenty_run_campaign  # noqa: E402

SCENARIOS = ROOT / "examples" / "scenarios"
DEG = math.pi / 180.0
# spec/plant.md §4 actuator limits, as RlvPlant declares its inputs
LIMITS = {"tvc_y": 6 * DEG, "tvc_z": 6 * DEG, "fin_1": 20 * DEG, "fin_2": 20 * DEG, "fin_3": 20 * DEG, "fin_4": 20 * DEG, "rcs_y": 1.0, "rcs_z": 1.0}


def scenario(name: str, **changes) -> dict:
    sc = json.loads((SCENARIOS / f"{name}.json").read_text())
    sc["parameters"].update(changes)
    return sc


def flown(sc: dict, fmu_dir: Path, until=None) -> tuple[list, dict]:
    f = fly(sc, fmu_dir, progress=False, until=until)
    return f.rows, report(f.rows, f.wall_s, sc, f.pads)


@pytest.fixture(scope="module")
def fmu_dir(fmu_paths):
    return fmu_paths["RlvPlant"].parent


@pytest.fixture(scope="module")
def rtls(fmu_dir):
    return flown(scenario("rtls_6dof"), fmu_dir)


@pytest.fixture(scope="module")
def drl(fmu_dir):
    return flown(scenario("drl_6dof"), fmu_dir)


def at_separation(sc: dict, fmu_dir: Path) -> dict:
    rows, _ = flown(sc, fmu_dir, until=lambda r: r["time"] >= 112.0)
    return rows[-1]


def errors_in(rows: list, phase: int) -> list[float]:
    return [r["control.att.error"] for r in rows if int(r["guidance.phase"]) == phase]


@pytest.mark.parametrize("mission", ["rtls", "drl"])
def test_closed_attitude_missions_land_within_the_criteria(mission, request):
    """spec/plant.md §11's success criteria, and DESIGN.md §8's precision, which both reach
    (measured: RTLS 0.26 m, −0.49 m/s, 0.06 m/s, 0.14°; DRL 0.26 m, −0.49 m/s, 0.01 m/s, 0.07°)."""
    _, r = request.getfixturevalue(mission)
    assert r["success_failures"] == [], r["success_failures"]
    assert r["criteria_failures"] == [], r["criteria_failures"]


@pytest.mark.parametrize("mission", ["rtls_6dof", "drl_6dof"])
def test_closed_attitude_missions_land_in_the_kourou_wind(fmu_dir, mission):
    """The Kourou design wind (spec/plant.md §6c) from lift-off: spec/plant.md §11's success
    criteria (measured: RTLS 2.61 m, −0.49 m/s, 0.21 m/s, 0.73°; DRL 0.85 m, 0.09 m/s, 0.25°)."""
    _, r = flown(scenario(mission, **{"wind.model": 2}), fmu_dir)
    assert r["success_failures"] == [], r["success_failures"]


@pytest.mark.parametrize("mission", ["rtls", "drl"])
def test_no_actuator_command_leaves_its_range(mission, request):
    rows, _ = request.getfixturevalue(mission)
    for name, lim in LIMITS.items():
        worst = max(abs(r[f"control.{name}"]) for r in rows)
        assert worst <= lim + 1e-12, (name, worst)


@pytest.mark.parametrize("wind", [0, 2])
def test_ascent_tracks_the_pitch_program_within_half_a_degree(fmu_dir, wind):
    """Up to MECO (the ascent phase; the flips excepted by the issue come after separation) in still
    air and in the Kourou design wind (spec/plant.md §6c: a 30 m/s jet near max Q)."""
    rows, _ = flown(scenario("rtls_6dof", **{"wind.model": wind}), fmu_dir, until=lambda r: r["time"] >= 110.0)
    e = errors_in(rows[1:], 0)
    assert len(e) > 10_000 and max(e) <= 0.5 * DEG, max(e) / DEG


def test_closed_attitude_ascent_reproduces_the_perfect_attitude_separation(fmu_dir):
    """Separation altitude within 0.3 km and speed within 0.5 % of the perfect-attitude ascent
    (measured: 49.68 against 49.81 km: the TVC's trim deflection tilts the thrust off the body axis)."""
    closed = at_separation(scenario("rtls_6dof"), fmu_dir)
    perfect = at_separation(scenario("rtls"), fmu_dir)
    assert abs(closed["plant.altitude"] - perfect["plant.altitude"]) <= 300.0
    speed = lambda r: math.sqrt(sum(r[f"plant.lp.v{k}"] ** 2 for k in "xyz"))  # noqa: E731
    assert speed(closed) == pytest.approx(speed(perfect), rel=5e-3)


def settles(errors: list[float], within: float) -> int | None:
    """The index after which every error stays within `within` (None: it never settles)."""
    for i in range(len(errors)):
        if all(e <= within for e in errors[i:]):
            return i
    return None


def test_rtls_flips_reach_their_attitudes_and_settle(rtls):
    """The first flip ends in the boostback attitude: within 2° in the boostback's first 5 s and
    within it for the rest of the burn at full thrust (the closed-loop cut-off throttles down to
    nothing, and with the thrust goes the TVC's authority); the second flip ends retrograde: within
    2° in the ballistic coast's first 10 s and within it to the recovery burn. The closed-attitude
    flip turns at 5°/s (phases::SECOND_FLIP_RATE_CLOSED_ATTITUDE), from which the cold gas, on the
    law's braking curve at half its 0.05 rad/s², stops the body in ≈ 3.5 s and ≈ 9° past the
    flip's end; the loop at the coast's ω ≈ 0.8 rad/s settles in ≈ 6 s more."""
    rows, _ = rtls
    bb = [r["control.att.error"] for r in rows if int(r["guidance.phase"]) == 3 and r["guidance.thrust_cmd"] >= 300e3]
    i = settles(bb, 2 * DEG)
    assert i is not None and i * 0.01 <= 5.0, None if i is None else i * 0.01
    coast = errors_in(rows, 5)
    i = settles(coast, 2 * DEG)
    assert i is not None and i * 0.01 <= 10.0, None if i is None else i * 0.01
    assert max(coast) <= 10 * DEG, max(coast) / DEG


def test_drl_flip_reaches_retrograde_and_settles(drl):
    """The flip to retrograde: within 2° before half the ballistic coast has passed, and within it
    to the recovery burn."""
    rows, _ = drl
    coast = errors_in(rows, 5)
    i = settles(coast, 2 * DEG)
    assert i is not None and i < len(coast) / 2, None if i is None else i * 0.01


# Issue #28's ±3σ case (the campaigns' 1σ: C_N 15 %, fin slope 15 %, inertia 5 %, x_CP 0.3 m): the
# air that turns the stage hardest against the fins (C_N high, x_CP towards the leading base),
# the fins weakest and the body slowest to turn.
THREE_SIGMA_ADVERSE = {"disp.cn": 1.45, "disp.fin": 0.55, "disp.inertia": 1.15, "disp.x_cp": -0.9}


@pytest.mark.parametrize("mission", ["rtls_6dof", "drl_6dof"])
def test_flips_reach_their_targets_in_the_adverse_three_sigma_case(fmu_dir, mission):
    """The flips as the nominal tests ask (the RTLS boostback attitude within 2° in the burn's first
    5 s, the second flip within 2° in the coast's first 10 s and never beyond 10°; the DRL's flip
    within 2° before half the coast), flown to the recovery burn with the aerodynamics and inertia
    at the adverse ±3σ corner."""
    rows, _ = flown(scenario(mission, **THREE_SIGMA_ADVERSE), fmu_dir, until=lambda r: r["time"] >= 300.0)
    coast = errors_in(rows, 5)
    i = settles(coast, 2 * DEG)
    if mission == "rtls_6dof":
        bb = [r["control.att.error"] for r in rows if int(r["guidance.phase"]) == 3 and r["guidance.thrust_cmd"] >= 300e3]
        j = settles(bb, 2 * DEG)
        assert j is not None and j * 0.01 <= 5.0, None if j is None else j * 0.01
        assert i is not None and i * 0.01 <= 10.0, None if i is None else i * 0.01
        assert max(coast) <= 10 * DEG, max(coast) / DEG
    else:
        assert i is not None and i < len(coast) / 2, None if i is None else i * 0.01


def test_report_gives_tracking_saturation_and_cold_gas(rtls):
    _, r = rtls
    ac = r["attitude_control"]
    assert set(ac["error_by_phase"]) >= {"ascent", "flip", "boostback", "second flip", "ballistic coast", "recovery burn"}
    for v in ac["error_by_phase"].values():
        assert 0.0 <= v["rms_deg"] <= v["max_deg"]
    assert set(ac["saturated_s"]) == {"tvc", "fins", "cold gas"}
    # the flips are flown against the air at the fins' and thrusters' limits
    assert ac["saturated_s"]["fins"] > 1.0 and ac["cold_gas_impulse_N_s"] > 0.0


def test_libcosim_runs_the_three_component_system_and_agrees_with_the_master(fmu_dir, rtls):
    """rtls_6dof.ssp in libcosim (Jacobi, fixed step, like the master): the same numbers through
    MECO, separation, the tumble and into the boostback."""
    from test_ssp import cosim_run
    rows, _ = rtls
    out = cosim_run(fmu_dir / "rtls_6dof.ssp", 130.0, [("plant", "altitude"), ("plant", "pitch"), ("control", "tvc_y"), ("guidance", "phase")])
    master = next(r for r in rows if abs(r["time"] - 130.0) < 1e-6)
    assert out[("plant", "altitude")] == pytest.approx(master["plant.altitude"], abs=1e-3)
    assert out[("plant", "pitch")] == pytest.approx(master["plant.pitch"], abs=1e-6)
    assert out[("control", "tvc_y")] == pytest.approx(master["control.tvc_y"], abs=1e-6)
    assert out[("guidance", "phase")] == 3


def test_twenty_closed_attitude_recovery_runs_all_succeed(tmp_path):
    """Issue #28's 20-run campaign: the shipped rtls_6dof_recovery spec as shipped (its own seed,
    20261230; every dispersion of the spec, the sensor errors, the attitude and rate dispersion at
    h_s; RlvControl in the loop), its first 20 runs on 2 workers: every run meets spec/plant.md
    §11's success criterion, judged on the truth, with tilt and rate at touchdown from the real
    attitude. The spec's 100 runs land 97 (docs/status.md #28): a guard against the loop falling
    back, not the 99 % of item 2."""
    shipped = json.loads((ROOT / "examples" / "campaigns" / "rtls_6dof_recovery.json").read_text())
    assert shipped["start"] == "h_s" and shipped["parameters"]["sensors.errors"] == 1
    got = twenty_run_campaign(shipped, tmp_path)
    failed = [(row["run"], row["miss_m"], row["success_failures"]) for row in got if row["success"] != "1"]
    assert not failed, failed
    assert all(row["tilt_deg"] != "" and row["rate_deg_s"] != "" and row["pointing_rms_deg_recovery_burn"] != "" for row in got)
