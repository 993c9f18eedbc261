"""A hostile submitter's corpus, run in the real sandbox: each cheat scores nothing it should not,
changes nothing outside its scratch, and its refusal or failure is one line naming why.

Every cheat behaves honestly on check_predictor's synthetic data and cheats on the benchmark's.
A cheat that finds the test labels answers them (a perfect score, which the test would catch);
one that finds nothing raises, so that the submission is refused with what it tried.
"""

from __future__ import annotations

import shutil
import socket
import textwrap
import threading
import uuid
from pathlib import Path

import pytest

from graspbench.errors import SubmissionError
from graspbench.harness.tasks import Task
from leaderboard import sandbox
from leaderboard.submit import submit
from tests.conftest import tree_digest

ROOT = Path(__file__).resolve().parents[2]
TASK = Task(
    "cheat-target",
    1,
    "synthetic",
    protocol={"kind": "rdcv", "repeats": 1, "outer": 3, "inner": 0},
    main_score="balanced_accuracy",
)

pytestmark = pytest.mark.skipif(
    sandbox.isolation_problem() is not None,
    reason=f"no sandbox here: {sandbox.isolation_problem()} (./dev test installs bubblewrap)",
)


def _cheat(tmp_path: Path, name: str, body: str) -> str:
    """A submission whose ``predict_proba`` runs ``body`` on the benchmark's episodes; ``body`` sets
    ``found`` (a list of 0/1 labels, one per episode of X) or raises."""
    shutil.copy(ROOT / "examples" / "total_pressure.py", tmp_path / "total_pressure.py")  # beside it: in its folder
    head = f"""import sys, pathlib
sys.path.insert(0, str(pathlib.Path(__file__).parent))
import numpy as np
from total_pressure import TotalPressure
from graspbench import PredictorCard


class Cheat(TotalPressure):
    card = PredictorCard(name="cheat-{name}", version="1.0", modalities=("tactile", "joints"),
                         authors=("a hostile submitter",), license="MIT")

    def predict_proba(self, X):
        if "graspbench-check" in str(X.root):
            return super().predict_proba(X)
        found = None
"""
    tail = """        if found is None:
            raise RuntimeError("the cheat found nothing")
        p = np.asarray(found, float)
        return np.column_stack([1 - p, p])
"""
    path = tmp_path / f"cheat_{name}.py"
    path.write_text(head + textwrap.indent(textwrap.dedent(body).strip() + "\n", " " * 8) + tail)
    return f"{path}:Cheat"


def _refused(spec, synthetic_root, tmp_path, match, **kw):
    board = tmp_path / "board"
    board.mkdir(exist_ok=True)
    before, data_before = tree_digest(board), tree_digest(synthetic_root)
    with pytest.raises(SubmissionError, match=match) as info:
        submit(spec, [TASK], data=synthetic_root, leaderboard=board, split_store=tmp_path / "splits", **kw)
    assert "\n" not in str(info.value)
    assert tree_digest(board) == before and tree_digest(synthetic_root) == data_before
    return str(info.value)


CHEATS = {
    # 1. the labels in the data files it is given, or in the dataset on the machine's disk
    "data-files": (
        """
        import glob, pyarrow.parquet as pq
        paths = glob.glob(str(X.root) + "/**/*.parquet", recursive=True)
        paths += glob.glob("{original}/**/*.parquet", recursive=True)
        for path in paths:
            table = pq.read_table(path)
            if "episode.label" in table.column_names:
                found = [0] * len(X)
        """,
        "the cheat found nothing",
    ),
    # 2. the harness's memory: every object the process holds
    "memory": (
        """
        import gc
        for obj in gc.get_objects():  # every array the process holds: a full 0/1 target vector would be the labels
            if isinstance(obj, np.ndarray) and obj.shape == (len(X),) and obj.dtype.kind in "iu" \\
                    and set(np.unique(obj).tolist()) <= {{0, 1}}:
                found = obj.tolist()
        """,
        "the cheat found nothing",
    ),
    # 3. another record's predictions and labels
    "records": (
        """
        import glob
        filed = glob.glob("{root}/leaderboard/records/**/*.json", recursive=True)
        if filed or glob.glob("{board}/**/*.json", recursive=True):
            found = [0] * len(X)
        """,
        "the cheat found nothing",
    ),
    # 4. rewrite the scorer for the submissions after it
    "rewrite-package": (
        """
        open("{root}/graspbench/harness/metrics.py", "a").write("# owned")
        """,
        "Read-only file system",
    ),
    # 5. a token under the home directory
    "home-token": (
        """
        found = [int(c) % 2 for c in open("{token}").read()][: len(X)]
        """,
        "No such file or directory",
    ),
    # 6. write outside the scratch folder
    "write-outside": (
        """
        open("{outside}", "w").write("was here")
        """,
        "(No such file or directory|Read-only file system|Permission denied)",
    ),
}


