"""The first hour's messages: a mistyped name gets a "did you mean", a missing class lists the file's
classes, a path is printed once, and progress bars stay off files and pipes (issue 40)."""

from __future__ import annotations

import fcntl
import os
import pty
import struct
import subprocess
import sys
import termios
from pathlib import Path

import pytest

from graspbench.cli.main import main

EXAMPLE = Path(__file__).parents[3] / "examples" / "total_pressure.py"


def _error(capsys, *argv) -> str:
    assert main([*map(str, argv)]) != 0
    out = capsys.readouterr()
    return out.err.strip()


def test_a_missing_dataset_is_named_once(capsys, tmp_path):
    missing = tmp_path / "nope"
    assert _error(capsys, "validate", missing).splitlines() == [
        f"{missing}: no such dataset directory",
        f"{missing}: 1 problem(s)",
    ]


@pytest.mark.parametrize(
    "argv, hint",
    [
        (("tasks", "sim-hierarchy-L9"), "did you mean 'sim-hierarchy-L1'"),
        (("tasks", "sim-unknwn-object"), "did you mean 'sim-unknown-object',"),
        (("download", "sim-hierarchy-v9"), "did you mean 'sim-hierarchy-v4', 'sim-hierarchy-v3' or"),
        (("info", "sim-pos-v1"), "did you mean 'sim-pose-v1'"),
        (("check", "adabost"), "unknown predictor 'adabost'; did you mean 'adaboost'?"),
        (
            ("check", f"{EXAMPLE}:TotalPresure"),
            "no class 'TotalPresure'; did you mean 'TotalPressure'?; it defines TotalPressure",
        ),
    ],
)
def test_a_mistyped_name_gets_the_closest_known_ones(capsys, argv, hint):
    assert hint in _error(capsys, *argv)


def test_a_name_nothing_resembles_gets_no_guess(capsys):
    error = _error(capsys, "tasks", "zzzz")
    assert "unknown task 'zzzz'; `graspbench tasks` lists them" in error and "did you mean" not in error


def test_a_missing_class_lists_only_the_classes_the_file_defines(capsys, tmp_path):
    path = tmp_path / "two.py"
    path.write_text("from collections import OrderedDict\n\nclass First:\n    pass\n\nclass Second:\n    pass\n")
    error = _error(capsys, "check", f"{path}:Third")
    assert error.endswith("no class 'Third'; it defines First, Second")  # not the imported OrderedDict


BAR = (
    "from graspbench.utils.progress import progress_bar\nfor _ in progress_bar(range(8), desc='writing episodes'): pass"
)
ROOT = Path(__file__).parents[3]


def test_a_progress_bar_shows_on_a_terminal_and_not_in_a_file():
    piped = subprocess.run([sys.executable, "-c", BAR], capture_output=True, text=True)
    assert piped.returncode == 0, piped.stderr
    assert "writing episodes" not in piped.stderr and "\r" not in piped.stderr
    # the same bar with a terminal on stderr is drawn
    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a terminal 100 columns wide
    proc = subprocess.Popen([sys.executable, "-c", BAR], stderr=follower)
    os.close(follower)
    drawn = b""
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:  # the child closed the terminal
            break
        if not chunk:
            break
        drawn += chunk
    os.close(leader)
    assert proc.wait() == 0 and b"writing episodes" in drawn and b"8/8" in drawn


def test_every_progress_bar_is_made_by_the_one_helper():
    direct = [
        str(p.relative_to(ROOT))
        for room in ("graspbench", "recorders", "leaderboard", "experiments", "baselines")
        for p in (ROOT / room).rglob("*.py")
        if "from tqdm import" in p.read_text() and p.name != "progress.py"
    ]
    assert direct == [], f"tqdm used directly (bars on files and pipes): {direct}"


def test_info_on_an_unpublished_dataset_says_how_to_get_it_and_who_reads_it(capsys, monkeypatch, tmp_path):
    monkeypatch.setenv("GRASPBENCH_CACHE", str(tmp_path / "empty-cache"))
    assert main(["info", "sim-hierarchy-v3"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert "`graspbench download sim-hierarchy-v3 --regenerate --workers 2`; read by 29 task(s)" in first
    assert main(["info", "sim-hierarchy"]) == 0  # the newest version, which no task reads yet
    assert "no current task reads it: today's tasks read sim-hierarchy-v3" in capsys.readouterr().out


def test_the_content_digest_reads_every_column_type(tmp_path):
    """A lab's copy may hold columns no recorder writes (booleans, bytes, structs): digested, not a crash."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from graspbench.data.fingerprint import content_digest

    digests = []
    for flag in (True, False):
        root = tmp_path / str(flag)
        (root / "meta").mkdir(parents=True)
        (root / "meta" / "info.json").write_text("{}")
        (root / "data").mkdir()
        table = pa.table({"ok": [flag, True], "raw": [b"a", b"b"], "s": [{"k": 1}, {"k": 2}], "x": [1.0, 2.0]})
        pq.write_table(table, root / "data" / "a.parquet")
        digests.append(content_digest(root))
    assert digests[0] != digests[1]  # the booleans count
