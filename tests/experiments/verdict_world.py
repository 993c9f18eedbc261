"""A synthetic world of result records for every run of the reproduction's small plan: the stored
predictions (labels, classes, P(stable)) are drawn so that each unit scores a chosen balanced accuracy
(or AUC) around a chosen mean. A world where every claim is true is the start; a test moves the one
quantity its claim is about (tests/experiments/test_reproduce_verdicts.py, test_verdict_corrections.py)."""

from __future__ import annotations

import numpy as np

from experiments.reproduce import findings as F
from experiments.reproduce.plan import OBJECTS, POSE_NOISE, task_of, thesis_runs
from experiments.reproduce.thesis import TABLE_3_3

N_TEST = 100  # test episodes per unit (balanced; a balanced accuracy moves in steps of 0.01)
REPEATS = 6  # every run's repeats here (df 5 where units pair by repeat), enough for each claim to hold
CLASSES = ("bottle", "box", "cylinder", "sphere")
# the real set's objects, table 3.3's seven test objects first (a transfer unit's 400 test episodes cover them)
REAL = tuple(f"{o}@1.00" for o in (*TABLE_3_3, "cylinder", "box"))
LEFT_OUT = {"sim-unknown-object": CLASSES, "sim-real-set-unknown": REAL}  # the logo tasks' groups
TOP = F.noise_variant(POSE_NOISE[-1])


def _unit_predictions(rng, y: np.ndarray, score: float, spread: float):
    """Predictions whose balanced accuracy is ``score`` (rounded to the class sizes); P(stable) sits
    ``spread`` away from 0.5 on the predicted side, jittered so that ranks are defined."""
    score = float(np.clip(score, 0.0, 1.0))
    pred = 1 - y
    for c in (0, 1):
        idx = np.flatnonzero(y == c)
        right = rng.choice(idx, int(round(score * len(idx))), replace=False)
        pred[right] = c
    p = np.where(pred == 1, 0.5 + spread, 0.5 - spread) + rng.uniform(-0.01, 0.01, len(y))
    return pred, np.clip(p, 0.0, 1.0)


