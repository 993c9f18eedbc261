"""A dataset written under one supported environment is read identically under the other.

The two environments (README, "Two environments") are Python 3.11 with lerobot 0.4.4 and Python 3.12
with lerobot 0.7. ``./dev test`` builds both and names the 3.11 interpreter in
``GRASPBENCH_PEER_PYTHON`` to the 3.12 suite (one run covers both directions). The test writes a
dataset with this environment's lerobot, has the other write one with its own, and compares what
both environments read of both (frame values, per-episode columns, the hand description, the
statistics, lerobot's reader and ``delete_episodes``) through ``lerobot_probe.py``."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

PEER = os.environ.get("GRASPBENCH_PEER_PYTHON")
PROBE = Path(__file__).with_name("lerobot_probe.py")

pytestmark = pytest.mark.skipif(
    not PEER, reason="needs the other environment: ./dev test builds both and names it in GRASPBENCH_PEER_PYTHON"
)


def _probe(python: str, *args) -> None:
    done = subprocess.run(
        [python, str(PROBE), *map(str, args)], capture_output=True, text=True, timeout=900, cwd=PROBE.parents[3]
    )
    assert done.returncode == 0, f"{python} {PROBE.name} {' '.join(map(str, args))}:\n{done.stderr[-3000:]}"


@pytest.fixture(scope="module")
def views(tmp_path_factory) -> dict:
    """``{(writer, reader): view}`` for writer and reader in (this environment, the peer)."""
    assert Path(PEER).is_file(), f"GRASPBENCH_PEER_PYTHON={PEER}: no such interpreter"
    base = tmp_path_factory.mktemp("cross-version")
    pythons = {"here": sys.executable, "peer": PEER}
    for writer, python in pythons.items():
        _probe(python, "write", base / writer)
    out = {}
    for writer in pythons:
        for reader, python in pythons.items():
            path = base / f"{writer}-read-by-{reader}.json"
            _probe(python, "read", base / writer, path)
            out[writer, reader] = json.loads(path.read_text())
    return out


def test_the_two_environments_run_different_lerobot_lines(views):
    assert views["here", "here"]["lerobot"].split(".")[:2] != views["here", "peer"]["lerobot"].split(".")[:2]


@pytest.mark.parametrize("writer", ["here", "peer"])
def test_a_dataset_reads_the_same_in_both_environments(views, writer):
    here, peer = views[writer, "here"], views[writer, "peer"]
    for part in ("hand", "lengths", "frames", "episodes", "stats", "episode_stats"):
        assert here["graspbench"][part] == peer["graspbench"][part], f"written {writer}: {part} differs"
    assert here["graspbench"]["validate"] == peer["graspbench"]["validate"] == []


@pytest.mark.parametrize("writer", ["here", "peer"])
def test_lerobots_own_reader_and_tools_agree_in_both_environments(views, writer):
    here, peer = views[writer, "here"]["lerobot_reader"], views[writer, "peer"]["lerobot_reader"]
    assert here == peer
    assert here["deleted"]["validate"] == [] and here["deleted"]["episodes"] == here["episodes"] - 2


def _stat_arrays(stats: dict, stat: str) -> dict:
    """``{feature: values}`` of one statistic, from ``meta/stats.json`` or the episodes' ``stats/...`` columns."""
    if all(isinstance(v, dict) for v in stats.values()):
        return {key: np.asarray(v[stat], float) for key, v in stats.items() if stat in v}
    return {k: np.asarray(v, float) for k, v in stats.items() if k.endswith(f"/{stat}")}


def test_both_lerobots_write_the_same_dataset(views):
    """The same episodes written by 0.4.4 and by 0.7: the same frames, columns and hand; the statistics
    lerobot computes agree in count, min and max, and in mean and std to 1e-3 (0.7 reduces in another
    precision). Their quantiles differ (0.7 estimates them otherwise, up to 96 kPa apart on the
    aggregate of this dataset): not compared, and graspbench reads none of them (docs/datasets.md)."""
    ours, theirs = views["here", "here"]["graspbench"], views["peer", "here"]["graspbench"]
    for part in ("hand", "lengths", "frames", "episodes"):
        assert ours[part] == theirs[part], f"{part} differs between the lerobot lines' writers"
    for part in ("stats", "episode_stats"):
        for stat in ("count", "min", "max", "mean", "std"):
            a, b = _stat_arrays(ours[part], stat), _stat_arrays(theirs[part], stat)
            assert a.keys() == b.keys() and a, f"{part}: {stat} is not stored alike"
            for key in a:
                if stat in ("count", "min", "max"):
                    np.testing.assert_array_equal(a[key], b[key], err_msg=f"{part} {key} {stat}")
                else:  # NaN where neither line has a value (a constant column's statistics of a few)
                    np.testing.assert_allclose(a[key], b[key], rtol=1e-3, atol=1e-3, err_msg=f"{part} {key} {stat}")
