#!/usr/bin/env python3
"""Fly a recovery mission closed-loop: RlvPlant + RlvGuidance through fmpy.

    python examples/run_mission.py examples/scenarios/rtls.json [--out out/rtls] [--step 0.01]

Writes <out>/history.csv (every plant and guidance output at every communication point),
<out>/report.json and <out>/trajectory.png, and prints the mission report.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

from fmi_master import Master, MasterError, Progress, load

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "target" / "fmu"


def report(rows: list[dict], wall: float, scenario: dict) -> dict:
    last = rows[-1]
    touchdown = next((r for r in rows if r.get("plant.touchdown")), None)
    r = {
        "scenario": scenario.get("name"),
        "communication_step_s": scenario["step_size"],
        "simulated_time_s": last["time"],
        "wall_clock_s": round(wall, 3),
        "max_altitude_m": max(x["plant.altitude"] for x in rows),
        "max_dynamic_pressure_Pa": max(x["plant.dynamic_pressure"] for x in rows),
        "max_heat_flux_W_m2": max(x["plant.heat_flux"] for x in rows),
        "final_mass_kg": last["plant.mass"],
        "touchdown": None,
    }
    if touchdown:
        r["touchdown"] = {
            "time_s": touchdown["time"],
            "miss_m": (touchdown["plant.rp.x"] ** 2 + touchdown["plant.rp.y"] ** 2) ** 0.5,
            "vz_m_s": touchdown["plant.rp.vz"],
            "vh_m_s": (touchdown["plant.rp.vx"] ** 2 + touchdown["plant.rp.vy"] ** 2) ** 0.5,
            "tilt_deg": abs(90.0 - math.degrees(touchdown["plant.pitch"])),
            "propellant_left_kg": touchdown["plant.propellant_mass"],
            "t_f_s": scenario["parameters"].get("t_f"),
        }
    solves = [x["guidance.socp.solve_time"] for x in rows if x["guidance.phase"] == 6 and x["guidance.socp.solve_time"] > 0]
    r["guidance"] = {
        "solves": int(last["guidance.socp.solves"]),
        "median_step_solve_time_s": sorted(solves)[len(solves) // 2] if solves else None,
        "max_step_solve_time_s": max(solves) if solves else None,
    }
    return r


def print_report(r: dict):
    print(f"\n=== Mission report: {r['scenario']} ===")
    print(f"simulated {r['simulated_time_s']:.2f} s at h = {r['communication_step_s']} s in {r['wall_clock_s']:.2f} s wall clock")
    print(f"max altitude {r['max_altitude_m'] / 1e3:.2f} km, max Q {r['max_dynamic_pressure_Pa'] / 1e3:.2f} kPa, "
          f"max heat flux {r['max_heat_flux_W_m2'] / 1e3:.2f} kW/m2, final mass {r['final_mass_kg']:.1f} kg")
    td = r["touchdown"]
    if td:
        print(f"touchdown at {td['time_s']:.2f} s (t_f {td['t_f_s']} s): miss {td['miss_m']:.2f} m, v_z {td['vz_m_s']:.2f} m/s, "
              f"v_h {td['vh_m_s']:.2f} m/s, tilt {td['tilt_deg']:.2f}°, propellant left {td['propellant_left_kg']:.0f} kg")
    else:
        print("touchdown: not reached")
    g = r["guidance"]
    if g["median_step_solve_time_s"] is not None:
        print(f"guidance: {g['solves']} SOCPs, step solve time median {g['median_step_solve_time_s'] * 1e3:.1f} ms, max {g['max_step_solve_time_s'] * 1e3:.1f} ms")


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
    out.mkdir(parents=True, exist_ok=True)
    h, stop = scenario["step_size"], scenario["stop_time"]
    try:
        plant = load(a.fmu_dir / "RlvPlant.fmu", "plant")
        guidance = load(a.fmu_dir / "RlvGuidance.fmu", "guidance")
        m = Master([plant, guidance])
        m.initialize(scenario["parameters"], 0.0, stop)
        p_out = [n for n, v in plant.variables.items() if v.causality == "output"]
        g_out = [n for n, v in guidance.variables.items() if v.causality == "output"]

        def sample(t):
            row = {"time": t}
            row.update({f"plant.{k}": v for k, v in plant.get(p_out).items()})
            row.update({f"guidance.{k}": v for k, v in guidance.get(g_out).items()})
            return row

        rows = [sample(0.0)]
        bar = Progress(stop, scenario.get("name", "mission"))
        n = round(stop / h)
        for k in range(n):
            t = k * h
            m.step(t, h)
            rows.append(sample((k + 1) * h))
            bar.update((k + 1) * h, f"h={rows[-1]['plant.altitude'] / 1e3:6.2f} km")
            if rows[-1]["plant.touchdown"]:
                break
        wall = bar.done()
        m.terminate()
    except MasterError as e:
        print(f"run_mission: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # an FMU call failed (fmpy raises on status > Warning)
        print(f"run_mission: FMU call failed: {e}", file=sys.stderr)
        return 3
    with open(out / "history.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    r = report(rows, wall, scenario)
    (out / "report.json").write_text(json.dumps(r, indent=2))
    written = [out / "history.csv", out / "report.json"]
    if plot(rows, out / "trajectory.png"):
        written.append(out / "trajectory.png")
    print_report(r)
    print("\nwrote " + ", ".join(str(p) for p in written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
