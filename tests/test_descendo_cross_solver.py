"""DESCENDO's SOCPs on identical problem data with second solvers (spec/descendo.md §14.1): the
Rust side dumps (q, A, b, cones) of SOCP 1 and SOCP 2 for the RTLS and the DRL states at h_s
(the DRL: a shallow, fast re-entry with 1.8 times the mass, 600 kN, t_f = 384 s), with
Clarabel-rs's solution; ECOS and clarabel-python solve the same data and must agree on the
objective and on the propellant, and the independent cvxpy models on the physical data."""
from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import scipy.sparse as sp

ROOT = __import__("pathlib").Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module", params=["rtls", "drl"])
def dumps(request, tmp_path_factory):
    d = tmp_path_factory.mktemp(f"socp_{request.param}")
    subprocess.run(["cargo", "run", "--release", "-q", "-p", "fmu_guidance", "--example", "dump_socp", "--", str(d), "50", request.param],
                   cwd=ROOT, check=True, capture_output=True)
    return {"case": request.param, **{k: json.loads((d / f"{k}.json").read_text()) for k in ("socp1", "socp2", "reference", "socp1_burns")}}


def matrices(p):
    a = sp.csc_matrix((p["A"]["nzval"], p["A"]["rowval"], p["A"]["colptr"]), shape=(p["m"], p["n"]))
    return np.array(p["q"]), a, np.array(p["b"])


def solve_ecos(p):
    import ecos
    q, a, b = matrices(p)
    kinds = p["cones"]
    assert kinds[0][0] == "zero" and kinds[1][0] == "nonneg" and all(k == "soc" for k, _ in kinds[2:])
    nz = kinds[0][1]
    dims = {"l": kinds[1][1], "q": [d for _, d in kinds[2:]], "e": 0}
    g, h = a[nz:].tocsc(), b[nz:]
    sol = ecos.solve(q, g, h, dims, a[:nz].tocsc(), b[:nz], verbose=False, abstol=1e-9, reltol=1e-9, feastol=1e-9)
    assert sol["info"]["exitFlag"] in (0, 10), sol["info"]["infostring"]
    return sol["x"]


def solve_clarabel_python(p):
    import clarabel
    q, a, b = matrices(p)
    cones = []
    for k, d in p["cones"]:
        cones.append({"zero": clarabel.ZeroConeT, "nonneg": clarabel.NonnegativeConeT, "soc": clarabel.SecondOrderConeT}[k](d))
    s = clarabel.DefaultSettings()
    s.verbose = False
    solver = clarabel.DefaultSolver(sp.csc_matrix((p["n"], p["n"])), q, a, b, cones, s)
    sol = solver.solve()
    assert str(sol.status) in ("Solved", "SolverStatus.Solved"), sol.status
    return np.array(sol.x)


@pytest.mark.parametrize("which", ["socp1", "socp2", "socp1_burns"])
@pytest.mark.parametrize("solver", ["ecos", "clarabel-python"])
def test_same_problem_same_optimum(dumps, which, solver):
    d = dumps[which]
    p, rs = d["problem"], d["clarabel_rs"]
    assert rs["status"] == "Solved"
    x = (solve_ecos if solver == "ecos" else solve_clarabel_python)(p)
    q = np.array(p["q"])
    obj = float(q @ x)
    assert obj == pytest.approx(rs["objective"], rel=5e-4, abs=1e-5), (obj, rs["objective"])
    # propellant from the final log-mass z[N] = ln(m_N / m_0), m_0 the state's mass
    m0 = d["physics"]["mass"]
    fuel = m0 * (1 - math.exp(x[d["z_final_index"]]))
    assert fuel == pytest.approx(rs["propellant"], rel=1e-3), (fuel, rs["propellant"])


