"""Each command the README shows runs (issue #26), in a short form: the ones the rest of the suite
does not already run."""
from __future__ import annotations

import subprocess
import sys

from conftest import ROOT


def test_descendo_cvxpy_runs_at_the_smallest_node_count():
    """`examples/descendo_cvxpy.py` (README "Benchmarks") at N = 25, one run: it exited 1 before
    issue #26 (the coast-arc dump's burn schedule [(0, 1), (24, 25)] had no landing burn of two
    nodes)."""
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "descendo_cvxpy.py"), "--nodes", "25", "--runs", "1"],
                       capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "step: SOCP 1 + 3 x SOCP 2" in r.stdout
