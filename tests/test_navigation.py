"""The guidance flies on its onboard navigation (issue #27, fmu_guidance/src/navigation/,
sensing.rs): connected by name to RlvPlant's sensors, the default `nav.source` −1 takes the
navigation; with error-free sensors it follows the truth, with the sensors' class errors the stage
still lands within spec/plant.md §11 (a GNSS outage of 10 s in the last 2 km included) and lands
where the receiver says the pad is; `nav.source` 0 flies the truth as the paper's scenario does.
The filter itself is tested against a known trajectory in fmu_guidance/tests/navigation.rs."""
from __future__ import annotations

import math
import sys

import pytest

from conftest import FMU_DIR, ROOT, assert_within_the_touchdown_criteria, twenty_run_campaign

sys.path.insert(0, str(ROOT / "examples"))
from run_mission import SUCCESS, criteria_failures, fly, report  # noqa: E402

RTLS = {"name": "rtls", "step_size": 0.01, "stop_time": 450.0, "parameters": {}}


def flown(parameters: dict, tmp_path):
    """The RTLS on the FMUs' defaults (nav.source −1: the navigation, the sensors connected)."""
    sc = {**RTLS, "parameters": dict(parameters)}
    with open(tmp_path / "fmu.log", "w") as log:
        f = fly(sc, FMU_DIR, log=log, progress=False)
    return report(f.rows, f.wall_s, sc, f.pads), f.rows, (tmp_path / "fmu.log").read_text()


def navigation_errors(rows):
    """(position, velocity) error of each communication point: the guidance's nav.* recorded at
    row k + 1 were computed from the plant's outputs of row k."""
    out = []
    for p, g in zip(rows, rows[1:]):
        e = [g[f"guidance.nav.{a}"] - p[f"plant.rp.{a}"] for a in ("x", "y", "z", "vx", "vy", "vz")]
        out.append((p["time"], math.hypot(*e[:3]), math.hypot(*e[3:]), g["guidance.nav.sigma_position"]))
    return out


def test_connected_sensors_are_flown_on_and_error_free_they_are_the_truth(tmp_path):
    r, rows, log = flown({}, tmp_path)
    assert "flying on the onboard navigation" in log
    assert all(row["guidance.nav.active"] == 1 for row in rows[2:])
    errors = navigation_errors(rows[1:])
    worst = max(e[1] for e in errors)
    assert worst < 0.01, f"worst navigation error {worst} m with error-free sensors (perfect attitude)"
    assert abs(rows[-1]["guidance.nav.mass"] - rows[-2]["plant.mass"]) < 50.0, "the mass estimate"
    assert_within_the_touchdown_criteria(r["touchdown"])


def test_nav_source_0_flies_the_truth(tmp_path):
    sc = {**RTLS, "parameters": {"nav.source": 0}}
    with open(tmp_path / "fmu.log", "w") as f:
        rows = fly(sc, FMU_DIR, log=f, progress=False).rows
    log = (tmp_path / "fmu.log").read_text()
    assert "navigation" not in log.lower().replace("nav.source", "")
    for p, g in list(zip(rows, rows[1:]))[1::500]:
        assert g["guidance.nav.active"] == 0 and g["guidance.nav.sigma_position"] == 0.0
        assert (g["guidance.nav.x"], g["guidance.nav.mass"]) == (p["plant.rp.x"], p["plant.mass"])


@pytest.mark.parametrize("seed", [7, 8])
def test_with_the_class_errors_the_stage_lands_where_the_receiver_says(seed, tmp_path):
    """HG1700, the RTK receiver, the terminal radar, base-first air data (sensors.errors 1):
    success; the miss is the navigation's horizontal error at touchdown, inside the filter's own
    3σ, and the guidance's own part of it."""
    r, rows, _ = flown({"sensors.errors": 1, "sensors.seed": seed}, tmp_path)
    assert criteria_failures(r["touchdown"], SUCCESS) == []
    t, pos, vel, sigma = navigation_errors(rows)[-1]
    assert pos < 3.0 * sigma and abs(r["touchdown"]["miss_m"] - pos) < 0.5, (pos, sigma, r["touchdown"]["miss_m"])


# RlvPlant's gnss.* set to the GPS SPS class (fmu_plant/src/sensors/gnss.rs GPS_SPS)
GPS_SPS = {"gnss.sigma_horizontal": 9.0 / 2.45, "gnss.sigma_vertical": 15.0 / 1.96, "gnss.ppm": 0.0, "gnss.sigma_velocity": 0.05}


