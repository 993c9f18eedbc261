"""Shared fixtures: the random seed, the --slow switch, and small datasets written by lerobot."""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

import pytest

import graspbench
from tests import NO_PYBULLET

SEED = int(os.environ.get("GRASPBENCH_TEST_SEED", "0"))


def pytest_addoption(parser):
    parser.addoption("--slow", action="store_true", help="also run tests marked slow")


# The longest modules first (seconds measured on the 2-core box, 2026-12-15): `--dist loadscope` hands
# out modules in collection order, so a long one collected last would run alone at the end.
LONGEST_FIRST = (
    "tests/leaderboard/test_shipped_records.py",  # 90-170 (verifies every committed record)
    "tests/leaderboard/test_submit.py",  # 146
    "tests/baselines/test_on_the_rig.py",  # 143
    "tests/leaderboard/test_cheats.py",  # 134
    "tests/graspbench/cli/test_cli.py",  # 120
    "tests/graspbench/harness/test_harness.py",  # 90
    "tests/recorders/test_terminal_keyboard.py",  # 87
    "tests/recorders/test_session_faults.py",  # 77
    "tests/leaderboard/test_site_in_a_browser.py",  # 68
    "tests/recorders/test_recorder.py",  # 67
    "tests/experiments/test_reproduce_findings.py",  # 60
    "tests/test_docs_commands.py",  # 57
    "tests/baselines/test_known_answers.py",  # 53
    "tests/recorders/test_teleop_session.py",  # 50
    "tests/recorders/test_batched_write.py",  # 45
)


def pytest_collection_modifyitems(config, items):
    rank = {path: i for i, path in enumerate(LONGEST_FIRST)}
    root = Path(config.rootpath)
    items.sort(key=lambda item: rank.get(Path(item.fspath).relative_to(root).as_posix(), len(rank)))  # stable
    if config.getoption("--slow"):
        return
    skip = pytest.mark.skip(reason="slow; run with ./dev test --slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


def pytest_report_header(config):
    return f"graspbench test seed: GRASPBENCH_TEST_SEED={SEED}"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.failed:
        report.sections.append(("graspbench", f"reproduce with GRASPBENCH_TEST_SEED={SEED}"))


@pytest.fixture(scope="session")
def seed() -> int:
    return SEED


@pytest.fixture(scope="session")
def synthetic_root(tmp_path_factory, seed) -> Path:
    """A 36-episode synthetic dataset written once per session through lerobot. Never modify it."""
    from graspbench.data.synthetic import write_synthetic_dataset

    root = tmp_path_factory.mktemp("datasets") / "synthetic"
    write_synthetic_dataset(root, n_episodes=36, seed=seed)
    return root


@pytest.fixture
def dataset_copy(synthetic_root, tmp_path) -> Path:
    """A private copy of the synthetic dataset that a test may break."""
    dst = tmp_path / "copy"
    shutil.copytree(synthetic_root, dst)
    return dst


def tree_digest(root: Path) -> dict[str, str]:
    """Content hash and mtime of every file under ``root``: proof that nothing changed on disk."""
    out = {}
    for path in sorted(root.rglob("*")):
        if path.is_file():
            out[str(path.relative_to(root))] = (
                hashlib.sha256(path.read_bytes()).hexdigest() + f"@{path.stat().st_mtime_ns}"
            )
    return out


def record_rig(tmp_path_factory, name, **kw) -> graspbench.GraspDataset:
    """A PyBullet recording of ``sim-hierarchy-v1`` made once per test run, whatever the number of
    pytest-xdist workers: the first worker to ask records it, the others wait for it and read it."""
    from filelock import FileLock

    from graspbench.rigs import record_once

    base = tmp_path_factory.getbasetemp()
    shared = (base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base) / "shared-recordings"
    shared.mkdir(parents=True, exist_ok=True)
    out = shared / name
    with FileLock(str(out) + ".lock"):
        record_once("pybullet", out, progress=False, recipe="sim-hierarchy-v1", workers=2, **kw)
    return graspbench.load(out)


@pytest.fixture(scope="session")
def mixed(tmp_path_factory):
    """80 balanced episodes over all five objects, three scales and three strategies (several rooms' tests)."""
    pytest.importorskip("pybullet", reason=NO_PYBULLET)
    return record_rig(tmp_path_factory, "mixed-80", episodes=80, seed=11)
