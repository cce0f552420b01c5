"""RlvGuidance's wind estimate from the air data (issue #12; fmu_guidance/src/air_data.rs): the
recovery from the calm nominal h_s state flown in the full Kourou mean wind. The estimate the
guidance logs follows the W2 profile of spec/plant.md §6c (written out here, independently of both
FMUs), and flying the onboard drag model in it brings the stage down near the pad, where in still
air it never touches down."""
from __future__ import annotations

import copy
import json
import math
import re
import sys

import pytest

from conftest import FMU_DIR, ROOT

sys.path.insert(0, str(ROOT / "examples"))
from campaign_spec import start_from_row  # noqa: E402
from run_mission import REPORT_COLUMNS, fly, report  # noqa: E402

# spec/plant.md §6c W2, "Kourou design": |w| [m/s] against altitude [km], blowing towards the West
KOUROU_W2 = [(0.0, 5.0), (1.0, 10.0), (10.0, 25.0), (12.0, 30.0), (15.0, 20.0), (20.0, 10.0), (30.0, 10.0), (50.0, 20.0), (90.0, 20.0)]


def w2(h_m: float) -> float:
    h = h_m / 1e3
    for (h0, w0), (h1, w1) in zip(KOUROU_W2, KOUROU_W2[1:]):
        if h0 <= h <= h1:
            return w0 + (h - h0) / (h1 - h0) * (w1 - w0)
    return KOUROU_W2[-1][1]


# The wind estimate's effect on the paper's guidance (examples/scenarios/rtls_paper.json's switches:
# without the defaults' other estimates, 15 deg tilt and cone look-ahead, which land the stage in
# this wind even without it, issue #26)
NOMINAL_PARAMETERS = json.loads((ROOT / "examples" / "scenarios" / "rtls.json").read_text())["parameters"]
PAPER_SWITCHES = {k: v for k, v in json.loads((ROOT / "examples" / "scenarios" / "rtls_paper.json").read_text())["parameters"].items() if k not in NOMINAL_PARAMETERS}


@pytest.fixture(scope="module")
def windy_recoveries(tmp_path_factory):
    base = json.loads((ROOT / "examples" / "scenarios" / "rtls.json").read_text())
    # the paper's guidance from lift-off too: its fixed boostback's h_s state (9.78 km downrange)
    base["parameters"].update(PAPER_SWITCHES)
    to_hs = fly(base, FMU_DIR, columns=[*REPORT_COLUMNS, "plant.roll"], progress=False, until=lambda r: r["guidance.phase"] >= 6)
    start = start_from_row(to_hs.rows[-1])
    out = {}
    for estimate in (True, False):
        sc = copy.deepcopy(base)
        sc["start_time"] = start["time_s"]
        sc["parameters"].update({**start["state"], "init.mode": 1, "init.separated": True, "init.phase": 6,
                                 "wind.model": 2, "gui.wind_estimation": estimate})
        log = tmp_path_factory.mktemp("wind") / "fmu.log"
        with open(log, "w") as f:
            flight = fly(sc, FMU_DIR, log=f, progress=False)
        out[estimate] = (flight, report(flight.rows, flight.wall_s, sc, flight.pads), log.read_text())
    return out


def test_the_logged_wind_estimate_follows_the_kourou_profile(windy_recoveries):
    """RTLS: RP = LP, whose y axis points West (azimuth −0.02°), so the W2 wind is (0, +|w|). The
    estimate is a 2 s low-pass, so it is compared with the profile 2 s of descent earlier."""
    flight, _, log = windy_recoveries[True]
    alt = {round(r["time"], 2): r["plant.altitude"] for r in flight.rows}
    checked = 0
    for m in re.finditer(r"t = ([\d.]+) s: .*\[wind estimate \(([-\d.]+), ([-\d.]+)\) m/s\]", log):
        t, wx, wy = float(m.group(1)), float(m.group(2)), float(m.group(3))
        earlier = alt.get(round(t - 2.0, 2))
        if earlier is None or alt[round(t, 2)] < 2000.0:      # near the ground the flow is slow and gusty
            continue
        assert abs(wx) < 1.0, (t, wx)
        assert wy == pytest.approx(w2(earlier), abs=1.5), (t, earlier, wy)
        checked += 1
    assert checked >= 60, f"only {checked} guidance steps logged a wind estimate above 2 km"


def test_flying_in_the_estimated_wind_lands_near_the_pad_where_still_air_does_not(windy_recoveries):
    """Measured: with the estimate, touchdown 0.05 m from the pad at −0.49 m/s (0.01 m/s
    horizontal) at 405.0 s, after the terminal descent's bounded hover flew out the 13 m the stage
    was off at the hand-over (7.4 m off at 2.6 m/s horizontal before the terminal descent law); in
    still air no touchdown by 450 s, or one km away."""
    _, with_estimate, _ = windy_recoveries[True]
    _, still_air, _ = windy_recoveries[False]
    td = with_estimate["touchdown"]
    assert td is not None and td["miss_m"] <= 10.0 and -1.0 <= td["vz_m_s"] <= 0.0, td
    assert still_air["touchdown"] is None or still_air["touchdown"]["miss_m"] > 1000.0, still_air["touchdown"]
