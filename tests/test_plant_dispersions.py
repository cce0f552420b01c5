"""The plant truth of dispersion campaigns through RlvPlant's FMI interface (DESIGN.md §4): declared
as documented, nominal by default, wired to the physics (the Rust tests in
fmu_plant/tests/dispersions.rs check each effect exactly), refused out of range, and unknown to the
guidance."""
from __future__ import annotations

import math
import zipfile

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from fmi2_capi import DISCARD, OK, Instance

# name: (unit, nominal start)
DISPERSIONS = {"disp.thrust": ("1", 1.0), "disp.dry_mass": ("kg", 0.0), "disp.ca": ("1", 1.0), "disp.cn": ("1", 1.0),
               "disp.x_cp": ("m", 0.0), "disp.fin": ("1", 1.0), "disp.density": ("1", 1.0),
               "disp.tvc_y": ("rad", 0.0), "disp.tvc_z": ("rad", 0.0), "wind.scale": ("1", 1.0),
               "wind.direction": ("deg", 270.0),
               # what only the closed-attitude loop feels (issue #28)
               "disp.inertia": ("1", 1.0), "disp.x_cg": ("m", 0.0), "disp.cg_y": ("m", 0.0), "disp.cg_z": ("m", 0.0),
               "disp.fin_1": ("rad", 0.0), "disp.fin_2": ("rad", 0.0), "disp.fin_3": ("rad", 0.0), "disp.fin_4": ("rad", 0.0),
               "disp.tvc_rate": ("1", 1.0), "disp.fin_rate": ("1", 1.0), "disp.actuator_delay": ("s", 0.0)}


def test_declared_fixed_parameters_with_nominal_start_values_and_documented(fmu_paths):
    md = read_model_description(str(fmu_paths["RlvPlant"]))
    vs = {v.name: v for v in md.modelVariables}
    doc = zipfile.ZipFile(fmu_paths["RlvPlant"]).read("documentation/index.html").decode()
    for name, (unit, start) in DISPERSIONS.items():
        v = vs[name]
        assert (v.causality, v.variability, v.type, v.unit) == ("parameter", "fixed", "Real", unit), name
        assert float(v.start) == start, name
        assert v.min is not None and v.max is not None and float(v.min) <= start <= float(v.max), name
        assert f"<code>{name}</code>" in doc, f"{name} not documented"
    for other in ("RlvGuidance", "RlvControl"):
        names = {v.name for v in read_model_description(str(fmu_paths[other])).modelVariables}
        assert not names & set(DISPERSIONS), f"{other} must never see the plant's truth"


class Plant:
    """RlvPlant started mid-flight (init.mode = 1) with some parameters set; outputs after init."""

    def __init__(self, path, params: dict, state: dict, commands: dict | None = None, integers: dict | None = None):
        md = read_model_description(str(path))
        self.vs = {v.name: v for v in md.modelVariables}
        self.f = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier="RlvPlant", instanceName="p")
        self.f.instantiate()
        self.f.setupExperiment(startTime=0.0)
        ints = {"init.mode": 1, **(integers or {})}
        self.f.setInteger([self.vs[k].valueReference for k in ints], list(ints.values()))
        self.f.setBoolean([self.vs["init.separated"].valueReference], [True])
        vals = {**state, **params, **(commands or {})}
        self.f.setReal([self.vs[k].valueReference for k in vals], [float(x) for x in vals.values()])
        self.f.enterInitializationMode()
        self.f.exitInitializationMode()

    def get(self, *names):
        return dict(zip(names, self.f.getReal([self.vs[n].valueReference for n in names])))

    def close(self):
        self.f.terminate()
        self.f.freeInstance()


# 10 km up, falling at 300 m/s and drifting, pitched 80° (base first at ≈ 24° incidence)
DESCENDING = {"init.rp.x": 1000.0, "init.rp.z": 10_000.0, "init.rp.vx": -200.0, "init.rp.vz": -300.0,
              "init.pitch": math.radians(80.0), "init.roll": 0.0, "init.propellant_mass": 2000.0}


def outputs(path, params, state=DESCENDING, commands=None, integers=None,
            names=("dynamic_pressure", "mach", "mass", "x_cg", "x_cp", "alpha", "beta", "thrust")):
    p = Plant(path, params, state, {"pitch_cmd": state["init.pitch"], "roll_cmd": 0.0, **(commands or {})}, integers)
    try:
        return p.get(*names)
    finally:
        p.close()


