"""The campaign report from DIR/runs.csv: DIR/summary.json, DIR/report.md and the plots (touchdown
scatter, histograms, solve times, the worst runs' trajectories)."""
from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from run_mission import SUCCESS

# the touchdown quantities with percentiles in the report: (column, label)
QUANTITIES = [("miss_m", "miss [m]"), ("vz_m_s", "v_z [m/s]"), ("vh_m_s", "v_h [m/s]"), ("tilt_deg", "tilt [deg]"),
              ("rate_deg_s", "|ω| [deg/s]"), ("propellant_left_kg", "propellant margin [kg]")]
# the navigation's errors (runs flown on the onboard navigation only): (column, label)
NAV_QUANTITIES = [("nav_error_hs_m", "navigation position error at h_s [m]"), ("nav_error_td_m", "navigation position error at touchdown [m]"),
                  ("nav_error_td_horizontal_m", "its horizontal part [m]"), ("nav_mass_error_td_kg", "mass estimate error at touchdown [kg]")]
# closed attitude (runs with RlvControl in the loop only): (column, label)
ATTITUDE_QUANTITIES = [("pointing_rms_deg_flip", "pointing error RMS, flip [deg]"), ("pointing_rms_deg_boostback", "pointing error RMS, boostback [deg]"),
                       ("pointing_rms_deg_second_flip", "pointing error RMS, second flip [deg]"),
                       ("pointing_rms_deg_ballistic_coast", "pointing error RMS, ballistic coast [deg]"),
                       ("pointing_rms_deg_recovery_burn", "pointing error RMS, recovery burn [deg]"),
                       ("pointing_max_deg_recovery_burn", "pointing error max, recovery burn [deg]"),
                       ("saturated_s_tvc", "TVC at a limit [s]"), ("saturated_s_fins", "fins at a limit [s]"),
                       ("saturated_s_cold_gas", "cold gas at a limit [s]"), ("cold_gas_impulse_kN_s", "cold-gas impulse [kN s]")]
PERCENTILES = (50, 95, 99)
WORST = 10
Z95 = 1.959963984540054  # two-sided 95 % normal quantile


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval for k successes in n trials (Wilson 1927)."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z / den * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (max(0.0, centre - half), min(1.0, centre + half))


def percentile(xs: list[float], q: float) -> float | None:
    """The q-th percentile, linear between order statistics (numpy's default); None for no data."""
    return float(np.percentile(xs, q)) if xs else None


def complete_lines(path: Path, header: list[str]) -> dict[int, list[str]]:
    """The complete lines of a runs.csv by run index, the first of a run kept: a line cut short by
    an interrupted write (too few cells, or no run index) is dropped."""
    out: dict[int, list[str]] = {}
    if not path.exists():
        return out
    with open(path, newline="") as f:
        r = csv.reader(f)
        if next(r, None) != header:
            raise ValueError(f"{path}: its columns differ from this campaign's")
        for cells in r:
            if len(cells) == len(header) and cells[0].isdigit():
                out.setdefault(int(cells[0]), cells)
    return out


def read_rows(path: Path, header: list[str]) -> list[dict]:
    """The complete rows of a runs.csv (`complete_lines`), parsed: numbers as floats, empty cells
    as None."""
    rows = []
    for _, cells in sorted(complete_lines(path, header).items()):
        row = {}
        for k, v in zip(header, cells):
            if k in ("error", "success_failures", "precision_failures", "step_times_ms"):
                row[k] = v
            elif v == "":
                row[k] = None
            else:
                try:
                    row[k] = float(v)
                except ValueError:
                    row[k] = v
        row["run"] = int(row["run"])
        rows.append(row)
    return rows


def causes(row: dict) -> list[str]:
    """Why a run misses the success criteria: 'error', 'no touchdown' or the criteria's names."""
    if row["error"]:
        return ["error"]
    if not row["touchdown"]:
        return ["no touchdown"]
    return [c.split(" ")[0] if not c.startswith("propellant") else "propellant" for c in row["success_failures"].split("; ") if c]


