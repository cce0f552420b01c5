"""Dispersion-campaign specs (examples/campaigns/*.json): loading, validation against the FMUs'
own declarations, the draws of one run, and the scenario that run flies.

A spec names a base scenario, where the runs start, how many there are, the campaign seed, fixed
parameter values, and one distribution per dispersed parameter:

    {"name": "rtls_recovery", "scenario": "rtls", "start": "h_s", "runs": 200, "seed": 2026,
     "parameters": {"wind.model": 2},
     "dispersions": {"disp.thrust": {"dist": "normal", "mean": 1.0, "sigma": 0.01},
                     "disp.density": {"dist": "uniform", "low": 0.85, "high": 1.15},
                     "wind.turbulence": {"dist": "choice", "values": [0, 1, 2, 3]},
                     "wind.seed": {"dist": "seed"},
                     "init.rp.x": {"dist": "normal", "mean": 0.0, "sigma": 330.0}}}

- "scenario": a name of examples/scenarios/ or a path (relative to the spec file).
- "start": "lift-off" (the mission from the pad) or "h_s" (the nominal state where the recovery
  guidance takes over, found by flying the base scenario as it is, plus the optional
  "start_parameters", up to that point; the runs start there with init.mode = 1, init.phase = 6).
  At h_s a dispersion of an init.* value is an offset from that nominal state. The fixed
  "parameters" apply to every run, not to the nominal flight: a campaign in wind starts from the
  calm nominal state, and the init.* dispersions stand for the ascent's.
- distributions: normal (mean, sigma), uniform (low, high: [low, high)), choice (values: each
  equally likely), seed (a fresh integer seed per run, for wind.seed).

Each run's values derive from (campaign seed, run index, parameter name) only, so a run is the
same whatever the worker, the order or the other parameters of the spec.
"""
from __future__ import annotations

import copy
import json
import math
import zlib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "examples" / "scenarios"
STARTS = ("lift-off", "h_s")
# The plant state at h_s a run starts from (init.mode = 1); dispersions of these are offsets there.
INIT_STATE = [*(f"init.rp.{n}" for n in ("x", "y", "z", "vx", "vy", "vz")), "init.roll", "init.pitch", "init.yaw",
              "init.propellant_mass", "init.p", "init.q", "init.r"]
# set by the runner for an h_s start, never dispersed
INIT_FIXED = ("init.mode", "init.phase", "init.separated")
RECOVERY_PHASE = 6
# A normal draw further than this many σ from its mean is treated as part of its support when the
# spec is checked against the declared range (a 6σ draw happens once in 5e8).
NORMAL_SUPPORT_SIGMAS = 6.0


class SpecError(ValueError):
    """A campaign spec that cannot run; the message names the entry."""


def load_spec(path: Path) -> dict:
    """Read a spec and embed its base scenario (so the spec alone defines every run)."""
    path = Path(path)
    try:
        spec = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise SpecError(f"{path}: cannot read the spec: {e}") from None
    if not isinstance(spec, dict):
        raise SpecError(f"{path}: a spec is a JSON object")
    sc = spec.get("scenario")
    if not isinstance(sc, str):
        raise SpecError(f"{path}: 'scenario' must name a scenario of examples/scenarios/ or a file")
    candidates = [SCENARIOS / f"{sc}.json", path.parent / sc, Path(sc)]
    found = next((c for c in candidates if c.is_file()), None)
    if found is None:
        raise SpecError(f"{path}: scenario '{sc}' not found (looked for {', '.join(str(c) for c in candidates)})")
    spec = dict(spec)
    spec["base_scenario"] = json.loads(found.read_text())
    spec["spec_file"] = str(path)
    return spec


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def support(name: str, d: dict) -> tuple[float, float]:
    """The interval a distribution can draw from; raises SpecError for an impossible one."""
    kind = d.get("dist") if isinstance(d, dict) else None
    where = f"dispersion '{name}'"
    if kind == "normal":
        mean, sigma = d.get("mean"), d.get("sigma")
        if not (_number(mean) and _number(sigma)) or sigma < 0:
            raise SpecError(f"{where}: normal needs a finite mean and a sigma >= 0, got {d}")
        return mean - NORMAL_SUPPORT_SIGMAS * sigma, mean + NORMAL_SUPPORT_SIGMAS * sigma
    if kind == "uniform":
        lo, hi = d.get("low"), d.get("high")
        if not (_number(lo) and _number(hi)) or lo > hi:
            raise SpecError(f"{where}: uniform needs finite low <= high, got {d}")
        return lo, hi
    if kind == "choice":
        vals = d.get("values")
        if not isinstance(vals, list) or not vals or not all(_number(v) for v in vals):
            raise SpecError(f"{where}: choice needs a non-empty list of finite numbers, got {d}")
        return min(vals), max(vals)
    if kind == "seed":
        return 1, 2**31 - 2
    raise SpecError(f"{where}: unknown distribution {kind!r} (normal, uniform, choice or seed)")


