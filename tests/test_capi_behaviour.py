"""Raw C API behaviour of the generic adapter (spec/fmi2.md §6 items 11–17 and 23–38), through
the Oscillator test FMU; the analytic solution is the reference wherever a value is checked."""
from __future__ import annotations

import ctypes as C
import locale
import math
import os
import struct
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from fmi2_capi import (CO_SIMULATION, DISCARD, ERROR, LAST_SUCCESSFUL_TIME, MODEL_EXCHANGE, OK, TERMINATED_KIND,
                       WARNING, Instance, Library, Log, vrs)

HERE = Path(__file__).parent


def analytic_x(t, x0=1.0, v0=0.0, w=2.0, z=0.1, u=0.0):
    wd = w * math.sqrt(1 - z * z)
    a = x0 - u
    return u + math.exp(-z * w * t) * (a * math.cos(wd * t) + (v0 + z * w * a) / wd * math.sin(wd * t))


def instantiate_raw(lib, osc, log, name=b"x", fmu_type=CO_SIMULATION, guid=None, uri=b"default", functions=True):
    g = osc.guid.encode() if guid is None else guid
    u = osc.resource_uri.encode() if uri == b"default" else uri
    return lib.Instantiate(name, fmu_type, g, u, C.byref(log.functions) if functions else None, 0, 0)


# ---- Instantiate / free ----------------------------------------------------------------------------

@pytest.mark.parametrize("kw,needle", [
    (dict(guid=b"{00000000-0000-0000-0000-000000000000}"), "GUID"),
    (dict(guid=None), None),
    (dict(fmu_type=MODEL_EXCHANGE), "fmuType"),
    (dict(fmu_type=7), "fmuType"),
    (dict(name=b""), "instanceName"),
    (dict(name=b"   "), "instanceName"),
    (dict(name=None), "instanceName"),
])
def test_instantiate_refusals_return_null_and_log(osc_lib, osc, kw, needle):
    log = Log()
    if needle is None:  # a NULL GUID
        c = osc_lib.Instantiate(b"x", CO_SIMULATION, None, osc.resource_uri.encode(), C.byref(log.functions), 0, 0)
        needle = "fmuGUID"
    else:
        c = instantiate_raw(osc_lib, osc, log, **kw)
    assert not c
    assert any(needle in m for _, _, m in log.errors()), str(log)


def test_instantiate_with_null_functions_returns_null(osc_lib, osc):
    assert not instantiate_raw(osc_lib, osc, Log(), functions=False)


@pytest.mark.parametrize("form", ["file:///", "file:/", "percent", "null", "empty", "localhost"])
def test_resource_uri_forms(osc_lib, osc, tmp_path, form):
    d = tmp_path / "my resources"
    d.mkdir()
    uri = {
        "file:///": d.as_uri(), "file:/": "file:" + str(d), "percent": d.as_uri(),
        "null": None, "empty": "", "localhost": "file://localhost" + str(d),
    }[form]
    if form == "percent":
        assert "%20" in uri
    log = Log()
    c = instantiate_raw(osc_lib, osc, log, uri=None if uri is None else uri.encode())
    assert c, str(log)
    assert not log.errors()
    osc_lib.FreeInstance(c)


def resource_text(inst):
    s = (C.c_char_p * 1)()
    assert inst.lib.GetString(inst.c, vrs(inst.vr("resource_text")), 1, s) == OK
    return s[0].decode()


@pytest.mark.parametrize("uri", ["given", "file:/", "null", "empty"])
def test_resources_are_found_with_or_without_a_uri(osc_lib, osc, uri):
    """libcosim passes NULL: the adapter then finds resources/ from the binary's own path."""
    u = {"given": osc.resource_uri, "file:/": "file:" + str(osc.root / "resources"), "null": None, "empty": ""}[uri]
    inst = Instance(osc_lib, osc, resource_uri=u)
    inst.init()
    assert resource_text(inst) == "oscillator resource probe"
    inst.free()


def test_a_wrong_resource_uri_is_not_silently_replaced(osc_lib, osc, tmp_path):
    inst = Instance(osc_lib, osc, resource_uri=tmp_path.as_uri())
    inst.init()
    assert resource_text(inst) == ""
    inst.free()


