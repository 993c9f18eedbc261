"""``--rig synthetic``: episodes of :mod:`graspbench.data.synthetic`, written through lerobot, no physics.

A rig like the others (found by entry point, options from its config), for trying the pipeline in
seconds; its labels follow a hidden rule, so scores on it say nothing about grasp stability.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from graspbench.data.synthetic import write_synthetic_dataset
from graspbench.errors import DatasetError
from graspbench.rigs.config import RecordRequest, RigConfig


@dataclass(frozen=True)
class SyntheticRigConfig(RigConfig):
    """Synthetic episodes (no options beyond the shared ones: --episodes, default 36, and --seed)."""

    def record(self, request: RecordRequest) -> Path | None:
        if request.out is None:
            raise DatasetError("--rig synthetic records into --out PATH")
        out = Path(request.out)
        if out.exists():
            raise DatasetError(f"{out}: already exists; graspbench never records into an existing dataset")
        write_synthetic_dataset(out, n_episodes=request.episodes or 36, seed=request.seed, progress=request.progress)
        return out
