"""A fixed-step FMI 2.0 co-simulation master on fmpy: loads FMUs, applies one scenario to all of
them, connects outputs to inputs of the same name, and steps them in lock-step (Jacobi: all
outputs are read at t, then every FMU steps from t to t + h). Used by run_mission.py."""
from __future__ import annotations

import math
import sys
import time
from ctypes import byref
from dataclasses import dataclass, field
from pathlib import Path

from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2Boolean, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2Integer, fmi2Real, fmi2ValueReference)
from fmpy.logging import addLoggerProxy


class MasterError(RuntimeError):
    pass


@dataclass
class Component:
    name: str
    fmu: FMU2Slave
    variables: dict
    unzip_dir: str

    def vr(self, name):
        return self.variables[name].valueReference

    def get(self, names):
        out = {}
        for kind in ("Real", "Integer", "Boolean"):
            ns = [n for n in names if self.variables[n].type == kind]
            if ns:
                vals = getattr(self.fmu, f"get{kind}")([self.vr(n) for n in ns])
                out.update(zip(ns, vals))
        return out

    def set(self, values: dict):
        for kind, conv in (("Real", float), ("Integer", int), ("Boolean", bool)):
            ns = [n for n in values if self.variables[n].type == kind]
            if ns:
                getattr(self.fmu, f"set{kind}")([self.vr(n) for n in ns], [conv(values[n]) for n in ns])


# FMUs unzipped by this process, by (path, size, modification time): a campaign worker flies many
# runs and unzips each FMU once.
_UNZIPPED: dict[tuple, tuple] = {}


C_TYPES = {"Real": fmi2Real, "Integer": fmi2Integer, "Boolean": fmi2Boolean}


class Channel:
    """A fixed set of one component's variables read or written at every step, with its
    value-reference and value arrays built once (fmpy's getReal & co. build both on every call,
    which dominated the master's own time in a campaign)."""

    def __init__(self, c: Component, names: list):
        self.c = c
        self.parts = []
        for kind, ctype in C_TYPES.items():
            ns = [n for n in names if c.variables[n].type == kind]
            if ns:
                vrs = (fmi2ValueReference * len(ns))(*[c.vr(n) for n in ns])
                self.parts.append((kind, ns, vrs, (ctype * len(ns))()))

    def read(self):
        """Fill the value arrays from the FMU."""
        fmu = self.c.fmu
        for kind, ns, vrs, vals in self.parts:
            getattr(fmu, f"fmi2Get{kind}")(fmu.component, vrs, len(ns), vals)

    def get(self) -> dict:
        self.read()
        out = {}
        for _, ns, _, vals in self.parts:
            out.update(zip(ns, vals))
        return out


def load(path: Path, instance_name: str) -> Component:
    if not Path(path).exists():
        raise MasterError(f"{path} does not exist: build the FMUs first (cargo run --release -p build_fmu)")
    st = Path(path).stat()
    key = (str(Path(path).resolve()), st.st_size, st.st_mtime_ns)
    if key not in _UNZIPPED:
        _UNZIPPED[key] = (read_model_description(str(path)), extract(str(path)))
    md, d = _UNZIPPED[key]
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=instance_name)
    return Component(instance_name, fmu, {v.name: v for v in md.modelVariables}, d)


@dataclass
class Connection:
    """Outputs of `src` to the inputs of the same names of `dst`: one value array per type shared
    by both sides, so a step's exchange copies no value in Python."""
    src: Component
    dst: Component
    names: list = field(default_factory=list)

    def __post_init__(self):
        self.channel = Channel(self.src, self.names)
        self.dst_vrs = [(kind, (fmi2ValueReference * len(ns))(*[self.dst.vr(n) for n in ns]), vals)
                        for kind, ns, _, vals in self.channel.parts]

    def transfer(self):
        self.channel.read()
        fmu = self.dst.fmu
        for kind, vrs, vals in self.dst_vrs:
            getattr(fmu, f"fmi2Set{kind}")(fmu.component, vrs, len(vals), vals)


STATUS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]