def test_solution_satisfies_the_cones(dumps):
    """Clarabel-rs's own x is primal feasible for the dumped data (s = b − Ax in K)."""
    for d in (dumps["socp1"], dumps["socp2"], dumps["socp1_burns"]):
        p = d["problem"]
        _, a, b = matrices(p)
        s = b - a @ np.array(d["clarabel_rs"]["x"])
        row = 0
        for k, dim in p["cones"]:
            blk = s[row:row + dim]
            if k == "zero":
                assert np.max(np.abs(blk)) < 1e-5
            elif k == "nonneg":
                assert blk.min() > -1e-5
            else:
                assert blk[0] - np.linalg.norm(blk[1:]) > -1e-5
            row += dim
        assert row == p["m"]


@pytest.mark.parametrize("solver", ["ECOS", "CLARABEL"])
def test_independent_cvxpy_model_gives_the_same_fuel(dumps, solver):
    """spec/descendo.md §14.1: SOCP 1 written again in cvxpy from the spec's equations
    (examples/descendo_cvxpy.py: its own variables, dynamics and bounds, not our matrices) on the
    same physical data gives the same propellant within 0.1 %, and its relaxation is lossless."""
    sys.path.insert(0, str(ROOT / "examples"))
    from descendo_cvxpy import TOLERANCES, propellant, socp1_model
    ph = dumps["socp1"]["physics"]
    prob, var = socp1_model(ph)
    prob.solve(solver=solver, **TOLERANCES[solver])
    assert prob.status == "optimal", prob.status
    fuel = propellant(ph, var["z"].value[-1])
    ours = dumps["socp1"]["clarabel_rs"]["propellant"]
    assert fuel == pytest.approx(ours, rel=1e-3), (fuel, ours)
    gap = var["sigma"].value - np.linalg.norm(var["w"].value, axis=1)
    # σ = ‖w‖ within 0.01 m/s² (spec §8; the model's unit is 10 m/s²) on the RTLS state. The DRL
    # seed is not lossless (measured: σ − ‖w‖ up to ≈ 46 m/s² with both solvers, where the frozen
    # ballistic drag and r_z ≥ 0 bind): above h_P SOCP 1 only seeds SOCP 2, whose first pass is
    # lossless on the burn (next test). The fuel of the two models agrees on both.
    if dumps["case"] == "rtls":
        assert np.max(gap) < 1e-3


@pytest.mark.parametrize("solver", ["ECOS", "CLARABEL"])
def test_independent_cvxpy_model_of_socp2_gives_the_same_fuel(dumps, solver):
    """The first SOCP 2 pass written again in cvxpy (examples/descendo_cvxpy.py `socp2_model`:
    affine drag, virtual control, trust region, flight-path cone, incidence limit and steering)
    on the same physical data: objective and propellant within 0.1 % (measured: 6e-5 and 7e-5),
    σ = ‖w‖ within 0.01 m/s² wherever the thrust is above its minimum, and no virtual control."""
    sys.path.insert(0, str(ROOT / "examples"))
    from descendo_cvxpy import TOLERANCES, propellant, socp2_model
    ph = dumps["socp2"]["physics"]
    prob, var = socp2_model(ph)
    prob.solve(solver=solver, **TOLERANCES[solver])
    assert prob.status == "optimal", prob.status
    rs = dumps["socp2"]["clarabel_rs"]
    assert prob.value == pytest.approx(rs["objective"], rel=1e-3)
    assert propellant(ph, var["z"].value[-1]) == pytest.approx(rs["propellant"], rel=1e-3)
    assert np.sum(np.abs(var["nu"].value)) * 100.0 < 0.05        # Σ|ν| < 0.05 m/s (spec §8)
    sigma, w = var["sigma"].value, var["w"].value
    thrust = sigma * 10.0 * ph["mass"] * np.exp(var["z"].value)  # model units: 10 m/s²
    burn = thrust > 2.0 * ph["thrust_min"]
    assert burn.any() and np.max((sigma - np.linalg.norm(w, axis=1))[burn]) < 1e-3


# The guidance's documented onboard constants (fmu_guidance/doc/guidance.html): reference area of the
# Ø 3 m stage, normal-force slope, the dynamic pressure above which incidence limit and steering
# apply, the incidence limit, the steering tilt, the flight-path cone's floor.
S_REF, CN_ALPHA, Q_MIN, INCIDENCE_MAX, STEERING_TILT, GAMMA_MIN = math.pi * 1.5 ** 2, 2.0, 1e3, math.radians(2.0), math.radians(10.0), math.radians(5.0)


