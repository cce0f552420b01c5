"""examples/campaign.py, the Monte Carlo runner on Dask (issue #11): a small campaign completes and
writes every output; the same seed gives the same rows whatever the workers; --resume after a kill
flies every run exactly once; a run the FMU refuses is recorded, not fatal; a bad spec is refused
before anything runs; --replay reproduces a run's touchdown exactly."""
from __future__ import annotations

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import FMU_DIR, ROOT

sys.path.insert(0, str(ROOT / "examples"))
import campaign_report  # noqa: E402
from campaign_spec import SpecError, draw, load_spec  # noqa: E402

CAMPAIGN = [sys.executable, str(ROOT / "examples" / "campaign.py")]
SPEC = ROOT / "examples" / "campaigns" / "rtls_recovery.json"
RUNS = 6
# wall-clock columns: everything else in a row is a function of (spec, seed, run index)
CLOCK = {"wall_s", "dostep_s", "solve_median_ms", "solve_max_ms", "step_times_ms"}


def campaign(*args, timeout=900):
    return subprocess.run([*CAMPAIGN, *map(str, args)], capture_output=True, text=True, timeout=timeout, cwd=ROOT)


def rows(out: Path) -> list[dict]:
    with open(out / "runs.csv", newline="") as f:
        return list(csv.DictReader(f))


def deterministic(r: dict) -> dict:
    return {k: v for k, v in r.items() if k not in CLOCK}


@pytest.fixture(scope="module")
def six(tmp_path_factory):
    """The shipped rtls_recovery spec, 6 runs on 2 workers."""
    out = tmp_path_factory.mktemp("campaign") / "six"
    r = campaign(SPEC, "--out", out, "--runs", RUNS, "--workers", 2)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    return out


def test_a_small_campaign_writes_every_output(six):
    got = rows(six)
    assert sorted(int(r["run"]) for r in got) == list(range(RUNS))
    spec = json.loads(SPEC.read_text())
    for r in got:
        assert not r["error"], r["error"]
        for name in spec["dispersions"]:
            assert r[name] != "", f"drawn value of {name} missing"
        assert r["touchdown"] in ("0", "1") and r["success"] in ("0", "1") and r["precision"] in ("0", "1")
        assert float(r["wall_s"]) > float(r["dostep_s"]) > 0.0
        if r["touchdown"] == "1":
            for k in ("touchdown_time_s", "miss_m", "vz_m_s", "vh_m_s", "tilt_deg", "rate_deg_s", "propellant_left_kg"):
                assert math.isfinite(float(r[k])), k
        assert int(r["steps"]) > 0 and len(r["step_times_ms"].split()) == int(r["steps"])
    s = json.loads((six / "summary.json").read_text())
    assert s["runs"] == RUNS and s["runs_planned"] == RUNS
    for crit in ("success", "precision"):
        k = sum(int(r[crit]) for r in got)
        assert s[crit]["count"] == k
        lo, hi = s[crit]["wilson95"]
        # the Wilson bounds are the roots b of (k/n - b)^2 = z^2 b (1 - b) / n (Wilson 1927), z the
        # normal 97.5 % quantile: each reported bound is checked against that equation, not against
        # the report's own formula (k/n lies inside any interval, so that alone could not fail)
        z2 = 1.959963984540054 ** 2
        assert 0.0 <= lo < hi <= 1.0
        for b in (lo, hi):
            assert abs((k / RUNS - b) ** 2 - z2 * b * (1.0 - b) / RUNS) < 1e-9, (crit, k, lo, hi)
    assert len(s["worst_runs"]) == RUNS and all("--replay" in w["replay"] for w in s["worst_runs"])
    assert s["guidance_step_solve_time_ms"]["steps"] == sum(int(r["steps"]) for r in got)
    md = (six / "report.md").read_text()
    assert "Wilson" in md and "Failures by cause" in md
    for png in ("touchdown_scatter", "touchdown_histograms", "solve_time", "worst_trajectories"):
        assert (six / f"{png}.png").stat().st_size > 10_000, png
    assert len(list((six / "tracks").glob("run_*.csv"))) == RUNS
    # the drawn init.* values are the nominal h_s state plus the offsets the spec describes
    nominal = json.loads((six / "campaign.json").read_text())["nominal_start"]
    start = nominal["state"]
    # the calm nominal at h_s, although every run of the spec flies in the Kourou wind: the base
    # scenario flown here again, on its own, to its first row in the recovery phase (with the
    # FMUs' default closed-loop boostback it is 8.2 km downrange at 276 s; the paper's fixed burn
    # of spec/plant.md §8 leaves it at 9.78 km)
    from run_mission import fly
    base = json.loads((ROOT / "examples" / "scenarios" / "rtls.json").read_text())
    flown = fly(base, FMU_DIR, progress=False, until=lambda r: r["guidance.phase"] >= 6).rows[-1]
    assert flown["guidance.phase"] == 6 and abs(flown["plant.altitude"] - 25_000.0) < 100.0
    assert nominal["time_s"] == pytest.approx(flown["time"], abs=1e-9)
    for n in ("x", "y", "z", "vx", "vy", "vz"):
        assert start[f"init.rp.{n}"] == pytest.approx(flown[f"plant.rp.{n}"], rel=1e-12, abs=1e-9), n
    spec_full = load_spec(SPEC)
    for r in got:
        off = draw(spec_full, int(r["run"]))
        assert float(r["init.rp.x"]) == start["init.rp.x"] + off["init.rp.x"]
        assert float(r["disp.thrust"]) == off["disp.thrust"]


