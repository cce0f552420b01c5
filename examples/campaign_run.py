"""One run of a dispersion campaign: a pure function of (resolved spec, run index) that flies the
run's scenario through the mission master and returns its row (and a thinned recovery track for the
plots). It never raises: a failed FMU call or any other error is the row's `error`."""
from __future__ import annotations

import hashlib
import math
import tempfile
import time
from pathlib import Path

from campaign_spec import run_scenario
from run_mission import ACTUATORS, REPORT_COLUMNS, fly, report

# Row columns before the drawn values; `step_times_ms` (every guidance step's solve time) is last.
OUTCOME = ["run", "error", "touchdown", "success", "precision", "success_failures", "precision_failures",
           "touchdown_time_s", "miss_m", "x_m", "y_m", "vz_m_s", "vh_m_s", "tilt_deg", "rate_deg_s",
           "propellant_left_kg", "max_q_Pa", "max_q_descent_Pa", "steps", "failed_or_rejected_steps",
           "solve_median_ms", "solve_max_ms", "nav_error_hs_m", "nav_error_td_m", "nav_error_td_horizontal_m",
           "nav_mass_error_td_kg", "wall_s", "dostep_s"]
# Closed attitude (RlvControl in the loop; empty otherwise): the pointing error per phase of the
# recovery (RMS, and the recovery burn's largest), the time each actuator spent at a position limit,
# the cold-gas impulse (run_mission.attitude_report).
ATTITUDE_PHASES = {"flip": "flip", "boostback": "boostback", "second flip": "second_flip", "ballistic coast": "ballistic_coast",
                   "recovery burn": "recovery_burn"}
ATTITUDE = [*(f"pointing_rms_deg_{k}" for k in ATTITUDE_PHASES.values()), "pointing_max_deg_recovery_burn",
            *(f"saturated_s_{k.replace(' ', '_')}" for k in ACTUATORS), "cold_gas_impulse_kN_s"]
# the controller's outputs the attitude columns are computed from
ATTITUDE_SOURCES = ["control.att.error", *ACTUATORS.values(), "control.rcs_y", "control.rcs_z"]
STEP_TIMES = "step_times_ms"
TRACK_EVERY_S = 0.5  # the recovery track keeps one point per this much flight time


def columns(spec: dict) -> list[str]:
    """The runs.csv header of a campaign."""
    return [*OUTCOME, *ATTITUDE, *sorted(spec.get("dispersions", {})), STEP_TIMES]


class WarningsOnly:
    """A log sink for the FMUs that keeps only what went wrong (warnings, discards, errors)."""

    def __init__(self):
        self.lines = []

    def write(self, line: str):
        if not line.startswith("[OK]"):
            self.lines.append(line.rstrip())


_MATERIALISED: dict[str, str] = {}


def materialise(fmus) -> Path:
    """A directory holding the loop's FMUs: `fmus` is such a directory already (one machine), or a
    {file name: bytes} mapping (scattered to a cluster's workers), written once per worker process."""
    if isinstance(fmus, (str, Path)):
        return Path(fmus)
    key = hashlib.sha256(b"".join(hashlib.sha256(fmus[k]).digest() for k in sorted(fmus))).hexdigest()
    if key not in _MATERIALISED:
        d = Path(tempfile.mkdtemp(prefix=f"rlv-fmus-{key[:8]}-"))
        for name, data in fmus.items():
            (d / name).write_bytes(data)
        _MATERIALISED[key] = str(d)
    return Path(_MATERIALISED[key])


