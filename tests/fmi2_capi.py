"""A minimal ctypes importer for FMI 2.0 CS binaries: the raw C API, no fmpy in between.

Used by the state-machine, bad-argument, FMU-state and robustness tests. The logger callback is
declared with six arguments: on x86-64 System V a variadic argument travels in the same register
as a fixed one, so the sixth argument is the string our FMUs pass behind their "%s" format.
"""
from __future__ import annotations

import ctypes as C
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
import xml.etree.ElementTree as ET

OK, WARNING, DISCARD, ERROR, FATAL, PENDING = range(6)
STATUS_NAMES = ["fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"]
MODEL_EXCHANGE, CO_SIMULATION = 0, 1
DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED_KIND = range(4)

LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_char_p)
ALLOC = C.CFUNCTYPE(C.c_void_p, C.c_size_t, C.c_size_t)
FREE = C.CFUNCTYPE(None, C.c_void_p)
STEP_FINISHED = C.CFUNCTYPE(None, C.c_void_p, C.c_int)


class CallbackFunctions(C.Structure):
    _fields_ = [
        ("logger", LOGGER),
        ("allocateMemory", C.c_void_p),
        ("freeMemory", C.c_void_p),
        ("stepFinished", C.c_void_p),
        ("componentEnvironment", C.c_void_p),
    ]


vr_p = C.POINTER(C.c_uint)

# name -> (restype, argtypes)
PROTOTYPES = {
    "fmi2GetTypesPlatform": (C.c_char_p, []),
    "fmi2GetVersion": (C.c_char_p, []),
    "fmi2SetDebugLogging": (C.c_int, [C.c_void_p, C.c_int, C.c_size_t, C.POINTER(C.c_char_p)]),
    "fmi2Instantiate": (C.c_void_p, [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.POINTER(CallbackFunctions), C.c_int, C.c_int]),
    "fmi2FreeInstance": (None, [C.c_void_p]),
    "fmi2SetupExperiment": (C.c_int, [C.c_void_p, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double]),
    "fmi2EnterInitializationMode": (C.c_int, [C.c_void_p]),
    "fmi2ExitInitializationMode": (C.c_int, [C.c_void_p]),
    "fmi2Terminate": (C.c_int, [C.c_void_p]),
    "fmi2Reset": (C.c_int, [C.c_void_p]),
    "fmi2GetReal": (C.c_int, [C.c_void_p, vr_p, C.c_size_t, C.POINTER(C.c_double)]),
    "fmi2GetInteger": (C.c_int, [C.c_void_p, vr_p, C.c_size_t, C.POINTER(C.c_int)]),
    "fmi2GetBoolean": (C.c_int, [C.c_void_p, vr_p, C.c_size_t, C.POINTER(C.c_int)]),
    "fmi2GetString": (C.c_int, [C.c_void_p, vr_p, C.c_size_t, C.POINTER(C.c_char_p)]),
    "fmi2SetReal": (C.c_int, [C.c_void_p, vr_p, C.c_size_t, C.POINTER(C.c_double)]),
    "fmi2SetInteger": (C.c_int, [C.c_void_p, vr_p, C.c_size_t, C.POINTER(C.c_int)]),
    "fmi2SetBoolean": (C.c_int, [C.c_void_p, vr_p, C.c_size_t, C.POINTER(C.c_int)]),
    "fmi2SetString": (C.c_int, [C.c_void_p, vr_p, C.c_size_t, C.POINTER(C.c_char_p)]),
    "fmi2GetFMUstate": (C.c_int, [C.c_void_p, C.POINTER(C.c_void_p)]),
    "fmi2SetFMUstate": (C.c_int, [C.c_void_p, C.c_void_p]),
    "fmi2FreeFMUstate": (C.c_int, [C.c_void_p, C.POINTER(C.c_void_p)]),
    "fmi2SerializedFMUstateSize": (C.c_int, [C.c_void_p, C.c_void_p, C.POINTER(C.c_size_t)]),
    "fmi2SerializeFMUstate": (C.c_int, [C.c_void_p, C.c_void_p, C.c_char_p, C.c_size_t]),
    "fmi2DeSerializeFMUstate": (C.c_int, [C.c_void_p, C.c_char_p, C.c_size_t, C.POINTER(C.c_void_p)]),
    "fmi2GetDirectionalDerivative": (C.c_int, [C.c_void_p, vr_p, C.c_size_t, vr_p, C.c_size_t, C.POINTER(C.c_double), C.POINTER(C.c_double)]),
    "fmi2SetRealInputDerivatives": (C.c_int, [C.c_void_p, vr_p, C.c_size_t, C.POINTER(C.c_int), C.POINTER(C.c_double)]),
    "fmi2GetRealOutputDerivatives": (C.c_int, [C.c_void_p, vr_p, C.c_size_t, C.POINTER(C.c_int), C.POINTER(C.c_double)]),
    "fmi2DoStep": (C.c_int, [C.c_void_p, C.c_double, C.c_double, C.c_int]),
    "fmi2CancelStep": (C.c_int, [C.c_void_p]),
    "fmi2GetStatus": (C.c_int, [C.c_void_p, C.c_int, C.POINTER(C.c_int)]),
    "fmi2GetRealStatus": (C.c_int, [C.c_void_p, C.c_int, C.POINTER(C.c_double)]),
    "fmi2GetIntegerStatus": (C.c_int, [C.c_void_p, C.c_int, C.POINTER(C.c_int)]),
    "fmi2GetBooleanStatus": (C.c_int, [C.c_void_p, C.c_int, C.POINTER(C.c_int)]),
    "fmi2GetStringStatus": (C.c_int, [C.c_void_p, C.c_int, C.POINTER(C.c_char_p)]),
}
assert len(PROTOTYPES) == 34