def test_a_gps_sps_receiver_told_to_the_filter_lands_where_it_says(tmp_path):
    """nav.gnss_class 1: the filter models the plant's GPS SPS receiver (metres): the stage
    succeeds (spec/plant.md §11: within 10 m, not DESIGN.md §8's 1 m, which needs the
    differential fix), the miss is the navigation's horizontal error, inside the filter's 3σ."""
    r, rows, _ = flown({"sensors.errors": 1, "sensors.seed": 7, **GPS_SPS, "nav.gnss_class": 1}, tmp_path)
    assert criteria_failures(r["touchdown"], SUCCESS) == []
    t, pos, vel, sigma = navigation_errors(rows)[-1]
    assert pos < 3.0 * sigma and abs(r["touchdown"]["miss_m"] - pos) < 0.5, (pos, sigma, r["touchdown"]["miss_m"])


def test_a_gnss_outage_of_10_s_in_the_last_2_km_is_flown_through_on_the_imu(tmp_path):
    """The nominal RTLS passes 2 km at ≈ 370.6 s: no fix from 370 to 380 s."""
    r, rows, log = flown({"sensors.errors": 1, "sensors.seed": 7, "gnss.outage_start": 370.0, "gnss.outage_duration": 10.0}, tmp_path)
    assert "no GNSS fix" in log and "used again" in log
    assert criteria_failures(r["touchdown"], SUCCESS) == []
    during = [e for e in navigation_errors(rows) if 370.0 < e[0] < 380.0]
    assert during and max(e[1] for e in during) < 10.0


SENSOR_SEED = 20261231  # a campaign seed no change was tuned on


def test_twenty_recovery_runs_on_the_navigation_with_the_sensor_errors_all_succeed(tmp_path):
    """Issue #27: the shipped rtls_recovery campaign with the sensors' class errors drawn per run
    (sensors.errors 1, sensors.seed drawn: the shipped spec's own) and the guidance on its navigation (the default), 20
    runs of a fresh seed on 2 workers: every run meets spec/plant.md §11's success criterion, and
    the navigation's error at touchdown (judged on the truth) is recorded and under 1 m."""
    import json
    shipped = json.loads((ROOT / "examples" / "campaigns" / "rtls_recovery.json").read_text())
    assert shipped["seed"] != SENSOR_SEED
    assert shipped["parameters"]["sensors.errors"] == 1 and shipped["dispersions"]["sensors.seed"] == {"dist": "seed"}
    assert "nav.source" not in shipped["parameters"]  # the default flies the navigation
    spec = {**shipped, "name": "rtls_recovery_sensors", "seed": SENSOR_SEED}
    got = twenty_run_campaign(spec, tmp_path)
    failed = [(row["run"], row["miss_m"], row["success_failures"]) for row in got if row["success"] != "1"]
    assert not failed, failed
    assert all(row["nav_error_td_m"] != "" and float(row["nav_error_td_m"]) < 1.0 for row in got), [row["nav_error_td_m"] for row in got]


def test_the_controller_flies_on_the_navigated_attitude_where_the_guidance_does(libs, unpacked):
    """RlvControl (issue #27): with ctl.nav_source −1 (the default) its pointing error is the one of
    the guidance's nav.pitch at every step the guidance reports nav.active = 1, the truth's pitch
    otherwise; 0 always the truth, 1 always the sensed. The stage is vertical (pitch π/2, the
    reference's), the navigated pitch 0.1 rad off."""
    import ctypes as C
    from fmi2_capi import OK, Instance, vrs

    def pointing_error(nav_source: int, nav_active: int) -> float:
        inst = Instance(libs["RlvControl"], unpacked["RlvControl"])
        try:
            assert inst.setup() == OK and inst.lib.EnterInitializationMode(inst.c) == OK
            assert inst.lib.SetInteger(inst.c, vrs(inst.vr("ctl.nav_source")), 1, (C.c_int * 1)(nav_source)) == OK
            assert inst.lib.ExitInitializationMode(inst.c) == OK, str(inst.log)
            assert inst.set_real(**{"pitch": math.pi / 2, "pitch_cmd": math.pi / 2, "nav.pitch": math.pi / 2 - 0.1, "nav.roll": math.pi, "nav.yaw": 0.0}) == OK
            assert inst.lib.SetInteger(inst.c, vrs(inst.vr("nav.active")), 1, (C.c_int * 1)(nav_active)) == OK
            assert inst.step(0.01) == OK, str(inst.log)
            return inst.get_real("att.error")[0]
        finally:
            inst.free()

    assert pointing_error(-1, 1) == pytest.approx(0.1, abs=1e-6)
    assert pointing_error(-1, 0) == pytest.approx(0.0, abs=1e-9)
    assert pointing_error(0, 1) == pytest.approx(0.0, abs=1e-9)
    assert pointing_error(1, 0) == pytest.approx(0.1, abs=1e-6)