def test_the_same_seed_gives_the_same_rows_on_another_worker_count(six, tmp_path):
    out = tmp_path / "again"
    r = campaign(SPEC, "--out", out, "--runs", 3, "--workers", 1)
    assert r.returncode == 0, r.stderr[-3000:]
    first = {int(x["run"]): deterministic(x) for x in rows(six)}
    for x in rows(out):
        assert deterministic(x) == first[int(x["run"])]


def test_resume_after_a_kill_flies_every_run_exactly_once(six, tmp_path):
    out = tmp_path / "killed"
    p = subprocess.Popen([*CAMPAIGN, str(SPEC), "--out", str(out), "--runs", str(RUNS), "--workers", "2"],
                         cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 600
    try:
        while time.time() < deadline:
            if (out / "runs.csv").exists() and len((out / "runs.csv").read_text().splitlines()) >= 3:
                break
            assert p.poll() is None, "the campaign ended before it could be killed"
            time.sleep(0.2)
    finally:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()
    before = len(rows(out))
    assert 2 <= before < RUNS
    r = campaign(SPEC, "--out", out, "--runs", RUNS, "--workers", 2, "--resume")
    assert r.returncode == 0, r.stderr[-3000:]
    got = rows(out)
    assert sorted(int(x["run"]) for x in got) == list(range(RUNS)), "every run exactly once"
    first = {int(x["run"]): deterministic(x) for x in rows(six)}
    assert all(deterministic(x) == first[int(x["run"])] for x in got)
    # without --resume the runner refuses to write into a campaign
    r = campaign(SPEC, "--out", out, "--runs", RUNS)
    assert r.returncode == 2 and "--resume" in r.stderr


def test_a_run_the_fmu_refuses_is_recorded_and_the_campaign_goes_on(tmp_path):
    """Each value is in its declared range, but a minimum thrust above the maximum is refused by
    the plant at fmi2ExitInitializationMode: every run fails, the campaign completes."""
    spec = {"name": "refused", "scenario": "rtls", "start": "lift-off", "runs": 2, "seed": 1,
            "dispersions": {"engine.thrust_min": {"dist": "choice", "values": [4e6]}}}
    path = tmp_path / "refused.json"
    path.write_text(json.dumps(spec))
    out = tmp_path / "out"
    r = campaign(path, "--out", out, "--workers", 2)
    assert r.returncode == 0, r.stderr[-3000:]
    got = rows(out)
    assert len(got) == 2
    for x in got:
        assert x["success"] == "0" and x["touchdown"] == "0"
        assert "engine.thrust_min = 4000000 N exceeds engine.thrust_max" in x["error"], x["error"]
    s = json.loads((out / "summary.json").read_text())
    assert s["errors"] == 2 and s["failure_causes"]["error"]["runs"] == 2


@pytest.mark.parametrize("change, message", [
    ({"dispersions": {"disp.thrustt": {"dist": "normal", "mean": 1.0, "sigma": 0.01}}}, "dispersion 'disp.thrustt': no FMU declares"),
    ({"dispersions": {"disp.ca": {"dist": "normal", "mean": 1.0, "sigma": -0.1}}}, "dispersion 'disp.ca': normal needs"),
    ({"dispersions": {"disp.ca": {"dist": "uniform", "low": 1.2, "high": 0.8}}}, "dispersion 'disp.ca': uniform needs"),
    ({"dispersions": {"disp.ca": {"dist": "lognormal", "mu": 0.0}}}, "dispersion 'disp.ca': unknown distribution"),
    ({"dispersions": {"disp.thrust": {"dist": "uniform", "low": 0.2, "high": 1.0}}}, "dispersion 'disp.thrust': [0.2, 1] lies outside the declared range [0.5, 1.5]"),
    ({"dispersions": {"disp.density": {"dist": "normal", "mean": 1.0, "sigma": 0.2}}}, "dispersion 'disp.density': [-0.2, 2.2] lies outside"),
    ({"dispersions": {"wind.turbulence": {"dist": "uniform", "low": 0, "high": 3}}}, "an Integer parameter takes a choice or a seed"),
    ({"dispersions": {"rp.x": {"dist": "normal", "mean": 0.0, "sigma": 1.0}}}, "'rp.x' is not a parameter"),
    ({"parameters": {"wind.model": 7}}, "parameter 'wind.model': 7 lies outside the declared range [0, 2]"),
    ({"start": "apogee"}, "'start' must be one of"),
    ({"runs": 0}, "'runs' must be an integer >= 1"),
    ({"start": "lift-off", "dispersions": {"init.rp.x": {"dist": "normal", "mean": 0.0, "sigma": 1.0}}}, "only for start 'h_s'"),
    ({"scenario": "mars"}, "scenario 'mars' not found"),
])
def test_a_bad_spec_is_refused_before_anything_runs(tmp_path, change, message):
    spec = {"name": "bad", "scenario": "rtls", "start": "h_s", "runs": 2, "seed": 1, "dispersions": {}}
    spec.update(change)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(spec))
    out = tmp_path / "out"
    r = campaign(path, "--out", out, timeout=120)
    assert r.returncode == 2, r.stderr
    assert message in r.stderr, r.stderr
    assert not out.exists(), "nothing may run or be written for a bad spec"


