"""RlvPlant driven open loop through fmpy with the command tables of spec/plant.md §8 (no guidance
FMU) reproduces the reference trajectory of §8 within the regression tolerances of §9, and the
paper's targets within the paper's tolerances."""
from __future__ import annotations

import math

import numpy as np
import pytest

from plant_driver import BOOSTBACK_END, MECO, SEPARATION, fly


@pytest.fixture(scope="module")
def rtls(fmu_paths):
    return fly(fmu_paths["RlvPlant"], "RTLS")


@pytest.fixture(scope="module")
def drl(fmu_paths):
    return fly(fmu_paths["RlvPlant"], "DRL")


def at(r, t):
    i = int(np.argmin(np.abs(r["time"] - t)))
    assert abs(r["time"][i] - t) < 1e-6, t
    return {k: v[i] for k, v in r.items()}


def vh(s):
    return math.hypot(s["lp.vx"], s["lp.vy"])


# spec/plant.md §8 reference trajectory: t, h km, x km, v_x, v_z, M, Q kPa, m kg, α_eff deg.
REFERENCE = [
    (10, 0.34, 0.02, 9.1, 72.0, 0.214, 3.13, 129_753, 0.40),
    (30, 3.71, 1.20, 135.1, 274.9, 0.940, 39.64, 111_196, 0.09),
    (48, 10.24, 5.50, 357.7, 445.1, 1.913, 65.41, 94_474, 0.11),
    (70, 22.02, 17.39, 735.9, 611.6, 3.228, 29.46, 76_751, 0.14),
    (90, 35.06, 35.89, 1118.8, 666.3, 4.222, 7.11, 64_784, 4.21),
    (110, 48.50, 62.50, 1550.6, 649.9, 5.098, 1.75, 54_644, 4.21),
    (112, 49.81, 65.60, 1550.3, 630.5, 5.075, 1.47, 11_644, 3.60),
    (123, 56.35, 82.54, 1519.5, 519.6, 4.996, 0.62, 11_592, 161.1),
    (140, 64.00, 99.88, 454.6, 352.9, 1.869, 0.03, 7_904, 142.2),
    (153, 67.75, 98.43, -739.8, 227.8, 2.570, 0.03, 5_135, 16.6),
    (176, 70.22, 81.40, -741.4, 7.8, 2.499, 0.02, 5_135, 45.9),
    (225, 58.78, 45.14, -736.8, -460.5, 2.739, 0.14, 5_135, 176.5),
    (265, 33.20, 16.36, -661.6, -766.9, 3.320, 5.75, 5_135, 179.9),
    (276, 25.02, 9.78, -515.0, -688.9, 2.882, 14.78, 5_135, 179.9),
    (283, 20.64, 6.67, -371.4, -554.1, 2.258, 17.85, 5_135, 180.0),
    (330, 7.15, 1.01, -20.8, -180.7, 0.584, 9.59, 5_135, 179.9),
    (379, 0.06, 0.73, -0.5, -119.4, 0.351, 8.69, 5_135, 179.9),
]


@pytest.mark.parametrize("row", REFERENCE, ids=[f"t={r[0]}" for r in REFERENCE])
def test_reference_trajectory_table(rtls, row):
    """Each printed value within one unit of its last printed digit (the table rounds)."""
    t, h, x, vx, vz, mach, q, m, a = row
    s = at(rtls, t)
    assert s["altitude"] / 1e3 == pytest.approx(h, abs=0.01 + 1e-9)
    assert s["lp.x"] / 1e3 == pytest.approx(x, abs=0.01 + 1e-9)
    assert s["lp.vx"] == pytest.approx(vx, abs=0.1 + 1e-9)
    assert s["lp.vz"] == pytest.approx(vz, abs=0.1 + 1e-9)
    assert s["mach"] == pytest.approx(mach, abs=0.001 + 1e-9)
    assert s["dynamic_pressure"] / 1e3 == pytest.approx(q, abs=0.01 + 1e-9)
    # The 112 s row lists the mass just after separation: the FMU applies separation_cmd in the
    # step that starts at 112 s, so it shows at the next communication point.
    mass = at(rtls, t + 0.01)["mass"] if t == SEPARATION else s["mass"]
    assert mass == pytest.approx(m, abs=1.0)
    # α_eff is printed to 0.1° (0.01° below 1°); the flips at 15°/s move it 0.15° per step.
    assert math.degrees(s["alpha_eff"]) == pytest.approx(a, abs=0.11 if a > 1 else 0.011)


def test_liftoff_mass_properties(rtls):
    s = at(rtls, 0.0)
    assert s["mass"] == 138_000.0
    assert s["x_cg"] == pytest.approx(8.6802, abs=5e-5)


