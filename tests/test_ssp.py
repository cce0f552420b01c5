"""target/fmu/rtls.ssp and drl.ssp (DESIGN.md §3) run in fmpy's simulate_ssp and in libcosim
(from_ssp_file), and agree with the fmpy master script of examples/ on the same fixed step.
Compared at 130 s (through MECO, separation, the flip and into the boostback) and at the RTLS
touchdown (time, miss, vertical and horizontal speed)."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "examples"))
from fmi_master import Master, load  # noqa: E402

T_END, H = 130.0, 0.01


@pytest.fixture(scope="module")
def master_at_t_end(fmu_paths):
    plant, guidance = load(fmu_paths["RlvPlant"], "plant"), load(fmu_paths["RlvGuidance"], "guidance")
    m = Master([plant, guidance])
    m.initialize({}, 0.0, 400.0)
    for k in range(round(T_END / H)):
        m.step(k * H, H)
    out = plant.get(["altitude", "lp.vx", "mass"])
    m.terminate()
    return out


def master_drl_mass_at_t_end(fmu_paths) -> float:
    import json
    params = json.loads((Path(__file__).resolve().parent.parent / "examples" / "scenarios" / "drl.json").read_text())["parameters"]
    plant, guidance = load(fmu_paths["RlvPlant"], "plant"), load(fmu_paths["RlvGuidance"], "guidance")
    m = Master([plant, guidance])
    m.initialize(params, 0.0, 450.0)
    for k in range(round(T_END / H)):
        m.step(k * H, H)
    mass = plant.get(["mass"])["mass"]
    m.terminate()
    return mass


def test_simulate_ssp_agrees_with_the_master(fmu_paths, master_at_t_end):
    ssp = fmu_paths["RlvPlant"].parent / "rtls.ssp"
    res = simulate_ssp(str(ssp), stop_time=T_END, step_size=H)
    names = res.dtype.names
    alt = res["plant.altitude"] if "plant.altitude" in names else res["altitude"]
    assert abs(res["time"][-1] - T_END) < H + 1e-9
    # fmpy's simulate_ssp steps the components in sequence (plant then guidance) while the master
    # exchanges after both stepped (Jacobi): a one-step difference in when commands arrive.
    assert alt[-1] == pytest.approx(master_at_t_end["altitude"], abs=25.0)   # measured: 18 m


def cosim_run(path, t_end, names):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(ssp_path=str(path), step_size=int(H * 1e9))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    assert ex.simulate_until(target_time=int(round(t_end * 1e9)))
    slaves = {s.name.decode(): s.index for s in ex.slave_infos()}
    out = {}
    for comp, var in names:
        idx = slaves[comp]
        info = {v.name.decode(): v for v in ex.slave_variables(idx)}[var]
        getter = obs.last_real_values if info.type == 0 else obs.last_integer_values if info.type == 1 else obs.last_boolean_values
        out[(comp, var)] = getter(idx, [info.reference])[0]
    return out


def test_libcosim_runs_the_rtls_system_and_agrees_with_the_master(fmu_paths, master_at_t_end):
    out = cosim_run(fmu_paths["RlvPlant"].parent / "rtls.ssp", T_END, [("plant", "altitude"), ("plant", "mass"), ("guidance", "phase")])
    # libcosim steps and exchanges like the master (Jacobi, fixed step): the same numbers.
    assert out[("plant", "altitude")] == pytest.approx(master_at_t_end["altitude"], abs=1e-3)
    assert out[("plant", "mass")] == pytest.approx(master_at_t_end["mass"], abs=1e-3)
    assert out[("guidance", "phase")] == 3   # boostback


TD_STOP = 410.0


def touchdown_of(t, x, y, vx, vy, vz):
    return {"time": t, "miss": (x * x + y * y) ** 0.5, "vz": vz, "vh": (vx * vx + vy * vy) ** 0.5}


@pytest.fixture(scope="module")
def master_touchdown(fmu_paths):
    plant, guidance = load(fmu_paths["RlvPlant"], "plant"), load(fmu_paths["RlvGuidance"], "guidance")
    m = Master([plant, guidance])
    m.initialize({}, 0.0, TD_STOP)
    names = ["rp.x", "rp.y", "rp.vx", "rp.vy", "rp.vz", "touchdown"]
    try:
        for k in range(round(TD_STOP / H)):
            m.step(k * H, H)
            o = plant.get(names)
            if o["touchdown"]:
                return touchdown_of((k + 1) * H, *(o[n] for n in names[:5]))
    finally:
        m.terminate()
    pytest.fail("the master's RTLS run did not touch down")


def test_libcosim_touchdown_agrees_with_the_master(fmu_paths, master_touchdown):
    """Same stepping (Jacobi, fixed step): the same touchdown. libcosim's communication points
    are integer nanoseconds, the master's k·h in floating point; the last-bit time differences pass
    through ≈ 440 interior-point solves and the navigation filter to ≈ 1e-4 m at touchdown:
    tolerance 1 mm and 1 mm/s, and the touchdown step the same or the next (the nominal RTLS
    meets the ground 1 ms after the 394.00 s communication point, within that spread of it)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(ssp_path=str(fmu_paths["RlvPlant"].parent / "rtls.ssp"), step_size=int(H * 1e9))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    idx = {s.name.decode(): s.index for s in ex.slave_infos()}["plant"]
    info = {v.name.decode(): v for v in ex.slave_variables(idx)}
    refs = [info[n].reference for n in ["rp.x", "rp.y", "rp.vx", "rp.vy", "rp.vz"]]
    t0 = master_touchdown["time"] - 5.0
    assert ex.simulate_until(target_time=int(round(t0 * 1e9)))
    steps = round(t0 / H)
    while not obs.last_boolean_values(idx, [info["touchdown"].reference])[0]:
        assert steps * H < TD_STOP, "libcosim's RTLS run did not touch down"
        assert ex.step(1)
        steps += 1
    td = touchdown_of(steps * H, *obs.last_real_values(idx, refs))
    assert td["time"] == pytest.approx(master_touchdown["time"], abs=H + 1e-9)
    for k in ("miss", "vz", "vh"):
        assert td[k] == pytest.approx(master_touchdown[k], abs=1e-3), k


