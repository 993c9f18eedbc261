"""The house rules a test can see: one-way doors between rooms, no import cycle, bounds with reasons.

The doors are read from the code itself: every import statement of every first-party module,
lazy ones inside functions included. Inside the core, each subpackage's docstring says what it
may import (a line ``May import: ...``); this test holds the code to that sentence.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
ROOMS = ("graspbench", "recorders", "baselines", "leaderboard", "experiments")
# What each room outside the core may import of the others (graspbench is everybody's floor).
OUTSIDE = {
    "recorders": {"graspbench"},
    "baselines": {"graspbench"},
    "leaderboard": {"graspbench"},
    "experiments": {"graspbench", "baselines"},
}
FOUNDATION = {"graspbench.errors", "graspbench.version"}  # modules of the core's root every room may name


def modules() -> dict[str, Path]:
    out = {}
    for room in ROOMS:
        for path in sorted((ROOT / room).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


MODULES = modules()


def imports(path: Path) -> set[str]:
    """Every first-party module ``path`` imports, by full dotted name (``from a.b import c`` is
    ``a.b.c`` when ``c`` is a module, else ``a.b``)."""
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):  # imports for type annotations only do not run
        if isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING", "typing.TYPE_CHECKING"):
            node.body = []
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for a in node.names:
                full = f"{node.module}.{a.name}"
                out.add(full if full in MODULES else node.module)
    return {m for m in out if m.split(".")[0] in ROOMS}


GRAPH = {name: imports(path) for name, path in MODULES.items()}


def room_of(module: str) -> str:
    parts = module.split(".")
    if parts[0] != "graspbench" or len(parts) == 1:
        return parts[0]
    candidate = ".".join(parts[:2])
    return candidate if (ROOT / "graspbench" / parts[1]).is_dir() else module


def declared_doors() -> dict[str, set[str]]:
    """Each core subpackage -> the rooms its docstring says it may import."""
    out = {}
    for init in sorted((ROOT / "graspbench").glob("*/__init__.py")):
        sub = f"graspbench.{init.parent.name}"
        doc = ast.get_docstring(ast.parse(init.read_text())) or ""
        match = re.search(r"May import: (.+?)\.(?:\n\n|$)", doc, re.S)
        assert match, f"{init.relative_to(ROOT)}: the docstring says what the subpackage owns and 'May import: ...'"
        text = " ".join(match.group(1).split())
        out[sub] = {"*"} if text.startswith("anything") else set(re.findall(r"graspbench(?:\.\w+)?", text))
    return out


DOORS = declared_doors()


@pytest.mark.parametrize("module", sorted(m for m in GRAPH if m.startswith("graspbench")))
def test_the_core_never_imports_the_other_rooms(module):
    assert not {m.split(".")[0] for m in GRAPH[module]} - {"graspbench"}, GRAPH[module]


@pytest.mark.parametrize("module", sorted(m for m in GRAPH if m.split(".")[0] in OUTSIDE))
def test_the_other_rooms_import_only_what_their_door_allows(module):
    room = module.split(".")[0]
    wrong = {m for m in GRAPH[module] if m.split(".")[0] not in OUTSIDE[room] | {room}}
    assert not wrong, f"{module} imports {sorted(wrong)}"


@pytest.mark.parametrize("sub", sorted(DOORS))
def test_core_subpackages_import_only_what_their_docstring_allows(sub):
    allowed = DOORS[sub]
    if "*" in allowed:
        return
    for module, targets in GRAPH.items():
        if room_of(module) != sub:
            continue
        for target in targets:
            there = room_of(target)
            if there == sub or target in FOUNDATION:
                continue
            assert there in allowed, f"{module} imports {target}; {sub} may import {', '.join(sorted(allowed))}"


def test_no_core_module_imports_the_package_itself():
    # `from graspbench import x` inside the core goes through the package's __init__, which
    # imports the whole core: a cycle waiting to happen. Only the outside rooms use the front door.
    offenders = [m for m, targets in GRAPH.items() if m.startswith("graspbench.") and "graspbench" in targets]
    assert not offenders


def test_there_is_no_import_cycle():
    index, low, stack, on, cycles = {}, {}, [], set(), []

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in GRAPH.get(v, ()):
            if w not in GRAPH:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    assert cycles == []


def test_no_two_modules_of_a_package_differ_only_by_a_suffix():
    # check/checks, verify/verify_run, records/recording side by side: look-alikes a newcomer confuses.
    rooms: dict[str, set[str]] = {}
    for name in MODULES:
        if "." in name:
            rooms.setdefault(name.rsplit(".", 1)[0], set()).add(name.rsplit(".", 1)[-1])
    clashes = [
        (room, a, b)
        for room, stems in rooms.items()
        for a in stems
        for b in stems
        if a != b and b.startswith(a) and b[len(a) :] in ("s", "_run", "ing", "_", "er")
    ]
    assert not clashes


def test_the_door_check_sees_a_forbidden_import(tmp_path):
    # The checks above must be able to fail: a module that imports a baseline is seen doing so,
    # lazily inside a function as well as at the top.
    bad = tmp_path / "bad.py"
    bad.write_text("import numpy\n\ndef f():\n    from baselines.svm import SVMStability\n    return SVMStability\n")
    assert "baselines.svm" in imports(bad)
    guarded = tmp_path / "guarded.py"
    guarded.write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import baselines.svm\n")
    assert imports(guarded) == set()


def test_every_dependency_bound_has_a_comment():
    text = (ROOT / "pyproject.toml").read_text()
    bounded = [line for line in text.splitlines() if re.match(r'\s*"[A-Za-z0-9_.\-\[\]]+\s*[<>=~!]', line)]
    assert len(bounded) >= 8  # the requirement lines were found at all
    for line in bounded:
        assert "#" in line or _previous_is_comment(text, line), f"bound without a reason: {line.strip()}"


def _previous_is_comment(text: str, line: str) -> bool:
    lines = text.splitlines()
    i = lines.index(line)
    return i > 0 and lines[i - 1].strip().startswith("#")


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    ci = [
        line
        for line in (ROOT / ".ci" / "run").read_text().splitlines()
        if line.strip() and not line.startswith(("#", "set ", "cd "))
    ]
    assert ci == ["./dev test"]
    assert "./dev test" in readme and "./dev demo" in readme
