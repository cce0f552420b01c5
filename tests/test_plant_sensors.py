"""The sensors block through RlvPlant's FMI interface (issue #27; fmu_plant/src/sensors/, whose
Rust tests check each sensor's error statistics against its data-sheet figures): declared and
documented with their hardware classes, the truth with errors off, seeded and reproducible with
them on, GNSS outages and the altimeter's range, and an FMU state that restores the sensors."""
from __future__ import annotations

import math
import zipfile

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from test_plant_dispersions import DESCENDING, Plant

IMU = ["imu.fx", "imu.fy", "imu.fz", "imu.p", "imu.q", "imu.r"]
GNSS = ["gnss.x", "gnss.y", "gnss.z", "gnss.vx", "gnss.vy", "gnss.vz", "gnss.epoch"]
SENSED = IMU + GNSS + ["radar.altitude", "air.alpha", "air.beta", "air.mach"]
FLAGS = ["gnss.valid", "radar.valid", "air.valid"]
# parameter: (unit, class figure): HG1700 (1 mg, 0.065 ft/s/√h, 1 °/h, 0.125 °/√h), RTK with the reference
# station at the pad (1 cm + 1 ppm horizontal, 2 cm + 1 ppm vertical, 0.03 m/s)
CLASS = {"imu.accel_bias": ("m/s2", 1e-3 * 9.80665), "imu.accel_noise": (None, 0.065 * 0.3048 / 60),
         "imu.gyro_bias": ("rad/s", math.radians(1.0) / 3600), "imu.gyro_noise": (None, math.radians(0.125) / 60),
         "gnss.sigma_horizontal": ("m", 0.01), "gnss.sigma_vertical": ("m", 0.02), "gnss.ppm": ("1", 1e-6),
         "gnss.sigma_velocity": ("m/s", 0.03), "gnss.rate": ("1/s", 10.0)}


class Flight(Plant):
    def __init__(self, path, params=None, integers=None):
        super().__init__(path, params or {}, DESCENDING, {"pitch_cmd": DESCENDING["init.pitch"], "roll_cmd": 0.0}, integers)
        self.t = 0.0

    def flags(self):
        return dict(zip(FLAGS, self.f.getBoolean([self.vs[n].valueReference for n in FLAGS])))

    def fly(self, seconds, h=0.01):
        rows = []
        for _ in range(round(seconds / h)):
            self.f.doStep(self.t, h)
            self.t += h
            rows.append((self.t, self.get(*SENSED), self.flags()))
        return rows


def test_declared_with_their_hardware_class_and_documented(fmu_paths):
    md = read_model_description(str(fmu_paths["RlvPlant"]))
    vs = {v.name: v for v in md.modelVariables}
    doc = zipfile.ZipFile(fmu_paths["RlvPlant"]).read("documentation/index.html").decode()
    # the hand-written sensors section, not the generated variable table (which lists every name)
    doc = doc[doc.index("<h2>Sensors"):]
    doc = doc[:doc.index("<h2>", 4)]
    for name, (unit, start) in CLASS.items():
        v = vs[name]
        assert (v.causality, v.variability, v.unit) == ("parameter", "fixed", unit), name
        assert float(v.start) == pytest.approx(start, rel=1e-12), name
    assert vs["sensors.errors"].start == "0", "error-free by default: the nominal stays the nominal"
    for name in SENSED + FLAGS + ["sensors.errors", "sensors.seed"]:
        assert vs[name].causality in ("output", "parameter"), name
        assert f"<code>{name}</code>" in doc, f"{name} not documented"
    guidance = {v.name for v in read_model_description(str(fmu_paths["RlvGuidance"])).modelVariables}
    assert not {n for n in vs if n.startswith(("sensors.", "imu.accel", "imu.gyro", "gnss.sigma", "radar.sigma", "air.angle"))} & guidance


