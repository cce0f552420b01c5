"""RlvGuidance on its own, started in the recovery phase (init.phase = 6) with its inputs set by
the test: infeasible or failed solves keep the previous table, are reported in socp.status and
the log with their reason, and never produce a non-finite command (issue #4, spec/descendo.md §8)."""
from __future__ import annotations

import io
import math
import sys

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "examples"))
from fmi_master import file_callbacks  # noqa: E402

# RTLS at h_s from the plant's reference run (guidance.rs RTLS_AT_H_S), RP = LP frame.
FEASIBLE = {"rp.x": 9779.81, "rp.y": 1234.97, "rp.z": 25012.21, "rp.vx": -514.976, "rp.vy": 0.977, "rp.vz": -688.883,
            "mass": 5135.25}
# 10 kg of propellant left (Δv ≈ 10 m/s) at 2 km, falling at 100 m/s: no soft landing exists, and
# the mass floor z ≥ ln(m_dry/m) makes every SOCP infeasible. (A fast fall alone is not enough:
# 1000 m/s at 2 km is stopped by the drag at 500 kPa of dynamic pressure.)
IMPOSSIBLE = {"rp.x": 0.0, "rp.y": 0.0, "rp.z": 2000.0, "rp.vx": 0.0, "rp.vy": 0.0, "rp.vz": -100.0, "mass": 2760.0}
COMMANDS = ["thrust_cmd", "roll_cmd", "pitch_cmd", "yaw_cmd"]


class Guidance:
    def __init__(self, fmu_paths, t0):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave
        path = str(fmu_paths["RlvGuidance"])
        md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.log = io.StringIO()
        self.cb = file_callbacks(self.log)
        self.f = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                           instanceName="guidance")
        self.f.instantiate(callbacks=self.cb, loggingOn=True)
        self.f.setupExperiment(startTime=t0)
        self.f.setInteger([self.vr["init.phase"]], [6])
        self.t = t0

    def set_state(self, s: dict):
        lp = {k.replace("rp.", "lp."): v for k, v in s.items() if k.startswith("rp.")}
        vals = {**s, **lp, "altitude": s["rp.z"]}
        self.f.setReal([self.vr[k] for k in vals], list(vals.values()))

    def init(self, s):
        self.f.enterInitializationMode()
        self.set_state(s)
        self.f.exitInitializationMode()

    def run(self, seconds, h=0.1):
        for _ in range(round(seconds / h)):
            self.f.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
            self.t += h
            cmd = self.f.getReal([self.vr[n] for n in COMMANDS])
            assert all(math.isfinite(c) for c in cmd), (self.t, cmd)

    def out(self, names):
        reals = [n for n in names if n not in ("socp.status", "socp.solves", "phase")]
        ints = [n for n in names if n in ("socp.status", "socp.solves", "phase")]
        o = dict(zip(reals, self.f.getReal([self.vr[n] for n in reals])))
        o.update(zip(ints, self.f.getInteger([self.vr[n] for n in ints])))
        return o

    def close(self):
        self.f.terminate()
        self.f.freeInstance()


def test_an_impossible_start_is_reported_and_commands_stay_finite(fmu_paths):
    g = Guidance(fmu_paths, 276.0)
    g.init(IMPOSSIBLE)
    g.run(1.5)
    o = g.out(["socp.status", "socp.solves", "plan.propellant", "thrust_cmd"])
    g.close()
    assert o["socp.status"] in (2, 3, 4, 6), o            # infeasible / failed: no plan accepted
    assert o["socp.solves"] >= 1 and o["plan.propellant"] == 0.0
    assert o["thrust_cmd"] == 0.0                           # no plan yet: engine off, coasting
    text = g.log.getvalue()
    assert "logSolver" in text and "failed: PrimalInfeasible; the previous plan is kept" in text


def test_an_impossible_state_keeps_the_previous_table(fmu_paths):
    g = Guidance(fmu_paths, 276.0)
    g.init(FEASIBLE)
    g.run(0.5)
    held = g.out(["socp.status", "plan.propellant", "plan.touchdown_time"])
    assert held["socp.status"] in (0, 1) and held["plan.propellant"] > 0.0 and held["plan.touchdown_time"] == 390.0
    g.set_state(IMPOSSIBLE)
    g.run(2.0)                                              # two guidance steps at 1 Hz
    o = g.out(["socp.status", "plan.propellant", "plan.touchdown_time", "thrust_cmd"])
    g.close()
    assert o["socp.status"] in (2, 3, 4, 5, 6), o
    assert o["plan.propellant"] == held["plan.propellant"] and o["plan.touchdown_time"] == held["plan.touchdown_time"]
    assert 0.0 <= o["thrust_cmd"] <= 300e3
    rejected = [line for line in g.log.getvalue().splitlines() if "previous plan is kept" in line]
    assert len(rejected) >= 2 and all(line.startswith("[Warning]") for line in rejected)