def severity(row: dict) -> float:
    """How far a run is from success: the largest ratio of a criterion's excess to its limit
    (inf for an error or no touchdown; negative margins for a success)."""
    if row["error"] or not row["touchdown"]:
        return math.inf
    worst = -math.inf
    for k, (lo, hi) in SUCCESS.items():
        v = row[k]
        if hi is not None:
            worst = max(worst, (v - hi) / max(abs(hi), 1.0))
        if lo is not None:
            worst = max(worst, (lo - v) / max(abs(lo), 1.0))
    if row["propellant_left_kg"] is not None and row["propellant_left_kg"] < 0:
        worst = max(worst, 1.0)
    return worst


def spread(rows: list[dict], quantities: list[tuple[str, str]]) -> dict:
    """Per quantity (column, label) the percentiles, min and max over the rows that have it."""
    out = {}
    for col, _ in quantities:
        xs = [r[col] for r in rows if r.get(col) is not None]
        out[col] = {**{f"p{q}": percentile(xs, q) for q in PERCENTILES}, "min": min(xs) if xs else None, "max": max(xs) if xs else None}
    return out


def spread_table(title: str, quantities: list[tuple[str, str]], spreads: dict, digits: int = 2) -> list[str]:
    """The markdown lines of a `spread` table."""
    L = ["", title, "", "| quantity | min | p50 | p95 | p99 | max |", "|---|---|---|---|---|---|"]
    for col, label in quantities:
        p = spreads[col]
        L.append(f"| {label} | " + " | ".join(fmt(p[k], digits) for k in ("min", "p50", "p95", "p99", "max")) + " |")
    return L


def summarise(spec: dict, rows: list[dict], replay_cmd: str, elapsed_s: float | None, workers: int | None) -> dict:
    n = len(rows)
    step_times = [float(x) for r in rows if r["step_times_ms"] for x in r["step_times_ms"].split()]
    ok = [r for r in rows if not r["error"]]
    out = {"campaign": spec["name"], "spec_file": spec.get("spec_file"), "start": spec["start"], "seed": spec["seed"],
           "runs_planned": spec["runs"], "runs": n, "errors": sum(1 for r in rows if r["error"]),
           "no_touchdown": sum(1 for r in ok if not r["touchdown"])}
    for crit in ("success", "precision"):
        k = sum(1 for r in rows if r[crit])
        lo, hi = wilson(k, n)
        out[crit] = {"count": k, "rate": k / n if n else None, "wilson95": [lo, hi]}
    td = [r for r in ok if r["touchdown"]]
    out["percentiles"] = spread(td, QUANTITIES)
    navigated = [r for r in td if r.get("nav_error_td_m") is not None]
    out["navigation_percentiles"] = spread(navigated, NAV_QUANTITIES) if navigated else {}
    closed = [r for r in ok if r.get("cold_gas_impulse_kN_s") is not None]
    out["attitude_percentiles"] = spread(closed, ATTITUDE_QUANTITIES) if closed else {}
    out["guidance_step_solve_time_ms"] = {**{f"p{q}": percentile(step_times, q) for q in PERCENTILES},
                                          "max": max(step_times) if step_times else None, "steps": len(step_times)}
    groups: dict[str, list[int]] = {}
    for r in rows:
        if not r["success"]:
            for c in causes(r):
                groups.setdefault(c, []).append(r["run"])
    out["failure_causes"] = {c: {"runs": len(v), "examples": v[:10]} for c, v in sorted(groups.items(), key=lambda kv: -len(kv[1]))}
    errors: dict[str, int] = {}
    for r in rows:
        if r["error"]:
            key = r["error"].split(" | ")[0][:160]
            errors[key] = errors.get(key, 0) + 1
    out["errors_by_message"] = errors
    worst = sorted(rows, key=lambda r: (-severity(r), r["run"]))[:WORST]
    out["worst_runs"] = [{"run": r["run"], "severity": None if math.isinf(severity(r)) else severity(r),
                          "why": r["error"] or r["success_failures"] or "success",
                          "replay": replay_cmd.format(run=r["run"])} for r in worst]
    wall = sum(r["wall_s"] for r in rows if r["wall_s"])
    dostep = sum(r["dostep_s"] for r in ok if r["dostep_s"])
    wall_ok = sum(r["wall_s"] for r in ok if r["wall_s"])
    out["throughput"] = {
        "mean_run_wall_s": wall / n if n else None,
        "runs_per_hour_per_core": 3600.0 * n / wall if wall else None,
        "share_outside_fmi2DoStep": 1.0 - dostep / wall_ok if wall_ok else None,
        "campaign_elapsed_s": elapsed_s,
        "workers": workers,
    }
    return out


