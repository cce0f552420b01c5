"""FMU states in every state that allows fmi2GetFMUstate, in all three FMUs: each state an FMU
returned restores (fmi2SetFMUstate) and round-trips through fmi2SerializeFMUstate /
fmi2DeSerializeFMUstate (FMI 2.0 §2.1.8; both capabilities are declared). And a panic inside a
model reaches the host only through the logger: nothing on its stdout or stderr."""
from __future__ import annotations

import ctypes as C
import pickle
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from fmi2_capi import FATAL, OK, Instance

HERE = Path(__file__).parent
STATES = ["Instantiated", "InitializationMode", "StepComplete", "Terminated"]


def reach(inst: Instance, state: str):
    if state == "Instantiated":
        return
    assert inst.setup() == OK
    assert inst.lib.EnterInitializationMode(inst.c) == OK
    if state == "InitializationMode":
        return
    assert inst.lib.ExitInitializationMode(inst.c) == OK, str(inst.log)
    assert inst.step(0.01) == OK, str(inst.log)
    if state == "Terminated":
        assert inst.lib.Terminate(inst.c) == OK


@pytest.mark.parametrize("fmu", ["Oscillator", "RlvPlant", "RlvGuidance", "RlvControl"])
@pytest.mark.parametrize("state", STATES)
def test_every_returned_state_restores_and_round_trips(libs, unpacked, fmu, state):
    inst = Instance(libs[fmu], unpacked[fmu])
    try:
        reach(inst, state)
        h = inst.get_state()
        assert inst.lib.SetFMUstate(inst.c, h) == OK, f"{fmu} in {state}: {inst.log}"
        blob = inst.serialize(h)
        s, h2 = inst.deserialize(blob)
        assert s == OK, f"{fmu} in {state}: {inst.log}"
        assert inst.lib.SetFMUstate(inst.c, h2) == OK, f"{fmu} in {state}: {inst.log}"
        assert inst.serialize(h2) == blob
        assert not inst.log.errors(), str(inst.log)
        for handle in (h, h2):
            assert inst.lib.FreeFMUstate(inst.c, C.byref(handle)) == OK
    finally:
        inst.free()


def test_a_panic_is_reported_through_the_logger_only(osc):
    """A subprocess that makes the oscillator panic in fmi2DoStep: fmi2Fatal with the panic's
    message and location in the log, and not one byte on fd 1 or fd 2."""
    script = textwrap.dedent(f"""
        import sys, pickle; sys.path.insert(0, {str(HERE)!r})
        from fmi2_capi import Library, Instance, Unpacked, FATAL
        from pathlib import Path
        u = Unpacked(Path({str(osc.root)!r}), {osc.guid!r}, 'Oscillator', pickle.loads(bytes.fromhex(sys.argv[1])))
        inst = Instance(Library(u.binary), u); inst.init()
        inst.set_boolean(**{{"test.inject_panic": True}})
        ok = inst.step(0.01) == FATAL and any(st == FATAL and "panic: test hook test.inject_panic at " in m
                                              for st, _, m in inst.log.records)
        inst.free()
        sys.exit(0 if ok else 1)
    """)
    r = subprocess.run([sys.executable, "-c", script, pickle.dumps(osc.variables).hex()], capture_output=True,
                       env={"RUST_BACKTRACE": "1", "PATH": "/usr/bin:/bin"})
    assert r.returncode == 0, "no fmi2Fatal with the panic's message in the log"
    assert r.stdout == b"" and r.stderr == b"", (r.stdout, r.stderr)