def test_replay_reproduces_the_touchdown_exactly(six):
    got = {int(x["run"]): x for x in rows(six)}
    run = next(i for i in sorted(got) if got[i]["touchdown"] == "1")
    r = campaign(SPEC, "--out", six, "--runs", RUNS, "--replay", run)
    assert r.returncode == 0, r.stderr[-3000:]
    out = six / f"replay_{run}"
    for f in ("history.csv", "report.json", "fmu.log", "trajectory.png", "scenario.json"):
        assert (out / f).exists(), f
    td = json.loads((out / "report.json").read_text())["touchdown"]
    for k in ("time_s", "miss_m", "vz_m_s", "vh_m_s", "tilt_deg", "rate_deg_s", "propellant_left_kg"):
        col = "touchdown_time_s" if k == "time_s" else k
        assert td[k] == float(got[run][col]), k


def test_draws_depend_on_seed_index_and_name_only(tmp_path):
    spec = load_spec(SPEC)
    a = draw(spec, 7)
    assert a == draw(spec, 7)
    assert a != draw(spec, 8) and a != draw({**spec, "seed": spec["seed"] + 1}, 7)
    fewer = {**spec, "dispersions": {k: v for k, v in spec["dispersions"].items() if k != "disp.ca"}}
    b = draw(fewer, 7)
    assert all(b[k] == a[k] for k in b), "removing one parameter leaves the others' draws unchanged"
    # the distributions the spec names: uniform within bounds, choice among values, normal near its mean
    many = [draw(spec, i) for i in range(400)]
    assert all(0.85 <= d["disp.density"] < 1.15 and d["wind.turbulence"] in (0, 1, 2, 3) for d in many)
    xs = [d["disp.thrust"] for d in many]
    mean = sum(xs) / len(xs)
    sd = math.sqrt(sum((x - mean) ** 2 for x in xs) / (len(xs) - 1))
    assert abs(mean - 1.0) < 4 * 0.01 / math.sqrt(len(xs)) and 0.0085 < sd < 0.0115


def test_wilson_interval_against_published_values():
    # Newcombe (1998), Table I: 0/10 → [0, 0.2775]; 1/10 → [0.0179, 0.4042]; 81/263 → [0.2553, 0.3662]
    assert campaign_report.wilson(0, 10)[1] == pytest.approx(0.2775, abs=5e-5)
    lo, hi = campaign_report.wilson(1, 10)
    assert (lo, hi) == (pytest.approx(0.0179, abs=5e-5), pytest.approx(0.4042, abs=5e-5))
    lo, hi = campaign_report.wilson(81, 263)
    assert (lo, hi) == (pytest.approx(0.2553, abs=5e-5), pytest.approx(0.3662, abs=5e-5))
    assert campaign_report.wilson(10, 10)[0] == pytest.approx(1 - 0.2775, abs=5e-5)


def test_a_spec_error_is_a_spec_error():
    with pytest.raises(SpecError, match="cannot read"):
        load_spec(ROOT / "examples" / "campaigns" / "no_such.json")


def test_a_closed_attitude_run_records_its_pointing_errors_and_actuator_use(six, tmp_path):
    """A closed-attitude campaign's row (issue #28's closing figures) carries the pointing error per
    phase flown, the time each actuator spent at a limit and the cold-gas impulse, as the mission
    report computes them; a perfect-attitude row leaves them empty."""
    out = tmp_path / "closed"
    r = campaign(ROOT / "examples" / "campaigns" / "rtls_6dof_recovery.json", "--out", out, "--runs", 1, "--workers", 1)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    row = rows(out)[0]
    rms, worst = float(row["pointing_rms_deg_recovery_burn"]), float(row["pointing_max_deg_recovery_burn"])
    assert 0.0 < rms <= worst < 180.0, row
    assert row["pointing_rms_deg_flip"] == "" and row["pointing_rms_deg_boostback"] == "", "an h_s start flies no flip"
    for k in ("saturated_s_tvc", "saturated_s_fins", "saturated_s_cold_gas", "cold_gas_impulse_kN_s"):
        assert float(row[k]) >= 0.0, (k, row[k])
    assert "Closed attitude (RlvControl in the loop)" in (out / "report.md").read_text()
    perfect = rows(six)[0]
    assert all(perfect[k] == "" for k in ("pointing_rms_deg_recovery_burn", "saturated_s_fins", "cold_gas_impulse_kN_s"))
    assert "Closed attitude" not in (six / "report.md").read_text()
