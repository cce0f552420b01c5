#!/usr/bin/env python3
"""Run a Monte Carlo dispersion campaign of the closed loop on Dask distributed.

    python examples/campaign.py SPEC.json --out DIR [--runs N] [--workers K] [--scheduler ADDRESS]
                                [--resume] [--replay RUN]

By default a LocalCluster with one single-threaded worker process per core; with --scheduler the
runs go to an existing Dask cluster (its workers need the Python packages of requirements.txt;
the FMUs and this directory's modules are sent to them). Each run is campaign_run.run(spec, index),
a pure function of the resolved spec and the run index; this runner only schedules runs and
appends their rows, as they finish, to DIR/runs.csv (so an interrupted campaign loses at most the
runs in flight, and --resume completes it). At the end it writes DIR/summary.json, DIR/report.md
and the plots. --replay RUN re-flies one run locally with the mission master and writes its
history, report, FMU log and plots to DIR/replay_RUN/.

Exit status: 0 the campaign ran (whatever its success rate), 2 a bad spec or output directory,
3 the cluster could not be reached.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time
import uuid
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import campaign_report  # noqa: E402
import campaign_run  # noqa: E402
from campaign_spec import SpecError, check_offsets, load_spec, nominal_start_scenario, run_scenario, start_from_row, validate  # noqa: E402
from fmi_master import MasterError  # noqa: E402
from run_mission import FMU_DIR, REPORT_COLUMNS, ROOT, fly, fly_and_write  # noqa: E402

# every FMU a scenario may list (examples/run_mission.py FMU_FILES); the 6-DoF scenarios fly RlvControl too
FMUS = ("RlvPlant.fmu", "RlvGuidance.fmu", "RlvControl.fmu")
# the modules a worker imports to fly a run (sent to a remote cluster's workers)
MODULES = ("fmi_master.py", "run_mission.py", "campaign_spec.py", "campaign_run.py")
RESOLVED = "campaign.json"


def fmu_variables(fmu_dir: Path) -> dict:
    from fmpy import read_model_description
    out = {}
    for f in FMUS:
        p = fmu_dir / f
        if not p.exists():
            raise SpecError(f"{p} does not exist: build the FMUs first (cargo run --release -p build_fmu)")
        for v in read_model_description(str(p)).modelVariables:
            out.setdefault(v.name, v)
    return out


def resolve(spec: dict, fmu_dir: Path, variables: dict) -> dict:
    """The spec with what every run shares computed once: for an h_s start, the nominal state
    there (the base scenario with the fixed parameters, flown from lift-off to the recovery phase)."""
    if spec["start"] == "h_s" and "nominal_start" not in spec:
        print(f"{spec['name']}: flying the nominal mission to h_s for the start state ...", file=sys.stderr)
        f = fly(nominal_start_scenario(spec), fmu_dir, columns=[*REPORT_COLUMNS, "plant.roll"], progress=False,
                until=lambda r: r["guidance.phase"] >= 6)
        last = f.rows[-1]
        if last["guidance.phase"] < 6:
            raise SpecError(f"the nominal {spec['base_scenario'].get('name')} never reaches the recovery phase")
        spec["nominal_start"] = start_from_row(last)
        check_offsets(spec, variables)
    return spec


def same_campaign(a: dict, b: dict) -> bool:
    keep = lambda s: {k: v for k, v in s.items() if k not in ("runs", "nominal_start", "spec_file")}  # noqa: E731
    return keep(a) == keep(b)


class Bar:
    """Runs done, success so far and the estimated time left, on stderr (a line per tenth when
    stderr is not a terminal)."""

    def __init__(self, name: str, total: int, done: int, succeeded: int):
        self.name, self.total, self.done, self.ok = name, total, done, succeeded
        self.start_done, self.t0 = done, time.perf_counter()
        self.tty = sys.stderr.isatty()
        self.last_decile = -1

    def add(self, success: bool):
        self.done += 1
        self.ok += int(success)
        new = self.done - self.start_done
        left = (time.perf_counter() - self.t0) / new * (self.total - self.done) if new else 0.0
        pct = 100 * self.done // max(self.total, 1)
        if self.tty or pct // 10 != self.last_decile or self.done == self.total:
            self.last_decile = pct // 10
            bar = "#" * (pct // 4) + "-" * (25 - pct // 4)
            rate = 100.0 * self.ok / self.done
            sys.stderr.write(f"{self.name} [{bar}] {self.done}/{self.total} runs, success {self.ok}/{self.done} "
                             f"({rate:.1f} %), ETA {left / 60:.1f} min{chr(13) if self.tty else chr(10)}")
            sys.stderr.flush()

    def close(self):
        if self.tty:
            sys.stderr.write("\n")


def shown(p) -> str:
    """A path as a user at the repository root would type it."""
    p = Path(p).resolve()
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(p)


def replay_command(spec_file: str, out: Path) -> str:
    return f".venv/bin/python examples/campaign.py {shown(spec_file)} --out {shown(out)} --replay {{run}}"


def append_row(path: Path, header: list[str], row: dict):
    new = not path.exists() or path.stat().st_size == 0
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=header)
        if new:
            w.writeheader()
        w.writerow(row)
        f.flush()
        os.fsync(f.fileno())


def write_track(out: Path, run: int, track: list):
    d = out / "tracks"
    d.mkdir(exist_ok=True)
    with open(d / f"run_{run:05d}.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "rp_x_m", "rp_y_m", "rp_z_m", "rp_vz_m_s"])
        w.writerows(track)


def clean_runs_file(path: Path, header: list[str]):
    """Rewrite runs.csv with its complete lines only (campaign_report.complete_lines)."""
    lines = campaign_report.complete_lines(path, header)
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(lines[k] for k in sorted(lines))
    tmp.replace(path)


def with_saved_start(spec: dict, out: Path, variables: dict) -> dict:
    """The spec with the nominal start saved in `out`'s campaign.json, when there is one; refuses
    (SpecError) a campaign.json made from a different spec."""
    saved_path = out / RESOLVED
    if not saved_path.exists():
        return spec
    saved = json.loads(saved_path.read_text())
    if not same_campaign(saved, spec):
        raise SpecError(f"{saved_path} was made from a different spec; refusing to mix campaigns")
    if "nominal_start" in saved:
        spec = {**spec, "nominal_start": saved["nominal_start"]}
        check_offsets(spec, variables)
    return spec


def start_client(a):
    from dask.distributed import Client, LocalCluster
    import logging
    if a.scheduler:
        client = Client(a.scheduler, timeout="30s")
        for m in MODULES:
            client.upload_file(str(HERE / m))
        return client, None
    n = a.workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    return Client(cluster), cluster


def run_campaign(a, spec: dict, variables: dict) -> int:
    out: Path = a.out
    runs_csv = out / "runs.csv"
    resolved_path = out / RESOLVED
    if runs_csv.exists() and not a.resume:
        print(f"campaign: {out} already holds a campaign: --resume completes it, or choose another --out", file=sys.stderr)
        return 2
    if a.resume:
        spec = with_saved_start(spec, out, variables)
    out.mkdir(parents=True, exist_ok=True)
    spec = resolve(spec, a.fmu_dir, variables)
    resolved_path.write_text(json.dumps(spec, indent=2))
    header = campaign_run.columns(spec)
    if runs_csv.exists():
        clean_runs_file(runs_csv, header)
    done = campaign_report.read_rows(runs_csv, header)
    have = {r["run"] for r in done}
    todo = [i for i in range(spec["runs"]) if i not in have]
    replay = replay_command(spec["spec_file"], out)
    t0 = time.perf_counter()
    if todo:
        try:
            client, cluster = start_client(a)
        except Exception as e:  # noqa: BLE001
            print(f"campaign: cannot start or reach the Dask cluster: {e}", file=sys.stderr)
            return 3
        try:
            from dask.distributed import as_completed
            workers = len(client.scheduler_info()["workers"])
            print(f"{spec['name']}: {len(todo)} runs to fly ({len(have)} done) on {workers} workers", file=sys.stderr)
            tag = uuid.uuid4().hex[:8]  # task keys unique to this invocation on a shared cluster
            if a.scheduler:  # the workers may share no file system with us: send them the FMUs
                fmus_f = client.scatter({"fmus": {f: (a.fmu_dir / f).read_bytes() for f in FMUS}}, broadcast=True)["fmus"]
            else:
                fmus_f = str(a.fmu_dir.resolve())
            spec_f = client.scatter({"spec": spec}, broadcast=True)["spec"]
            futures = {client.submit(campaign_run.run, spec_f, i, fmus_f, key=f"{spec['name']}-run-{i}-{tag}", pure=False): i
                       for i in todo}
            bar = Bar(spec["name"], spec["runs"], len(have), sum(1 for r in done if r["success"]))
            for fut in as_completed(futures):
                i = futures[fut]
                try:
                    res = fut.result()
                except Exception as e:  # noqa: BLE001 (the worker died: the run failed, the campaign goes on)
                    res = {"row": {**{k: "" for k in header}, "run": i, "error": f"worker lost: {type(e).__name__}: {e}",
                                   "touchdown": 0, "success": 0, "precision": 0}, "track": []}
                append_row(runs_csv, header, res["row"])
                if res["track"]:
                    write_track(out, i, res["track"])
                bar.add(bool(res["row"]["success"]))
                fut.release()
            bar.close()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    rows = campaign_report.read_rows(runs_csv, header)
    s = campaign_report.write(out, spec, rows, replay, elapsed_s=time.perf_counter() - t0, workers=a.workers or os.cpu_count())
    print(campaign_report.markdown(s))
    print(f"wrote {out / 'runs.csv'}, {out / 'summary.json'}, {out / 'report.md'} and the plots in {out}")
    return 0


def replay(a, spec: dict, variables: dict) -> int:
    spec = resolve(with_saved_start(spec, a.out, variables), a.fmu_dir, variables)
    if not 0 <= a.replay < spec["runs"]:
        print(f"campaign: run {a.replay} is not in 0..{spec['runs'] - 1}", file=sys.stderr)
        return 2
    scenario, drawn = run_scenario(spec, a.replay)
    out = a.out / f"replay_{a.replay}"
    out.mkdir(parents=True, exist_ok=True)
    (out / "scenario.json").write_text(json.dumps(scenario, indent=2))
    print(f"replaying run {a.replay}: " + ", ".join(f"{k} = {v:g}" for k, v in drawn.items()), file=sys.stderr)
    try:
        fly_and_write(scenario, out, a.fmu_dir)
    except MasterError as e:
        print(f"campaign: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # noqa: BLE001
        print(f"campaign: run {a.replay} failed: {e} (see {out / 'fmu.log'})", file=sys.stderr)
    print(f"the scenario of the run is {out / 'scenario.json'} (examples/run_mission.py flies it as it is)")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("spec", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--runs", type=int, default=None, help="number of runs (default: the spec's)")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: one per core)")
    ap.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler (tcp://host:8786)")
    ap.add_argument("--resume", action="store_true", help="complete the campaign in --out without redoing any run")
    ap.add_argument("--replay", type=int, default=None, metavar="RUN", help="re-fly one run with the mission master")
    ap.add_argument("--fmu-dir", type=Path, default=FMU_DIR)
    a = ap.parse_args(argv)
    try:
        spec = load_spec(a.spec)
        if a.runs is not None:
            spec["runs"] = a.runs
        variables = fmu_variables(a.fmu_dir)
        validate(spec, variables)
    except SpecError as e:
        print(f"campaign: bad spec {a.spec}: {e}", file=sys.stderr)
        return 2
    try:
        return replay(a, spec, variables) if a.replay is not None else run_campaign(a, spec, variables)
    except SpecError as e:
        print(f"campaign: bad spec {a.spec}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