def run(spec: dict, index: int, fmus) -> dict:
    """Fly run `index` of a resolved spec; returns {"row": ..., "track": [[t, x, y, z, v_z], ...]}."""
    wall0 = time.perf_counter()
    row = {k: "" for k in columns(spec)}
    row["run"] = index
    track = []
    log = WarningsOnly()
    try:
        scenario, drawn = run_scenario(spec, index)
        row.update(drawn)
        f = fly(scenario, materialise(fmus), log=log, columns=[*REPORT_COLUMNS, *ATTITUDE_SOURCES], progress=False)
        r = report(f.rows, f.wall_s, scenario, f.pads)
        td = r["touchdown"]
        g = r["guidance"]
        row.update({
            "touchdown": int(td is not None),
            "success": int(not r["success_failures"]),
            "precision": int(not r["criteria_failures"]),
            "success_failures": "; ".join(r["success_failures"]),
            "precision_failures": "; ".join(r["criteria_failures"]),
            "max_q_Pa": r["max_dynamic_pressure_Pa"],
            "max_q_descent_Pa": r["descent"]["max_dynamic_pressure_Pa"],
            "steps": g["steps"],
            "failed_or_rejected_steps": g["failed_or_rejected_steps"],
            "solve_median_ms": "" if g["median_step_solve_time_s"] is None else 1e3 * g["median_step_solve_time_s"],
            "solve_max_ms": "" if g["max_step_solve_time_s"] is None else 1e3 * g["max_step_solve_time_s"],
            "dostep_s": f.dostep_s,
            STEP_TIMES: " ".join(f"{1e3 * x:.3f}" for x in g["step_solve_times_s"]),
        })
        nav = r.get("navigation")
        if nav:
            hs, at_td = nav["at_h_s"], nav["at_touchdown"]
            row.update({"nav_error_hs_m": "" if hs is None else hs["position_m"], "nav_error_td_m": at_td["position_m"],
                        "nav_error_td_horizontal_m": at_td["horizontal_m"], "nav_mass_error_td_kg": at_td["mass_kg"]})
        att = r.get("attitude_control")
        if att:
            for phase, key in ATTITUDE_PHASES.items():
                if phase in att["error_by_phase"]:
                    row[f"pointing_rms_deg_{key}"] = att["error_by_phase"][phase]["rms_deg"]
            if "recovery burn" in att["error_by_phase"]:
                row["pointing_max_deg_recovery_burn"] = att["error_by_phase"]["recovery burn"]["max_deg"]
            row.update({f"saturated_s_{k.replace(' ', '_')}": v for k, v in att["saturated_s"].items()})
            row["cold_gas_impulse_kN_s"] = att["cold_gas_impulse_N_s"] / 1e3
        end = f.rows[-1]
        if td is not None:
            row.update({"touchdown_time_s": td["time_s"], "miss_m": td["miss_m"], "vz_m_s": td["vz_m_s"],
                        "vh_m_s": td["vh_m_s"], "tilt_deg": td["tilt_deg"], "rate_deg_s": td["rate_deg_s"],
                        "propellant_left_kg": td["propellant_left_kg"]})
        else:
            row["propellant_left_kg"] = end["plant.propellant_mass"]
        row["x_m"], row["y_m"] = end["plant.rp.x"], end["plant.rp.y"]
        next_t = -math.inf
        for x in f.rows:
            if x["guidance.phase"] >= 6 and x["time"] >= next_t - 1e-9:
                track.append([x["time"], x["plant.rp.x"], x["plant.rp.y"], x["plant.rp.z"], x["plant.rp.vz"]])
                next_t = x["time"] + TRACK_EVERY_S
        if track and track[-1][0] != end["time"]:
            track.append([end["time"], end["plant.rp.x"], end["plant.rp.y"], end["plant.rp.z"], end["plant.rp.vz"]])
    except Exception as e:  # noqa: BLE001 (a run's failure is its result, never the campaign's)
        why = " | ".join(ln for ln in log.lines if ln.startswith(("[Error]", "[Fatal]", "[Discard]")))[-600:]
        row.update({"error": f"{type(e).__name__}: {e}" + (f" | FMU log: {why}" if why else ""), "touchdown": 0,
                    "success": 0, "precision": 0})
    row["wall_s"] = time.perf_counter() - wall0
    return {"row": row, "track": track}