def test_meco_and_separation(rtls):
    meco, sep = at(rtls, MECO), at(rtls, SEPARATION)
    burnt = 100 * (1 - meco["propellant_mass"] / 92_250.0)
    assert burnt == pytest.approx(90.359, abs=0.01)            # regression; paper 90.35 ± 0.1
    assert burnt == pytest.approx(90.35, abs=0.1)
    assert sep["altitude"] / 1e3 == pytest.approx(49.81, abs=0.05)
    assert sep["altitude"] / 1e3 == pytest.approx(51.0, abs=2.5)  # paper
    asc = rtls["time"] <= SEPARATION
    vmax = np.hypot(rtls["lp.vx"], rtls["lp.vy"])[asc].max()
    assert vmax == pytest.approx(1550.6, abs=1.0)
    assert vh(sep) == pytest.approx(1550.3, abs=1.0)
    assert vh(sep) / vmax >= 0.995
    assert sep["mach"] == pytest.approx(5.075, abs=0.005)
    assert sep["mach"] == pytest.approx(5.3, abs=0.35)           # paper
    assert at(rtls, SEPARATION + 0.01)["mass"] == pytest.approx(11_644.0, abs=1.0)


def test_ascent_angle_of_attack(rtls):
    asc = rtls["time"] <= MECO
    a = np.degrees(rtls["alpha_eff"][asc]).max()
    assert a == pytest.approx(4.21, abs=0.02)
    assert a < 5.0


def test_apogee_and_boostback(rtls):
    h = rtls["altitude"]
    assert h.max() / 1e3 == pytest.approx(70.22, abs=0.05)
    assert h.max() / 1e3 == pytest.approx(72.0, abs=2.5)          # paper
    ratio = rtls["lp.vx"][np.argmin(np.abs(rtls["time"] - (BOOSTBACK_END + 0.01)))] / vh(at(rtls, SEPARATION))
    assert ratio == pytest.approx(-0.477, abs=0.002)
    assert -0.60 <= ratio <= -0.40                                # paper
    assert at(rtls, 153.0)["mass"] == pytest.approx(5_135.25, abs=0.5)


def test_reentry_and_recovery_altitude(rtls):
    t, h = rtls["time"], rtls["altitude"]
    late = t > 200
    m = rtls["mach"][late].max()
    assert m == pytest.approx(3.32, abs=0.01)
    k = np.argmax(late & (h <= 25_000.0))
    # linear interpolation of the crossing of h_s = 25 km
    f = (h[k - 1] - 25_000.0) / (h[k - 1] - h[k])
    t25 = t[k - 1] + f * (t[k] - t[k - 1])
    x25 = rtls["lp.x"][k - 1] + f * (rtls["lp.x"][k] - rtls["lp.x"][k - 1])
    assert t25 == pytest.approx(276.0, abs=0.1)
    assert x25 / 1e3 == pytest.approx(9.8, abs=0.1)
    assert rtls["dynamic_pressure"][late].max() / 1e3 == pytest.approx(17.9, abs=0.1)


def test_unpowered_impact(rtls):
    assert rtls["time"][-1] == pytest.approx(379.5, abs=0.05)
    assert rtls["lp.x"][-1] / 1e3 == pytest.approx(0.73, abs=0.01)


def test_centre_of_pressure_ahead_of_cg_both_ways(rtls):
    t, a = rtls["time"], np.degrees(rtls["alpha_eff"])
    up = (t > 20) & (t < MECO) & (a > 0.05)
    assert np.all(rtls["x_cp"][up] > rtls["x_cg"][up])
    down = (t > 240) & (rtls["altitude"] > 1000) & (a > 150)
    assert np.all(rtls["x_cp"][down] < rtls["x_cg"][down])


def test_downrange_landing_variant(drl):
    h, t = drl["altitude"], drl["time"]
    i = int(np.argmax(h))
    # The DRL flip profile is not fixed by spec/plant.md §8 (ours: 15°/s through the vertical to
    # retrograde); the flip's drag near 50 km moves the apogee by < 0.1 km.
    assert h[i] / 1e3 == pytest.approx(72.07, abs=0.1)
    assert t[i] == pytest.approx(181.0, abs=1.0)
    assert drl["lp.x"][i] / 1e3 == pytest.approx(171.0, abs=1.0)
    assert t[-1] == pytest.approx(359.0, abs=0.5)
    assert drl["lp.x"][-1] / 1e3 == pytest.approx(343.0, abs=0.5)
    late = t > 200
    assert drl["dynamic_pressure"][late].max() / 1e3 == pytest.approx(58.5, abs=0.1)


@pytest.mark.parametrize("h", [0.005, 0.02])
def test_meco_state_independent_of_the_communication_step(fmu_paths, rtls, h):
    other = fly(fmu_paths["RlvPlant"], "RTLS", h=h, stop=MECO)
    a, b = at(rtls, MECO), {k: v[-1] for k, v in other.items()}
    assert abs(b["time"] - MECO) < 1e-9
    dr = math.dist((a["lp.x"], a["lp.y"], a["altitude"]), (b["lp.x"], b["lp.y"], b["altitude"]))
    dv = math.dist((a["lp.vx"], a["lp.vy"], a["lp.vz"]), (b["lp.vx"], b["lp.vy"], b["lp.vz"]))
    assert dr < 1.0 and dv < 0.01, (dr, dv)
    assert abs(a["mass"] - b["mass"]) < 0.01