# spec/plant.md §5, stage configuration: viscous cross-flow drag coefficient against M sin α, η, S_p/S_ref
CDC = [(0.0, 1.2), (0.4, 1.2), (0.8, 1.5), (1.0, 1.7), (1.5, 1.6), (2.0, 1.45), (4.0, 1.3), (10.0, 1.3)]
ETA, PLANFORM = 0.65, 4.71


def lift_slope_at_steering_tilt(mach: float, ca: float) -> float:
    """The force across the flow of the base-first stage tilted by the steering tilt φ, per Q S and
    per sin φ (spec/plant.md §5's nominal normal force CN = |sin 2φ cos(φ/2)| + η C_Dc(M sin φ)
    S_p/S sin² φ against the cross-flow, the axial force CA cos² φ along the body):
    (CN cos φ − CA cos² φ sin φ)/sin φ, with CA the guidance's base-first drag coefficient."""
    phi = STEERING_TILT
    s, c = math.sin(phi), math.cos(phi)
    cdc = float(np.interp(mach * s, [p[0] for p in CDC], [p[1] for p in CDC]))
    cn = abs(math.sin(2 * phi) * math.cos(phi / 2)) * CN_ALPHA / 2 + ETA * cdc * PLANFORM * s * s
    return (cn * c - ca * c * c * s) / s


def socp2_data_from_spec(ph: dict, ref: dict) -> dict:
    """The data of the first SOCP 2 pass recomputed from spec/descendo.md §3 (Taylor drag
    linearisation about the reference: d* = −c|v*|v*, J_v = −c(|v*| I + v* v*ᵀ/|v*|), J_h = −d*/H,
    mass dependence frozen), §5 (z expansion about the reference mass, trust-region reference, the
    flight-path cone from the current state) and our steering and incidence limit, from the SOCP 1
    solution and the onboard atmosphere at its nodes alone."""
    n = len(ref["t"])
    r, v, m = np.array(ref["r"]), np.array(ref["v"]), np.array(ref["mass"])
    c0, jv, jh = np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3))
    for k in range(n):
        speed = max(np.linalg.norm(v[k]), 1e-3)
        c = 0.5 * ref["rho"][k] * S_REF * ref["cd"][k] / m[k]
        dstar = -c * speed * v[k]
        jv[k] = -c * (speed * np.eye(3) + np.outer(v[k], v[k]) / speed)
        jh[k] = -dstar / ref["scale_height"][k]
        c0[k] = dstar - jv[k] @ v[k] - jh[k] * r[k, 2]
    v_now = v.copy()
    v_now[0] = ref["nav_v"]
    incidence, lift = [], []
    for k in range(n):
        speed = np.linalg.norm(v_now[k])
        q = 0.5 * ref["rho_steering"][k] * speed ** 2
        u = (-v_now[k] / speed).tolist() if speed > 5.0 and q > Q_MIN else None
        incidence.append(u)
        lift_slope = lift_slope_at_steering_tilt(ref["mach_steering"][k], ref["cd_steering"][k])
        lift.append([u, abs(ref["sigma"][k] - q * S_REF * lift_slope / m[k]) * math.sin(STEERING_TILT)] if u else [[0.0, 0.0, 1.0], 0.0])
    r0 = ph["r0"]
    gamma = max(math.atan(math.hypot(r0[0], r0[1]) / max(r0[2], 1.0)), GAMMA_MIN)
    return {"drag": {"c0": c0, "jv": jv, "jz": np.zeros((n, 3)), "jh": jh}, "z_expansion": np.log(m / ph["mass"]),
            "incidence": incidence, "incidence_cos": math.cos(INCIDENCE_MAX), "lift": lift, "cone_tan": math.tan(gamma),
            "w_ref": ref["w"], "l_ref": ref["lift"]}


