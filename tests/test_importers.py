"""The adapter end to end through two real third-party importers: fmpy (simulate_fmu and a
hand-written FMU2Slave loop) and libcosim (libcosimpy, the Open Simulation Platform's master),
checked against the oscillator's analytic solution (spec/fmi2.md §6 items 30, 39, 40)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from test_capi_behaviour import analytic_x


def test_fmpy_simulate_fmu_matches_analytic(fmu_paths):
    res = simulate_fmu(str(fmu_paths["Oscillator"]), fmi_type="CoSimulation", stop_time=10.0, output_interval=0.01,
                       output=["x", "v", "steps"])
    exact = np.array([analytic_x(t) for t in res["time"]])
    assert len(res) == 1001
    assert np.max(np.abs(res["x"] - exact)) < 1e-9
    assert res["steps"][-1] == 10_000


def test_fmpy_simulate_fmu_with_start_values_and_input(fmu_paths):
    u = np.array([(0.0, 0.4), (20.0, 0.4)], dtype=[("time", np.float64), ("u", np.float64)])
    res = simulate_fmu(str(fmu_paths["Oscillator"]), fmi_type="CoSimulation", stop_time=4.0, output_interval=0.05,
                       start_values={"x0": -1.0, "v0": 0.5}, input=u, output=["x"])
    exact = np.array([analytic_x(t, x0=-1.0, v0=0.5, u=0.4) for t in res["time"]])
    assert np.max(np.abs(res["x"] - exact)) < 1e-9


@pytest.fixture(scope="module")
def cosim():
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    log_output_level(CosimLogLevel.WARNING)
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    return CosimExecution, CosimLocalSlave, CosimObserver


def vr_of(ex, slave, name):
    return next(v.reference for v in ex.slave_variables(slave) if v.name.decode() == name)


def test_libcosim_runs_the_oscillator_to_the_analytic_solution(fmu_paths, cosim):
    CosimExecution, CosimLocalSlave, CosimObserver = cosim
    ex = CosimExecution.from_step_size(step_size=int(1e7))  # 10 ms, in nanoseconds
    s = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_paths["Oscillator"]), instance_name="osc"))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    assert ex.simulate_until(target_time=int(5e9))
    x = obs.last_real_values(s, [vr_of(ex, s, "x")])[0]
    assert abs(x - analytic_x(5.0)) < 1e-9


def test_libcosim_connects_two_oscillators(fmu_paths, cosim):
    """a.x drives b.u; b follows a's trajectory as its moving equilibrium (one-step delayed)."""
    CosimExecution, CosimLocalSlave, CosimObserver = cosim
    ex = CosimExecution.from_step_size(step_size=int(1e7))
    a = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_paths["Oscillator"]), instance_name="a"))
    b = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_paths["Oscillator"]), instance_name="b"))
    ex.connect_real_variables(a, vr_of(ex, a, "x"), b, vr_of(ex, b, "u"))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    assert ex.simulate_until(target_time=int(3e9))
    xa = obs.last_real_values(a, [vr_of(ex, a, "x")])[0]
    ub = obs.last_real_values(b, [vr_of(ex, b, "u")])[0]
    assert abs(xa - analytic_x(3.0)) < 1e-9
    assert abs(ub - analytic_x(2.99)) < 1e-9     # the value a had one communication step earlier


@pytest.mark.parametrize("name", ["RlvPlant", "RlvGuidance", "RlvControl"])
def test_libcosim_loads_and_steps_the_benchmark_fmus(fmu_paths, cosim, name):
    CosimExecution, CosimLocalSlave, CosimObserver = cosim
    ex = CosimExecution.from_step_size(step_size=int(1e7))
    ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_paths[name]), instance_name=name.lower()))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    assert ex.simulate_until(target_time=int(1e9))


def test_fmpy_and_libcosim_agree_on_the_same_fixed_step(fmu_paths, cosim):
    CosimExecution, CosimLocalSlave, CosimObserver = cosim
    res = simulate_fmu(str(fmu_paths["Oscillator"]), fmi_type="CoSimulation", stop_time=2.0, output_interval=0.02,
                       output=["x"])
    ex = CosimExecution.from_step_size(step_size=int(2e7))
    s = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_paths["Oscillator"]), instance_name="osc"))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    ex.simulate_until(target_time=int(2e9))
    assert obs.last_real_values(s, [vr_of(ex, s, "x")])[0] == pytest.approx(res["x"][-1], abs=1e-12)
