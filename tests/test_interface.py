"""The public signal contract of DESIGN.md §4: names, causality, types and units of RlvPlant and
RlvGuidance, the RTLS defaults as start values, and name-to-name wiring of the two FMUs. Users'
scripts and independent acceptance tests rely on exactly these names."""
from __future__ import annotations

import math

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

PAD_STATE = ["x", "y", "z", "vx", "vy", "vz"]
PLANT_INPUTS = {"thrust_cmd": "N", "roll_cmd": "rad", "pitch_cmd": "rad", "yaw_cmd": "rad", "separation_cmd": None,
                "tvc_y": "rad", "tvc_z": "rad", "fin_1": "rad", "fin_2": "rad", "fin_3": "rad", "fin_4": "rad",
                "rcs_y": "1", "rcs_z": "1"}
PLANT_OUTPUTS = {**{f"rp.{n}": ("m" if len(n) == 1 else "m/s") for n in PAD_STATE},
                 **{f"lp.{n}": ("m" if len(n) == 1 else "m/s") for n in PAD_STATE},
                 "altitude": "m", "latitude": "rad", "longitude": "rad", "mass": "kg", "propellant_mass": "kg",
                 "roll": "rad", "pitch": "rad", "yaw": "rad", "p": "rad/s", "q": "rad/s", "r": "rad/s",
                 "mach": "1", "dynamic_pressure": "Pa", "heat_flux": "W/m2", "alpha": "rad", "beta": "rad",
                 "alpha_eff": "rad", "x_cg": "m", "x_cp": "m", "inertia_axial": "kg.m2", "inertia_lateral": "kg.m2",
                 "aero_moment": "N.m", "touchdown": None}
GUIDANCE_OUTPUTS = {"thrust_cmd": "N", "roll_cmd": "rad", "pitch_cmd": "rad", "yaw_cmd": "rad",
                    "separation_cmd": None, "phase": None, "socp.status": None, "socp.iterations": None,
                    "socp.solve_time": "s", "socp.solves": None, "plan.propellant": "kg", "plan.touchdown_time": "s"}
SCENARIO = {"mission": 0, "lp.lat": 5.2, "lp.lon": -52.8, "lp.alt": 0.0, "lp.azimuth": -0.02,
            "rp.lat": 5.2, "rp.lon": -52.8, "rp.alt": 0.0, "rp.azimuth": -0.02, "h_s": 25000.0, "t_f": 390.0}
PLANT_PARAMETERS = ["attitude_mode", "engine.thrust_max", "engine.thrust_min", "engine.isp", "gravity.model",
                    "wind.model", "wind.turbulence", "wind.seed", "sim.dt", "init.mode",
                    *[f"init.rp.{n}" for n in PAD_STATE], "init.roll", "init.pitch", "init.yaw",
                    "init.propellant_mass", "init.separated"]
GUIDANCE_PARAMETERS = ["gui.rate", "gui.nodes", "gui.iterations", "gui.h_p", "gui.trust_weight", "gui.thrust_min",
                       "gui.thrust_max", "gui.tilt_max", "boostback.thrust", "boostback.duration", "boostback.pitch",
                       "boostback.yaw", "flip1.rate", "flip2.rate", "init.phase"]


def variables(path):
    return {v.name: v for v in read_model_description(str(path)).modelVariables}


def check(vs, expected, causality):
    for name, unit in expected.items():
        assert name in vs, f"missing {causality} {name}"
        v = vs[name]
        assert v.causality == causality, name
        if unit is None:
            assert v.type in ("Boolean", "Integer"), name
        else:
            assert v.type == "Real" and v.unit == unit, (name, v.unit)


def test_plant_contract(fmu_paths):
    vs = variables(fmu_paths["RlvPlant"])
    check(vs, PLANT_INPUTS, "input")
    check(vs, PLANT_OUTPUTS, "output")
    for n in PLANT_PARAMETERS + list(SCENARIO):
        assert vs[n].causality == "parameter", n
    assert vs["touchdown"].type == "Boolean" and vs["separation_cmd"].type == "Boolean"


def test_guidance_contract(fmu_paths):
    vs = variables(fmu_paths["RlvGuidance"])
    check(vs, GUIDANCE_OUTPUTS, "output")
    for n in GUIDANCE_PARAMETERS + list(SCENARIO):
        assert vs[n].causality == "parameter", n
    for n in [f"rp.{s}" for s in PAD_STATE] + ["mass", "altitude"]:
        assert vs[n].causality == "input", n
    assert vs["phase"].type == "Integer" and vs["socp.status"].type == "Integer"


@pytest.mark.parametrize("name", ["RlvPlant", "RlvGuidance"])
def test_rtls_defaults_are_the_start_values(fmu_paths, name):
    vs = variables(fmu_paths[name])
    for n, value in SCENARIO.items():
        assert float(vs[n].start) == pytest.approx(value, abs=0), n
    if name == "RlvPlant":
        assert float(vs["engine.thrust_max"].start) == 3.0e6
        assert float(vs["engine.isp"].start) == 282.0
        assert int(vs["init.mode"].start) == 0 and int(vs["attitude_mode"].start) == 0
    else:
        assert float(vs["gui.thrust_min"].start) == 3e3 and float(vs["gui.thrust_max"].start) == 3e5
        assert float(vs["gui.tilt_max"].start) == 45.0 and int(vs["gui.nodes"].start) == 50
        assert float(vs["boostback.thrust"].start) == 600e3 and float(vs["boostback.duration"].start) == 30.0


def load(path, name):
    md = read_model_description(str(path))
    d = extract(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    return fmu, md, {v.name: v for v in md.modelVariables}


def test_plant_and_guidance_wire_name_to_name_in_fmpy(fmu_paths):
    """The skeleton of the mission master: every guidance output that is a plant input, and every
    plant output that is a guidance input, connected by name; stepped at the default 0.01 s."""
    (p, pmd, pv), (g, gmd, gv) = load(fmu_paths["RlvPlant"], "plant"), load(fmu_paths["RlvGuidance"], "guidance")
    g_to_p = [n for n, v in gv.items() if v.causality == "output" and n in pv and pv[n].causality == "input"]
    p_to_g = [n for n, v in pv.items() if v.causality == "output" and n in gv and gv[n].causality == "input"]
    assert set(g_to_p) == {"thrust_cmd", "roll_cmd", "pitch_cmd", "yaw_cmd", "separation_cmd"}
    assert {f"rp.{s}" for s in PAD_STATE} | {"mass", "altitude"} <= set(p_to_g)
    for f in (p, g):
        f.instantiate()
        f.setupExperiment(startTime=0.0, stopTime=1.0)
        f.enterInitializationMode()
        f.exitInitializationMode()

    def transfer(src, sv, dst, dv, names):
        for kind in ("Real", "Integer", "Boolean"):
            ns = [n for n in names if sv[n].type == kind]
            if ns:
                values = getattr(src, f"get{kind}")([sv[n].valueReference for n in ns])
                getattr(dst, f"set{kind}")([dv[n].valueReference for n in ns], values)

    t = 0.0
    for _ in range(100):
        transfer(p, pv, g, gv, p_to_g)
        transfer(g, gv, p, pv, g_to_p)
        p.doStep(currentCommunicationPoint=t, communicationStepSize=0.01)
        g.doStep(currentCommunicationPoint=t, communicationStepSize=0.01)
        t += 0.01
    out = p.getReal([pv[n].valueReference for n in PLANT_OUTPUTS if pv[n].type == "Real"])
    assert all(math.isfinite(x) for x in out)
    for f in (p, g):
        f.terminate()
        f.freeInstance()
