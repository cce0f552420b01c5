#!/usr/bin/env python3
"""Fly a recovery mission closed-loop: RlvPlant + RlvGuidance (+ RlvControl) through fmpy.

    python examples/run_mission.py examples/scenarios/rtls.json [--out out/rtls] [--step 0.01]

The scenario's "fmus" lists the FMUs (default plant and guidance; "control" adds RlvControl for
the plant's closed-attitude mode). Writes <out>/history.csv (every output of every FMU at every
communication point), <out>/report.json, <out>/trajectory.png (and <out>/actuators.png in closed
attitude) and <out>/fmu.log (the FMUs' log: phase changes, every guidance solve, each rejected
plan and why), and prints the mission report. Exit status: 0 landed
within the DESIGN.md §8 criteria, 2 bad scenario or missing FMU, 3 an FMU call failed, 4 not landed
within the criteria.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from fmi_master import Channel, Master, MasterError, Progress, load

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "target" / "fmu"


PHASES = ["ascent", "coast to separation", "flip", "boostback", "second flip", "ballistic coast", "recovery burn", "landed"]
# guidance.socp.status: 0 solved, 1 almost solved, 2 infeasible, 3 iteration limit, 4 other solver
# failure, 5 solution rejected (previous plan kept), 6 problem not built or first solve failed, 7 plan frozen
FAILED = {2, 3, 4, 5, 6}
# Touchdown criteria, (lower, upper) bounds on the report's touchdown values (None: unbounded).
# PRECISION: DESIGN.md §8 (miss ≤ 1 m, |v_z| ≤ 1 m/s, |v_h| ≤ 0.5 m/s, tilt ≤ 2°);
# SUCCESS: spec/plant.md §11 (10 m, v_z ∈ [−2, 0] m/s, |v_h| ≤ 1 m/s, tilt ≤ 5°, |ω| ≤ 5°/s).
# Both also ask for propellant left > 0 and no flame-out (the engine running dry while thrust is
# commanded) before touchdown: the plant clamps the propellant at 0, so "≥ 0" alone cannot fail.
PRECISION = {"miss_m": (None, 1.0), "vz_m_s": (-1.0, 1.0), "vh_m_s": (None, 0.5), "tilt_deg": (None, 2.0)}
SUCCESS = {"miss_m": (None, 10.0), "vz_m_s": (-2.0, 0.0), "vh_m_s": (None, 1.0), "tilt_deg": (None, 5.0),
           "rate_deg_s": (None, 5.0)}


def criteria_failures(td: dict | None, criteria: dict = PRECISION) -> list[str]:
    """The criteria a touchdown misses, each named with its value and limit (all of them, as
    "no touchdown", when there is none)."""
    if td is None:
        return ["no touchdown"]
    out = []
    for k, (lo, hi) in criteria.items():
        v = td[k]
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            limit = f"limit {hi}" if lo is None or lo == -hi else f"limits [{lo}, {hi}]"
            out.append(f"{k} = {v:.3f} ({limit})")
    if td["propellant_left_kg"] <= 0:
        out.append(f"propellant left {td['propellant_left_kg']:.1f} kg, not > 0")
    if td.get("flame_out_s") is not None:
        out.append(f"flame-out at t = {td['flame_out_s']:.2f} s: the engine ran dry before touchdown")
    return out


def touchdown_failures(td: dict | None) -> list[str]:
    """The DESIGN.md §8 (precision) criteria a touchdown misses."""
    return criteria_failures(td, PRECISION)


def pad_axes(lat_deg: float, lon_deg: float, azimuth_deg: float):
    """A pad frame's axes in ECEF (x along the azimuth from North towards East, z the WGS84
    ellipsoid normal, y = z × x), as DESIGN.md §4 defines the LP and RP frames."""
    la, lo, az = (math.radians(v) for v in (lat_deg, lon_deg, azimuth_deg))
    north = (-math.sin(la) * math.cos(lo), -math.sin(la) * math.sin(lo), math.cos(la))
    east = (-math.sin(lo), math.cos(lo), 0.0)
    up = (math.cos(la) * math.cos(lo), math.cos(la) * math.sin(lo), math.sin(la))
    x = tuple(n * math.cos(az) + e * math.sin(az) for n, e in zip(north, east))
    y = (up[1] * x[2] - up[2] * x[1], up[2] * x[0] - up[0] * x[2], up[0] * x[1] - up[1] * x[0])
    return x, y, up


def tilt_from_rp_vertical_deg(pitch: float, yaw: float, pads: dict) -> float:
    """Angle between the stage's long axis and the recovery pad's vertical [deg]. The plant's
    attitude angles are relative to the LP frame (body axis (cos θ cos ψ, cos θ sin ψ, sin θ)); at a
    downrange pad the local vertical differs from the LP's by the Earth's curvature (≈ 3° at 340 km)."""
    lx, ly, lz = pad_axes(pads["lp.lat"], pads["lp.lon"], pads["lp.azimuth"])
    up_rp = pad_axes(pads["rp.lat"], pads["rp.lon"], pads["rp.azimuth"])[2]
    b = (math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw), math.sin(pitch))
    axis = [b[0] * lx[i] + b[1] * ly[i] + b[2] * lz[i] for i in range(3)]
    c = sum(a * u for a, u in zip(axis, up_rp))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def report(rows: list[dict], wall: float, scenario: dict, pads: dict) -> dict:
    """The mission report of DESIGN.md §7 from the time history. `pads`: the LP and RP geodetic
    parameters in effect (the FMU start values, overridden by the scenario)."""
    last = rows[-1]
    touchdown = next((r for r in rows if r.get("plant.touchdown")), None)
    events, prev = [], None
    for x in rows:
        ph = int(x["guidance.phase"])
        if ph != prev:
            events.append({"time_s": x["time"], "phase": PHASES[ph] if 0 <= ph < len(PHASES) else str(ph), "altitude_m": x["plant.altitude"]})
            prev = ph
    if touchdown:
        events.append({"time_s": touchdown["time"], "phase": "touchdown", "altitude_m": touchdown["plant.altitude"]})
    first = lambda cond: next((x for x in rows if cond(x)), None)  # noqa: E731
    sep = first(lambda x: x["guidance.separation_cmd"])
    i_apo = max(range(len(rows)), key=lambda i: rows[i]["plant.altitude"])
    # each burn from the row where its phase starts to the row where the next one starts
    bb = first(lambda x: x["guidance.phase"] == 3)
    bb_end = first(lambda x: x["guidance.phase"] > 3)
    rec = first(lambda x: x["guidance.phase"] >= 6)
    end = touchdown or last
    p0 = rows[0]["plant.propellant_mass"]
    used = lambda a, b: (a["plant.propellant_mass"] - b["plant.propellant_mass"]) if a and b else None  # noqa: E731
    pct = lambda m: None if m is None else 100.0 * m / p0  # noqa: E731
    split = {"launch": used(rows[0], sep), "boostback": used(bb, bb_end), "recovery": used(rec, end)}
    # the engine ran dry while thrust was commanded (the plant logs it too)
    dry = first(lambda x: x["plant.propellant_mass"] <= 0.0 and x["guidance.thrust_cmd"] > 0.0)
    ascent, descent = rows[: i_apo + 1], rows[i_apo:]
    r = {
        "scenario": scenario.get("name"),
        "communication_step_s": scenario["step_size"],
        "simulated_time_s": last["time"],
        "wall_clock_s": round(wall, 3),
        "events": events,
        "separation": None if sep is None else {
            "time_s": sep["time"], "altitude_m": sep["plant.altitude"], "mach": sep["plant.mach"],
            "speed_m_s": math.sqrt(sep["plant.lp.vx"] ** 2 + sep["plant.lp.vy"] ** 2 + sep["plant.lp.vz"] ** 2)},
        "apogee": {"time_s": rows[i_apo]["time"], "altitude_m": rows[i_apo]["plant.altitude"]},
        "max_altitude_m": rows[i_apo]["plant.altitude"],
        "max_dynamic_pressure_Pa": max(x["plant.dynamic_pressure"] for x in rows),
        "max_heat_flux_W_m2": max(x["plant.heat_flux"] for x in rows),
        "ascent": {"max_dynamic_pressure_Pa": max(x["plant.dynamic_pressure"] for x in ascent),
                   "max_heat_flux_W_m2": max(x["plant.heat_flux"] for x in ascent)},
        "descent": {"max_dynamic_pressure_Pa": max(x["plant.dynamic_pressure"] for x in descent),
                    "max_heat_flux_W_m2": max(x["plant.heat_flux"] for x in descent)},
        "propellant": {
            "initial_kg": p0,
            **{f"{k}_kg": v for k, v in split.items()},
            **{f"{k}_pct": pct(v) for k, v in split.items()},
            "margin_kg": end["plant.propellant_mass"],
            "margin_pct": pct(end["plant.propellant_mass"]),
        },
        "final_mass_kg": last["plant.mass"],
        "flame_out_s": None if dry is None else dry["time"],
        "touchdown": None,
    }
    if touchdown:
        r["touchdown"] = {
            "time_s": touchdown["time"],
            "miss_m": (touchdown["plant.rp.x"] ** 2 + touchdown["plant.rp.y"] ** 2) ** 0.5,
            "vz_m_s": touchdown["plant.rp.vz"],
            "vh_m_s": (touchdown["plant.rp.vx"] ** 2 + touchdown["plant.rp.vy"] ** 2) ** 0.5,
            "tilt_deg": tilt_from_rp_vertical_deg(touchdown["plant.pitch"], touchdown["plant.yaw"], pads),
            "rate_deg_s": math.degrees(math.sqrt(touchdown["plant.p"] ** 2 + touchdown["plant.q"] ** 2 + touchdown["plant.r"] ** 2)),
            "propellant_left_kg": touchdown["plant.propellant_mass"],
            "flame_out_s": None if dry is None or dry["time"] > touchdown["time"] else dry["time"],
            "t_f_s": scenario["parameters"].get("t_f"),
            # the touchdown time of the guidance's last plan (t_f after any re-search)
            "t_f_planned_s": touchdown["guidance.plan.touchdown_time"],
        }
    # one guidance step per increase of the solve counter; its status and time are on that row
    steps = [x for p, x in zip(rows, rows[1:]) if x["guidance.socp.solves"] > p["guidance.socp.solves"]]
    times = sorted(x["guidance.socp.solve_time"] for x in steps)
    r["guidance"] = {
        "solves": int(last["guidance.socp.solves"]),
        "steps": len(steps),
        "failed_or_rejected_steps": sum(1 for x in steps if int(x["guidance.socp.status"]) in FAILED),
        "median_step_solve_time_s": times[len(times) // 2] if times else None,
        "max_step_solve_time_s": times[-1] if times else None,
        "step_solve_times_s": [x["guidance.socp.solve_time"] for x in steps],
    }
    r["navigation"] = navigation_report(rows, touchdown)
    r["criteria_failures"] = touchdown_failures(r["touchdown"])
    r["success_failures"] = criteria_failures(r["touchdown"], SUCCESS)
    if "control.att.error" in rows[0]:
        r["attitude_control"] = attitude_report(rows, touchdown)
    return r


def navigation_error_at(rows: list[dict], i: int) -> dict:
    """The error of the navigation solution computed from the plant's outputs of row i − 1 (the
    guidance's nav.* recorded on row i) against that row's truth: position (and its horizontal
    and vertical parts), velocity, the filter's own position σ, the mass estimate's error."""
    p, g = rows[i - 1], rows[i]
    e = [g[f"guidance.nav.{a}"] - p[f"plant.rp.{a}"] for a in ("x", "y", "z", "vx", "vy", "vz")]
    return {"time_s": p["time"], "position_m": math.hypot(*e[:3]), "horizontal_m": math.hypot(e[0], e[1]),
            "vertical_m": e[2], "velocity_m_s": math.hypot(*e[3:]), "sigma_position_m": g["guidance.nav.sigma_position"],
            "mass_kg": g["guidance.nav.mass"] - p["plant.mass"]}


def navigation_report(rows: list[dict], touchdown: dict | None) -> dict | None:
    """The navigation's error (issue #27) at h_s (the recovery burn's first row) and at touchdown,
    when the guidance flew on its onboard navigation (nav.active 1); None on the truth inputs."""
    if "guidance.nav.active" not in rows[0] or not any(x["guidance.nav.active"] == 1 for x in rows):
        return None
    i_hs = next((i for i, x in enumerate(rows) if x["guidance.phase"] >= 6 and i > 0), None)
    i_td = rows.index(touchdown) if touchdown else len(rows) - 1
    return {"at_h_s": None if i_hs is None else navigation_error_at(rows, i_hs),
            "at_touchdown": navigation_error_at(rows, max(i_td, 1))}


RCS_THRUST_N = 400.0  # cold-gas thruster force T̄_thr (the paper's §2.5, spec/plant.md §4)
ACTUATORS = {"tvc": "control.sat.tvc", "fins": "control.sat.fins", "cold gas": "control.sat.rcs"}


def attitude_report(rows: list[dict], touchdown: dict | None) -> dict:
    """Closed attitude (RlvControl in the loop): the pointing error per phase (max and RMS, from
    the controller's att.error output, up to touchdown), the time each actuator spent at a
    position limit, and the cold-gas use (impulse ∫ T̄ (|β_y| + |β_z|) dt, spec/plant.md §4's
    400 N per axis)."""
    end = rows.index(touchdown) if touchdown else len(rows) - 1
    flown = rows[1:end + 1]
    per_phase = {}
    for ph, name in enumerate(PHASES):
        errs = [math.degrees(x["control.att.error"]) for x in flown if int(x["guidance.phase"]) == ph]
        if errs:
            per_phase[name] = {"max_deg": max(errs), "rms_deg": math.sqrt(sum(e * e for e in errs) / len(errs)), "duration_s": len(errs) * (rows[1]["time"] - rows[0]["time"])}
    dt = [b["time"] - a["time"] for a, b in zip(rows[:end], rows[1:end + 1])]
    saturated = {k: sum(d for d, x in zip(dt, flown) if x[v]) for k, v in ACTUATORS.items()}
    impulse = sum(d * RCS_THRUST_N * (abs(x["control.rcs_y"]) + abs(x["control.rcs_z"])) for d, x in zip(dt, flown))
    return {"error_by_phase": per_phase, "saturated_s": saturated, "cold_gas_impulse_N_s": impulse}


def print_report(r: dict):
    f = lambda v, scale=1.0, d=1: "n/a" if v is None else f"{v * scale:.{d}f}"  # noqa: E731
    print(f"\n=== Mission report: {r['scenario']} ===")
    print(f"simulated {r['simulated_time_s']:.2f} s at h = {r['communication_step_s']} s in {r['wall_clock_s']:.2f} s wall clock")
    print("events: " + ", ".join(f"{e['phase']} {e['time_s']:.2f} s" for e in r["events"]))
    sp = r["separation"]
    if sp:
        print(f"separation at {sp['time_s']:.2f} s: {sp['altitude_m'] / 1e3:.2f} km, {sp['speed_m_s']:.0f} m/s, Mach {sp['mach']:.2f}")
    print(f"apogee {r['apogee']['altitude_m'] / 1e3:.2f} km at {r['apogee']['time_s']:.1f} s")
    for k in ("ascent", "descent"):
        print(f"{k}: max Q {r[k]['max_dynamic_pressure_Pa'] / 1e3:.2f} kPa, max heat flux {r[k]['max_heat_flux_W_m2'] / 1e3:.2f} kW/m2")
    p = r["propellant"]
    print(f"propellant of {p['initial_kg']:.0f} kg: launch {f(p['launch_kg'], d=0)} kg ({f(p['launch_pct'], d=2)} %), "
          f"boostback {f(p['boostback_kg'], d=0)} kg ({f(p['boostback_pct'], d=2)} %), recovery {f(p['recovery_kg'], d=0)} kg "
          f"({f(p['recovery_pct'], d=2)} %), margin {p['margin_kg']:.0f} kg ({p['margin_pct']:.2f} %)")
    if r["flame_out_s"] is not None:
        print(f"flame-out at {r['flame_out_s']:.2f} s: the engine ran dry with thrust commanded")
    td = r["touchdown"]
    if td:
        print(f"touchdown at {td['time_s']:.2f} s (t_f {td['t_f_s']} s, last plan {td['t_f_planned_s']:.1f} s): miss {td['miss_m']:.2f} m, v_z {td['vz_m_s']:.2f} m/s, "
              f"v_h {td['vh_m_s']:.2f} m/s, tilt {td['tilt_deg']:.2f}°, propellant left {td['propellant_left_kg']:.0f} kg")
    else:
        print("touchdown: not reached")
    g = r["guidance"]
    if g["median_step_solve_time_s"] is not None:
        print(f"guidance: {g['steps']} steps, {g['solves']} SOCPs, {g['failed_or_rejected_steps']} steps failed or rejected, "
              f"step solve time median {g['median_step_solve_time_s'] * 1e3:.1f} ms, max {g['max_step_solve_time_s'] * 1e3:.1f} ms")
    nav = r.get("navigation")
    if nav:
        for k, name in (("at_h_s", "at h_s"), ("at_touchdown", "at touchdown")):
            e = nav[k]
            if e:
                print(f"navigation error {name} ({e['time_s']:.2f} s): position {e['position_m']:.3f} m (horizontal {e['horizontal_m']:.3f} m, "
                      f"vertical {e['vertical_m']:+.3f} m; the filter's σ {e['sigma_position_m']:.3f} m), velocity {e['velocity_m_s']:.3f} m/s, "
                      f"mass {e['mass_kg']:+.1f} kg")
    ac = r.get("attitude_control")
    if ac:
        print("attitude tracking (pointing error, max / RMS): " + ", ".join(f"{k} {v['max_deg']:.2f}° / {v['rms_deg']:.2f}°" for k, v in ac["error_by_phase"].items()))
        print("actuators at a limit: " + ", ".join(f"{k} {v:.1f} s" for k, v in ac["saturated_s"].items())
              + f"; cold-gas impulse {ac['cold_gas_impulse_N_s'] / 1e3:.1f} kN s")
    if r["criteria_failures"]:
        print("NOT within the DESIGN.md §8 touchdown criteria: " + "; ".join(r["criteria_failures"]))
    else:
        print("within the DESIGN.md §8 touchdown criteria")


def plot(rows: list[dict], path: Path):
    """The panels of the paper's Fig. 5 plus a ground track and the recovery in the RP frame."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no plots written", file=sys.stderr)
        return False
    col = lambda k: [r[k] for r in rows]  # noqa: E731
    t = col("time")
    deg = lambda k: [math.degrees(x) for x in col(k)]  # noqa: E731
    vh = [math.hypot(r["plant.lp.vx"], r["plant.lp.vy"]) for r in rows]
    alt_km = [a / 1e3 for a in col("plant.altitude")]
    fig, ax = plt.subplots(3, 3, figsize=(15, 12))
    a = ax[0, 0]
    a.plot(col("plant.lp.vz"), alt_km, label="vertical")
    a.plot(vh, alt_km, label="horizontal")
    a.set_xlabel("velocity [m/s]"); a.set_ylabel("altitude [km]"); a.set_title("velocity vs altitude"); a.legend()
    a = ax[0, 1]
    a.plot(col("plant.mach"), [q / 1e3 for q in col("plant.dynamic_pressure")], label="Q [kPa]")
    a.plot(col("plant.mach"), [q / 1e3 for q in col("plant.heat_flux")], label="heat flux [kW/m²]")
    a.set_xlabel("Mach"); a.set_title("dynamic pressure and heat flux vs Mach"); a.legend()
    a = ax[0, 2]
    a.plot(t, deg("guidance.pitch_cmd"), label="θ_ref"); a.plot(t, deg("guidance.yaw_cmd"), label="ψ_ref")
    a.plot(t, deg("plant.alpha_eff"), label="α_eff")
    a.set_xlabel("time [s]"); a.set_ylabel("[deg]"); a.set_title("attitude references and total angle of attack"); a.legend()
    a = ax[1, 0]
    a.plot(t, [x / 1e3 for x in col("guidance.thrust_cmd")], label="T_ref [kN]")
    a.plot(t, [x / 1e3 for x in col("plant.aero_moment")], label="|M_aero| [kN m]")
    a.set_xlabel("time [s]"); a.set_title("thrust and aerodynamic moment"); a.legend()
    a = ax[1, 1]
    a.semilogy(t, col("plant.mass")); a.set_xlabel("time [s]"); a.set_ylabel("mass [kg]"); a.set_title("mass")
    a = ax[1, 2]
    a.plot(t, col("plant.x_cp"), label="x_CP"); a.plot(t, col("plant.x_cg"), label="x_CG")
    a.set_xlabel("time [s]"); a.set_ylabel("from the stage base [m]"); a.set_title("CP and CG travel"); a.legend()
    a = ax[2, 0]
    a.plot([math.degrees(x) for x in col("plant.longitude")], [math.degrees(x) for x in col("plant.latitude")])
    a.set_xlabel("longitude [deg]"); a.set_ylabel("latitude [deg]"); a.set_title("ground track")
    rec = [r for r in rows if r["guidance.phase"] >= 6]
    a = ax[2, 1]
    if rec:
        a.plot([r["plant.rp.x"] for r in rec], [r["plant.rp.z"] / 1e3 for r in rec], label="x")
        a.plot([r["plant.rp.y"] for r in rec], [r["plant.rp.z"] / 1e3 for r in rec], label="y")
        a.legend()
    a.set_xlabel("RP-frame position [m]"); a.set_ylabel("height [km]"); a.set_title("recovery in the RP frame")
    a = ax[2, 2]
    if rec:
        tr = [r["time"] for r in rec]
        a.plot(tr, [r["plant.rp.vz"] for r in rec], label="v_z")
        a.plot(tr, [math.hypot(r["plant.rp.vx"], r["plant.rp.vy"]) for r in rec], label="v_h")
        a.legend()
    a.set_xlabel("time [s]"); a.set_ylabel("[m/s]"); a.set_title("recovery velocities (RP frame)")
    for a in ax.flat:
        a.grid(True)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return True


def plot_actuators(rows: list[dict], path: Path) -> bool:
    """Closed attitude: the actuator commands, the pointing error and the commanded moments."""
    if "control.tvc_y" not in rows[0]:
        return False
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    t = [r["time"] for r in rows]
    deg = lambda k: [math.degrees(r[k]) for r in rows]  # noqa: E731
    fig, ax = plt.subplots(5, 1, figsize=(13, 15), sharex=True)
    ax[0].plot(t, deg("control.att.error"), label="pointing error")
    ax[0].set_ylabel("[deg]"); ax[0].set_yscale("symlog", linthresh=0.5); ax[0].set_title("attitude tracking")
    for k in ("tvc_y", "tvc_z"):
        ax[1].plot(t, deg(f"control.{k}"), label=k)
    ax[1].set_ylabel("[deg]"); ax[1].set_title("TVC (limit ±6°)")
    for k in ("fin_1", "fin_3"):
        ax[2].plot(t, deg(f"control.{k}"), label=f"{k} ({'pitch' if k == 'fin_1' else 'yaw'} pair)")
    ax[2].set_ylabel("[deg]"); ax[2].set_title("fins (limit ±20°)")
    for k in ("rcs_y", "rcs_z"):
        ax[3].plot(t, [r[f"control.{k}"] for r in rows], label=k)
    ax[3].set_title("cold-gas thrusters (−1..1)")
    for k in ("cmd_y", "cmd_z"):
        ax[4].plot(t, [r[f"control.moment.{k}"] / 1e3 for r in rows], label=f"commanded {k[-1]}")
        ax[4].plot(t, [r[f"control.moment.alloc_{k[-1]}"] / 1e3 for r in rows], "--", label=f"allocated {k[-1]}")
    ax[4].set_ylabel("[kN m]"); ax[4].set_yscale("symlog", linthresh=1.0); ax[4].set_title("moments")
    ax[4].set_xlabel("time [s]")
    for a in ax:
        a.grid(True)
        a.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return True


# The history columns report() and plot() read (a campaign samples only these).
REPORT_COLUMNS = ["plant.touchdown", "plant.altitude", "plant.mach", "plant.lp.vx", "plant.lp.vy", "plant.lp.vz",
                  "plant.propellant_mass", "plant.dynamic_pressure", "plant.heat_flux", "plant.mass",
                  *[f"plant.rp.{n}" for n in ("x", "y", "z", "vx", "vy", "vz")], "plant.pitch", "plant.yaw",
                  "plant.p", "plant.q", "plant.r", "guidance.phase", "guidance.separation_cmd", "guidance.thrust_cmd",
                  "guidance.plan.touchdown_time", "guidance.socp.solves", "guidance.socp.solve_time",
                  "guidance.socp.status", *[f"guidance.nav.{n}" for n in ("x", "y", "z", "vx", "vy", "vz")],
                  "guidance.nav.sigma_position", "guidance.nav.mass", "guidance.nav.active"]
PAD_NAMES = [f"{p}.{k}" for p in ("lp", "rp") for k in ("lat", "lon", "azimuth")]


# The FMUs a scenario may list under "fmus" (default: plant and guidance), by instance name; the
# master connects every output to the inputs of the same name (DESIGN.md §4).
FMU_FILES = {"plant": "RlvPlant.fmu", "guidance": "RlvGuidance.fmu", "control": "RlvControl.fmu"}
DEFAULT_FMUS = ["plant", "guidance"]


def components(scenario: dict, fmu_dir: Path) -> list:
    """The scenario's FMUs, loaded: "fmus" lists instance names of FMU_FILES (plant and guidance
    are required; "control" adds RlvControl for the plant's closed-attitude mode)."""
    names = scenario.get("fmus", DEFAULT_FMUS)
    unknown = [n for n in names if n not in FMU_FILES]
    if unknown or "plant" not in names or "guidance" not in names or len(set(names)) != len(names):
        raise MasterError(f"scenario \"fmus\" must list plant, guidance and optionally control, each once; got {names}")
    return [load(fmu_dir / FMU_FILES[n], n) for n in names]


@dataclass
class Flight:
    """A flown mission: the time history (one row per communication point), the wall clock of
    the loop and of the FMUs' fmi2DoStep within it, and the pads in effect."""
    rows: list
    wall_s: float
    dostep_s: float
    pads: dict


def fly(scenario: dict, fmu_dir: Path = FMU_DIR, log=None, columns: list | None = None, progress: bool = True,
        until=None) -> Flight:
    """Fly a scenario (its "parameters" applied to both FMUs, from "start_time" [s, default 0] to
    "stop_time" or touchdown, at "step_size"; "experiment_stop_time", default "stop_time", is the
    stop time declared to the FMUs, null for none). `columns`: the history columns to sample ("plant.x",
    "guidance.y"; default every output); `log`: an open file for both FMUs' log; `until`: a test on
    the latest row that ends the flight early. Raises MasterError for a bad scenario or missing
    FMU, and fmpy's exception when an FMU call fails."""
    h, stop = scenario["step_size"], scenario["stop_time"]
    t0 = float(scenario.get("start_time", 0.0))
    comps = components(scenario, fmu_dir)
    guidance = next(c for c in comps if c.name == "guidance")
    m = Master(comps, log=log)
    try:
        wall0 = time.perf_counter()
        # the stop time declared to fmi2SetupExperiment: the flight's own unless the scenario says
        # otherwise ("experiment_stop_time", null for an undefined one); the FMUs' flight must not
        # depend on it (DESIGN.md §4)
        m.initialize(scenario["parameters"], t0, scenario.get("experiment_stop_time", stop))
        want = set(columns) if columns is not None else None
        outs = [(c.name, Channel(c, [n for n, v in c.variables.items() if v.causality == "output"
                                     and (want is None or f"{c.name}.{n}" in want)])) for c in comps]

        def sample(t):
            row = {"time": t}
            for prefix, ch in outs:
                row.update({f"{prefix}.{k}": v for k, v in ch.get().items()})
            return row

        rows = [sample(t0)]
        bar = Progress(stop - t0, scenario.get("name", "mission")) if progress else None
        n = round((stop - t0) / h)
        for k in range(n):
            m.step(t0 + k * h, h)
            rows.append(sample(t0 + (k + 1) * h))
            if bar:
                bar.update((k + 1) * h, f"h={rows[-1]['plant.altitude'] / 1e3:6.2f} km")
            if rows[-1]["plant.touchdown"] or (until is not None and until(rows[-1])):
                break
        if bar:
            bar.done()
        wall = time.perf_counter() - wall0
        m.terminate()
    finally:
        m.close()
    pads = {n: float(scenario["parameters"].get(n, guidance.variables[n].start)) for n in PAD_NAMES}
    return Flight(rows, wall, m.dostep_s, pads)


def fly_and_write(scenario: dict, out: Path, fmu_dir: Path = FMU_DIR, quiet: bool = False) -> dict:
    """Fly a scenario and write <out>/history.csv, report.json, fmu.log and trajectory.png (the
    mission master's outputs); print the report unless `quiet`. Returns the report."""
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "fmu.log", "w") as log:
        f = fly(scenario, fmu_dir, log=log, progress=not quiet)
    with open(out / "history.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(f.rows[0]))
        w.writeheader()
        w.writerows(f.rows)
    r = report(f.rows, f.wall_s, scenario, f.pads)
    (out / "report.json").write_text(json.dumps(r, indent=2))
    written = [out / "history.csv", out / "report.json", out / "fmu.log"]
    if plot(f.rows, out / "trajectory.png"):
        written.append(out / "trajectory.png")
    if plot_actuators(f.rows, out / "actuators.png"):
        written.append(out / "actuators.png")
    if not quiet:
        print_report(r)
        print("\nwrote " + ", ".join(str(p) for p in written))
    return r


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", type=Path)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--step", type=float, default=None, help="communication step [s] (default: the scenario's)")
    ap.add_argument("--fmu-dir", type=Path, default=FMU_DIR)
    a = ap.parse_args(argv)
    scenario = json.loads(a.scenario.read_text())
    if a.step:
        scenario["step_size"] = a.step
    out = a.out or ROOT / "out" / a.scenario.stem
    try:
        r = fly_and_write(scenario, out, a.fmu_dir)
    except MasterError as e:
        print(f"run_mission: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # an FMU call failed (fmpy raises on status > Warning)
        print(f"run_mission: FMU call failed: {e}", file=sys.stderr)
        return 3
    if r["criteria_failures"]:
        print(f"run_mission: the vehicle did not land within the criteria: {'; '.join(r['criteria_failures'])}", file=sys.stderr)
        return 4
    return 0


if __name__ == "__main__":
    sys.exit(main())
