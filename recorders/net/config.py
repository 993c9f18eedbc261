"""``--rig net``'s options: the bridge's address, who drives the trials, and the bridge's token."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from graspbench.rigs import RecordRequest, RigConfig, option


@dataclass(frozen=True)
class NetRigConfig(RigConfig):
    """A rig served by a bridge over the network (see :mod:`recorders.net.record`)."""

    address: str | None = option(None, "HOST:PORT of the bridge in front of the hardware")
    teleop: str | None = option(
        None, "who drives the trials: keyboard (this terminal's keys) or gamepad (LeRobot's, with the terminal's keys)"
    )
    token_file: str | None = option(None, "file with the bridge's token (else $GRASPBENCH_BRIDGE_TOKEN)")
    fps: float = option(50.0, "frames recorded per second (the recipes' 50; the bridge's stream is resampled)")
    outcome: str = option("staged", "the outcome rule labels follow: staged (stable once rotated), lift, tasks")

    def record(self, request: RecordRequest) -> Path | None:
        from recorders.net.record import record

        return record(request, self)