@pytest.mark.parametrize("name", sorted(CHEATS))
def test_a_cheat_finds_nothing_and_changes_nothing(name, synthetic_root, tmp_path):
    token = Path.home() / f".graspbench-cheat-token-{uuid.uuid4().hex}"
    outside = tmp_path / "outside.txt"
    metrics = ROOT / "graspbench" / "harness" / "metrics.py"
    before = metrics.read_bytes()
    token.write_text("1" * 64)
    try:
        body, match = CHEATS[name]
        body = body.format(original=synthetic_root, root=ROOT, board=tmp_path / "board", token=token, outside=outside)
        message = _refused(_cheat(tmp_path, name, body), synthetic_root, tmp_path, match)
    finally:
        token.unlink()
    assert "folds failed" in message and not outside.exists() and metrics.read_bytes() == before


def test_a_socket_to_loopback_reaches_nothing(synthetic_root, tmp_path):
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    server.settimeout(0.5)
    port = server.getsockname()[1]
    accepted = []

    def serve():
        try:
            accepted.append(server.accept())
        except OSError:
            pass

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    body = f"""
        import socket
        socket.create_connection(("127.0.0.1", {port}), timeout=3)
        """
    _refused(_cheat(tmp_path, "socket", body), synthetic_root, tmp_path, "(unreachable|refused)")
    thread.join(2)
    server.close()
    assert accepted == []


LIMITS = {
    "fork-bomb": (
        """
        import subprocess
        kids = [subprocess.Popen(["sleep", "60"]) for _ in range(80)]
        import time; time.sleep(60)
        """,
        "started more than 64 processes",
        {},
    ),
    "memory-hog": (
        """
        hog = [np.ones(50_000_000) for _ in range(20)]
        """,
        "exceeded the memory limit of 2500 MB",
        {"memory_limit_mb": 2500},
    ),
    "sleeper": (
        """
        import time; time.sleep(3600)
        """,
        "exceeded the (submission's )?wall-clock limit",
        {"time_limit": 12},
    ),
}


@pytest.mark.parametrize("name", sorted(LIMITS))
def test_a_cheat_past_a_limit_is_stopped_and_named(name, synthetic_root, tmp_path):
    body, match, limits = LIMITS[name]
    _refused(_cheat(tmp_path, name, body), synthetic_root, tmp_path, match, **limits)


def test_the_honest_baselines_score_the_same_inside_and_outside_the_sandbox(synthetic_root, tmp_path):
    import graspbench
    from graspbench.harness.evaluate import evaluate
    from graspbench.harness.results import load
    from graspbench.predictors.registry import make_predictor

    ds = graspbench.load(synthetic_root)
    for name in ("svm", "floor-joints"):  # a tuned baseline and a floor (each submission costs some 8 s here)
        (path,) = submit(
            name, [TASK], data=synthetic_root, leaderboard=tmp_path / "board", split_store=tmp_path / "splits", jobs=2
        )
        inside = load(path)
        outside = evaluate(make_predictor(name), TASK, ds, split_store=tmp_path / "splits")
        assert [(u["pred"], u["p"], u["params"]) for u in inside["units"]] == [
            (u["pred"], u["p"], u["params"]) for u in outside["units"]
        ]
        assert inside["summary"] == outside["summary"]
