"""The house rules that a test can see: one-way doors and dependency bounds with reasons."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("path", sorted((ROOT / "graspbench").rglob("*.py")), ids=lambda p: str(p.relative_to(ROOT)))
def test_graspbench_never_imports_the_other_rooms(path):
    assert not _imports(path) & {"recorders", "baselines", "leaderboard"}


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
    ci = [l for l in (ROOT / ".ci" / "run").read_text().splitlines()
          if l.strip() and not l.startswith(("#", "set ", "cd "))]
    assert ci == ["./dev test"]
    assert "./dev test" in readme and "./dev demo" in readme
