"""The guidance crate's modules import each other without a circle (issue #26: descendo/command.rs
-> descendo/guidance.rs -> phases/ -> descendo/command.rs was one): every module's `crate::` and
`super::` imports outside its tests, resolved to the module files of fmu_guidance/src, form an
acyclic graph (a module's edges to its own parent or children, `mod.rs` declaring them, aside)."""
from __future__ import annotations

import re
from pathlib import Path

from conftest import ROOT

SRC = ROOT / "fmu_guidance" / "src"


def module_of(path: Path) -> str:
    rel = path.relative_to(SRC).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "mod":
        parts.pop()
    return "::".join(parts)


def exists(module: str) -> bool:
    p = SRC.joinpath(*module.split("::"))
    return p.with_suffix(".rs").exists() or (p / "mod.rs").exists()


def imports() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for path in SRC.rglob("*.rs"):
        name = module_of(path)
        if name in ("lib", ""):
            continue
        parent = name.rsplit("::", 1)[0] if "::" in name else ""
        code = path.read_text().split("#[cfg(test)]")[0]
        deps = set()
        for base, rest in re.findall(r"\b(crate|super)::([a-z_]+(?:::[a-z_]+)*)", code):
            full = (f"{parent}::{rest}" if parent else rest) if base == "super" else rest
            parts = full.split("::")
            for k in range(len(parts), 0, -1):
                candidate = "::".join(parts[:k])
                if exists(candidate):
                    if candidate != name and not candidate.startswith(name + "::") and not name.startswith(candidate + "::"):
                        deps.add(candidate)
                    break
        graph[name] = deps
    return graph


def test_the_modules_import_each_other_without_a_circle():
    graph = imports()
    assert "descendo::guidance" in graph and "descendo::command" in graph, sorted(graph)
    state: dict[str, int] = {}
    circle: list[str] = []

    def visit(m: str, path: list[str]) -> bool:
        state[m] = 1
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                circle.extend(path[path.index(d):] + [m, d] if d in path else [m, d])
                return True
            if d not in state and visit(d, path + [m]):
                return True
        state[m] = 2
        return False

    for m in sorted(graph):
        if m not in state and visit(m, []):
            break
    assert not circle, " -> ".join(circle)
