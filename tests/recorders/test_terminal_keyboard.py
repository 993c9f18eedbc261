"""The terminal keyboard mode driven as a person drives it: keys typed into tmux, the screen read back.

A bridge process serves the PyBullet rig on loopback; ``graspbench record --rig net --teleop keyboard``
runs in a tmux pane; the test types into it with ``send-keys`` and reads it with ``capture-pane``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("pybullet")
if shutil.which("tmux") is None:
    pytest.skip("tmux is not installed", allow_module_level=True)

import graspbench  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
TOKEN = "tmux-test-token"


def _tmux(*args: str) -> str:
    return subprocess.run(["tmux", *args], check=True, capture_output=True, text=True).stdout


def _screen(session: str) -> str:
    return _tmux("capture-pane", "-p", "-t", session)


def _wait_for(session: str, text: str, timeout: float = 90.0) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        screen = _screen(session)
        if text in screen:
            return screen
        time.sleep(0.2)
    raise AssertionError(f"{text!r} never appeared; the screen:\n{_screen(session)}")


@pytest.fixture
def bridge():
    env = {**os.environ, "GRASPBENCH_BRIDGE_TOKEN": TOKEN}
    proc = subprocess.Popen(
        [sys.executable, "-m", "recorders.net.bridge", "--port", "0", "--hz", "100"],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    line = proc.stdout.readline()
    while line and not line.startswith("bridge: serving"):
        line = proc.stdout.readline()
    yield line.rsplit(" ", 1)[-1].strip()
    proc.terminate()
    proc.wait(10)
    proc.stdout.close()


def _start(tmp_path, bridge, out, episodes: int, name: str) -> str:
    session = f"graspbench-test-{os.getpid()}-{name}"
    token = tmp_path / "token"
    token.write_text(TOKEN)
    graspbench_cli = Path(sys.executable).with_name("graspbench")
    command = (
        f"cd {ROOT} && {graspbench_cli} record --rig net --address {bridge} --token-file {token} "
        f"--teleop keyboard --objects sphere@1.00 --episodes {episodes} --out {out}; echo SESSION-EXIT-$?; sleep 60"
    )
    _tmux("new-session", "-d", "-s", session, "-x", "160", "-y", "40", command)
    return session


def _keep_one_trial(session: str) -> None:
    _wait_for(session, "phase: approach")
    _tmux("send-keys", "-t", session, "c")
    _wait_for(session, "k keep, x discard, g redo")
    _tmux("send-keys", "-t", session, "k")


def test_an_operator_records_a_trial_from_the_terminal(bridge, tmp_path):
    out = tmp_path / "typed"
    session = _start(tmp_path, bridge, out, 1, "one")
    try:
        _wait_for(session, "phase: approach")
        for key in "wwwww":
            _tmux("send-keys", "-t", session, key)
            time.sleep(0.05)
        _tmux("send-keys", "-t", session, "c")
        screen = _wait_for(session, "k keep, x discard, g redo")
        assert "sphere@1.00 0/1" in screen and "outcome test:" in screen
        assert any(ch in screen for ch in "#%@")  # the live pads show pressure
        _tmux("send-keys", "-t", session, "k")
        screen = _wait_for(session, "SESSION-EXIT-")
        assert "SESSION-EXIT-0" in screen, screen
        assert f"recorded {out}" in screen
    finally:
        subprocess.run(["tmux", "kill-session", "-t", session], capture_output=True)
    ds = graspbench.load(out)
    assert len(ds) == 1 and ds.episodes.object_id.tolist() == ["sphere@1.00"]
    assert ds.episodes.rig.tolist() == ["net"] and len(ds.lerobot) == int(ds.lengths.sum())


@pytest.mark.parametrize("how", ["ctrl-c", "sigkill"])
def test_an_interrupted_or_killed_session_resumes_where_it_stopped(bridge, tmp_path, how):
    import signal

    out = tmp_path / "stopped"
    session = _start(tmp_path, bridge, out, 2, how)
    try:
        _keep_one_trial(session)
        _wait_for(session, "kept 1:")
        _tmux("send-keys", "-t", session, "c")  # the second trial is closing when the session stops
        _wait_for(session, "phase: closing")
        if how == "ctrl-c":
            _tmux("send-keys", "-t", session, "C-c")
            screen = _wait_for(session, "SESSION-EXIT-")
            assert "interrupted; the trials kept so far are in" in screen and "SESSION-EXIT-2" in screen
        else:
            shell = int(_tmux("list-panes", "-t", session, "-F", "#{pane_pid}").split()[0])
            child = int(subprocess.run(["pgrep", "-P", str(shell)], capture_output=True, text=True).stdout.split()[0])
            os.kill(child, signal.SIGKILL)
            assert "SESSION-EXIT-137" in _wait_for(session, "SESSION-EXIT-")
    finally:
        subprocess.run(["tmux", "kill-session", "-t", session], capture_output=True)
    assert not out.exists()  # nothing half-written where the dataset goes
    assert [p.name for p in sorted((tmp_path / "stopped.session" / "trials").iterdir())] == [
        "00000.npz",
        "00000.streams",
    ]
    session = _start(tmp_path, bridge, out, 2, how + "-again")
    try:
        screen = _wait_for(session, "phase: approach")
        assert "kept 1:" in screen and "sphere@1.00 1/2" in screen  # resumed, not started over
        _keep_one_trial(session)
        assert "SESSION-EXIT-0" in _wait_for(session, "SESSION-EXIT-")
    finally:
        subprocess.run(["tmux", "kill-session", "-t", session], capture_output=True)
    ds = graspbench.load(out)  # one object, so possibly one class: the only complaint validate may have
    assert len(ds) == 2 and [p for p in graspbench.validate(out) if "only one class" not in p.message] == []
    assert len(ds.lerobot) == int(ds.lengths.sum())