@dataclass
class Variable:
    name: str
    vr: int
    type: str
    causality: str
    variability: str
    initial: str | None
    start: str | None
    min: str | None = None
    max: str | None = None


@dataclass
class Unpacked:
    """An FMU unzipped into a folder: its description and binary."""

    root: Path
    guid: str
    model_identifier: str
    variables: dict[str, Variable] = field(default_factory=dict)

    @property
    def binary(self) -> Path:
        return self.root / "binaries" / "linux64" / f"{self.model_identifier}.so"

    @property
    def resource_uri(self) -> str:
        return (self.root / "resources").as_uri()


def unpack(fmu: Path, dest: Path) -> Unpacked:
    with zipfile.ZipFile(fmu) as z:
        z.extractall(dest)
    md = ET.parse(dest / "modelDescription.xml").getroot()
    u = Unpacked(dest, md.get("guid"), md.find("CoSimulation").get("modelIdentifier"))
    for sv in md.find("ModelVariables"):
        t = sv[0]
        u.variables[sv.get("name")] = Variable(
            sv.get("name"), int(sv.get("valueReference")), t.tag, sv.get("causality", "local"),
            sv.get("variability", "continuous"), sv.get("initial"), t.get("start"), t.get("min"), t.get("max"))
    return u


class Library:
    """The 34 functions of one shared object, loaded with ctypes (RTLD_LOCAL)."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.dll = C.CDLL(str(path), mode=os.RTLD_LOCAL | os.RTLD_NOW)
        for name, (res, args) in PROTOTYPES.items():
            f = getattr(self.dll, name)
            f.restype, f.argtypes = res, args
            setattr(self, name[4:], f)

    def close(self):
        import _ctypes
        _ctypes.dlclose(self.dll._handle)


class Log:
    """Collects (status, category, message) triples from the FMU's logger callback."""

    def __init__(self):
        self.records: list[tuple[int, str | None, str]] = []
        self.env_seen: set[int | None] = set()

        def cb(env, name, status, category, fmt, arg):
            self.env_seen.add(env)
            text = arg.decode() if fmt == b"%s" and arg is not None else (fmt or b"").decode()
            self.records.append((status, category.decode() if category else None, text))

        self.callback = LOGGER(cb)
        self.functions = CallbackFunctions(self.callback, None, None, None, C.c_void_p(0xC0FFEE))

    def clear(self):
        self.records.clear()

    def errors(self):
        return [r for r in self.records if r[0] >= ERROR]

    def has(self, status: int, needle: str) -> bool:
        return any(s == status and needle in m for s, _, m in self.records)

    def __str__(self):
        return "\n".join(f"[{STATUS_NAMES[s]}|{c}] {m}" for s, c, m in self.records)


