"""``--rig pybullet``'s options: the recipe, its filters and size, balance, workers, the GUI, the fidelity report.

Importing this module does not import PyBullet: the CLI reads every rig's options to build its
flags, and records only with the rig asked for.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from graspbench.rigs import RecordRequest, RigConfig, option


@dataclass(frozen=True)
class PyBulletRigConfig(RigConfig):
    """The simulated rig of thesis 3.2 (see :mod:`recorders.pybullet_rig.recorder`)."""

    recipe: str | None = option(
        None,
        "shipped recipe by name (newest version) or id (sim-hierarchy-v3), or a "
        "recipe .toml file; default sim-hierarchy-v3",
    )
    thesis_size: bool = option(False, "record the recipe at the size the thesis used")
    scales: tuple[float, ...] = option((), "comma-separated scales (filter the recipe's)")
    strategies: tuple[str, ...] = option((), "comma-separated strategies (filter the recipe's)")
    balanced: bool | None = option(
        None, "keep equal numbers of stable and unstable episodes (default: the recipe's choice)", negation="unbalanced"
    )
    workers: int = option(1, "parallel worker processes on this machine")
    scheduler: str | None = option(None, "Dask scheduler address (tcp://HOST:PORT) to run trials on a cluster")
    gui: bool = option(False, "show the simulation window (one worker)")
    fidelity: int = option(
        0, "print the rig's fidelity report on N trials of the recipe instead of recording", metavar="N"
    )

    def record(self, request: RecordRequest) -> Path | None:
        from recorders.pybullet_rig import require_pybullet

        require_pybullet()
        if self.fidelity:
            from recorders.pybullet_rig.fidelity import fidelity_report, format_report
            from recorders.pybullet_rig.recorder import effective_recipe

            recipe = effective_recipe(request, self)
            print(format_report(fidelity_report(recipe, request.seed, self.fidelity, progress=request.progress)))
            return None
        from recorders.pybullet_rig.recorder import record

        return record(request, self)
