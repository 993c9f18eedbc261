"""The terminal keyboard mode driven as a person drives it: keys typed into tmux, the screen read back.

A bridge process serves the PyBullet rig on loopback; ``graspbench record --rig net --teleop keyboard``
runs in a tmux pane; the test types into it with ``send-keys`` and reads it with ``capture-pane``.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)
if shutil.which("tmux") is None:
    pytest.skip("tmux is not installed", allow_module_level=True)

import graspbench  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
TOKEN = "tmux-test-token"


# A tmux server of this worker's own, kept alive while it has no session: on the shared default server
# a kill-session that empties it makes it exit, and a new-session racing that exit fails (CI, stop 29).
SOCKET = f"graspbench-test-{os.getpid()}"


def _tmux(*args: str) -> str:
    return subprocess.run(["tmux", "-L", SOCKET, *args], check=True, capture_output=True, text=True).stdout


def _kill(session: str) -> None:
    subprocess.run(["tmux", "-L", SOCKET, "kill-session", "-t", session], capture_output=True)


@pytest.fixture(scope="module", autouse=True)
def _tmux_server():
    _tmux("start-server", ";", "set-option", "-g", "exit-empty", "off")
    yield
    subprocess.run(["tmux", "-L", SOCKET, "kill-server"], capture_output=True)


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


def _serve(*flags: str):
    env = {**os.environ, "GRASPBENCH_BRIDGE_TOKEN": TOKEN}
    proc = subprocess.Popen(
        [sys.executable, "-m", "recorders.net.bridge", "--port", "0", "--hz", "100", *flags],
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


@pytest.fixture
def bridge():
    yield from _serve()


@pytest.fixture
def operator_bridge():
    """The simulated rig without an outcome test of its own, as most hardware: the operator labels."""
    yield from _serve("--operator-labels")


APPROACH = "w" * 30  # typed at once: one wrist step per control step, from the pre-grasp start to a grasp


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
    _tmux("send-keys", "-t", session, APPROACH + "c")
    _wait_for(session, "k keep, x discard, g redo")
    _tmux("send-keys", "-t", session, "k")


def test_an_operator_records_a_trial_from_the_terminal(bridge, tmp_path):
    out = tmp_path / "typed"
    session = _start(tmp_path, bridge, out, 1, "one")
    try:
        for decision, confirmed in (("x", "discarded trial 1"), ("g", "redo trial 1: a new scene on sphere@1.00")):
            _wait_for(session, "phase: approach")
            _tmux("send-keys", "-t", session, APPROACH + "c")
            _wait_for(session, "k keep, x discard, g redo")
            _tmux("send-keys", "-t", session, decision)
            assert "kept 0:" in _wait_for(session, confirmed)  # each decision confirmed, none kept
        _wait_for(session, "phase: approach")
        _tmux("send-keys", "-t", session, APPROACH + "c")
        screen = _wait_for(session, "k keep, x discard, g redo")
        assert "sphere@1.00 0/1" in screen and "outcome test:" in screen
        assert any(ch in screen for ch in "#%@")  # the live pads show pressure
        _tmux("send-keys", "-t", session, "k")
        screen = _wait_for(session, "SESSION-EXIT-")
        assert "SESSION-EXIT-0" in screen, screen
        assert f"recorded {out}" in screen and "last: " in screen and "kept trial 1: sphere@1.00" in screen
        assert "session over: every object has its 1 trial(s)" in screen
    finally:
        _kill(session)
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
        _tmux("send-keys", "-t", session, APPROACH + "c")  # the second trial is closing when the session stops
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
        _kill(session)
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
        _kill(session)
    ds = graspbench.load(out)  # one object, so possibly one class: the only complaint validate may have
    assert len(ds) == 2 and [p for p in graspbench.validate(out) if "only one class" not in p.message] == []
    assert len(ds.lerobot) == int(ds.lengths.sum())


def _wrist_x(screen: str) -> float:
    return float(re.search(r"wrist x ([-+][0-9.]+)", screen).group(1))


def test_every_key_shows_its_effect_on_the_screen(bridge, tmp_path):
    session = _start(tmp_path, bridge, tmp_path / "keys", 1, "keys")
    try:
        # the help line is the screen's last: waiting for it, not the first line, reads a whole redraw
        screen = _wait_for(session, "? all keys, q end")
        assert "phase: approach" in screen  # the help line names every key, q too
        assert "step 4 mm" in screen and "preshape 0 deg" in screen and "hand open" in screen
        contact, *texels = screen.split("finger1_proximal", 1)[1].split("\n\n", 1)[0].splitlines()[1:]
        assert "contact" not in contact and "".join(texels).strip() == ""  # out of contact; the noise stays blank
        x = _wrist_x(screen)
        assert "distance 0.2" in screen  # the pre-grasp start: about a hand's length from the object
        _tmux("send-keys", "-t", session, "w")
        screen = _wait_for(session, "wrist +x 4 mm: applied")
        assert _wrist_x(screen) == pytest.approx(x + 0.004, abs=1e-9)
        _tmux("send-keys", "-t", session, "]")
        _wait_for(session, "step 8 mm ([ ] change)")
        _tmux("send-keys", "-t", session, "w")
        screen = _wait_for(session, "wrist +x 8 mm: applied")
        assert _wrist_x(screen) == pytest.approx(x + 0.012, abs=1e-9)
        _tmux("send-keys", "-t", session, "p")
        screen = _wait_for(session, "preshape 60 deg: applied")
        assert "preshape 60 deg (p next)" in screen
        _tmux("send-keys", "-t", session, "?")
        screen = _wait_for(session, "halve / double the step")
        assert "keep / discard / redo the trial" in screen
        _tmux("send-keys", "-t", session, "]]" + "s" * 12)  # 32 mm steps towards -x, past the workspace
        screen = _wait_for(session, "clipped")
        assert "x >= -0.50 m" in screen and _wrist_x(screen) >= -0.5
        _tmux("send-keys", "-t", session, "]")
        _wait_for(session, "step 32 mm (the")  # "(the largest)": the limit is named, not a silent repeat
        _tmux("send-keys", "-t", session, "q")
        _wait_for(session, "q: press q again to end the session (trial 1 is not")  # the line wraps at 160
        _tmux("send-keys", "-t", session, "q")
        screen = _wait_for(session, "SESSION-EXIT-")
        assert "SESSION-EXIT-0" in screen and "session over: ended with q, 0 trial(s) kept" in screen
    finally:
        _kill(session)


def test_a_lifted_but_not_rotated_trial_gets_the_recipes_label(operator_bridge, tmp_path):
    out = tmp_path / "lifted"
    session = _start(tmp_path, operator_bridge, out, 1, "lifted")
    try:
        _wait_for(session, "phase: approach")
        _tmux("send-keys", "-t", session, APPROACH + "c")
        screen = _wait_for(session, "label it:")
        assert "stable once at least rotated" in screen
        _tmux("send-keys", "-t", session, "4")  # a slip of the finger: rotated (stable)
        _wait_for(session, "rotated, so stable: k keep")
        _tmux("send-keys", "-t", session, "2")  # corrected before k: the stage is editable until kept
        screen = _wait_for(session, "lifted, so unstable: k keep")
        assert "stage rotated -> lifted, so unstable" in screen
        _tmux("send-keys", "-t", session, "k")
        assert "SESSION-EXIT-0" in _wait_for(session, "SESSION-EXIT-")
    finally:
        _kill(session)
    ds = graspbench.load(out)
    assert ds.episodes.stage.tolist() == ["lifted"] and ds.episodes.label.tolist() == ["unstable"]
    assert ds.info["fps"] == 50  # the recipes' rate, from a 100 Hz stream
    assert [p for p in graspbench.validate(out) if "only one class" not in p.message] == []
    source = json.loads((out / "meta" / "graspbench_source.json").read_text())
    assert source["recorded"]["outcome_test"] == "staged"  # which rule labelled it


def _teleoperation_block() -> list[str]:
    text = (ROOT / "docs" / "teleoperation.md").read_text()
    block = text.split("```bash\n", 1)[1].split("```", 1)[0]
    return [line for line in block.splitlines() if line.strip()]


def test_the_docs_teleoperation_block_runs_verbatim(tmp_path):
    """The block of docs/teleoperation.md typed into a shell, as a reader would, in a folder of their own."""
    (tmp_path / ".venv").symlink_to(ROOT / ".venv")
    session = f"graspbench-test-{os.getpid()}-docs"
    _tmux("new-session", "-d", "-s", session, "-x", "160", "-y", "40", "-c", str(tmp_path), "bash --norc --noprofile")
    try:
        for line in _teleoperation_block():
            _tmux("send-keys", "-t", session, "-l", line)
            _tmux("send-keys", "-t", session, "Enter")
        _wait_for(session, "phase: approach")
        _tmux("send-keys", "-t", session, APPROACH + "c")
        _wait_for(session, "k keep, x discard, g redo")
        _tmux("send-keys", "-t", session, "k")
        _wait_for(session, "kept 1:")
        _tmux("send-keys", "-t", session, "qq")
        _wait_for(session, "recorded ")
    finally:
        _kill(session)
        subprocess.run(["pkill", "-f", "recorders.net.bridge --rig pybullet --port 8765"], capture_output=True)
    ds = graspbench.load(tmp_path / "my-trials")
    assert len(ds) == 1 and ds.info["fps"] == 50
