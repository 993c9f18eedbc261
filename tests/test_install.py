"""Installing graspbench into an environment that already runs a LeRobot keeps that LeRobot.

A researcher's robot environment has its lerobot (0.7 on Python 3.12, 0.4.4 on 3.11), torch and
numpy; ``pip install graspbench`` there must not replace them. pip's own resolver is asked, in the
running environment (which has them), what installing graspbench from this checkout would change.
"""

from __future__ import annotations

import json
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_pip_install_of_graspbench_keeps_the_environments_lerobot_and_everything_else(tmp_path):
    report = tmp_path / "report.json"
    done = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--dry-run", "--quiet", "--disable-pip-version-check"]
        + ["--report", str(report), str(REPO)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    would_install = {
        item["metadata"]["name"].lower(): item["metadata"]["version"]
        for item in json.loads(report.read_text())["install"]
    }
    assert set(would_install) == {"graspbench"}, (
        f"with lerobot {version('lerobot')}, pip would also install {would_install}"
    )