def validate(spec: dict, variables: dict) -> None:
    """Refuse a spec that cannot run, before anything runs. `variables`: name -> fmpy
    ScalarVariable of every FMU of the loop (a name both declare must agree, as the scenario does)."""
    name = spec.get("name")
    if not isinstance(name, str) or not name:
        raise SpecError("'name' must be a non-empty string")
    if spec.get("start") not in STARTS:
        raise SpecError(f"'start' must be one of {STARTS}, got {spec.get('start')!r}")
    for k in ("runs", "seed"):
        v = spec.get(k)
        if not isinstance(v, int) or isinstance(v, bool) or v < (1 if k == "runs" else 0):
            raise SpecError(f"'{k}' must be an integer >= {1 if k == 'runs' else 0}, got {v!r}")
    fixed = spec.get("parameters", {})
    disp = spec.get("dispersions", {})
    start_params = spec.get("start_parameters", {})
    if not isinstance(fixed, dict) or not isinstance(disp, dict) or not isinstance(start_params, dict):
        raise SpecError("'parameters', 'start_parameters' and 'dispersions' must be objects")
    if start_params and spec.get("start") != "h_s":
        raise SpecError("'start_parameters' shape the nominal flight to h_s: only for start 'h_s'")

    def check_in_range(entry: str, pname: str, lo: float, hi: float):
        v = variables[pname]
        vmin = float(v.min) if v.min is not None else -math.inf
        vmax = float(v.max) if v.max is not None else math.inf
        if lo < vmin or hi > vmax:
            span = f"{lo:g}" if lo == hi else f"[{lo:g}, {hi:g}]"
            raise SpecError(f"{entry}: {span} lies outside the declared range [{vmin:g}, {vmax:g}] of {pname}")

    def known_parameter(entry: str, pname: str):
        if pname not in variables:
            raise SpecError(f"{entry}: no FMU declares a variable '{pname}'")
        if variables[pname].causality != "parameter":
            raise SpecError(f"{entry}: '{pname}' is not a parameter (causality {variables[pname].causality})")

    for pname, value in [*fixed.items(), *start_params.items()]:
        entry = f"parameter '{pname}'"
        known_parameter(entry, pname)
        if not (_number(value) or isinstance(value, bool)):
            raise SpecError(f"{entry}: value must be a number or a Boolean, got {value!r}")
        if _number(value):
            check_in_range(entry, pname, value, value)
        if pname in disp and pname in fixed:
            raise SpecError(f"{entry}: both fixed and dispersed")
    for pname, d in disp.items():
        entry = f"dispersion '{pname}'"
        known_parameter(entry, pname)
        lo, hi = support(pname, d)
        v = variables[pname]
        if pname in INIT_FIXED:
            raise SpecError(f"{entry}: set by the runner for the start, cannot be dispersed")
        if pname.startswith("init.") and spec["start"] != "h_s":
            raise SpecError(f"{entry}: init.* values are dispersed only for start 'h_s' (a lift-off starts on the pad)")
        if v.type == "Boolean":
            raise SpecError(f"{entry}: Boolean parameters cannot be dispersed")
        if v.type == "Integer" and d["dist"] not in ("choice", "seed"):
            raise SpecError(f"{entry}: an Integer parameter takes a choice or a seed, not {d['dist']}")
        if v.type == "Integer" and d["dist"] == "choice" and not all(float(x).is_integer() for x in d["values"]):
            raise SpecError(f"{entry}: an Integer parameter's choices must be integers")
        if v.type == "Real" and d["dist"] == "seed":
            raise SpecError(f"{entry}: a seed is an Integer parameter's distribution")
        if spec["start"] == "h_s" and pname in INIT_STATE:
            continue  # an offset from the nominal state; checked once that state is known (check_offsets)
        check_in_range(entry, pname, lo, hi)