def test_simulate_ssp_touchdown_agrees_with_the_master(fmu_paths, master_touchdown):
    """fmpy's simulate_ssp steps plant then guidance and connects after both (a one-step
    difference in when commands arrive). Stated tolerance 1 s, 0.5 m, 0.5 m/s, and it lands within
    the DESIGN.md §8 criteria as well. Measured: 390.20 s against 390.28 s, miss 0.00 / 0.01 m,
    v_z −0.09 / −0.15 m/s, v_h 0.00 / 0.02 m/s."""
    res = simulate_ssp(str(fmu_paths["RlvPlant"].parent / "rtls.ssp"), stop_time=TD_STOP, step_size=H)
    hit = np.flatnonzero(res["plant.touchdown"])
    assert hit.size, "simulate_ssp's RTLS run did not touch down"
    r = res[hit[0]]
    # a row holds the outputs after the step that starts at its time
    td = touchdown_of(r["time"] + H, *(r[f"plant.rp.{n}"] for n in ("x", "y", "vx", "vy", "vz")))
    assert td["time"] == pytest.approx(master_touchdown["time"], abs=1.0)
    assert td["miss"] == pytest.approx(master_touchdown["miss"], abs=0.5)
    assert td["vz"] == pytest.approx(master_touchdown["vz"], abs=0.5)
    assert td["vh"] == pytest.approx(master_touchdown["vh"], abs=0.5)
    assert td["miss"] <= 1.0 and abs(td["vz"]) <= 1.0 and td["vh"] <= 0.5


def test_libcosim_applies_the_drl_parameter_set(fmu_paths):
    out = cosim_run(fmu_paths["RlvPlant"].parent / "drl.ssp", T_END, [("guidance", "phase"), ("plant", "mass"), ("guidance", "mission")])
    assert out[("guidance", "mission")] == 1
    # the DRL's phases, not the RTLS's: at T_END past its short correction burn (phase 3, 122.8-125.6 s;
    # the RTLS boostback runs to ~150 s), turning to retrograde (4) or coasting (5)
    assert out[("guidance", "phase")] in (4, 5)
    # the DRL stage at T_END, after its short correction burn, as the master flies drl.json
    assert out[("plant", "mass")] == pytest.approx(master_drl_mass_at_t_end(fmu_paths), abs=1e-3)
