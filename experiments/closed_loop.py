"""The closed loop of the thesis' algorithms 1 and 2: lift only the grasps the predictor trusts.

*Calibration* (algorithm 1) is a recording plus training: :func:`calibrate` chooses the predictor's
parameters by inner cross-validation on a training recording (the harness' grid search) and fits it.

*Operation* (algorithm 2): a scene is an object to be picked up. The rig grasps it, the predictor
gives P(stable) from what the hand felt before lifting, and the robot lifts only when P(stable)
reaches the threshold, else it re-plans: the next grasp its strategy draws for that object (a new
grasp from the planner or strategy, or, with an exploring recipe, another local adjustment around
the initial grasp). A lifted grasp that fails is a drop; the robot then re-plans too. A scene ends
at its first successful lift or after ``max_attempts`` grasps.

Every attempt is simulated once and the loop is replayed from the recording (:func:`replay`): in
the simulation each attempt starts from the scene as it was, so what a lift would do does not
depend on the decisions before it, and one recording serves every policy and threshold alike.
Policies: *open loop* lifts every grasp; *gated* lifts when P(stable) >= threshold; the *oracle*
lifts exactly the grasps that hold. The measures: drops per 100 lifts, grasps per successful
lift, and scenes left without a successful lift.

Examples
--------
>>> scenes = [[0.9, 0.2], [0.4, 0.8]]     # P(stable) of each scene's grasps, in order
>>> holds = [[False, True], [True, True]]
>>> r = replay(scenes, holds, threshold=0.5)
>>> r.lifts, r.drops, r.successes, r.attempts   # scene 1: lifts 0.9, drops, gives up; scene 2: lifts 0.8
(2, 1, 1, 4)
>>> replay(scenes, holds, threshold=None).drops      # open loop: the first grasp is lifted and drops
1
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from sklearn.base import clone
from sklearn.model_selection import StratifiedKFold

from graspbench.harness.metrics import get_metric
from graspbench.harness.search import select
from graspbench.predictors.contract import predictor_modalities


@dataclass(frozen=True)
class LoopResult:
    scenes: int
    attempts: int  # grasps executed (fingers closed)
    lifts: int
    drops: int
    successes: int

    @property
    def drops_per_100_lifts(self) -> float:
        return 100.0 * self.drops / self.lifts if self.lifts else 0.0

    @property
    def attempts_per_success(self) -> float:
        return self.attempts / self.successes if self.successes else float("inf")

    @property
    def unsolved(self) -> int:
        return self.scenes - self.successes

    def to_dict(self) -> dict:
        return {
            **asdict(self),
            "drops_per_100_lifts": self.drops_per_100_lifts,
            "attempts_per_success": self.attempts_per_success,
            "unsolved": self.unsolved,
        }


def replay(p_stable, holds, *, threshold: float | None, oracle: bool = False) -> LoopResult:
    """Run the loop over ``scenes``; ``threshold=None`` is the open loop, ``oracle=True`` the oracle."""
    attempts = lifts = drops = successes = 0
    for p_scene, h_scene in zip(p_stable, holds):
        for p, held in zip(p_scene, h_scene):
            attempts += 1
            lift = held if oracle else (threshold is None or p >= threshold)
            if not lift:
                continue
            lifts += 1
            if held:
                successes += 1
                break
            drops += 1
    return LoopResult(len(p_stable), attempts, lifts, drops, successes)


def scenes_of(episodes, max_attempts: int) -> list[np.ndarray]:
    """Episode positions grouped into scenes: each object's grasps in recording order, ``max_attempts`` a scene."""
    out = []
    for _, rows in episodes.reset_index(drop=True).groupby("object_id", sort=True):
        order = rows.index.to_numpy()
        out += [order[i : i + max_attempts] for i in range(0, len(order) - max_attempts + 1, max_attempts)]
    return out


def _seen(predictor, ds):
    """What the predictor may read before the lift: its declared modalities, never the outcome."""
    return ds.restrict(predictor_modalities(predictor))


def calibrate(predictor, train, *, folds: int = 5, seed: int = 0, metric: str = "accuracy"):
    """Algorithm 1's training step: parameters chosen by inner CV on ``train``, then fitted on all of it."""
    y = train.labels
    train = _seen(predictor, train)
    inner = list(StratifiedKFold(folds, shuffle=True, random_state=seed).split(np.zeros(len(y)), y))
    chosen, _ = select(predictor, train, y, inner, get_metric(metric))
    return clone(predictor).set_params(**chosen).fit(train, y), chosen


def stable_probability(model, ds) -> np.ndarray:
    proba = np.asarray(model.predict_proba(_seen(model, ds)))
    return proba[:, list(model.classes_).index(1)]


def sweep(p_stable, holds, thresholds) -> list[dict]:
    """The gated loop at every threshold: the trade-off between drops and grasps spent."""
    return [{"threshold": float(t), **replay(p_stable, holds, threshold=float(t)).to_dict()} for t in thresholds]
