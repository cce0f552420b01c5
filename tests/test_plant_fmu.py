"""RlvPlant through its FMI interface: the initial-condition override, bad input, resources."""
from __future__ import annotations

import ctypes as C
import math
import shutil

import numpy as np
import pytest

from fmi2_capi import DISCARD, ERROR, OK, WARNING, Instance, Log, vrs
from plant_driver import fly


def test_init_override_restarts_a_flight_at_h_s(fmu_paths):
    """Record the open-loop RTLS at 276 s (≈ h_s), restart a fresh instance there with
    init.mode = 1 and the recorded state: the continuation lands where the full flight does."""
    full = fly(fmu_paths["RlvPlant"], "RTLS")
    i = int(np.argmin(np.abs(full["time"] - 276.0)))
    s = {k: v[i] for k, v in full.items()}
    start = {"init.mode": 1, "init.separated": True, "init.propellant_mass": float(s["propellant_mass"]),
             "init.pitch": float(s["pitch"]), "init.roll": math.pi, "init.yaw": 0.0,
             **{f"init.rp.{n}": float(s[f"rp.{n}"]) for n in ("x", "y", "z", "vx", "vy", "vz")}}
    part = fly(fmu_paths["RlvPlant"], "RTLS", start=276.0, start_values=start, flip2_locked=True)
    assert part["altitude"][0] == pytest.approx(s["altitude"], abs=1e-3)
    assert part["time"][-1] == pytest.approx(full["time"][-1], abs=0.011)
    assert part["lp.x"][-1] == pytest.approx(full["lp.x"][-1], abs=0.5)
    assert part["lp.y"][-1] == pytest.approx(full["lp.y"][-1], abs=0.5)


@pytest.fixture()
def plant(libs, unpacked):
    inst = Instance(libs["RlvPlant"], unpacked["RlvPlant"])
    yield inst
    inst.free()


def test_non_finite_commands_are_refused(plant):
    plant.init()
    for bad in (math.nan, math.inf):
        assert plant.set_real(thrust_cmd=bad) == DISCARD
        assert plant.set_real(pitch_cmd=bad) == DISCARD
    assert plant.log.has(DISCARD, "'thrust_cmd'") and plant.log.has(DISCARD, "'pitch_cmd'")
    assert plant.step(0.01) == OK
    assert all(math.isfinite(x) for x in plant.get_real("altitude", "mass", "rp.vz"))


def test_thrust_above_the_declared_range_saturates_with_a_warning(plant):
    plant.init()
    assert plant.set_real(thrust_cmd=5e6) == WARNING
    assert plant.get_real("thrust_cmd") == [3e6]
    assert plant.log.has(WARNING, "saturated to 3000000")


def test_thrust_above_engine_limit_is_saturated_and_warned_once(plant):
    assert plant.set_real(**{"engine.thrust_max": 2.5e6}) == OK
    plant.init()
    plant.set_real(thrust_cmd=2.9e6)
    assert plant.step(0.01) == WARNING
    assert plant.log.has(WARNING, "thrust_cmd = 2900000 N exceeds engine.thrust_max = 2500000 N")
    assert plant.step(0.01) == OK          # once per excursion
    assert plant.step(0.01) == OK
    assert plant.get_real("thrust") == [2.5e6]


def test_parameters_out_of_range_are_refused(plant):
    assert plant.set_real(**{"sim.dt": 1.0}) == DISCARD
    assert plant.log.has(DISCARD, "'sim.dt'")
    m = (C.c_int * 1)(5)
    assert plant.lib.SetInteger(plant.c, vrs(plant.vr("mission")), 1, m) == DISCARD
    plant.init()
    assert plant.get_real("sim.dt") == [0.01]


def test_engine_limits_must_be_consistent(plant):
    plant.set_real(**{"engine.thrust_min": 2e6, "engine.thrust_max": 1e6})
    plant.setup()
    assert plant.lib.EnterInitializationMode(plant.c) == OK
    assert plant.lib.ExitInitializationMode(plant.c) == ERROR
    assert plant.log.has(ERROR, "engine.thrust_min")


def test_missing_resources_fail_instantiation_with_a_clear_message(libs, unpacked, tmp_path):
    log = Log()
    with pytest.raises(RuntimeError):
        Instance(libs["RlvPlant"], unpacked["RlvPlant"], resource_uri=tmp_path.as_uri(), log=log)
    assert any("cannot read" in m and "axial_force.csv" in m for _, _, m in log.errors()), str(log)


def test_malformed_table_names_file_and_line(libs, unpacked, tmp_path):
    res = tmp_path / "resources"
    shutil.copytree(unpacked["RlvPlant"].root / "resources", res)
    f = res / "aero" / "crossflow_drag.csv"
    f.write_text(f.read_text().replace("1.5,1.6", "1.5,oops"))
    log = Log()
    with pytest.raises(RuntimeError):
        Instance(libs["RlvPlant"], unpacked["RlvPlant"], resource_uri=res.as_uri(), log=log)
    assert any("crossflow_drag.csv line" in m and "oops" in m for _, _, m in log.errors()), str(log)


def test_fmu_state_round_trip_mid_flight_is_bit_exact(plant):
    plant.set_real(thrust_cmd=2.2e6)
    plant.init()
    for _ in range(500):
        plant.step(0.01)
    h = plant.get_state()
    for _ in range(300):
        assert plant.step(0.01) == OK
    ref = plant.get_real("altitude", "rp.vz", "mass")
    assert plant.lib.SetFMUstate(plant.c, h) == OK
    plant.t = 5.0
    for _ in range(300):
        assert plant.step(0.01) == OK
    assert plant.get_real("altitude", "rp.vz", "mass") == ref


def test_a_state_with_commands_in_the_actuator_delay_line_restores_bit_exact(plant):
    """Closed attitude with a 50 ms actuator delay (disp.actuator_delay, issue #28): a state saved
    while commands are on their way through the delay line, serialised and restored, continues
    exactly as the first flight did under the same commands."""
    for name, value in (("init.mode", 1), ("attitude_mode", 1)):
        assert plant.lib.SetInteger(plant.c, vrs(plant.vr(name)), 1, (C.c_int * 1)(value)) == OK
    assert plant.set_boolean(**{"init.separated": True}) == OK
    assert plant.set_real(**{"init.rp.z": 3000.0, "init.rp.vz": -150.0, "init.pitch": -math.pi / 2, "init.roll": 0.0,
                             "init.propellant_mass": 2000.0, "disp.actuator_delay": 0.05, "thrust_cmd": 4e5}) == OK
    plant.init()

    def fly(k0, n):
        out = []
        for k in range(k0, k0 + n):
            plant.set_real(tvc_y=0.02 * math.sin(0.7 * k), tvc_z=-0.01 * math.cos(0.3 * k), fin_1=0.05 * math.sin(0.2 * k))
            assert plant.step(0.01) == OK, str(plant.log)
            out.append(plant.get_real("pitch", "yaw", "q", "r"))
        return out

    fly(0, 20)
    data = plant.serialize(plant.get_state())
    t_saved = plant.t
    first = fly(20, 30)
    status, h = plant.deserialize(data)
    assert status == OK
    assert plant.lib.SetFMUstate(plant.c, h) == OK, str(plant.log)
    plant.t = t_saved
    assert fly(20, 30) == first
