"""The quick command blocks of the README and the docs run exactly as printed, so they cannot rot.

A block is quick when the line before its fence is ``<!-- test: quick -->``: seconds, no network,
nothing outside the folder it runs in. The blocks of one page run in order in a fresh folder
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


def quick_blocks(page: Path) -> list[tuple[str, str]]:
    return BLOCK.findall(page.read_text())


PAGES_WITH_BLOCKS = [p for p in PAGES if quick_blocks(p)]


def test_the_readme_and_the_predictor_guide_have_quick_blocks():
    assert len(quick_blocks(ROOT / "README.md")) >= 2
    assert quick_blocks(ROOT / "docs" / "predictors.md")


@pytest.mark.parametrize("page", PAGES_WITH_BLOCKS, ids=lambda p: str(p.relative_to(ROOT)))
def test_quick_blocks_run_as_printed(page, tmp_path):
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
    for i, (language, code) in enumerate(quick_blocks(page)):
        argv = ["bash", "-c", "set -euo pipefail\n" + code] if language == "bash" else [sys.executable, "-c", code]
        done = subprocess.run(argv, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, f"block {i + 1} of {page.name} failed:\n{code}\n--- stderr:\n{done.stderr[-3000:]}"
