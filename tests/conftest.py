"""Shared fixtures: the packaged FMUs (built by `cargo run --release -p build_fmu`, which the
README's test command runs first) unzipped once per session, and their binaries loaded."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
from fmi2_capi import Library, unpack  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "target" / "fmu"
FMUS = {
    "RlvPlant": FMU_DIR / "RlvPlant.fmu",
    "RlvGuidance": FMU_DIR / "RlvGuidance.fmu",
    "Oscillator": FMU_DIR / "test" / "Oscillator.fmu",
}


def fly(scenario: Path, out: Path, *extra: str) -> dict:
    """examples/run_mission.py on a scenario file: it must exit 0 (landed within the DESIGN.md §8
    criteria) and write its outputs; returns the report."""
    import json
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "run_mission.py"), str(scenario), "--out", str(out), *extra],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-1500:] + r.stderr[-1500:]
    assert (out / "history.csv").exists() and (out / "trajectory.png").exists()
    assert "logSolver" in (out / "fmu.log").read_text()
    return json.loads((out / "report.json").read_text())


def pytest_sessionstart(session):
    missing = [str(p) for p in FMUS.values() if not p.exists()]
    if missing:
        # Running pytest directly: build them (the README's `make test` has done this already).
        subprocess.run(["cargo", "run", "--release", "-q", "-p", "build_fmu"], cwd=ROOT, check=True)


@pytest.fixture(scope="session")
def fmu_paths():
    return FMUS


@pytest.fixture(scope="session")
def unpacked(tmp_path_factory):
    return {k: unpack(p, tmp_path_factory.mktemp(k)) for k, p in FMUS.items()}


@pytest.fixture(scope="session")
def osc(unpacked):
    return unpacked["Oscillator"]


@pytest.fixture(scope="session")
def osc_lib(osc):
    return Library(osc.binary)


@pytest.fixture(scope="session")
def libs(unpacked):
    return {k: Library(u.binary) for k, u in unpacked.items()}
