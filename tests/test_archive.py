"""Archive and static checks of every packaged FMU (spec/fmi2.md §6 items 1–10)."""
from __future__ import annotations

import re
import sys
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import pytest
from fmpy.validation import validate_fmu

from fmi2_capi import PROTOTYPES

NAMES = ["RlvPlant", "RlvGuidance", "RlvControl", "Oscillator"]


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validate_reports_no_problem(fmu_paths, name):
    assert validate_fmu(str(fmu_paths[name])) == []


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_cli_validate(fmu_paths, name):
    r = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(fmu_paths[name])], capture_output=True, text=True)
    assert r.returncode == 0 and "No problems found" in r.stdout, r.stdout + r.stderr


@pytest.mark.parametrize("name", NAMES)
def test_zip_layout(fmu_paths, name):
    with zipfile.ZipFile(fmu_paths[name]) as z:
        infos = z.infolist()
        names = [i.filename for i in infos]
        assert "modelDescription.xml" in names
        assert f"binaries/linux64/{name}.so" in names
        assert "documentation/index.html" in names
        for i in infos:
            assert "\\" not in i.filename
            assert i.compress_type in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED)
            assert i.extract_version <= 20, (i.filename, i.extract_version)
            assert i.flag_bits & 0x1 == 0, "encrypted"
            assert not (i.flag_bits & 0x8 and i.compress_type == zipfile.ZIP_STORED)
            mode = (i.external_attr >> 16) & 0o170000
            assert mode != 0o120000, f"{i.filename} is a symlink"
        assert not any(i.file_size >= 0xFFFFFFFF for i in infos)


@pytest.mark.parametrize("name", NAMES)
def test_exports_exactly_the_34_functions(unpacked, name):
    out = subprocess.run(["nm", "-D", "--defined-only", str(unpacked[name].binary)], capture_output=True, text=True, check=True).stdout
    symbols = {line.split()[-1] for line in out.splitlines() if line.strip()}
    assert symbols == set(PROTOTYPES), symbols ^ set(PROTOTYPES)


@pytest.mark.parametrize("name", NAMES)
def test_links_only_system_libraries(unpacked, name):
    out = subprocess.run(["ldd", str(unpacked[name].binary)], capture_output=True, text=True, check=True).stdout
    allowed = ("linux-vdso", "libc.so", "libm.so", "libgcc_s.so", "ld-linux", "libpthread", "libdl", "librt")
    for line in out.splitlines():
        lib = line.strip().split()[0].rsplit("/", 1)[-1]
        assert lib.startswith(allowed), f"unexpected dependency {line}"
    objdump = subprocess.run(["objdump", "-T", str(unpacked[name].binary)], capture_output=True, text=True, check=True).stdout
    versions = [tuple(map(int, v.split("."))) for v in re.findall(r"GLIBC_(\d+(?:\.\d+)+)", objdump)]
    # The build machine's glibc (Debian 12: 2.36) bounds what we can require.
    assert max(versions) <= (2, 36), max(versions)


@pytest.mark.parametrize("name", NAMES)
def test_description_attributes(unpacked, name):
    md = ET.parse(unpacked[name].root / "modelDescription.xml").getroot()
    assert md.get("fmiVersion") == "2.0"
    cs = md.find("CoSimulation")
    assert re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", cs.get("modelIdentifier"))
    assert cs.get("canNotUseMemoryManagementFunctions") == "true"
    assert cs.get("canGetAndSetFMUstate") == "true" and cs.get("canSerializeFMUstate") == "true"
    assert cs.get("providesDirectionalDerivative") in (None, "false")
    assert cs.get("canRunAsynchronuously") in (None, "false")
    assert float(md.find("DefaultExperiment").get("stepSize")) > 0
    variables = list(md.find("ModelVariables"))
    outputs = [i + 1 for i, v in enumerate(variables) if v.get("causality") == "output"]
    listed = [int(u.get("index")) for u in md.find("ModelStructure/Outputs")]
    assert listed == outputs
    for v in variables:
        t = v[0]
        if t.tag != "Real":
            assert v.get("variability") != "continuous", v.get("name")
        if v.get("causality") == "input":
            assert t.get("start") is not None, v.get("name")
        if v.get("causality") == "output":
            assert t.get("start") is None, v.get("name")
    units = {u.get("name") for u in md.find("UnitDefinitions")}
    for v in variables:
        if v[0].get("unit"):
            assert v[0].get("unit") in units


def test_guids_are_distinct_fingerprints(unpacked):
    guids = {u.guid for u in unpacked.values()}
    assert len(guids) == len(unpacked)
    for g in guids:
        assert re.fullmatch(r"\{[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}\}", g)


@pytest.mark.parametrize("name", NAMES)
def test_documentation_lists_every_variable(unpacked, name):
    html = (unpacked[name].root / "documentation" / "index.html").read_text()
    for v in unpacked[name].variables:
        assert f"<code>{v}</code>" in html, v


def test_direct_feedthrough_is_declared_truthfully(unpacked):
    """Oscillator.y_ft = gain * u depends on u at the same communication point; x does not."""
    md = ET.parse(unpacked["Oscillator"].root / "modelDescription.xml").getroot()
    names = [v.get("name") for v in md.find("ModelVariables")]
    deps = {names[int(u.get("index")) - 1]: u.get("dependencies") for u in md.find("ModelStructure/Outputs")}
    assert deps["y_ft"] == str(names.index("u") + 1)
    assert deps["x"] == ""
