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
    proc = subprocess.Popen([sys.executable, "-m", "recorders.net.bridge", "--port", "0", "--hz", "100"], cwd=ROOT,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    line = proc.stdout.readline()
    while line and not line.startswith("bridge: serving"):
        line = proc.stdout.readline()
    yield line.rsplit(" ", 1)[-1].strip()
    proc.terminate()
    proc.wait(10)
    proc.stdout.close()


def test_an_operator_records_a_trial_from_the_terminal(bridge, tmp_path):
    session = f"graspbench-test-{os.getpid()}"
    out = tmp_path / "typed"
    token = tmp_path / "token"
    token.write_text(TOKEN)
    graspbench_cli = Path(sys.executable).with_name("graspbench")
    command = (f"cd {ROOT} && {graspbench_cli} record --rig net --address {bridge} --token-file {token} "
               f"--teleop keyboard --objects sphere@1.00 --episodes 1 --out {out}; echo SESSION-EXIT-$?; sleep 60")
    _tmux("new-session", "-d", "-s", session, "-x", "160", "-y", "40", command)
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