def fmt(x, d=2):
    return "n/a" if x is None else f"{x:.{d}f}"


def markdown(s: dict) -> str:
    L = [f"# Campaign {s['campaign']}", "",
         f"Spec `{s['spec_file']}`, start `{s['start']}`, seed {s['seed']}: {s['runs']} of {s['runs_planned']} runs done, "
         f"{s['errors']} failed to run, {s['no_touchdown']} without a touchdown.", "",
         "| criterion | runs met | rate | 95 % interval (Wilson) |", "|---|---|---|---|"]
    for crit, what in (("success", "success (spec/plant.md §11: 10 m, v_z ∈ [−2, 0], v_h ≤ 1 m/s, tilt ≤ 5°, |ω| ≤ 5°/s)"),
                       ("precision", "precision (DESIGN.md §8: 1 m, |v_z| ≤ 1, v_h ≤ 0.5 m/s, tilt ≤ 2°)")):
        c = s[crit]
        L.append(f"| {what} | {c['count']} / {s['runs']} | {fmt(100 * c['rate'] if c['rate'] is not None else None, 1)} % | "
                 f"[{100 * c['wilson95'][0]:.1f} %, {100 * c['wilson95'][1]:.1f} %] |")
    L += spread_table("Touchdown quantities over the runs that touched down:", QUANTITIES, s["percentiles"])
    if s.get("navigation_percentiles"):
        L += spread_table("The onboard navigation's errors against the truth (runs flown on it):", NAV_QUANTITIES, s["navigation_percentiles"], 3)
    if s.get("attitude_percentiles"):
        L += spread_table("Closed attitude (RlvControl in the loop), over the runs flown (to touchdown or the end):", ATTITUDE_QUANTITIES,
                          s["attitude_percentiles"])
    g = s["guidance_step_solve_time_ms"]
    L += ["", f"Guidance step solve time over all {g['steps']} steps: median {fmt(g['p50'], 1)} ms, p95 {fmt(g['p95'], 1)} ms, "
          f"p99 {fmt(g['p99'], 1)} ms, max {fmt(g['max'], 1)} ms (DESIGN.md §9 budget: median ≤ 50 ms, p99 ≤ 150 ms).", ""]
    t = s["throughput"]
    L += [f"Throughput: {fmt(t['runs_per_hour_per_core'], 0)} runs per hour per core (mean run {fmt(t['mean_run_wall_s'], 1)} s); "
          f"{fmt(100 * t['share_outside_fmi2DoStep'] if t['share_outside_fmi2DoStep'] is not None else None, 1)} % of a run's "
          f"wall clock outside the FMUs' fmi2DoStep.", ""]
    L += ["## Failures by cause", ""]
    if s["failure_causes"]:
        L += ["| cause | runs | examples |", "|---|---|---|"]
        L += [f"| {c} | {v['runs']} | {', '.join(map(str, v['examples']))} |" for c, v in s["failure_causes"].items()]
    else:
        L.append("Every run met the success criteria.")
    if s["errors_by_message"]:
        L += ["", "Runs that failed to run, by message:", ""]
        L += [f"- {n} × `{m}`" for m, n in s["errors_by_message"].items()]
    L += ["", f"## The {len(s['worst_runs'])} worst runs", "", "| run | why | replay |", "|---|---|---|"]
    L += [f"| {w['run']} | {w['why']} | `{w['replay']}` |" for w in s["worst_runs"]]
    L += ["", "Plots: `touchdown_scatter.png`, `touchdown_histograms.png`, `solve_time.png`, `worst_trajectories.png`.", ""]
    return "\n".join(L)


