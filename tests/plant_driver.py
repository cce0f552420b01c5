"""Open-loop drive of the RlvPlant FMU with the command tables of spec/plant.md §8 (no guidance
FMU): the pre-programmed ascent, MECO at 110 s, separation at 112 s, flip 1 at 15°/s, the RTLS
boostback (600 kN × 30 s at θ = 180°), flip 2 at 2°/s to retrograde, then α_eff = 180° (θ follows
the retrograde direction of the LP-frame air-relative velocity; no wind, so v_air = v_LP).

Tables are sampled at the middle of each communication step: for a held input that is exact for the
impulse of a piecewise-linear table."""
from __future__ import annotations

import math

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

THRUST_T = [0.0, 27.5, 55.0, 82.5, 110.0]
THRUST_KN = [2184.0, 2716.0, 2365.0, 1551.0, 1317.0]
PITCH_TABLE = [(0, 90), (2.2, 90), (12.2, 80.25), (15, 77.628), (16, 76.623), (17, 75.625), (18, 74.636), (19, 73.656),
               (20, 72.689), (22.5, 70.33), (25, 68.064), (27.5, 65.901), (30, 63.841), (35, 59.979), (40, 56.402),
               (45, 53.079), (50, 49.994), (55, 47.134), (60, 44.484), (65, 42.019), (70, 39.714), (72.5, 38.071),
               (75, 36.424), (77.5, 34.776), (80, 33.13), (82.5, 31.486), (85, 29.844), (87.5, 28.204), (90, 26.567),
               (92.5, 25.47), (95, 24.402), (100, 22.345), (105, 20.39), (110, 18.531)]
MECO, SEPARATION = 110.0, 112.0
FLIP1_RATE, FLIP2_RATE = 15.0, 2.0          # deg/s
BOOSTBACK_THRUST, BOOSTBACK_DURATION = 600e3, 30.0
THETA_MECO = PITCH_TABLE[-1][1]
FLIP1_END = SEPARATION + (180.0 - THETA_MECO) / FLIP1_RATE
BOOSTBACK_END = FLIP1_END + BOOSTBACK_DURATION

OUTPUTS = ["altitude", "lp.x", "lp.y", "lp.vx", "lp.vy", "lp.vz", "mach", "dynamic_pressure", "mass", "propellant_mass",
           "alpha_eff", "thrust", "heat_flux", "x_cg", "x_cp", "pitch", "rp.x", "rp.y", "rp.z", "rp.vx", "rp.vy", "rp.vz"]


def commands(t: float, mission: str, lp_v: tuple[float, float], flip2_state: dict):
    """(thrust N, pitch rad, separation) for the open-loop profile at time t."""
    if t < MECO:
        thrust = 1e3 * float(np.interp(t, THRUST_T, THRUST_KN))
        theta = float(np.interp(t, [p[0] for p in PITCH_TABLE], [p[1] for p in PITCH_TABLE]))
        return thrust, math.radians(theta), False
    if t < SEPARATION:
        return 0.0, math.radians(THETA_MECO), False
    vx, vz = lp_v
    retro = math.degrees(math.atan2(-vz, -vx))
    if mission == "DRL":
        # No boostback: from separation pitch up through the vertical at the flip-1 rate until the
        # body axis meets the retrograde direction (θ_retro + 360°, continuing past 180°).
        retro = retro + 360.0 if retro < 0 else retro
        theta = THETA_MECO + FLIP1_RATE * (t - SEPARATION)
        if theta >= retro or flip2_state.get("locked"):
            flip2_state["locked"] = True
            theta = retro
        return 0.0, math.radians(theta), True
    if t < FLIP1_END:
        return 0.0, math.radians(min(180.0, THETA_MECO + FLIP1_RATE * (t - SEPARATION))), True
    if t < BOOSTBACK_END:
        return BOOSTBACK_THRUST, math.radians(180.0), True
    theta = 180.0 - FLIP2_RATE * (t - BOOSTBACK_END)
    if retro <= -90:          # atan2 branch: keep θ_retro in (−180°, 180°] continuous with 180°
        retro += 360.0
    if flip2_state.get("locked") or theta <= retro:
        flip2_state["locked"] = True
        theta = retro
    return 0.0, math.radians(theta), True


def fly(fmu_path, mission="RTLS", h=0.01, stop=400.0, start_values=None, start=0.0, flip2_locked=False):
    """Fly the open-loop profile from `start` to `stop`; returns a dict of numpy arrays
    (time + OUTPUTS). `start_values` are set before initialization (e.g. an init.* state)."""
    md = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu_path)), modelIdentifier="RlvPlant", instanceName="plant")
    fmu.instantiate()
    fmu.setupExperiment(startTime=start, stopTime=stop)
    for k, v in (start_values or {}).items():
        setter = fmu.setBoolean if isinstance(v, bool) else fmu.setReal if isinstance(v, float) else fmu.setInteger
        setter([vr[k]], [v])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    out_vrs = [vr[n] for n in OUTPUTS]
    rows = [[start] + fmu.getReal(out_vrs)]
    state: dict = {"locked": flip2_locked}
    n = round((stop - start) / h)
    for k in range(n):
        t = start + k * h
        last = dict(zip(OUTPUTS, rows[-1][1:]))
        thrust, theta, sep = commands(t + 0.5 * h, mission, (last["lp.vx"], last["lp.vz"]), state)
        fmu.setReal([vr["thrust_cmd"], vr["pitch_cmd"], vr["yaw_cmd"], vr["roll_cmd"]], [thrust, theta, 0.0, math.pi])
        fmu.setBoolean([vr["separation_cmd"]], [sep])
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        rows.append([start + (k + 1) * h] + fmu.getReal(out_vrs))
        if fmu.getBoolean([vr["touchdown"]])[0]:
            break
    fmu.terminate()
    fmu.freeInstance()
    a = np.array(rows)
    return {"time": a[:, 0], **{name: a[:, i + 1] for i, name in enumerate(OUTPUTS)}}