def test_each_parameter_reaches_the_physics(fmu_paths):
    path = fmu_paths["RlvPlant"]
    nom = outputs(path, {})
    assert nom == outputs(path, {n: s for n, (_, s) in DISPERSIONS.items()}), "explicit nominal values change nothing"
    d = outputs(path, {"disp.density": 1.1})
    assert d["dynamic_pressure"] == pytest.approx(1.1 * nom["dynamic_pressure"], rel=1e-12) and d["mach"] == nom["mach"]
    d = outputs(path, {"disp.dry_mass": 55.0})
    assert d["mass"] == pytest.approx(nom["mass"] + 55.0, abs=1e-9)
    assert d["x_cg"] == pytest.approx((nom["mass"] * nom["x_cg"] + 55.0 * 4.60) / (nom["mass"] + 55.0), abs=1e-12)
    assert outputs(path, {"disp.x_cp": 0.3})["x_cp"] == pytest.approx(nom["x_cp"] + 0.3, abs=1e-12)
    lit = {"thrust_cmd": 250e3}
    assert outputs(path, {"disp.thrust": 1.02}, commands=lit)["thrust"] == pytest.approx(1.02 * 250e3, rel=1e-15)
    # the rigid body's: the CG moved along the axis, both inertias scaled (fmu_plant's Rust tests
    # check the lever arms, the rate limits, the delay and the fins in the dynamics)
    rb = ("x_cg", "inertia_axial", "inertia_lateral", "mass")
    n6 = outputs(path, {}, names=rb)
    d = outputs(path, {"disp.x_cg": -0.05, "disp.inertia": 1.05}, names=rb)
    assert d["x_cg"] == pytest.approx(n6["x_cg"] - 0.05, abs=1e-12) and d["mass"] == n6["mass"]
    assert d["inertia_lateral"] == pytest.approx(1.05 * n6["inertia_lateral"], rel=1e-12)
    assert d["inertia_axial"] == pytest.approx(1.05 * n6["inertia_axial"], rel=1e-12)


def test_wind_direction_and_scale_through_the_fmu(fmu_paths):
    path = fmu_paths["RlvPlant"]
    rest = {"init.rp.z": 12_000.0, "init.pitch": math.pi / 2, "init.roll": 0.0, "init.propellant_mass": 2000.0}

    def air(params):
        o = outputs(path, params, state=rest, integers={"wind.model": 2}, names=("dynamic_pressure", "alpha", "beta"))
        return {"q": o["dynamic_pressure"], "alpha": o["alpha"], "beta": o["beta"]}

    west, north, half = air({}), air({"wind.direction": 0.0}), air({"wind.scale": 0.5})
    assert north["q"] == pytest.approx(west["q"], rel=1e-6) and west["q"] > 100.0
    assert half["q"] == pytest.approx(0.25 * west["q"], rel=1e-6)
    # upright, a lateral flow: α and β tell its direction, which turns with the heading
    assert (west["alpha"], west["beta"]) != pytest.approx((north["alpha"], north["beta"]), abs=0.1)


def test_out_of_range_values_are_refused(libs, unpacked):
    inst = Instance(libs["RlvPlant"], unpacked["RlvPlant"])
    try:
        for name, bad in (("disp.thrust", 2.0), ("disp.density", 0.1), ("wind.scale", -1.0), ("disp.tvc_y", 0.5),
                          ("disp.inertia", 0.0), ("disp.actuator_delay", -0.01), ("disp.tvc_rate", 0.0)):
            assert inst.set_real(**{name: bad}) == DISCARD, name
            assert inst.log.has(DISCARD, f"'{name}'"), (name, str(inst.log))
        assert inst.set_real(**{"disp.thrust": 1.01}) == OK
    finally:
        inst.free()


def test_the_engine_enforces_its_minimum_thrust(fmu_paths):
    """engine.thrust_min is the plant's truth (issue #14 item 1): lit, the engine delivers at least
    it whatever is commanded; a command of 0 N is the engine off."""
    path = fmu_paths["RlvPlant"]
    lit = {"engine.thrust_min": 60e3}
    assert outputs(path, lit, commands={"thrust_cmd": 30e3})["thrust"] == 60e3
    assert outputs(path, lit, commands={"thrust_cmd": 90e3})["thrust"] == 90e3
    assert outputs(path, lit, commands={"thrust_cmd": 0.0})["thrust"] == 0.0