def plots(out: Path, rows: list[dict], s: dict) -> list[Path]:
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no campaign plots", file=sys.stderr)
        return []
    written = []
    td = [r for r in rows if not r["error"] and r["touchdown"]]
    fig, ax = plt.subplots(1, 2, figsize=(13, 6))
    for a, lim in zip(ax, (12.0, None)):
        for ok, c, lab in ((1, "tab:green", "success"), (0, "tab:red", "miss")):
            pts = [r for r in td if bool(r["success"]) == bool(ok)]
            a.scatter([r["x_m"] for r in pts], [r["y_m"] for r in pts], s=12, c=c, label=f"{lab} ({len(pts)})")
        for rad, ls in ((1.0, "-"), (10.0, "--")):
            th = [2 * math.pi * i / 200 for i in range(201)]
            a.plot([rad * math.cos(t) for t in th], [rad * math.sin(t) for t in th], "k" + ls, lw=0.8, label=f"{rad:g} m")
        a.set_aspect("equal")
        a.set_xlabel("RP x [m]"); a.set_ylabel("RP y [m]"); a.grid(True)
        if lim:
            a.set_xlim(-lim, lim); a.set_ylim(-lim, lim); a.set_title("touchdown points (RP frame), ±12 m")
        else:
            a.set_title("touchdown points (RP frame), all")
    ax[0].legend(loc="upper right", fontsize=8)
    fig.suptitle(f"{s['campaign']}: {len(td)} touchdowns of {len(rows)} runs")
    fig.tight_layout(); p = out / "touchdown_scatter.png"; fig.savefig(p, dpi=90); plt.close(fig); written.append(p)

    fig, ax = plt.subplots(2, 2, figsize=(12, 8))
    for a, (col, label, lims) in zip(ax.flat, (("vz_m_s", "v_z [m/s]", (-2.0, 0.0)), ("vh_m_s", "v_h [m/s]", (1.0,)),
                                               ("tilt_deg", "tilt [deg]", (5.0,)), ("propellant_left_kg", "propellant margin [kg]", (0.0,)))):
        xs = [r[col] for r in td if r[col] is not None]
        if xs:
            a.hist(xs, bins=30, color="tab:blue")
        for v in lims:
            a.axvline(v, color="tab:red", ls="--", lw=1)
        a.set_xlabel(label); a.set_ylabel("runs"); a.grid(True)
    fig.suptitle(f"{s['campaign']}: touchdown distributions (red: success limits)")
    fig.tight_layout(); p = out / "touchdown_histograms.png"; fig.savefig(p, dpi=90); plt.close(fig); written.append(p)

    fig, a = plt.subplots(figsize=(8, 5))
    st = [float(x) for r in rows if r["step_times_ms"] for x in r["step_times_ms"].split()]
    if st:
        a.hist(st, bins=60, color="tab:blue")
    for v, lab in ((50.0, "median budget"), (150.0, "p99 budget")):
        a.axvline(v, color="tab:red", ls="--", lw=1, label=lab)
    a.set_xlabel("guidance step solve time [ms]"); a.set_ylabel("steps"); a.legend(); a.grid(True)
    a.set_title(f"{s['campaign']}: {len(st)} guidance steps")
    fig.tight_layout(); p = out / "solve_time.png"; fig.savefig(p, dpi=90); plt.close(fig); written.append(p)

    fig, ax = plt.subplots(1, 2, figsize=(13, 6))
    for w in s["worst_runs"]:
        track = out / "tracks" / f"run_{w['run']:05d}.csv"
        if not track.exists():
            continue
        with open(track, newline="") as f:
            pts = [[float(v) for v in line] for line in list(csv.reader(f))[1:]]
        if not pts:
            continue
        ax[0].plot([q[1] for q in pts], [q[3] / 1e3 for q in pts], lw=1, label=f"run {w['run']}")
        ax[1].plot([q[1] for q in pts], [q[2] for q in pts], lw=1)
        ax[1].plot(pts[-1][1], pts[-1][2], "kx")
    ax[0].set_xlabel("RP x [m]"); ax[0].set_ylabel("height [km]"); ax[0].set_title("worst runs: recovery, x vs height")
    ax[1].set_xlabel("RP x [m]"); ax[1].set_ylabel("RP y [m]"); ax[1].set_title("worst runs: ground track (x: end)")
    for a in ax:
        a.grid(True)
    if s["worst_runs"]:
        ax[0].legend(fontsize=7)
    fig.tight_layout(); p = out / "worst_trajectories.png"; fig.savefig(p, dpi=90); plt.close(fig); written.append(p)
    return written


def write(out: Path, spec: dict, rows: list[dict], replay_cmd: str, elapsed_s=None, workers=None) -> dict:
    s = summarise(spec, rows, replay_cmd, elapsed_s, workers)
    (out / "summary.json").write_text(json.dumps(s, indent=2))
    (out / "report.md").write_text(markdown(s))
    plots(out, rows, s)
    return s
