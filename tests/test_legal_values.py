"""Every legal value of every parameter and input of the three FMUs, one at a time, through the raw
C API: the ends of its declared range, −0.0, the smallest subnormal, and the largest finite value
where the range allows it (issue #28 item 6). Each is set, the instance initialised and stepped
once, and the state it then returns restored.

What must hold: no call returns fmi2Fatal (a dead instance: a panic caught at the C ABI); a value
set within its range is accepted; an input the model cannot use is refused at the step that would
use it (fmi2Discard, the input named in the log), never an fmi2Error; a parameter the model cannot
use is refused at fmi2ExitInitializationMode with a logged reason; and a state an FMU returned
always restores (fmi2SetFMUstate OK)."""
from __future__ import annotations

import ctypes as C
import math

import pytest

from fmi2_capi import DISCARD, ERROR, FATAL, OK, STATUS_NAMES, WARNING, Instance, vrs

HUGE = 1.7976931348623157e308
SUBNORMAL = 5e-324
INT_MIN, INT_MAX = -2**31, 2**31 - 1


def legal_values(v) -> list[float]:
    """The values to try for a variable: its range ends and the awkward values inside the range."""
    if v.type == "Boolean":
        return [0, 1]
    if v.type == "Integer":
        lo = int(v.min) if v.min is not None else INT_MIN
        hi = int(v.max) if v.max is not None else INT_MAX
        return sorted({lo, hi, max(lo, min(hi, 0))})
    lo = float(v.min) if v.min is not None else -HUGE
    hi = float(v.max) if v.max is not None else HUGE
    inside = [x for x in (-0.0, SUBNORMAL) if lo <= x <= hi]
    return [lo, hi] + inside


def cases(unpacked_names):
    return [(fmu, name) for fmu, names in unpacked_names for name in names]


def set_value(inst: Instance, v, x) -> int:
    vr = vrs(v.vr)
    if v.type == "Real":
        return inst.lib.SetReal(inst.c, vr, 1, (C.c_double * 1)(x))
    if v.type == "Integer":
        return inst.lib.SetInteger(inst.c, vr, 1, (C.c_int * 1)(x))
    return inst.lib.SetBoolean(inst.c, vr, 1, (C.c_int * 1)(x))


def settable(v) -> bool:
    return v.causality in ("parameter", "input") and v.variability != "constant" and v.type in ("Real", "Integer", "Boolean")


def fly_one(libs, unpacked, fmu: str, v, x) -> list[str]:
    """Set `x` on `v`, initialise, step, and round-trip the state; the list of what went wrong."""
    inst = Instance(libs[fmu], unpacked[fmu])
    wrong = []
    try:
        def check(what: str, status: int, allowed: tuple[int, ...]) -> int:
            if status not in allowed:
                wrong.append(f"{what} → {STATUS_NAMES[status]}")
            return status

        is_input = v.causality == "input"
        assert inst.setup() == OK
        assert inst.lib.EnterInitializationMode(inst.c) == OK
        if not is_input:
            check("set in initialization mode", set_value(inst, v, x), (OK,))
        exit_status = check("fmi2ExitInitializationMode", inst.lib.ExitInitializationMode(inst.c), (OK, WARNING, ERROR))
        if exit_status == ERROR:
            if not inst.log.errors():
                wrong.append("fmi2ExitInitializationMode refused the value without a logged reason")
            return wrong
        if is_input:
            check("set after initialization", set_value(inst, v, x), (OK,))
        step = check("fmi2DoStep", inst.lib.DoStep(inst.c, 0.0, 0.01, 1), (OK, WARNING, DISCARD))
        if step == DISCARD and not any(v.name in m for st, _, m in inst.log.records if st >= DISCARD):
            wrong.append(f"fmi2DoStep discarded without naming {v.name} in the log")
        h = C.c_void_p()
        if check("fmi2GetFMUstate", inst.lib.GetFMUstate(inst.c, C.byref(h)), (OK,)) == OK:
            check("fmi2SetFMUstate of the state it returned", inst.lib.SetFMUstate(inst.c, h), (OK,))
            inst.lib.FreeFMUstate(inst.c, C.byref(h))
    finally:
        if any("Fatal" in w for w in wrong) or wrong:
            wrong.append(str(inst.log)[-2000:])
        inst.free()
    return wrong


@pytest.mark.parametrize("fmu", ["RlvPlant", "RlvGuidance", "RlvControl"])
def test_every_legal_value_of_every_parameter_and_input_is_handled(libs, unpacked, fmu):
    failures = []
    for v in unpacked[fmu].variables.values():
        if not settable(v):
            continue
        for x in legal_values(v):
            wrong = fly_one(libs, unpacked, fmu, v, x)
            if wrong:
                failures.append(f"{v.name} = {x!r}: " + "; ".join(wrong[:-1]) + "\n" + wrong[-1])
    assert not failures, f"{len(failures)} values mishandled; the first:\n" + "\n\n".join(failures[:3])


def test_the_two_reproducers_of_issue_28(libs, unpacked):
    """RlvControl: ctl.integral_ratio = −0.0 (inside [0, 1]) set in initialization mode, then a step
    (was fmi2Fatal, 'min > max'); x_cg = the largest double, a step, and the state it returned
    restored (was: the step OK, the restore refused)."""
    v = unpacked["RlvControl"].variables
    assert fly_one(libs, unpacked, "RlvControl", v["ctl.integral_ratio"], -0.0) == []
    assert math.copysign(1.0, -0.0) < 0
    assert fly_one(libs, unpacked, "RlvControl", v["x_cg"], HUGE) == []
