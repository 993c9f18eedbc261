"""The analytic stability label of thesis 3.2.1, read from an episode's recorded quality.

A rig records three quality numbers per grasp (``schema.QUALITY_NAMES``): the force and torque
radii of the contact wrench space and the distance between the contacts' centroid and the
centre of mass. A grasp is *analytically* stable when all three are within the thresholds (the
thesis set them experimentally; these are the PyBullet rig's). The core needs the label to
compare it with the physical outcome (table 3.11) without importing the rig that computed it.

Examples
--------
>>> QualityThresholds().stable([0.3, 0.01, 0.01])
True
>>> analytic_labels([[0.3, 0.01, 0.01], [0.1, 0.01, 0.01], [float("nan")] * 3]).tolist()
[1, 0, -1]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class QualityThresholds:
    """The thresholds of the analytic label. The defaults define every task whose target is "analytic"
    (experiments/reproduce/tasks.toml): changing one changes those tasks' targets, so bump their version."""

    min_force: float = 0.2
    min_torque: float = 0.004  # N.m per unit normal force, with torques about the centre of mass (m)
    max_cmc: float = 0.025  # m

    def stable(self, quality) -> bool:
        eps_f, eps_t, eps_c = quality
        return bool(eps_f >= self.min_force and eps_t >= self.min_torque and eps_c <= self.max_cmc)


def analytic_labels(quality, thresholds: QualityThresholds = QualityThresholds()) -> np.ndarray:
    """1 analytically stable, 0 not, -1 where the rig recorded no quality (NaN)."""
    q = np.asarray(quality, float).reshape(-1, 3)
    return np.array([-1 if np.isnan(row).any() else int(thresholds.stable(row)) for row in q], int)