def test_socp2_data_recomputed_from_the_spec_agree_and_give_the_same_fuel(dumps):
    """spec/descendo.md §3/§5 written again in Python from the reference trajectory: the
    linearised drag, the mass expansion, the incidence directions, the steering bounds and the cone
    agree with what the Rust side put into SOCP 2 (relative 1e-9), and the independent cvxpy SOCP 2
    model on the recomputed data needs the propellant Clarabel-rs found (0.1 %)."""
    sys.path.insert(0, str(ROOT / "examples"))
    from descendo_cvxpy import TOLERANCES, propellant, socp2_model
    ph, ref = dumps["socp2"]["physics"], dumps["reference"]
    mine = socp2_data_from_spec(ph, ref)
    for key in ("c0", "jv", "jz", "jh"):
        ours = np.array(ph["drag"][key])
        assert np.allclose(mine["drag"][key], ours, rtol=1e-9, atol=1e-12 * max(1.0, np.abs(ours).max())), key
    assert np.allclose(mine["z_expansion"], ph["z_expansion"], rtol=0, atol=1e-12)
    for k, (a, b) in enumerate(zip(mine["incidence"], ph["incidence"])):
        assert (a is None) == (b is None), k
        if a is not None:
            assert np.allclose(a, b, atol=1e-12), k
    for k, ((ua, ra), (ub, rb)) in enumerate(zip(mine["lift"], ph["lift"])):
        assert np.allclose(ua, ub, atol=1e-12) and ra == pytest.approx(rb, rel=1e-9, abs=1e-12), k
    assert np.allclose(mine["w_ref"], ph["w_ref"], rtol=0, atol=1e-9) and np.allclose(mine["l_ref"], ph["l_ref"], rtol=0, atol=1e-9)
    assert mine["cone_tan"] == pytest.approx(ph["cone_tan"], rel=1e-12)
    assert mine["incidence_cos"] == pytest.approx(ph["incidence_cos"], rel=1e-15)
    prob, var = socp2_model({**ph, **mine})
    prob.solve(solver="CLARABEL", **TOLERANCES["CLARABEL"])
    assert prob.status == "optimal", prob.status
    assert propellant(ph, var["z"].value[-1]) == pytest.approx(dumps["socp2"]["clarabel_rs"]["propellant"], rel=1e-3)


def test_independent_cvxpy_model_of_a_coast_arc_problem_gives_the_same_fuel(dumps):
    """spec/descendo.md §7: the lossless SOCP 1 with a 60 kN minimum thrust on the burn schedule
    the relaxed solution's windows give (RTLS: a burn at the first two nodes, a 46-node coast, the
    landing burn; DRL: a coast, the re-entry burn, a coast, the landing burn), written again in cvxpy
    with its own burn-time mass bounds (descendo_cvxpy.burn_time): the same propellant as
    Clarabel-rs within 0.1 %, the engine off on the coasts and between T_min and T_max on the burns."""
    sys.path.insert(0, str(ROOT / "examples"))
    from descendo_cvxpy import TOLERANCES, propellant, socp1_model
    d = dumps["socp1_burns"]
    ph = d["physics"]
    on = ph["burns"]
    assert not all(on) and on[-1] and on[-2], "a coast arc and a landing burn"
    prob, var = socp1_model(ph)
    prob.solve(solver="CLARABEL", **TOLERANCES["CLARABEL"])
    assert prob.status == "optimal", prob.status
    assert propellant(ph, var["z"].value[-1]) == pytest.approx(d["clarabel_rs"]["propellant"], rel=1e-3)
    thrust = var["sigma"].value * 10.0 * ph["mass"] * np.exp(var["z"].value)   # model units: 10 m/s²
    off = [k for k in range(len(on)) if not on[k]]
    burn = [k for k in range(len(on)) if on[k]]
    assert np.max(np.abs(thrust[off])) < 1.0
    assert np.min(thrust[burn]) > 0.99 * ph["thrust_min"] and np.max(thrust[burn]) < 1.01 * ph["thrust_max"]
