"""The quick command blocks of the README and the docs run exactly as printed, so they cannot rot.

A block is quick when the line before its fence is ``<!-- test: quick -->``: seconds, no network,
nothing outside the folder it runs in; ``<!-- test: slow -->`` marks one that takes minutes (a
regeneration), run by ``./dev test --slow`` after the page's quick blocks. The blocks of one page
run in order in a fresh folder
holding the repository's ``examples/`` and a link to its ``.venv``; bash blocks under ``set -euo
pipefail``, python blocks with the environment's interpreter.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCK = re.compile(r"<!-- test: quick -->\n```(bash|python)\n(.*?)```", re.S)
SLOW_BLOCK = re.compile(r"<!-- test: slow -->\n```(bash|python)\n(.*?)```", re.S)


def quick_blocks(page: Path) -> list[tuple[str, str]]:
    return BLOCK.findall(page.read_text())


def slow_blocks(page: Path) -> list[tuple[str, str]]:
    return SLOW_BLOCK.findall(page.read_text())


PAGES_WITH_BLOCKS = [p for p in PAGES if quick_blocks(p)]


def test_the_readme_and_the_predictor_guide_have_quick_blocks():
    assert len(quick_blocks(ROOT / "README.md")) >= 2
    assert quick_blocks(ROOT / "docs" / "predictors.md")


@pytest.mark.parametrize("page", PAGES_WITH_BLOCKS, ids=lambda p: str(p.relative_to(ROOT)))
def test_quick_blocks_run_as_printed(page, tmp_path):
    _run_blocks(page, quick_blocks(page), tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("page", [p for p in PAGES if slow_blocks(p)], ids=lambda p: str(p.relative_to(ROOT)))
def test_slow_blocks_run_as_printed(page, tmp_path):
    _run_blocks(page, quick_blocks(page) + slow_blocks(page), tmp_path, timeout=1800)


def test_the_datasets_page_regenerates_a_small_copy_in_its_slow_block():
    (block,) = slow_blocks(ROOT / "docs" / "datasets.md")  # what the slow test runs, present in the default run
    assert "graspbench download sim-pose-v1 --regenerate" in block[1]


def _run_blocks(page: Path, blocks: list[tuple[str, str]], tmp_path: Path, timeout: float = 600) -> None:
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    (tmp_path / ".venv").symlink_to(Path(sys.prefix))
    env = {
        **os.environ,
        "GRASPBENCH_CACHE": str(tmp_path / "cache"),
        "GRASPBENCH_SPLITS": str(tmp_path / "splits"),
        "HF_HUB_OFFLINE": "1",
        "MPLBACKEND": "Agg",
    }
    env.pop("GRASPBENCH_TASKS", None)
    for i, (language, code) in enumerate(blocks):
        argv = ["bash", "-c", "set -euo pipefail\n" + code] if language == "bash" else [sys.executable, "-c", code]
        done = subprocess.run(argv, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=timeout)
        assert done.returncode == 0, f"block {i + 1} of {page.name} failed:\n{code}\n--- stderr:\n{done.stderr[-3000:]}"