def test_with_errors_off_every_reading_is_the_truth(fmu_paths):
    p = Flight(fmu_paths["RlvPlant"])
    try:
        p.fly(0.5)
        s = p.get(*SENSED)
        t = p.get("rp.x", "rp.y", "rp.z", "rp.vx", "rp.vz", "altitude", "alpha", "beta", "mach", "p", "q", "r", "rp.fx", "rp.fy", "rp.fz")
        assert (s["gnss.x"], s["gnss.y"], s["gnss.z"], s["gnss.vx"], s["gnss.vz"]) == (t["rp.x"], t["rp.y"], t["rp.z"], t["rp.vx"], t["rp.vz"])
        assert (s["air.alpha"], s["air.beta"], s["air.mach"]) == (t["alpha"], t["beta"], t["mach"])
        # a held attitude: the gyros sense the Earth's rotation, the truth's rates
        assert (s["imu.p"], s["imu.q"], s["imu.r"]) == pytest.approx((t["p"], t["q"], t["r"]), abs=1e-12)
        assert s["radar.altitude"] == pytest.approx(t["altitude"], abs=1e-9)  # rp.alt = 0
        # the accelerometers output the step's mean specific force (Δv/h), the truth rp.f* the
        # instant's: the same magnitude within the change over one 10 ms step of a falling stage
        assert math.hypot(s["imu.fx"], s["imu.fy"], s["imu.fz"]) == pytest.approx(math.hypot(t["rp.fx"], t["rp.fy"], t["rp.fz"]), rel=2e-3)
        assert all(p.flags().values())
    finally:
        p.close()


ON = {"sensors.errors": 1, "sensors.seed": 3}


def flown(path, integers, params=None, seconds=1.0):
    p = Flight(path, params, integers)
    try:
        return p.fly(seconds)
    finally:
        p.close()


def test_a_seed_gives_one_flight_of_readings_and_another_seed_another(fmu_paths):
    path = fmu_paths["RlvPlant"]
    a, b, c = flown(path, ON), flown(path, ON), flown(path, {**ON, "sensors.seed": 4})
    assert a == b
    assert [r[1]["imu.fx"] for r in a] != [r[1]["imu.fx"] for r in c]
    truth = flown(path, {})
    # the errors are of the class's size: GNSS centimetres (the latency, 0.1 s at ≈ 360 m/s, adds ≈ 36 m), IMU ≪ 1 m/s²
    t, s = truth[-1][1], a[-1][1]
    assert 0.0 < abs(s["gnss.z"] - t["gnss.z"]) < 80.0 and abs(s["imu.fx"] - t["imu.fx"]) < 0.2


def test_gnss_fixes_come_late_and_not_at_all_in_an_outage(fmu_paths):
    rows = flown(fmu_paths["RlvPlant"], ON, {"gnss.outage_start": 0.5, "gnss.outage_duration": 0.3})
    for t, s, f in rows:
        if t < 0.1 - 1e-9:
            assert not f["gnss.valid"], t  # the first fix needs its latency
        elif 0.5 + 0.1 + 1e-6 < t < 0.8 + 0.1 - 1e-6:
            assert not f["gnss.valid"] and s["gnss.epoch"] == pytest.approx(0.4, abs=1e-9), (t, s["gnss.epoch"])
        elif t > 0.9 + 1e-6:
            assert f["gnss.valid"] and t - 0.2 <= s["gnss.epoch"] <= t - 0.1 + 1e-9, (t, s["gnss.epoch"])


def test_the_altimeter_reads_nothing_beyond_its_range_and_no_air_data_is_no_reading(fmu_paths):
    path = fmu_paths["RlvPlant"]
    last = flown(path, ON, seconds=0.1)[-1][2]
    assert not last["radar.valid"] and last["air.valid"]  # 10 km up, range 5 km
    assert flown(path, ON, {"radar.max_range": 20_000.0}, seconds=0.1)[-1][2]["radar.valid"]
    md = read_model_description(str(path))
    vs = {v.name: v for v in md.modelVariables}
    f = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier="RlvPlant", instanceName="p")
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    f.setInteger([vs[k].valueReference for k in ("init.mode", "sensors.errors")], [1, 1])
    f.setBoolean([vs["init.separated"].valueReference, vs["air.available"].valueReference], [True, False])
    f.setReal([vs[k].valueReference for k in DESCENDING], list(DESCENDING.values()))
    f.enterInitializationMode()
    f.exitInitializationMode()
    f.doStep(0.0, 0.01)
    assert f.getBoolean([vs["air.valid"].valueReference]) == [False]
    f.terminate()
    f.freeInstance()


def test_an_fmu_state_restores_the_sensors(fmu_paths):
    p = Flight(fmu_paths["RlvPlant"], {"gnss.outage_start": 0.6, "gnss.outage_duration": 0.2}, ON)
    try:
        p.fly(0.55)
        saved, t = p.f.getFMUState(), p.t
        first = p.fly(0.5)
        p.f.setFMUState(saved)
        p.t = t
        assert p.fly(0.5) == first
        p.f.freeFMUState(saved)
    finally:
        p.close()
