#!/usr/bin/env python3
"""DESCENDO's SOCP 1 written independently in cvxpy from spec/descendo.md §3–§4, and a timing of
cvxpy + ECOS / cvxpy + Clarabel against Clarabel-rs on identical problem data.

    python examples/descendo_cvxpy.py [--nodes 25 50 100] [--runs 5]

For each N, `cargo run --example dump_socp` writes SOCP 1 and the first SOCP 2 of the RTLS state
at h_s (Clarabel standard form, SOCP 1 also as physical data) with Clarabel-rs's solution and its
build + setup + solve time. This script then times, end to end (problem construction, cvxpy's
canonicalisation, solve; best of --runs):
  * the independent models of SOCP 1 and SOCP 2 (`socp1_model`, `socp2_model`) with ECOS and Clarabel;
  * the dumped standard-form data of SOCP 1 and SOCP 2 (x free, b − A x ∈ K) with ECOS and Clarabel;
and prints them beside Clarabel-rs, with a guidance step estimated as SOCP 1 + NP × SOCP 2 (NP = 3).
tests/test_descendo_cross_solver.py uses the two models for the fuel cross-check.
"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
# Scaling for conditioning only (the same physics in any units): 1 km, 10 s.
L, TS = 1000.0, 10.0
V, A = L / TS, L / TS / TS
# The independent models are solved at Clarabel-rs's own tolerances (spec/descendo.md §10: 1e-6).
# At ECOS's 1e-8 defaults the SOCP 2 model stalls at iteration 19 as "optimal_inaccurate", with the
# same objective.
# ECOS's gap tolerances at 1e-5: on the DRL SOCP 2 (with the lift slope CN_α − CA of the steering
# bounds) it stalls at a relative gap of ≈ 2e-6 and reports "optimal_inaccurate" at 1e-6, with the
# objective it reaches at 1e-5 (3.663197 against Clarabel.rs's 3.662988); the comparisons are to 1e-3.
TOLERANCES = {"ECOS": {"abstol": 1e-5, "reltol": 1e-5, "feastol": 1e-6},
              "CLARABEL": {"tol_gap_abs": 1e-6, "tol_gap_rel": 1e-6, "tol_feas": 1e-6}}


def lossless_landing(ph: dict, drag, cos_tilt, lift=None, nu=None, node_constraints=None):
    """The parts SOCP 1 and SOCP 2 share (spec/descendo.md §3–§4): state r, v (scaled),
    z = ln(m/m0), thrust acceleration w and its bound σ; initial state; first-order-hold dynamics
    with the total acceleration w + ℓ + g + drag(k) (+ ν[k] on the velocity); r[N] = 0,
    v_h[N] = 0, w_h[N] = 0; per node ‖w‖ ≤ σ, the linearised upper and second-order lower thrust
    bounds about the mass expansion, the mass bounds, σ cos θ_k ≤ w_z with cos θ_k = cos_tilt(k);
    the stage's own per-node constraints `node_constraints(k, x)` → (after the tilt cone, after the
    mass bounds); the thrust-rate limit. Returns
    (variables, constraints, Δt scaled)."""
    import cvxpy as cp
    n = ph["nodes"]
    dt = (ph["tf"] - ph["t0"]) / (n - 1)
    h = dt / TS
    alpha = V / (ph["isp"] * ph["g0"])               # z' = −α σ in scaled units
    g = np.array([0.0, 0.0, -ph["g0"] / A])
    m0 = ph["mass"]
    rho1, rho2 = ph["thrust_min"] / m0, ph["thrust_max"] / m0
    a_si = 1.0 / (ph["isp"] * ph["g0"])
    x = {"r": cp.Variable((n, 3)), "v": cp.Variable((n, 3)), "z": cp.Variable(n), "w": cp.Variable((n, 3)), "sigma": cp.Variable(n)}
    r, v, z, w, sigma = x["r"], x["v"], x["z"], x["w"], x["sigma"]

    def acc(k):  # total acceleration, affine in the node's variables
        return (w[k] + lift[k] if lift is not None else w[k]) + g + drag(k, r, v, z)

    cons = [r[0] == np.array(ph["r0"]) / L, v[0] == np.array(ph["v0"]) / V, z[0] == 0]
    for k in range(n - 1):
        # first-order hold on the acceleration, exact for linear dynamics (spec §3)
        dv = h / 2 * (acc(k) + acc(k + 1)) + (nu[k] if nu is not None else 0)
        cons += [v[k + 1] == v[k] + dv,
                 r[k + 1] == r[k] + h / 2 * (v[k] + v[k + 1]) - h * h / 12 * (acc(k + 1) - acc(k)),
                 z[k + 1] == z[k] - alpha * h / 2 * (sigma[k] + sigma[k + 1])]
    cons += [r[n - 1] == 0, v[n - 1, 0] == 0, v[n - 1, 1] == 0, w[n - 1, 0] == 0, w[n - 1, 1] == 0]
    z_min = math.log(ph["dry_mass"] / m0)
    on = ph.get("burns") or [True] * n
    for k in range(n):
        if not on[k]:
            cons += [w[k] == 0, sigma[k] == 0]      # a coast (spec §7): engine off
            continue
        t_plus, t_minus = burn_time(on, k, dt)
        z_lo = max(math.log(max(1 - a_si * rho2 * t_plus, 1e-9)), z_min)
        z_hi = math.log(max(1 - a_si * rho1 * t_minus, 1e-9))
        z_e = min(max(ph["z_expansion"][k], z_lo), max(z_hi, z_lo))
        mu1, mu2 = rho1 * math.exp(-z_e) / A, rho2 * math.exp(-z_e) / A
        d = z[k] - z_e
        cons += [cp.norm(w[k]) <= sigma[k],
                 sigma[k] <= mu2 * (1 - d),                       # upper thrust bound, linearised
                 sigma[k] * cos_tilt(k) <= w[k, 2]]               # thrust within the tilt cone
        stage_first, stage_last = node_constraints(k, x) if node_constraints is not None else ([], [])
        cons += stage_first
        if mu1 > 0:
            cons.append(mu1 * (1 - d + cp.square(d) / 2) <= sigma[k])   # lower bound, 2nd-order
        if k > 0:
            cons += [z[k] >= z_lo, z[k] <= z_hi]
        cons += stage_last
    if math.isfinite(ph["thrust_rate_max"]):
        wdot = ph["thrust_rate_max"] / m0 * dt / A
        cons += [cp.norm(w[k + 1] - w[k]) <= wdot for k in range(n - 1)]
    return x, cons, h


def burn_time(on: list, k: int, dt: float) -> tuple[float, float]:
    """Burn time by node k for the mass bounds with coast arcs (spec/descendo.md §7, t⁺/t⁻): the
    trapezoidal mass update z[j+1] = z[j] − αΔt/2 (σ[j] + σ[j+1]) burns a whole interval between two
    burning nodes and half of one across a window's edge. t⁺ counts all of that, the most the engine
    can have burnt by node k (for the lower mass bound); t⁻, for the upper bound, drops both halves
    at each ignition after a coast, where the node before the burn has σ = 0 and the thrust can be
    anywhere down to T_min."""
    full = sum(1 for j in range(k) if on[j] and on[j + 1])
    edges = sum(1 for j in range(k) if on[j] != on[j + 1])
    ignitions = sum(1 for j in range(k) if not on[j] and on[j + 1])
    return (full + 0.5 * edges) * dt, max(0.0, (full + 0.5 * (edges - 2 * ignitions)) * dt)


def socp1_model(ph: dict):
    """The lossless-convexified fuel-optimal problem of spec/descendo.md §4 with fixed t_f, the
    frozen drag d[k] = −κ[k] v[k], −v_relax ≤ v_z[N] ≤ 0 and the stage above the ground, r_z ≥ 0.
    Returns (problem, variables)."""
    import cvxpy as cp
    kappa = np.array(ph["kappa"]) * TS
    x, cons, _ = lossless_landing(ph, lambda k, r, v, z: -kappa[k] * v[k], lambda k: math.cos(ph["tilt_max"]))
    vz = x["v"][ph["nodes"] - 1, 2]
    cons += [vz <= 0, vz >= -ph["v_relax"] / V, x["r"][1:-1, 2] >= 0]
    return cp.Problem(cp.Minimize(-x["z"][-1] - ph["w_vz"] * vz), cons), x


def socp2_model(ph: dict):
    """One successive-convexification pass (spec/descendo.md §5, with our aerodynamic steering and
    incidence limit, socp.rs): drag affine about the previous iterate, d = c0 + Jv v + jz z + jh r_z;
    v_z[N] = −v_td; virtual control ν in the velocity update with an L1 penalty; the trust region
    ‖(w − w*, ℓ − ℓ*)‖ ≤ η penalised with w_eta; the flight-path cone; thrust within the incidence
    limit of the retrograde direction u where given, the tilt cone widened to admit it; steering
    ℓ ⊥ u, ‖ℓ‖ ≤ R. Returns (problem, variables)."""
    import cvxpy as cp
    n = ph["nodes"]
    dr = ph["drag"]
    c0, jv = np.array(dr["c0"]) / A, np.array(dr["jv"]) * TS
    jz, jh = np.array(dr["jz"]) / A, np.array(dr["jh"]) * L / A
    lift, eta, nu = cp.Variable((n, 3)), cp.Variable(n), cp.Variable((n - 1, 3))

    def cos_tilt(k):
        u = ph["incidence"][k]
        if u is None:
            return math.cos(ph["tilt_max"])
        return math.cos(min(max(ph["tilt_max"], math.acos(u[2]) + math.acos(ph["incidence_cos"])), math.pi / 2))

    w_ref, l_ref = np.array(ph["w_ref"]) / A, np.array(ph["l_ref"]) / A

    def node_constraints(k, x):
        r, w = x["r"], x["w"]
        first = [cp.norm(cp.hstack([w[k] - w_ref[k], lift[k] - l_ref[k]])) <= eta[k],   # trust region
                 cp.norm(r[k, :2]) <= ph["cone_tan"] * r[k, 2]]                          # flight-path cone
        u = ph["incidence"][k]
        last = [] if u is None else [cp.norm(w[k]) * ph["incidence_cos"] <= np.array(u) @ w[k]]
        (ul, radius) = ph["lift"][k]
        last += [np.array(ul) @ lift[k] == 0, cp.norm(lift[k]) <= radius / A] if radius > 0 else [lift[k] == 0]
        return first, last

    x, cons, h = lossless_landing(ph, lambda k, r, v, z: c0[k] + jv[k] @ v[k] + jz[k] * z[k] + jh[k] * r[k, 2], cos_tilt,
                                  lift=lift, nu=nu, node_constraints=node_constraints)
    cons.append(x["v"][n - 1, 2] == -ph["v_td"] / V)
    obj = cp.Minimize(-x["z"][-1] + ph["w_eta"] * h * cp.sum(eta) + ph["w_nu"] * cp.sum(cp.abs(nu)))
    return cp.Problem(obj, cons), {**x, "lift": lift, "nu": nu}


def propellant(ph: dict, z_final: float) -> float:
    return ph["mass"] * (1.0 - math.exp(z_final))


def standard_form_model(p: dict):
    """The dumped (q, A, b, cones) as a cvxpy problem: min qᵀx s.t. b − A x ∈ K."""
    import cvxpy as cp
    import scipy.sparse as sp
    a = sp.csc_matrix((p["A"]["nzval"], p["A"]["rowval"], p["A"]["colptr"]), shape=(p["m"], p["n"]))
    b, q = np.array(p["b"]), np.array(p["q"])
    x = cp.Variable(p["n"])
    s = b - a @ x
    cons, row = [], 0
    for kind, dim in p["cones"]:
        blk = s[row:row + dim]
        cons.append(blk == 0 if kind == "zero" else blk >= 0 if kind == "nonneg" else cp.SOC(blk[0], blk[1:]))
        row += dim
    return cp.Problem(cp.Minimize(q @ x), cons), x


def timed(build, solver: str, runs: int):
    """Best end-to-end time, best solver-only time (the solver's own report), the last result."""
    best, best_solve, out = math.inf, math.inf, None
    for _ in range(runs):
        t0 = time.perf_counter()
        prob, var = build()
        prob.solve(solver=solver, **TOLERANCES[solver])
        best = min(best, time.perf_counter() - t0)
        best_solve = min(best_solve, prob.solver_stats.solve_time or math.nan)
        out = (prob, var)
    return best, best_solve, out


def dump(nodes: int, d: Path) -> dict:
    subprocess.run(["cargo", "run", "--release", "-q", "-p", "fmu_guidance", "--example", "dump_socp", "--", str(d), str(nodes)],
                   cwd=ROOT, check=True, capture_output=True)
    return {k: json.loads((d / f"{k}.json").read_text()) for k in ("socp1", "socp2")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, nargs="+", default=[25, 50, 100])
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args(argv)
    print("DESCENDO, RTLS state at h_s, end to end (build + canonicalise + solve), best of", a.runs, "runs, ms:")
    print("(in brackets: the solver's own solve time inside cvxpy)")
    print(f"{'N':>4} {'problem':>26} {'Clarabel-rs':>12} {'cvxpy+ECOS':>20} {'cvxpy+Clarabel':>20}  propellant (rs / ECOS) kg")
    for n in a.nodes:
        with tempfile.TemporaryDirectory() as tmp:
            dd = dump(n, Path(tmp))
        ph = dd["socp1"]["physics"]
        rs = {k: dd[k]["clarabel_rs"]["build_setup_solve_s"] for k in dd}
        row = {}
        ph2 = dd["socp2"]["physics"]
        for label, key, build in [("SOCP 1, independent model", "socp1", lambda: socp1_model(ph)),
                                  ("SOCP 2, independent model", "socp2", lambda: socp2_model(ph2)),
                                  ("SOCP 1, standard form", "socp1", lambda: standard_form_model(dd["socp1"]["problem"])),
                                  ("SOCP 2, standard form", "socp2", lambda: standard_form_model(dd["socp2"]["problem"]))]:
            te, se, (pe, ve) = timed(build, "ECOS", a.runs)
            tc, sc, _ = timed(build, "CLARABEL", a.runs)
            row[label] = (te, tc)
            fuel = propellant(ph, ve["z"].value[-1]) if isinstance(ve, dict) else float("nan")
            fuel_txt = f"{dd[key]['clarabel_rs']['propellant']:.2f} / {fuel:.2f}" if fuel == fuel else ""
            print(f"{n:>4} {label:>26} {rs[key] * 1e3:12.2f} {te * 1e3:11.1f} ({se * 1e3:6.1f}) {tc * 1e3:11.1f} ({sc * 1e3:6.1f})  {fuel_txt}")
        step_rs = rs["socp1"] + 3 * rs["socp2"]
        step_ecos = row["SOCP 1, standard form"][0] + 3 * row["SOCP 2, standard form"][0]
        step_cl = row["SOCP 1, standard form"][1] + 3 * row["SOCP 2, standard form"][1]
        print(f"{n:>4} {'step: SOCP 1 + 3 x SOCP 2':>26} {step_rs * 1e3:12.2f} {step_ecos * 1e3:20.1f} {step_cl * 1e3:20.1f}"
              f"  (cvxpy+ECOS / Clarabel-rs = {step_ecos / step_rs:.1f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
