"""Keyboard teleoperators for grasp trials, as LeRobot ``Teleoperator`` subclasses.

Both emit what LeRobot's ``keyboard_ee`` emits (``delta_x``, ``delta_y``, ``delta_z``, ``gripper``)
and, like it, put every other key pressed in ``misc_keys_queue``, where the operator session reads
its commands (label, keep, discard, ...). :class:`TerminalKeyboardTeleop` reads the terminal it runs
in (raw mode, no display or X server needed: over ssh, in tmux); :class:`ScriptedKeysTeleop` replays
a list of keys, one control step per entry, for tests and demos.

==========  =====================================================
w / s       wrist +x / -x          a / d   wrist +y / -y
r / f       wrist up / down        [ / ]   halve / double the step
c / o       close / open the hand  p       next preshape (0, 60, 90 deg)
1 ... 5     highest stage reached: reached, lifted, transported, rotated, pushed
k / x / g   keep / discard / redo the trial
?           show every key         q       end the session
==========  =====================================================

A motion key is one step of motion: keys typed faster than the control loop runs wait their turn
(one motion per control step), so ten presses move the wrist ten steps.
"""

from __future__ import annotations

import os
import queue
import select
import sys
from collections import deque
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
HELP_LINE = (
    "keys: w/s a/d r/f move, [ ] step, p preshape, c/o close/open, 1-5 stage, k/x/g keep/discard/redo, "
    "? all keys, q end"
)
# the table above, shown by "?" (the help line alone where docstrings are stripped, python -OO)
KEYS_TABLE = __doc__[__doc__.index("=====") :].split("\n\n")[0] if __doc__ else HELP_LINE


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
        self._pending: deque[str] = deque()
        self._connected = True

    def get_action(self) -> dict[str, float]:
        while select.select([self.fd], [], [], 0)[0]:
            char = os.read(self.fd, 1).decode(errors="ignore")
            if not char:
                break
            self._pending.append(char.lower())
        keys = []
        while self._pending:  # every command key now; motion keys one per control step
            key = self._pending[0]
            if key in MOTION and any(k in MOTION for k in keys):
                break
            keys.append(self._pending.popleft())
        return action_from_keys(keys, self.misc_keys_queue)

    def disconnect(self) -> None:
        if self._connected:
            import termios

            termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)
            self._connected = False


@TeleoperatorConfig.register_subclass("graspbench_gamepad_terminal")
@dataclass(kw_only=True)
class GamepadTerminalTeleopConfig(TeleoperatorConfig):
    calibration_dir: Path | None = field(default_factory=lambda: Path.home() / ".cache" / "graspbench" / "lerobot")


class GamepadTerminalTeleop(_KeyTeleop):
    """LeRobot's own ``GamepadTeleop`` moves the wrist and works the gripper (its sticks give
    ``delta_x/y/z``, its buttons ``gripper``: the action format of the keyboard); the session's
    commands (preshape, stage, keep, ...) stay on this terminal's keys. Needs pygame and a
    connected gamepad; without either, :meth:`connect` says so in one line."""

    config_class = GamepadTerminalTeleopConfig
    name = "graspbench_gamepad_terminal"

    def connect(self, calibrate: bool = True) -> None:
        from lerobot.teleoperators.gamepad import GamepadTeleop, GamepadTeleopConfig

        try:
            import pygame

            pygame.init()
            pygame.joystick.init()
            found = pygame.joystick.get_count()
        except ImportError:
            raise RuntimeError("--teleop gamepad needs pygame (pip install pygame) and a connected gamepad") from None
        if not found:
            raise RuntimeError("--teleop gamepad: no gamepad is connected to this machine")
        self.pad = GamepadTeleop(GamepadTeleopConfig(use_gripper=True))
        self.pad.connect()
        self.keys = TerminalKeyboardTeleop(TerminalKeyboardTeleopConfig())
        self.keys.misc_keys_queue = self.misc_keys_queue  # the session reads its commands here
        self.keys.connect()
        self._connected = True

    def get_action(self) -> dict[str, float]:
        keys = self.keys.get_action()
        pad = {k: float(v) for k, v in self.pad.get_action().items()}
        if round(pad.get("gripper", 1.0)) == 1:  # the pad's gripper stays: the keys' c / o still count
            pad["gripper"] = keys["gripper"]
        for axis in ("delta_x", "delta_y", "delta_z"):
            pad[axis] = pad.get(axis, 0.0) or keys[axis]
        return pad

    def disconnect(self) -> None:
        if self._connected:
            self.keys.disconnect()
            self.pad.disconnect()
            self._connected = False