def file_callbacks(log):
    """fmi2CallbackFunctions whose logger writes "[status] instance category: message" lines to the
    open text file `log` (fmpy's logger proxy formats the variadic message first)."""
    def logger(_component, instance, status, category, message):
        label = STATUS[status] if 0 <= status < len(STATUS) else str(status)
        log.write(f"[{label}] {instance.decode(errors='replace')} {category.decode(errors='replace')}: "
                  f"{message.decode(errors='replace')}\n")
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(logger)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(cb))
    return cb


class Master:
    def __init__(self, components: list[Component], log=None):
        """`log`: an open text file for every FMU's log messages (instances get loggingOn = True);
        None: fmpy's default logger with loggingOn = False (warnings and errors only)."""
        self.components = components
        self.log = log
        self.dostep_s = 0.0  # wall clock spent inside the FMUs' fmi2DoStep
        self.callbacks = file_callbacks(log) if log is not None else None
        self.connections = []
        for dst in components:
            for src in components:
                if src is dst:
                    continue
                names = [n for n, v in dst.variables.items() if v.causality == "input"
                         and n in src.variables and src.variables[n].causality == "output"]
                if names:
                    self.connections.append(Connection(src, dst, names))

    def apply_parameters(self, params: dict):
        """Each parameter goes to every component that declares it; one no component knows is an error."""
        unknown = [k for k in params if not any(k in c.variables for c in self.components)]
        if unknown:
            raise MasterError(f"scenario parameters no FMU declares: {unknown}")
        for c in self.components:
            mine = {k: v for k, v in params.items() if k in c.variables}
            bad = [k for k in mine if c.variables[k].causality != "parameter"]
            if bad:
                raise MasterError(f"{c.name}: {bad} are not parameters")
            c.set(mine)

    def initialize(self, params: dict, start: float, stop: float | None):
        for c in self.components:
            c.fmu.instantiate(callbacks=self.callbacks, loggingOn=self.log is not None)
            c.fmu.setupExperiment(startTime=start, stopTime=stop)
        self.apply_parameters(params)
        for c in self.components:
            c.fmu.enterInitializationMode()
        for c in self.components:
            c.fmu.exitInitializationMode()
        self.exchange()

    def exchange(self):
        for con in self.connections:
            con.transfer()

    def step(self, t: float, h: float):
        t0 = time.perf_counter()
        for c in self.components:
            c.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        self.dostep_s += time.perf_counter() - t0
        self.exchange()

    def terminate(self):
        for c in self.components:
            try:
                c.fmu.terminate()
            finally:
                c.fmu.freeInstance()
                c.fmu.component = None

    def close(self):
        """Free every instance after a failure (terminate where the FMU still allows it)."""
        for c in self.components:
            if getattr(c.fmu, "component", None) is None:
                continue
            try:
                c.fmu.terminate()
            except Exception:  # noqa: BLE001 (an FMU in Error state refuses fmi2Terminate)
                pass
            try:
                c.fmu.freeInstance()
            except Exception:  # noqa: BLE001
                pass
            c.fmu.component = None


class Progress:
    """A one-line progress bar on stderr (quiet when stderr is not a terminal, except at the end)."""

    def __init__(self, total: float, label: str):
        self.total, self.label, self.t0, self.last = total, label, time.perf_counter(), -1
        self.tty = sys.stderr.isatty()

    def update(self, t: float, note: str = ""):
        pct = int(100 * min(t / self.total, 1.0)) if self.total > 0 else 100
        if pct != self.last and (self.tty or pct % 25 == 0):
            bar = "#" * (pct // 4) + "-" * (25 - pct // 4)
            end = "\r" if self.tty else "\n"
            sys.stderr.write(f"{self.label} [{bar}] {pct:3d}% t={t:7.2f} s {note}{end}")
            sys.stderr.flush()
            self.last = pct

    def done(self):
        if self.tty:
            sys.stderr.write("\n")
        return time.perf_counter() - self.t0


def finite(x) -> bool:
    return not isinstance(x, float) or math.isfinite(x)
