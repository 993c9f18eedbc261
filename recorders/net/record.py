"""``graspbench record --rig net --address HOST:PORT --teleop keyboard --out PATH``: an operator's session.

The rig is whatever the bridge at ``--address`` serves (:mod:`recorders.net.bridge`); the trials are
driven from this terminal's keyboard (:class:`~recorders.teleop.keys.TerminalKeyboardTeleop`, no
display needed) through :mod:`recorders.teleop.session`. ``--objects`` names the objects the operator
will grasp (the simulated bridge sets each scene up itself) and ``--episodes`` the trials to keep per
object, ``--fps`` the frame rate recorded (default the recipes' 50) and ``--outcome`` the rule
labels follow (default the recipes' staged test: stable once at least rotated). ``--out`` may
exist: the session appends to it. A session stopped by Ctrl-C, a lost bridge
or a kill keeps every trial kept so far; the next one on the same ``--out`` resumes from them.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from graspbench.errors import DatasetError
from graspbench.rigs import RecordRequest

if TYPE_CHECKING:  # the config imports this module when it records
    from recorders.net.config import NetRigConfig

TELEOPS = ("keyboard", "gamepad")  # gamepad: LeRobot's GamepadTeleop moves, the terminal's keys command


def record(request: RecordRequest, config: NetRigConfig) -> Path | None:
    from recorders.net.bridge import TOKEN_ENV
    from recorders.net.client import NetRig
    from recorders.teleop.keys import TerminalKeyboardTeleop, TerminalKeyboardTeleopConfig
    from recorders.teleop.robot import GraspRigRobot, GraspRigRobotConfig
    from recorders.teleop.session import SessionConfig, run_session

    if request.out is None:
        raise DatasetError("--rig net records into --out PATH")
    if not config.address:
        raise DatasetError("--rig net needs --address HOST:PORT of a bridge (python -m recorders.net.bridge)")
    teleop = config.teleop or "keyboard"
    if teleop not in TELEOPS:
        raise DatasetError(f"--teleop {teleop}: known {', '.join(TELEOPS)}")
    if config.token_file:
        try:
            token = Path(config.token_file).read_text().strip()
        except OSError as exc:
            raise DatasetError(f"{config.token_file}: unreadable token file ({exc.strerror})") from None
    else:
        token = os.environ.get(TOKEN_ENV, "")
    if not token:
        raise DatasetError(f"--rig net: no token (--token-file or ${TOKEN_ENV}); the bridge refuses clients without it")
    robot = GraspRigRobot(GraspRigRobotConfig(rig=NetRig(config.address, token=token)))
    if teleop == "gamepad":
        from recorders.teleop.keys import GamepadTerminalTeleop, GamepadTerminalTeleopConfig

        keys = GamepadTerminalTeleop(GamepadTerminalTeleopConfig())
    else:
        keys = TerminalKeyboardTeleop(TerminalKeyboardTeleopConfig())
    session = SessionConfig(
        out=Path(request.out),
        objects=tuple(request.objects) or ("object",),
        per_object=request.episodes or 10,
        fps=config.fps,
        outcome=config.outcome,
        rig_name="net",
        extra={"bridge": config.address},
    )
    return run_session(robot, keys, session)
