"""Every FMI 2.0 CS function in every state of the state machine (spec/fmi2.md §1.5, checklist
items 18–22), through the raw C API of the Oscillator test FMU and of RlvControl (the same
generic adapter serves RlvPlant and RlvGuidance). The table of legal states below is written from
the standard's table, independently of the adapter's masks."""
from __future__ import annotations

import ctypes as C

import pytest

from fmi2_capi import DISCARD, ERROR, FATAL, OK, Instance, vrs

# Reachable states. stepInProgress / stepCanceled need an asynchronous FMU (canRunAsynchronuously
# is false), so no call sequence leads there.
STATES = ["Instantiated", "InitializationMode", "StepComplete", "StepFailed", "Terminated", "Error", "Fatal"]

I, IM, SC, SF, T, E = "Instantiated", "InitializationMode", "StepComplete", "StepFailed", "Terminated", "Error"
LEGAL = {
    "SetDebugLogging": {I, IM, SC, SF, T, E},
    "SetupExperiment": {I},
    "EnterInitializationMode": {I},
    "ExitInitializationMode": {IM},
    "Terminate": {SC, SF},
    "Reset": {I, IM, SC, SF, T, E},
    "GetReal": {IM, SC, SF, T, E},
    "GetInteger": {IM, SC, SF, T, E},
    "GetBoolean": {IM, SC, SF, T, E},
    "GetString": {IM, SC, SF, T, E},
    "SetReal": {I, IM, SC},
    "SetInteger": {I, IM, SC},
    "SetBoolean": {I, IM, SC},
    "SetString": {I, IM, SC},
    "GetFMUstate": {I, IM, SC, SF, T, E},
    "SetFMUstate": {I, IM, SC, SF, T, E},
    "FreeFMUstate": {I, IM, SC, SF, T, E},
    "SerializedFMUstateSize": {I, IM, SC, SF, T, E},
    "SerializeFMUstate": {I, IM, SC, SF, T, E},
    "DeSerializeFMUstate": {I, IM, SC, SF, T, E},
    "GetDirectionalDerivative": {IM, SC, SF, T, E},
    "SetRealInputDerivatives": {I, IM, SC},
    "GetRealOutputDerivatives": {SC, SF, T, E},
    "DoStep": {SC},
    "CancelStep": set(),  # only stepInProgress
    "GetStatus": {SC, SF, T},
    "GetRealStatus": {SC, SF, T},
    "GetIntegerStatus": {SC, SF, T},
    "GetBooleanStatus": {SC, SF, T},
    "GetStringStatus": {SC, SF, T},
}


# The variables each FMU's calls use: one of each type to get and to set (None: the FMU has no
# such variable, and the call is made with zero values, which is as well-formed), and how a step
# fails (a Boolean test hook, or a Real input out of the model's domain). RlvControl has no panic
# hook, so its Fatal state is not reachable.
PROBES = {
    "Oscillator": {"get_real": "x", "get_integer": "steps", "get_boolean": "at_rest", "get_string": "label_out",
                   "set_real": ("u", 0.5), "set_integer": "steps", "set_boolean": "test.inject_nan", "set_string": "label",
                   "fail": ("boolean", "test.inject_nan", True), "panic": "test.inject_panic"},
    "RlvControl": {"get_real": "tvc_y", "get_integer": "phase", "get_boolean": "sat.tvc", "get_string": None,
                   "set_real": ("pitch_cmd", 1.2), "set_integer": "phase", "set_boolean": "touchdown", "set_string": None,
                   "fail": ("real", "inertia_lateral", -1.0), "panic": None},
}