class World:
    """Means (and a spread over units) per run key; a case edits them, :meth:`records` draws the records."""

    def __init__(self, sd: float = 0.005, seed: int = 0):
        self.sd, self.seed = sd, seed
        self.mean: dict[str, float] = {}
        self.by_tag: dict[str, dict[str, float]] = {}
        self.variants: dict[str, dict[str, float]] = {}
        self.spread: dict[str, float] = {}
        self.unit_sd: dict[str, float] = {}
        for run in thesis_runs("small"):
            self.mean[run.key] = self._default(run.key)
        self.mean["sim-hierarchy-L1-svm"] = self.mean["sim-hierarchy-L1-adaboost"] = 0.7  # the root, below level 2
        for k in self.mean:
            if k.endswith("-nojoints"):
                self.mean[k] = self.mean[k.removesuffix("-nojoints")] - 0.01
        for p, curve in (
            ("svm", {"10": 0.6, "25": 0.66, "50": 0.7, "100": 0.8, "200": 0.82}),
            ("adaboost", {"10": 0.6, "25": 0.66, "50": 0.7, "100": 0.8, "200": 0.82}),
            ("hmm", {"10": 0.7, "25": 0.78, "50": 0.79, "100": 0.8, "200": 0.81}),
            ("floor-joints", dict.fromkeys(("10", "25", "50", "100", "200"), 0.55)),
            ("floor-majority", dict.fromkeys(("10", "25", "50", "100", "200"), 0.5)),
        ):
            self.by_tag[f"sim-sample-size-{p}"] = curve
        for name, groups in LEFT_OUT.items():
            for p in ("svm", "adaboost"):
                self.by_tag[f"{name}-{p}"] = dict.fromkeys(groups, 0.7)
                self.by_tag[f"{name}-{p}-nojoints"] = dict.fromkeys(groups, 0.69)
            for fl in ("floor-joints", "floor-majority"):
                self.by_tag[f"{name}-{fl}"] = dict.fromkeys(groups, 0.5)
        for o in OBJECTS:
            self.variants[f"sim-pose-touch-{o}-klr-pose"] = {F.noise_variant(x): 0.8 - x / 100 for x in POSE_NOISE}
            self.variants[f"sim-pose-touch-{o}-klr-pose"][TOP] = 0.52
            self.variants[f"sim-pose-touch-{o}-klr-tactile+pose"] = {F.noise_variant(x): 0.85 for x in POSE_NOISE}
            self.spread[f"sim-pose-touch-{o}-klr-tactile+pose"] = 0.4
        for name in ("sim-tasks-hand-over", "sim-tasks-pouring", "sim-tasks-dishwashing", "sim-partial-observation"):
            self.variants[f"{name}-bn"] = {"partial_observation": 0.88}

    @staticmethod
    def _default(key: str) -> float:
        rules = [
            ("floor-majority", 0.5),
            ("floor-joints", 0.55),
            ("-L2-", 0.8),
            ("-L3-", 0.9),
            ("hmm-", 0.85),
            ("known-object", 0.85),
            ("real-set-known", 0.85),
            ("real-set-from", 0.6),
            ("natural-object", 0.85),
            ("primitive-to-natural", 0.65),
            ("klr-tactile+pose", 0.9),
            ("klr-pose", 0.8),
            ("klr-tactile", 0.75),
            ("klr-full", 0.97),
            ("klr-partial", 0.8),
            ("-bn", 0.9),
        ]
        return next((v for k, v in rules if k in key), 0.7)

    def records(self) -> dict:
        rng = np.random.default_rng(self.seed)
        out = {}
        for run in thesis_runs("small"):
            out[run.key] = self._record(rng, run)
        return out

    @staticmethod
    def _episodes(kind: str, i: int, n_test: int) -> list[int]:
        """A unit's test episodes: the folds of every repeat partition the same episodes (as cross-validation's
        do); a learning curve's, a logo's or a transfer's units each take a block of their own."""
        start = (i % 5) * n_test if kind in ("rdcv", "kfold", "holdout") else i * n_test % 1560
        return list(range(start, start + n_test))

    def _record(self, rng, run) -> dict:
        task = task_of(run.task)
        kind = task.protocol.kind
        tags = self.by_tag.get(run.key)
        if kind == "learning_curve":
            layout = [(r, s) for r in range(REPEATS) for s in sorted(tags, key=int)]
        elif kind == "logo":
            layout = [(0, c) for c in sorted(tags)]
        elif kind == "transfer":
            layout = [(0, "")]
        else:
            folds = 1 if kind == "holdout" else 5
            layout = [(r, "") for r in range(REPEATS) for _ in range(folds)]
        sd = self.unit_sd.get(run.key, self.sd)
        units = []
        n_test = 400 if kind == "transfer" else N_TEST
        for i, (repeat, tag) in enumerate(layout):
            y = np.tile([0, 1], n_test // 2)
            noise = rng.normal(0, sd)
            centre = tags[tag] if tags else self.mean[run.key]
            pred, p = _unit_predictions(rng, y, centre + noise, self.spread.get(run.key, 0.2))
            variants = {}
            for name, v in self.variants.get(run.key, {}).items():
                vp, vq = _unit_predictions(rng, y, v + noise, self.spread.get(run.key, 0.2))
                variants[name] = {"pred": vp.tolist(), "p": vq.tolist()}
            units.append(
                {
                    "unit": i, "repeat": repeat, "fold": i % 5, "tag": tag, "status": "ok",
                    "episode_index": self._episodes(kind, i, n_test),
                    "y": y.tolist(), "pred": pred.tolist(), "p": p.tolist(), "variants": variants,
                }
            )  # fmt: skip
        return {
            "task": {
                "id": run.task,
                "main_score": task.main_score,
                "target": task.target,
                "protocol": {"test_size": 0.2, "kind": kind},
            },
            "predictor": {"name": run.predictor, "params": run.params},
            "dataset": {"episodes": 120, "fingerprint": "synthetic"},
            "splits": {"digest": run.task, "test_fraction": 0.2},
            "units": units,
        }


EPISODES = {
    # each block of N_TEST episodes belongs to one class, so the known classifier's folds cover all four
    "sim-hierarchy-v3": {"object_class": [CLASSES[(i // N_TEST) % 4] for i in range(1560 + N_TEST)]},
    # blocks of 50: a known unit's 100 test episodes hold two objects, a transfer's 400 the seven test objects
    "sim-real-set-v1": {"object_id": [REAL[(i // 50) % 9] for i in range(1560 + N_TEST)]},
}
