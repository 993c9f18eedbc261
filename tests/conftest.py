"""Shared fixtures: the random seed, the --slow switch, and small datasets written by lerobot."""

from __future__ import annotations

import hashlib
import os
import shutil
from collections import Counter
from pathlib import Path

import pytest

import graspbench
from tests import NO_PYBULLET

SEED = int(os.environ.get("GRASPBENCH_TEST_SEED", "0"))


def pytest_addoption(parser):
    parser.addoption("--slow", action="store_true", help="also run tests marked slow")
    parser.addoption(
        "--what-differs",
        action="store_true",
        help="run only the tests of what differs between the two environments (ROOMS_IN_BOTH, `both`, `smoke`)",
    )


# What the second environment's run tests (`./dev test` runs it with --what-differs after the 3.11
# suite; README, "Two environments"). The two environments run the same graspbench on different
# lerobot (0.4.4 / 0.7), datasets, pyarrow, scikit-learn, torch and numpy, so the 3.12 run keeps
#   1. every test of the rooms whose code is the seam to those libraries (ROOMS_IN_BOTH, with why);
#   2. every test marked `both` elsewhere: a test that writes or reads files through lerobot, datasets
#      or pyarrow, fits a baseline, or crosses versions, from a room that mostly does not;
#   3. every test marked `smoke`: one cheap end-to-end test per room, so that each room is seen to
#      import and run there;
# and leaves out the rest, which is the same code over the same arguments: it is listed at the end.
ROOMS_IN_BOTH = {
    "tests/graspbench/data": "the episode files: lerobot's writer and reader, datasets, pyarrow",
    "tests/graspbench/hub": "archives, downloads and cards of files written through lerobot",
    "tests/baselines": "the baselines' fits (scikit-learn, hmmlearn, pgmpy, torch)",
    "tests/test_predictor_contract.py": "scikit-learn's estimator checks of every predictor",
    "tests/test_install.py": "pip's resolver beside that environment's lerobot",
}


def _runs_in_both(item, root: Path) -> bool:
    where = Path(item.fspath).relative_to(root).as_posix()
    return (
        any(where == room or where.startswith(room + "/") for room in ROOMS_IN_BOTH)
        or item.get_closest_marker("both") is not None  # the marker, not a keyword: a parameter id may read "both"
        or item.get_closest_marker("smoke") is not None
    )


# The longest modules first (seconds measured on the 2-core AMD EPYC box with coverage on, 2026-12-18):
# `--dist loadscope --no-loadscope-reorder` (./dev) hands out modules in collection order, so a long one
# collected last would run alone at the end.
LONGEST_FIRST = (
    "tests/leaderboard/test_cheats.py",  # 116
    "tests/graspbench/cli/test_cli.py",  # 108
    "tests/leaderboard/test_submit.py",  # 99
    "tests/recorders/test_terminal_keyboard.py",  # 89
    "tests/baselines/test_on_the_rig.py",  # 89
    "tests/recorders/test_session_faults.py",  # 68
    "tests/graspbench/harness/test_harness.py",  # 56
    "tests/recorders/test_teleop_session.py",  # 54
    "tests/test_docs_commands.py",  # 47
    "tests/experiments/test_reproduce_verdicts.py",  # 47
    "tests/recorders/test_recorder.py",  # 43
    "tests/recorders/test_batched_write.py",  # 40
    "tests/baselines/test_known_answers.py",  # 40
    "tests/leaderboard/test_shipped_records.py",  # 39
    "tests/recorders/test_teleop_transfer.py",  # 37
    "tests/baselines/test_bayesnet.py",  # 36
)


def pytest_collection_modifyitems(config, items):
    rank = {path: i for i, path in enumerate(LONGEST_FIRST)}
    root = Path(config.rootpath)
    items.sort(key=lambda item: rank.get(Path(item.fspath).relative_to(root).as_posix(), len(rank)))  # stable
    if config.getoption("--what-differs"):
        kept = [item for item in items if _runs_in_both(item, root)]
        left = [item for item in items if not _runs_in_both(item, root)]
        config.hook.pytest_deselected(items=left)
        items[:] = kept
        config._graspbench_left_out = [item.nodeid for item in left]
        if hasattr(config, "workeroutput"):  # an xdist worker: its controller prints the list
            config.workeroutput["graspbench_left_out"] = config._graspbench_left_out
    if config.getoption("--slow"):
        return
    skip = pytest.mark.skip(reason="slow; run with ./dev test --slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.hookimpl(optionalhook=True)  # an xdist hook: a run without xdist has no such hook
def pytest_testnodedown(node, error):
    """xdist's controller: keep what a worker's --what-differs left out (every worker collects the same)."""
    left = getattr(node, "workeroutput", {}).get("graspbench_left_out")
    if left is not None:
        node.config._graspbench_left_out = left


def pytest_terminal_summary(terminalreporter, config):
    left = getattr(config, "_graspbench_left_out", None)
    if left is None:
        return
    per_module = Counter(nodeid.split("::", 1)[0] for nodeid in left)
    terminalreporter.section("left out of this run (--what-differs): tested in the other environment")
    for module, n in sorted(per_module.items()):
        terminalreporter.write_line(f"{module}: {n} test{'s' * (n != 1)}")
    terminalreporter.write_line(f"{len(left)} tests in {len(per_module)} modules left out")


# `./dev test` prints each environment's wall time and its five slowest tests at its end: pytest
# writes them to GRASPBENCH_TEST_TIMES (the controller, which sees every worker's reports).
_TIMES: dict[str, float] = {}


def pytest_runtest_logreport(report):
    _TIMES[report.nodeid] = _TIMES.get(report.nodeid, 0.0) + report.duration  # setup + call + teardown


def pytest_sessionfinish(session, exitstatus):
    out = os.environ.get("GRASPBENCH_TEST_TIMES")
    if not out or hasattr(session.config, "workerinput"):
        return
    import json

    slowest = sorted(_TIMES.items(), key=lambda kv: -kv[1])[:5]
    Path(out).write_text(json.dumps({"tests": len(_TIMES), "slowest": slowest}))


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
