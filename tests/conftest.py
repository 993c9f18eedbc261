"""Shared fixtures: the random seed, the --slow switch, and small datasets written by lerobot."""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

import pytest

SEED = int(os.environ.get("GRASPBENCH_TEST_SEED", "0"))


def pytest_addoption(parser):
    parser.addoption("--slow", action="store_true", help="also run tests marked slow")


def pytest_collection_modifyitems(config, items):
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
    from graspbench.synthetic import write_synthetic_dataset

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
            out[str(path.relative_to(root))] = hashlib.sha256(path.read_bytes()).hexdigest() + f"@{path.stat().st_mtime_ns}"
    return out
