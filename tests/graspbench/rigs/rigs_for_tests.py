"""A rig whose whole definition is its config: one new option, ``--greeting``, and a record() that uses it."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from graspbench.rigs import RecordRequest, RigConfig, option


@dataclass(frozen=True)
class EchoRigConfig(RigConfig):
    """Writes what it was asked into a file instead of a dataset (no physics, no hardware)."""

    greeting: str = option("hello", "what the rig writes")
    loud: bool = option(False, "write it in capitals")

    def record(self, request: RecordRequest) -> Path | None:
        request.out.mkdir(parents=True)
        text = self.greeting.upper() if self.loud else self.greeting
        (request.out / "greeting.txt").write_text(f"{text} x{request.episodes} seed {request.seed}")
        return request.out