def call(inst: Instance, name: str) -> int:
    """Call `name` with well-formed arguments."""
    lib, c = inst.lib, inst.c
    probe = PROBES[inst.fmu_name]
    d, i, s, p = C.c_double(), C.c_int(), C.c_char_p(), C.c_void_p()
    n = C.c_size_t()
    one = lambda v: vrs(inst.vr(v))  # noqa: E731
    # (value references, count) of a probe; a missing one is a zero-length call
    ref = lambda key: (one(probe[key]), 1) if probe[key] else (None, 0)  # noqa: E731
    sr = probe["set_real"]
    calls = {
        "SetDebugLogging": lambda: lib.SetDebugLogging(c, 1, 0, None),
        "SetupExperiment": lambda: lib.SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
        "EnterInitializationMode": lambda: lib.EnterInitializationMode(c),
        "ExitInitializationMode": lambda: lib.ExitInitializationMode(c),
        "Terminate": lambda: lib.Terminate(c),
        "Reset": lambda: lib.Reset(c),
        "GetReal": lambda: lib.GetReal(c, *ref("get_real"), C.byref(d)),
        "GetInteger": lambda: lib.GetInteger(c, *ref("get_integer"), C.byref(i)),
        "GetBoolean": lambda: lib.GetBoolean(c, *ref("get_boolean"), C.byref(i)),
        "GetString": lambda: lib.GetString(c, *ref("get_string"), C.byref(s)),
        "SetReal": lambda: lib.SetReal(c, one(sr[0]), 1, C.byref(C.c_double(sr[1]))),
        "SetInteger": lambda: lib.SetInteger(c, *ref("set_integer"), C.byref(C.c_int(1))),
        "SetBoolean": lambda: lib.SetBoolean(c, *ref("set_boolean"), C.byref(C.c_int(0))),
        "SetString": lambda: lib.SetString(c, *ref("set_string"), C.byref(C.c_char_p(b"x"))),
        "GetFMUstate": lambda: lib.GetFMUstate(c, C.byref(p)),
        "SetFMUstate": lambda: lib.SetFMUstate(c, None),
        "FreeFMUstate": lambda: lib.FreeFMUstate(c, C.byref(C.c_void_p())),
        "SerializedFMUstateSize": lambda: lib.SerializedFMUstateSize(c, None, C.byref(n)),
        "SerializeFMUstate": lambda: lib.SerializeFMUstate(c, None, None, 0),
        "DeSerializeFMUstate": lambda: lib.DeSerializeFMUstate(c, b"", 0, C.byref(p)),
        "GetDirectionalDerivative": lambda: lib.GetDirectionalDerivative(c, None, 0, None, 0, None, None),
        "SetRealInputDerivatives": lambda: lib.SetRealInputDerivatives(c, None, 0, None, None),
        "GetRealOutputDerivatives": lambda: lib.GetRealOutputDerivatives(c, None, 0, None, None),
        "DoStep": lambda: lib.DoStep(c, inst.t, 0.01, 1),
        "CancelStep": lambda: lib.CancelStep(c),
        "GetStatus": lambda: lib.GetStatus(c, 0, C.byref(i)),
        "GetRealStatus": lambda: lib.GetRealStatus(c, 2, C.byref(d)),
        "GetIntegerStatus": lambda: lib.GetIntegerStatus(c, 0, C.byref(i)),
        "GetBooleanStatus": lambda: lib.GetBooleanStatus(c, 3, C.byref(i)),
        "GetStringStatus": lambda: lib.GetStringStatus(c, 1, C.byref(s)),
    }
    r = calls[name]()
    if p.value:  # a state that GetFMUstate allocated
        lib.FreeFMUstate(c, C.byref(p))
    return r


def reach(inst: Instance, state: str):
    """Drive a fresh instance into `state`."""
    if state == "Instantiated":
        return
    if state == "Error":
        assert inst.lib.ExitInitializationMode(inst.c) == ERROR  # illegal in Instantiated
        inst.log.clear()
        return
    assert inst.setup(0.0) == OK
    assert inst.lib.EnterInitializationMode(inst.c) == OK
    if state == "InitializationMode":
        return
    assert inst.lib.ExitInitializationMode(inst.c) == OK
    if state == "StepComplete":
        return
    probe = PROBES[inst.fmu_name]
    if state == "StepFailed":
        kind, name, value = probe["fail"]
        assert (inst.set_boolean if kind == "boolean" else inst.set_real)(**{name: value}) == OK
        assert inst.step(0.01) == DISCARD
    elif state == "Terminated":
        assert inst.lib.Terminate(inst.c) == OK
    elif state == "Fatal":
        assert inst.set_boolean(**{probe["panic"]: True}) == OK
        assert inst.step(0.01) == FATAL
    inst.log.clear()


CASES = [(m, f, s) for m in PROBES for f in LEGAL for s in STATES if s != "Fatal" or PROBES[m]["panic"]]


@pytest.mark.parametrize("fmu,func,state", CASES, ids=[f"{m}-{f}-{s}" for m, f, s in CASES])
def test_function_in_state(libs, unpacked, fmu, func, state):
    inst = Instance(libs[fmu], unpacked[fmu], name=f"{func}-{state}")
    inst.fmu_name = fmu
    try:
        reach(inst, state)
        r = call(inst, func)
        illegal = [m for st, cat, m in inst.log.records if "Illegal call sequence" in m]
        if state in LEGAL[func]:
            assert not illegal, f"fmi2{func} refused in {state}: {illegal}"
        else:
            assert r == ERROR, f"fmi2{func} in {state} returned {r}"
            errs = inst.log.errors()
            assert errs and any(f"fmi2{func}" in m and "Illegal call sequence" in m for _, _, m in errs), str(inst.log)
            assert all(cat == "logStatusError" for st, cat, m in errs if st == ERROR)
    finally:
        inst.free()