def vrs(*v: int):
    return (C.c_uint * len(v))(*v)


class Instance:
    """One FMU instance driven through the raw API, with helpers to reach each state."""

    def __init__(self, lib: Library, fmu: Unpacked, name: str = "inst", logging_on: bool = False,
                 resource_uri: str | None = "default", log: Log | None = None):
        self.lib, self.fmu = lib, fmu
        self.log = log or Log()
        uri = fmu.resource_uri if resource_uri == "default" else resource_uri
        self.c = lib.Instantiate(name.encode(), CO_SIMULATION, fmu.guid.encode(),
                                 None if uri is None else uri.encode(), C.byref(self.log.functions), 0, int(logging_on))
        if not self.c:
            raise RuntimeError(f"fmi2Instantiate returned NULL:\n{self.log}")
        self.t = 0.0

    def vr(self, name: str) -> int:
        return self.fmu.variables[name].vr

    def free(self):
        if self.c:
            self.lib.FreeInstance(self.c)
            self.c = None

    # -- lifecycle ---------------------------------------------------------------------------------
    def setup(self, start=0.0, stop=None):
        self.t = start
        return self.lib.SetupExperiment(self.c, 0, 0.0, start, int(stop is not None), stop or 0.0)

    def init(self, start=0.0, stop=None):
        assert self.setup(start, stop) == OK
        assert self.lib.EnterInitializationMode(self.c) == OK
        assert self.lib.ExitInitializationMode(self.c) == OK, str(self.log)

    def step(self, h: float) -> int:
        s = self.lib.DoStep(self.c, self.t, h, 1)
        if s <= WARNING:
            self.t += h
        return s

    # -- values ------------------------------------------------------------------------------------
    def get_real(self, *names: str) -> list[float]:
        out = (C.c_double * len(names))()
        s = self.lib.GetReal(self.c, vrs(*[self.vr(n) for n in names]), len(names), out)
        assert s == OK, f"GetReal {names}: {STATUS_NAMES[s]}\n{self.log}"
        return list(out)

    def set_real(self, **values: float) -> int:
        names = list(values)
        arr = (C.c_double * len(names))(*[values[n] for n in names])
        return self.lib.SetReal(self.c, vrs(*[self.vr(n) for n in names]), len(names), arr)

    def set_boolean(self, **values: bool) -> int:
        names = list(values)
        arr = (C.c_int * len(names))(*[int(values[n]) for n in names])
        return self.lib.SetBoolean(self.c, vrs(*[self.vr(n) for n in names]), len(names), arr)

    def get_boolean(self, *names: str) -> list[int]:
        out = (C.c_int * len(names))()
        assert self.lib.GetBoolean(self.c, vrs(*[self.vr(n) for n in names]), len(names), out) == OK
        return list(out)

    # -- FMU state ---------------------------------------------------------------------------------
    def get_state(self, handle: C.c_void_p | None = None) -> C.c_void_p:
        h = handle if handle is not None else C.c_void_p()
        assert self.lib.GetFMUstate(self.c, C.byref(h)) == OK, str(self.log)
        return h

    def serialize(self, h: C.c_void_p) -> bytes:
        n = C.c_size_t()
        assert self.lib.SerializedFMUstateSize(self.c, h, C.byref(n)) == OK
        buf = C.create_string_buffer(n.value)
        assert self.lib.SerializeFMUstate(self.c, h, buf, n.value) == OK
        return buf.raw

    def deserialize(self, data: bytes) -> tuple[int, C.c_void_p]:
        h = C.c_void_p()
        s = self.lib.DeSerializeFMUstate(self.c, data, len(data), C.byref(h))
        return s, h