def test_callbacks_and_name_are_copied(osc_lib, osc):
    log = Log()
    name = C.create_string_buffer(b"original")
    funcs = CallbackCopy(log)
    c = osc_lib.Instantiate(name, CO_SIMULATION, osc.guid.encode(), None, C.byref(funcs.struct), 0, 0)
    assert c
    C.memset(name, ord("Z"), 8)          # the caller reuses its buffers …
    funcs.struct.componentEnvironment = None
    funcs.struct.logger = type(funcs.struct.logger)()   # … and its callback struct
    assert osc_lib.DoStep(c, 0.0, 0.1, 1) == ERROR     # illegal: logs through the copied callback
    assert log.records and all(e == 0xC0FFEE for e in log.env_seen)
    assert "ZZZZ" not in str(log)
    osc_lib.FreeInstance(c)


class CallbackCopy:
    def __init__(self, log):
        from fmi2_capi import CallbackFunctions
        self.struct = CallbackFunctions(log.callback, None, None, None, C.c_void_p(0xC0FFEE))


def rss_kib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024


def test_1000_instantiate_free_cycles_do_not_leak(osc_lib, osc):
    log = Log()
    def cycle(n):
        for _ in range(n):
            c = instantiate_raw(osc_lib, osc, log)
            assert c
            osc_lib.SetupExperiment(c, 0, 0, 0, 0, 0)
            osc_lib.EnterInitializationMode(c)
            osc_lib.ExitInitializationMode(c)
            osc_lib.DoStep(c, 0.0, 0.01, 1)
            p = C.c_void_p()
            osc_lib.GetFMUstate(c, C.byref(p))   # deliberately not freed: FreeInstance owns it
            osc_lib.FreeInstance(c)
    cycle(200)
    before = rss_kib()
    cycle(1000)
    assert rss_kib() - before < 2048, "resident memory grew by more than 2 MiB over 1000 cycles"