def test_null_component_returns_error_for_every_function(osc_lib):
    lib = osc_lib
    d, i, s, p, n = C.c_double(), C.c_int(), C.c_char_p(), C.c_void_p(), C.c_size_t()
    v = vrs(1)
    results = [
        lib.SetDebugLogging(None, 1, 0, None), lib.SetupExperiment(None, 0, 0, 0, 0, 0),
        lib.EnterInitializationMode(None), lib.ExitInitializationMode(None), lib.Terminate(None), lib.Reset(None),
        lib.GetReal(None, v, 1, C.byref(d)), lib.GetInteger(None, v, 1, C.byref(i)), lib.GetBoolean(None, v, 1, C.byref(i)),
        lib.GetString(None, v, 1, C.byref(s)), lib.SetReal(None, v, 1, C.byref(d)), lib.SetInteger(None, v, 1, C.byref(i)),
        lib.SetBoolean(None, v, 1, C.byref(i)), lib.SetString(None, v, 1, C.byref(s)), lib.GetFMUstate(None, C.byref(p)),
        lib.SetFMUstate(None, None), lib.FreeFMUstate(None, C.byref(p)), lib.SerializedFMUstateSize(None, None, C.byref(n)),
        lib.SerializeFMUstate(None, None, None, 0), lib.DeSerializeFMUstate(None, b"", 0, C.byref(p)),
        lib.GetDirectionalDerivative(None, None, 0, None, 0, None, None), lib.SetRealInputDerivatives(None, None, 0, None, None),
        lib.GetRealOutputDerivatives(None, None, 0, None, None), lib.DoStep(None, 0, 0.1, 1), lib.CancelStep(None),
        lib.GetStatus(None, 0, C.byref(i)), lib.GetRealStatus(None, 2, C.byref(d)), lib.GetIntegerStatus(None, 0, C.byref(i)),
        lib.GetBooleanStatus(None, 3, C.byref(i)), lib.GetStringStatus(None, 1, C.byref(s)),
    ]
    assert results == [ERROR] * len(results)
    lib.FreeInstance(None)  # a no-op
    assert lib.GetVersion() == b"2.0" and lib.GetTypesPlatform() == b"default"


def test_terminate_after_error_is_refused_but_reset_and_free_work(osc_lib, osc):
    inst = Instance(osc_lib, osc)
    inst.init()
    assert inst.lib.DoStep(inst.c, 0.0, -1.0, 1) == ERROR  # h <= 0 puts the instance in Error
    assert inst.lib.Terminate(inst.c) == ERROR
    assert inst.lib.Reset(inst.c) == OK
    inst.init()
    assert inst.step(0.1) == OK
    inst.free()


@pytest.mark.parametrize("fmu", list(PROBES))
def test_every_variable_readable_in_initialization_mode(libs, unpacked, fmu):
    inst = Instance(libs[fmu], unpacked[fmu])
    inst.fmu_name = fmu
    reach(inst, "InitializationMode")
    for v in unpacked[fmu].variables.values():
        vr = vrs(v.vr)
        out = {"Real": C.c_double(), "Integer": C.c_int(), "Boolean": C.c_int(), "String": C.c_char_p()}[v.type]
        f = getattr(inst.lib, f"Get{v.type}")
        assert f(inst.c, vr, 1, C.byref(out)) == OK, v.name
    inst.free()


def test_fatal_after_panic_keeps_the_host_alive(osc_lib, osc):
    inst = Instance(osc_lib, osc)
    inst.fmu_name = "Oscillator"
    reach(inst, "Fatal")
    inst2 = Instance(osc_lib, osc, name="other")  # the library is still usable
    inst2.init()
    assert inst2.step(0.1) == OK
    assert inst.lib.DoStep(inst.c, inst.t, 0.01, 1) == ERROR
    inst.free()
    inst2.free()


def test_panic_is_logged_as_fatal(osc_lib, osc):
    inst = Instance(osc_lib, osc)
    inst.init()
    inst.set_boolean(**{"test.inject_panic": True})
    assert inst.step(0.01) == FATAL
    assert any(st == FATAL and cat == "logStatusFatal" and "panic" in m for st, cat, m in inst.log.records), str(inst.log)
    inst.free()
