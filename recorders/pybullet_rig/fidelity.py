"""How far to trust the simulated labels: a fidelity report for a recipe.

- Step-size fidelity: the same trials re-run with a fine-step reference (dt = 1/1000 s, 150 solver
  iterations); the fraction whose stable/unstable label agrees with the recipe's settings.
- Analytic vs physical: how often the analytic label of thesis 3.2.1 (wrench-space radii and the
  contact-centroid distance, with the recipe's thresholds) agrees with the physical outcome, and
  how many analytically stable grasps fail physically (the thesis found up to 38% failing for real).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from recorders.pybullet_rig.recipes import Recipe
from recorders.pybullet_rig.trial import PhysicsSettings

REFERENCE = PhysicsSettings(dt=1 / 1000, solver_iterations=150)


def fidelity_report(recipe: Recipe, seed: int, n: int, *, progress: bool = True) -> dict:
    from graspbench.utils.progress import progress_bar
    from recorders.pybullet_rig.recorder import simulate

    fast = replace(recipe.settings, sense=False)
    fine = replace(fast, physics=replace(REFERENCE, fps=recipe.settings.physics.fps))
    rows = []
    for i in progress_bar(range(n), desc="fidelity trials", enabled=progress):
        a = simulate(recipe, seed, i, settings=fast)
        if not a.contact:
            continue
        b = simulate(recipe, seed, i, settings=fine)
        rows.append((a.meta.label == "stable", b.meta.label == "stable", a.analytic_stable, a.meta.drift_m))
    if not rows:
        return {"trials": 0}
    phys, ref, analytic, drift = (np.array(c) for c in zip(*rows))
    return {
        "recipe": recipe.id,
        "trials": len(rows),
        "step_label_agreement": float((phys == ref).mean()),
        "analytic_label_agreement": float((phys == analytic).mean()),
        "analytic_stable_that_failed": float((~phys[analytic]).mean()) if analytic.any() else float("nan"),
        "analytic_unstable_that_held": float(phys[~analytic].mean()) if (~analytic).any() else float("nan"),
        "physically_stable": float(phys.mean()),
        "median_drift_m": float(np.median(np.minimum(drift, 1.0))),
    }


def format_report(report: dict) -> str:
    if not report.get("trials"):
        return "fidelity: no trial touched the object"
    pct = lambda v: "n/a" if np.isnan(v) else f"{100 * v:.1f}%"  # noqa: E731
    return "\n".join(
        [
            f"fidelity of {report['recipe']} on {report['trials']} trials with contact",
            "  label agreement with the fine-step reference (dt=1/1000, 150 iterations): "
            f"{pct(report['step_label_agreement'])}",
            f"  analytic (3.2.1) vs physical label agreement: {pct(report['analytic_label_agreement'])}",
            f"  analytically stable grasps that failed physically: {pct(report['analytic_stable_that_failed'])} "
            "(thesis, real robot: up to 38%)",
            f"  analytically unstable grasps that held: {pct(report['analytic_unstable_that_held'])}",
            f"  physically stable: {pct(report['physically_stable'])}; "
            f"median drift {1000 * report['median_drift_m']:.1f} mm",
        ]
    )
