"""Keyboard teleoperators for grasp trials, as LeRobot ``Teleoperator`` subclasses.

Both emit what LeRobot's ``keyboard_ee`` emits (``delta_x``, ``delta_y``, ``delta_z``, ``gripper``)
and, like it, put every other key pressed in ``misc_keys_queue``, where the operator session reads
its commands (label, keep, discard, ...). :class:`TerminalKeyboardTeleop` reads the terminal it runs
in (raw mode, no display or X server needed: over ssh, in tmux); :class:`ScriptedKeysTeleop` replays
a list of keys, one control step per entry, for tests and demos.

==========  =====================================================
w / s       wrist +x / -x          a / d   wrist +y / -y
r / f       wrist up / down        c / o   close / open the hand
p           next preshape (parallel 0, ball 60, 90 deg)
1 ... 5     highest stage reached: reached, lifted, transported, rotated, pushed
y / n       stable / unstable      k / x / g   keep / discard / redo the trial
q           end the session
==========  =====================================================
"""

from __future__ import annotations

import os
import queue
import select
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lerobot.teleoperators.config import TeleoperatorConfig
from lerobot.teleoperators.teleoperator import Teleoperator

MOTION = {
    "w": ("delta_x", 1),
    "s": ("delta_x", -1),
    "a": ("delta_y", 1),
    "d": ("delta_y", -1),
    "r": ("delta_z", 1),
    "f": ("delta_z", -1),
}
GRIPPER = {"c": 0.0, "o": 2.0}


def action_from_keys(keys, misc: queue.Queue) -> dict[str, float]:
    """The end-effector action of the keys pressed in one control step; the rest go to ``misc``."""
    action = {"delta_x": 0.0, "delta_y": 0.0, "delta_z": 0.0, "gripper": 1.0}
    for key in keys:
        if key in MOTION:
            name, sign = MOTION[key]
            action[name] = float(sign)
        elif key in GRIPPER:
            action["gripper"] = GRIPPER[key]
        else:
            misc.put(key)
    return action


class _KeyTeleop(Teleoperator):
    def __init__(self, config):
        super().__init__(config)
        self.config = config
        self.misc_keys_queue: queue.Queue = queue.Queue()
        self._connected = False

    @property
    def action_features(self) -> dict:
        return {"dtype": "float32", "shape": (4,), "names": {"delta_x": 0, "delta_y": 1, "delta_z": 2, "gripper": 3}}

    @property
    def feedback_features(self) -> dict:
        return {}

    @property
    def is_connected(self) -> bool:
        return self._connected

    @property
    def is_calibrated(self) -> bool:
        return True

    def calibrate(self) -> None:
        pass

    def configure(self) -> None:
        pass

    def send_feedback(self, feedback: dict[str, Any]) -> None:
        pass


@TeleoperatorConfig.register_subclass("graspbench_scripted_keys")
@dataclass(kw_only=True)
class ScriptedKeysTeleopConfig(TeleoperatorConfig):
    steps: list = field(default_factory=list)  # one entry per control step: a string of keys, "" for none
    calibration_dir: Path | None = field(default_factory=lambda: Path.home() / ".cache" / "graspbench" / "lerobot")


class ScriptedKeysTeleop(_KeyTeleop):
    """Replays ``config.steps``; when they run out it presses ``q`` (end the session)."""

    config_class = ScriptedKeysTeleopConfig
    name = "graspbench_scripted_keys"

    def connect(self, calibrate: bool = True) -> None:
        self._steps = iter(self.config.steps)
        self._connected = True

    def get_action(self) -> dict[str, float]:
        return action_from_keys(next(self._steps, "q"), self.misc_keys_queue)

    def disconnect(self) -> None:
        self._connected = False


@TeleoperatorConfig.register_subclass("graspbench_terminal_keys")
@dataclass(kw_only=True)
class TerminalKeyboardTeleopConfig(TeleoperatorConfig):
    calibration_dir: Path | None = field(default_factory=lambda: Path.home() / ".cache" / "graspbench" / "lerobot")


class TerminalKeyboardTeleop(_KeyTeleop):
    """The keys typed in this terminal since the last control step (raw mode while connected)."""

    config_class = TerminalKeyboardTeleopConfig
    name = "graspbench_terminal_keys"

    def connect(self, calibrate: bool = True) -> None:
        import termios
        import tty

        self.fd = sys.stdin.fileno()
        if not os.isatty(self.fd):
            raise RuntimeError("the terminal keyboard needs a terminal on stdin (run it in a shell or tmux)")
        self._saved = termios.tcgetattr(self.fd)
        tty.setcbreak(self.fd)  # keys arrive one by one, unechoed; Ctrl-C still interrupts
        self._connected = True

    def get_action(self) -> dict[str, float]:
        keys = []
        while select.select([self.fd], [], [], 0)[0]:
            char = os.read(self.fd, 1).decode(errors="ignore")
            if not char:
                break
            keys.append(char.lower())
        return action_from_keys(keys, self.misc_keys_queue)

    def disconnect(self) -> None:
        if self._connected:
            import termios

            termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)
            self._connected = False