def test_100_load_unload_cycles_in_a_fresh_process(osc):
    script = textwrap.dedent(f"""
        import sys, os; sys.path.insert(0, {str(HERE)!r})
        import pickle
        from pathlib import Path
        from fmi2_capi import Library, Instance, Unpacked
        u = Unpacked(Path({str(osc.root)!r}), {osc.guid!r}, 'Oscillator', pickle.loads(bytes.fromhex(sys.argv[1])))
        for k in range(100):
            lib = Library(u.binary)
            inst = Instance(lib, u)
            inst.init()
            assert inst.step(0.1) == 0
            inst.free()
            lib.close()
        tasks = os.listdir('/proc/self/task')
        print('threads', len(tasks))
    """)
    import pickle
    r = subprocess.run([sys.executable, "-c", script, pickle.dumps(osc.variables).hex()], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "threads 1", r.stdout


def test_two_instances_share_nothing(osc_lib, osc):
    a, b = Instance(osc_lib, osc, "a"), Instance(osc_lib, osc, "b")
    assert b.set_real(x0=-2.0, u=0.5) == OK
    a.init(); b.init()
    for _ in range(100):
        assert a.step(0.01) == OK and b.step(0.01) == OK
    xa, xb = a.get_real("x")[0], b.get_real("x")[0]
    assert abs(xa - analytic_x(1.0)) < 1e-9
    assert abs(xb - analytic_x(1.0, x0=-2.0, u=0.5)) < 1e-9
    a.free(); b.free()


def run_once(inst, n=150, h=0.01):
    inst.init()
    out = []
    for _ in range(n):
        assert inst.step(h) == OK
        out.append(inst.get_real("x", "v"))
    return out


def test_reset_then_rerun_is_bit_identical(osc_lib, osc):
    inst = Instance(osc_lib, osc)
    inst.set_real(x0=0.3)
    first = run_once(inst)
    assert inst.lib.Terminate(inst.c) == OK
    assert inst.lib.Reset(inst.c) == OK
    inst.set_real(x0=0.3)
    second = run_once(inst)
    assert [struct.pack("dd", *r) for r in first] == [struct.pack("dd", *r) for r in second]
    inst.free()


# ---- Get / Set ---------------------------------------------------------------------------------------

def test_unknown_vr_and_wrong_type_are_errors(osc_lib, osc):
    inst = Instance(osc_lib, osc); inst.init()
    d = C.c_double()
    assert inst.lib.GetReal(inst.c, vrs(9999), 1, C.byref(d)) == ERROR
    assert inst.log.has(ERROR, "unknown value reference 9999")
    inst.free()
    inst = Instance(osc_lib, osc); inst.init()
    assert inst.lib.GetReal(inst.c, vrs(inst.vr("steps")), 1, C.byref(d)) == ERROR
    assert inst.log.has(ERROR, "is of type Integer, not Real")
    inst.free()


def test_set_of_fixed_parameter_after_initialization_is_an_error(osc_lib, osc):
    inst = Instance(osc_lib, osc); inst.init()
    assert inst.set_real(omega=3.0) == ERROR
    assert inst.log.has(ERROR, "'omega'") and inst.log.has(ERROR, "cannot be set in state StepComplete")
    inst.free()


def test_set_of_output_is_an_error(osc_lib, osc):
    inst = Instance(osc_lib, osc)
    assert inst.set_real(x=3.0) == ERROR
    inst.free()


def test_inputs_and_tunable_parameters_settable_at_communication_points(osc_lib, osc):
    inst = Instance(osc_lib, osc); inst.init()
    assert inst.step(0.01) == OK
    assert inst.set_real(u=1.0, gain=2.0) == OK
    assert inst.get_real("y_ft") == [2.0]   # Get after Set, no DoStep in between: consistent
    inst.free()


def test_zero_length_arrays(osc_lib, osc):
    inst = Instance(osc_lib, osc); inst.init()
    for f in ("GetReal", "GetInteger", "GetBoolean", "GetString", "SetReal", "SetInteger", "SetBoolean", "SetString"):
        assert getattr(inst.lib, f)(inst.c, None, 0, None) == OK, f
        assert getattr(inst.lib, f)(inst.c, None, 1, None) == ERROR, f
        inst.lib.Reset(inst.c); inst.init()
    inst.free()


def test_non_finite_real_is_refused_with_discard(osc_lib, osc):
    inst = Instance(osc_lib, osc); inst.init()
    assert inst.set_real(u=0.25) == OK
    for bad in (math.nan, math.inf, -math.inf):
        inst.log.clear()
        assert inst.set_real(u=bad) == DISCARD
        assert inst.log.has(DISCARD, "'u'") and inst.log.has(DISCARD, "not finite")
    assert inst.step(0.01) == OK
    assert inst.get_real("u") == [0.25]
    inst.free()


def test_out_of_range_input_saturates_with_warning_and_parameter_is_refused(osc_lib, osc):
    inst = Instance(osc_lib, osc)
    assert inst.set_real(zeta=5.0) == DISCARD          # parameter: refused
    assert inst.log.has(DISCARD, "'zeta'") and inst.log.has(DISCARD, "refused")
    inst.init()
    assert inst.set_real(u=1e6) == WARNING             # input: saturated to its max
    assert inst.get_real("u") == [100.0]
    assert inst.log.has(WARNING, "saturated to 100")
    inst.free()


def test_any_nonzero_boolean_is_true(osc_lib, osc):
    inst = Instance(osc_lib, osc); inst.init()
    v = (C.c_int * 1)(-7)
    assert inst.lib.SetBoolean(inst.c, vrs(inst.vr("test.inject_nan")), 1, v) == OK
    assert inst.get_boolean("test.inject_nan") == [1]
    inst.free()


def test_set_string_copies_its_input(osc_lib, osc):
    inst = Instance(osc_lib, osc)
    buf = C.create_string_buffer(b"hello %s #r1# ")
    arr = (C.c_char_p * 1)(C.cast(buf, C.c_char_p))
    assert inst.lib.SetString(inst.c, vrs(inst.vr("label")), 1, arr) == OK
    C.memset(buf, ord("X"), 5)
    inst.init()
    s = (C.c_char_p * 1)()
    assert inst.lib.GetString(inst.c, vrs(inst.vr("label_out")), 1, s) == OK
    assert s[0] == b"hello %s #r1# "
    inst.free()


# ---- DoStep and time ----------------------------------------------------------------------------------

def test_step_size_and_communication_point_checks(osc_lib, osc):
    for h, tc, needle in [(0.0, 5.0, "communicationStepSize"), (-0.1, 5.0, "communicationStepSize"),
                          (math.nan, 5.0, "communicationStepSize"), (0.1, 5.1, "expected currentCommunicationPoint"),
                          (0.1, 0.0, "expected currentCommunicationPoint")]:
        inst = Instance(osc_lib, osc); inst.init(start=5.0, stop=6.0)
        assert inst.lib.DoStep(inst.c, tc, h, 1) == ERROR
        assert inst.log.has(ERROR, needle), str(inst.log)
        inst.free()
    inst = Instance(osc_lib, osc); inst.init(start=5.0, stop=6.0)
    assert inst.lib.DoStep(inst.c, 5.0 + 1e-12, 0.5, 1) == OK      # within the tolerance
    inst.t = 5.5
    assert inst.lib.DoStep(inst.c, 5.5, 0.6, 1) == ERROR          # past stopTime
    assert inst.log.has(ERROR, "stopTime")
    inst.free()


def test_nanosecond_derived_times_are_accepted(osc_lib, osc):
    inst = Instance(osc_lib, osc); inst.init()
    step_ns = 10_000_000
    for k in range(300):
        assert inst.lib.DoStep(inst.c, (k * step_ns) / 1e9, step_ns / 1e9, 1) == OK, k
    assert abs(inst.get_real("x")[0] - analytic_x(3.0)) < 1e-9
    inst.free()


@pytest.mark.parametrize("h", [1e-4, 0.01, 0.37])
def test_variable_step_sizes_converge_to_the_analytic_solution(osc_lib, osc, h):
    inst = Instance(osc_lib, osc); inst.init()
    n = round(1.85 / h) if h < 0.37 else 5
    for _ in range(n):
        assert inst.step(h) == OK
    assert abs(inst.get_real("x")[0] - analytic_x(inst.t)) < 1e-9
    inst.free()


def test_discard_then_status_queries(osc_lib, osc):
    inst = Instance(osc_lib, osc); inst.init()
    assert inst.step(0.5) == OK
    inst.set_boolean(**{"test.inject_nan": True})
    assert inst.lib.DoStep(inst.c, 0.5, 0.1, 1) == DISCARD
    assert any("non-finite" in m or "became" in m for _, c, m in inst.log.records if c == "logStatusDiscard"), str(inst.log)
    d, b, i, s = C.c_double(), C.c_int(), C.c_int(), C.c_char_p()
    assert inst.lib.GetRealStatus(inst.c, LAST_SUCCESSFUL_TIME, C.byref(d)) == OK and d.value == 0.5
    assert inst.lib.GetBooleanStatus(inst.c, TERMINATED_KIND, C.byref(b)) == OK and b.value == 1
    assert inst.lib.GetStatus(inst.c, 0, C.byref(i)) == DISCARD
    assert inst.lib.GetIntegerStatus(inst.c, 0, C.byref(i)) == DISCARD
    assert inst.lib.GetStringStatus(inst.c, 1, C.byref(s)) == DISCARD
    assert inst.lib.GetRealStatus(inst.c, 0, C.byref(d)) == DISCARD
    assert inst.lib.Terminate(inst.c) == OK
    inst.free()


def test_unsupported_functions_return_error_with_a_log(osc_lib, osc):
    inst = Instance(osc_lib, osc); inst.init()
    assert inst.lib.GetDirectionalDerivative(inst.c, None, 0, None, 0, None, None) == ERROR
    assert inst.log.has(ERROR, "providesDirectionalDerivative")
    inst.free()
    inst = Instance(osc_lib, osc); inst.init()
    assert inst.lib.SetRealInputDerivatives(inst.c, None, 0, None, None) == ERROR
    assert inst.log.has(ERROR, "canInterpolateInputs")
    inst.free()
    inst = Instance(osc_lib, osc); inst.init()
    assert inst.lib.GetRealOutputDerivatives(inst.c, None, 0, None, None) == ERROR
    assert inst.lib.CancelStep(inst.c) == ERROR
    inst.free()


# ---- FMU state ------------------------------------------------------------------------------------------

def test_get_step_set_step_is_bit_exact_and_handles_are_reused(osc_lib, osc):
    inst = Instance(osc_lib, osc); inst.init()
    for _ in range(30):
        inst.step(0.01)
    h = inst.get_state()
    for _ in range(21):
        inst.step(0.01)
    ref = inst.get_real("x", "v")
    assert inst.lib.SetFMUstate(inst.c, h) == OK
    inst.t = 0.30
    for _ in range(21):
        assert inst.step(0.01) == OK
    assert inst.get_real("x", "v") == ref
    addr = h.value
    h2 = inst.get_state(h)                 # *state non-NULL: overwritten in place
    assert h2.value == addr
    assert inst.lib.FreeFMUstate(inst.c, C.byref(h)) == OK and h.value is None
    assert inst.lib.FreeFMUstate(inst.c, C.byref(h)) == OK        # NULL is ignored
    bogus = C.c_void_p(0x1234)
    assert inst.lib.SetFMUstate(inst.c, bogus) == ERROR           # not ours: refused, no crash
    inst.free()


def continue_from(inst, n=40):
    for _ in range(n):
        assert inst.step(0.01) == OK
    return inst.get_real("x", "v")


def test_serialized_state_restores_in_a_new_process(osc_lib, osc, tmp_path):
    inst = Instance(osc_lib, osc); inst.set_real(x0=0.7, u=0.1); inst.init()
    for _ in range(25):
        inst.step(0.01)
    blob = inst.serialize(inst.get_state())
    expected = continue_from(inst)
    inst.free()
    (tmp_path / "state.bin").write_bytes(blob)
    import pickle
    script = textwrap.dedent(f"""
        import sys, pickle, struct; sys.path.insert(0, {str(HERE)!r})
        from fmi2_capi import Library, Instance, Unpacked
        from pathlib import Path
        u = Unpacked(Path({str(osc.root)!r}), {osc.guid!r}, 'Oscillator', pickle.loads(bytes.fromhex(sys.argv[1])))
        lib = Library(u.binary); inst = Instance(lib, u); inst.init()
        s, h = inst.deserialize(Path(sys.argv[2]).read_bytes())
        assert s == 0, str(inst.log)
        assert lib.SetFMUstate(inst.c, h) == 0
        inst.t = 0.25
        for _ in range(40):
            assert inst.step(0.01) == 0
        print(struct.pack('dd', *inst.get_real('x', 'v')).hex())
    """)
    r = subprocess.run([sys.executable, "-c", script, pickle.dumps(osc.variables).hex(), str(tmp_path / "state.bin")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert bytes.fromhex(r.stdout.strip()) == struct.pack("dd", *expected)


def test_truncated_corrupted_and_foreign_states_are_refused(osc_lib, osc, libs, unpacked):
    inst = Instance(osc_lib, osc); inst.init(); inst.step(0.1)
    blob = inst.serialize(inst.get_state())
    corrupt = bytearray(blob); corrupt[len(blob) // 2] ^= 0x40
    plant = Instance(libs["RlvPlant"], unpacked["RlvPlant"]); plant.init()
    foreign = plant.serialize(plant.get_state())
    for bad, needle in [(blob[:-1], "checksum"), (blob[:10], "too short"), (bytes(corrupt), "checksum"),
                        (b"\0" * 64, "magic"), (foreign, "GUID")]:
        inst.log.clear()
        s, h = inst.deserialize(bad)
        assert s == ERROR and not h.value
        assert inst.log.has(ERROR, needle), (needle, str(inst.log))
    s, h = inst.deserialize(blob)
    assert s == OK and inst.lib.SetFMUstate(inst.c, h) == OK
    n = C.c_size_t()
    inst.lib.SerializedFMUstateSize(inst.c, h, C.byref(n))
    assert inst.lib.SerializeFMUstate(inst.c, h, C.create_string_buffer(n.value - 1), n.value - 1) == ERROR
    plant.free(); inst.free()


# ---- logging and process hygiene --------------------------------------------------------------------------

def test_log_messages_pass_percent_and_hash_verbatim(osc_lib, osc):
    inst = Instance(osc_lib, osc)
    weird = b"%s%n%d ## #r1# 100%"
    arr = (C.c_char_p * 1)(weird)
    assert inst.lib.SetDebugLogging(inst.c, 1, 1, arr) == ERROR      # unknown category
    assert inst.log.has(ERROR, "'%s%n%d ## #r1# 100%'"), str(inst.log)
    inst.free()


def test_logging_on_false_mutes_debug_but_not_errors(osc_lib, osc):
    quiet = Instance(osc_lib, osc, logging_on=False)
    quiet.init()
    assert not any(c in ("logEvents", "logAll") for _, c, _ in quiet.log.records)
    assert quiet.lib.DoStep(quiet.c, 99.0, 0.1, 1) == ERROR
    assert quiet.log.errors()
    quiet.free()
    loud = Instance(osc_lib, osc, logging_on=True)
    loud.init()
    assert any(c == "logEvents" for _, c, _ in loud.log.records)
    cats = (C.c_char_p * 1)(b"logEvents")
    assert loud.lib.SetDebugLogging(loud.c, 0, 1, cats) == OK
    loud.log.clear(); loud.lib.Terminate(loud.c)
    assert not any(c == "logEvents" for _, c, _ in loud.log.records)
    loud.free()


def test_process_state_is_untouched(osc_lib, osc):
    libm = C.CDLL("libm.so.6")
    before = (os.getcwd(), dict(os.environ), locale.setlocale(locale.LC_ALL), libm.fegetround())
    inst = Instance(osc_lib, osc); inst.init()
    for _ in range(10):
        inst.step(0.1)
    inst.serialize(inst.get_state())
    inst.lib.Terminate(inst.c); inst.free()
    after = (os.getcwd(), dict(os.environ), locale.setlocale(locale.LC_ALL), libm.fegetround())
    assert before == after