def check_offsets(spec: dict, variables: dict) -> None:
    """For an h_s start with its nominal state known: the dispersed init.* values stay in range."""
    for pname, d in spec.get("dispersions", {}).items():
        if pname in INIT_STATE:
            lo, hi = support(pname, d)
            base = spec["nominal_start"]["state"][pname]
            v = variables[pname]
            vmin = float(v.min) if v.min is not None else -math.inf
            vmax = float(v.max) if v.max is not None else math.inf
            if base + lo < vmin or base + hi > vmax:
                raise SpecError(f"dispersion '{pname}': the nominal {base:g} plus [{lo:g}, {hi:g}] leaves the declared "
                                f"range [{vmin:g}, {vmax:g}]")


def draw(spec: dict, index: int) -> dict:
    """The dispersed values of run `index`: each from its own stream seeded by (campaign seed,
    run index, CRC-32 of the parameter name)."""
    out = {}
    for pname in sorted(spec.get("dispersions", {})):
        d = spec["dispersions"][pname]
        rng = np.random.default_rng([spec["seed"], index, zlib.crc32(pname.encode())])
        kind = d["dist"]
        if kind == "normal":
            out[pname] = float(rng.normal(d["mean"], d["sigma"]))
        elif kind == "uniform":
            out[pname] = float(rng.uniform(d["low"], d["high"]))
        elif kind == "choice":
            out[pname] = d["values"][int(rng.integers(len(d["values"])))]
        else:
            out[pname] = int(rng.integers(1, 2**31 - 1))
    return out


def run_scenario(spec: dict, index: int) -> tuple[dict, dict]:
    """The scenario run `index` flies, and the values set for its dispersed parameters (absolute:
    an init.* offset is added to the nominal state)."""
    sc = copy.deepcopy(spec["base_scenario"])
    sc["name"] = f"{spec['name']} run {index}"
    params = sc["parameters"]
    params.update(spec.get("parameters", {}))
    drawn = draw(spec, index)
    if spec["start"] == "h_s":
        start = spec["nominal_start"]
        sc["start_time"] = start["time_s"]
        params.update(start["state"])
        params.update({"init.mode": 1, "init.separated": True, "init.phase": RECOVERY_PHASE})
        drawn = {k: (start["state"][k] + v if k in INIT_STATE else v) for k, v in drawn.items()}
    params.update(drawn)
    return sc, drawn


def nominal_start_scenario(spec: dict) -> dict:
    """The base scenario with the spec's start_parameters (not its fixed run parameters): flown
    to h_s for the nominal start."""
    sc = copy.deepcopy(spec["base_scenario"])
    sc["parameters"].update(spec.get("start_parameters", {}))
    sc["name"] = f"{spec['name']} nominal to h_s"
    return sc


def start_from_row(row: dict) -> dict:
    """The nominal start (time and init.* state) from the first history row in the recovery phase."""
    state = {f"init.rp.{n}": row[f"plant.rp.{n}"] for n in ("x", "y", "z", "vx", "vy", "vz")}
    state.update({"init.roll": row["plant.roll"], "init.pitch": row["plant.pitch"], "init.yaw": row["plant.yaw"],
                  "init.propellant_mass": row["plant.propellant_mass"]})
    # the body rates (closed attitude; a perfect plant follows its commands and ignores them): the
    # row's are inertial and init.p/q/r relative to the Earth, 7.3e-5 rad/s apart at most
    state.update({f"init.{k}": row[f"plant.{k}"] for k in ("p", "q", "r")})
    return {"time_s": row["time"], "state": state}
