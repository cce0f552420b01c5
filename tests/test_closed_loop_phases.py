"""RlvPlant + RlvGuidance connected name to name by the fmpy master of examples/, flying the paper's
configuration (examples/scenarios/rtls_paper.json: the fixed 30 s boostback the reference flies;
the FMUs' defaults close the boostback's loop on the pad instead, issue #26). The guidance's sequencer flies the launch, separation,
flip, boostback, second flip and ballistic coast; the trajectory must match the open-loop
reference of spec/plant.md §8 that the plant alone reproduces (tests/test_plant_reference.py), and
DESCENDO must take over at h_s with an accepted plan."""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "examples"))
from fmi_master import Master, load  # noqa: E402

from test_plant_reference import REFERENCE  # noqa: E402


@pytest.fixture(scope="module")
def flight(fmu_paths):
    plant, guidance = load(fmu_paths["RlvPlant"], "plant"), load(fmu_paths["RlvGuidance"], "guidance")
    m = Master([plant, guidance])
    paper = json.loads((Path(__file__).resolve().parent.parent / "examples" / "scenarios" / "rtls_paper.json").read_text())
    m.initialize(paper["parameters"], 0.0, 400.0)
    names_p = ["altitude", "lp.x", "lp.vx", "lp.vz", "mach", "dynamic_pressure", "mass", "alpha_eff"]
    names_g = ["phase", "socp.status", "plan.propellant", "thrust_cmd", "separation_cmd"]
    rows = []
    h = 0.01
    for k in range(round(278.0 / h)):
        t = k * h
        m.step(t, h)
        p, g = plant.get(names_p), guidance.get(names_g)
        rows.append({"time": (k + 1) * h, **p, **g})
    m.terminate()
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


def at(f, t):
    i = int(np.argmin(np.abs(f["time"] - t)))
    return {k: v[i] for k, v in f.items()}


@pytest.mark.parametrize("row", [r for r in REFERENCE if r[0] <= 276], ids=lambda r: f"t={r[0]}")
def test_guided_flight_follows_the_reference_to_h_s(flight, row):
    """The guidance computes each command from the state one communication step earlier, so the
    comparison allows 2 units of each printed digit (the open-loop driver test allows 1)."""
    t, h, x, vx, vz, mach, q, m, a = row
    s = at(flight, t)
    assert s["altitude"] / 1e3 == pytest.approx(h, abs=0.02)
    assert s["lp.x"] / 1e3 == pytest.approx(x, abs=0.02)
    assert s["lp.vx"] == pytest.approx(vx, abs=0.2)
    assert s["lp.vz"] == pytest.approx(vz, abs=0.2)
    assert s["mach"] == pytest.approx(mach, abs=0.002)
    assert s["dynamic_pressure"] / 1e3 == pytest.approx(q, abs=0.02)


def test_phase_sequence_and_events(flight):
    ph = flight["phase"]
    t = flight["time"]
    first = {p: t[np.argmax(ph == p)] for p in range(7) if np.any(ph == p)}
    assert set(first) == {0, 1, 2, 3, 4, 5, 6}
    assert first[1] == pytest.approx(110.0, abs=0.011)           # MECO
    assert first[2] == pytest.approx(112.0, abs=0.011)           # separation
    assert first[3] == pytest.approx(122.76, abs=0.02)           # flip 1 at 15 °/s to 180°
    assert first[4] == pytest.approx(152.76, abs=0.02)           # 30 s boostback
    assert first[6] == pytest.approx(276.0, abs=0.1)             # h_s = 25 km
    assert np.all(np.diff(ph) >= 0), "phases only advance"
    sep = flight["separation_cmd"]
    assert not sep[t < 111.99].any() and sep[t > 112.02].all()
    bb = (t > 123.0) & (t < 152.7)
    assert np.allclose(flight["thrust_cmd"][bb], 600e3)


def test_descendo_takes_over_with_an_accepted_plan(flight):
    s = at(flight, 277.0)
    assert s["phase"] == 6
    assert s["socp.status"] in (0, 1)
    # RTLS recovery propellant: DESIGN.md §6 feasibility study ≈ 650 kg at t_f = 390 s.
    assert 300.0 < s["plan.propellant"] < 900.0


def test_a_restored_state_keeps_the_scenario_parameters(fmu_paths):
    """fmi2DeSerializeFMUstate into a fresh instance initialised with the default parameters: the
    restored instance flies on with the saved instance's parameters (here a 5 deg/s flip and the
    DRL mission), not with the defaults of the instance it was restored into."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    path = str(fmu_paths["RlvGuidance"])
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(path)

    def new(name):
        f = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        f.instantiate()
        f.setupExperiment(startTime=0.0)
        return f

    def init(f):
        f.enterInitializationMode()
        f.exitInitializationMode()

    a = new("saved")
    a.setReal([vr["flip1.rate"]], [5.0])
    a.setInteger([vr["mission"]], [1])
    init(a)
    h, t = 0.01, 0.0
    while t < 113.0 - 1e-9:
        a.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
    blob = a.serializeFMUstate(a.getFMUState())
    b = new("restored")
    init(b)
    b.setFMUState(b.deSerializeFMUstate(blob))
    for f in (a, b):
        tt = t
        while tt < 118.0 - 1e-9:
            f.doStep(currentCommunicationPoint=tt, communicationStepSize=h)
            tt += h
    pa, pb = (f.getReal([vr["pitch_cmd"]])[0] for f in (a, b))
    assert pb == pa
    # the 5 deg/s flip is still under way at 118 s (a default 15 deg/s one would be over)
    assert b.getInteger([vr["phase"]])[0] == 2 and b.getInteger([vr["mission"]])[0] == 1
    for f in (a, b):
        f.terminate()
        f.freeInstance()
