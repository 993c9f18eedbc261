"""The ingestion program: what runs inside the sandbox, ``python -m leaderboard.ingest REQUEST.json``.

Two kinds of request, each in a sandbox of its own (:mod:`leaderboard.sandbox`), each answered with
``<scratch>/answer.json`` (or one line on stderr and exit code 2):

- ``describe``: resolve the predictor (importing the submitted code happens here, never in the
  parent), check its card is complete, run :func:`graspbench.check_predictor` on the synthetic check
  data, and report what the harness needs to know of it (card, class, parameters, grid, the
  modalities it reads, its capabilities, its code files).
- ``unit``: one unit of one task. The request holds the label-blind copy of the task's episodes
  (:func:`graspbench.data.blind.write_blind_copy`: no outcome of any episode), the positions of the
  unit's training and test episodes, **the training episodes' targets only**, the inner folds and
  the test-time variants. The answer is what :func:`graspbench.harness.evaluate.unit_work` computes:
  the chosen hyperparameters, the predicted classes and P(stable) of the test episodes. Every unit
  runs in a fresh process that knows one unit's training labels: the union of all units' training
  labels covers every episode, so a process that saw several could look a test episode's label
  up in another unit's training set.

The trusted parent (:mod:`leaderboard.submit`) alone holds the test labels; it checks the answer,
joins it with them and scores it.
"""

from __future__ import annotations

import inspect
import json
import sys
from pathlib import Path


def _code_files(cls) -> list[str]:
    try:
        return [str(Path(inspect.getsourcefile(cls)).resolve())]
    except (TypeError, OSError):
        return []


def describe(request: dict) -> dict:
    from graspbench.errors import GraspbenchError
    from graspbench.harness.evaluate import PredictorInfo
    from graspbench.hub.resolve import load
    from graspbench.predictors.checks import check_predictor
    from graspbench.predictors.contract import predictor_card
    from graspbench.predictors.registry import resolve_predictor

    cls = resolve_predictor(request["predictor"])
    card = predictor_card(cls)
    problems = card.problems() + [f"card.{k} is empty" for k in ("authors", "license") if not getattr(card, k)]
    if problems:
        raise GraspbenchError(f"{request['predictor']}: incomplete card: {'; '.join(problems)}")
    predictor = cls(**request.get("params", {}))
    report = check_predictor(predictor, load(request["check_data"]), raise_on_failure=False)
    if not report.ok:
        first = next(r for r in report.results if r.status == "failed")
        raise GraspbenchError(f"{request['predictor']}: check_predictor failed: {first.name}: {first.detail}")
    return {
        "info": PredictorInfo.of(predictor).to_dict(),
        "capabilities": list(card.capabilities),
        "class": f"{cls.__module__}:{cls.__qualname__}",
        "files": _code_files(cls),
    }


def unit(request: dict) -> dict:
    import numpy as np

    from graspbench.data.dataset import open_dataset
    from graspbench.harness.evaluate import unit_work
    from graspbench.predictors.registry import resolve_predictor

    predictor = resolve_predictor(request["predictor"])(**request.get("params", {}))
    # A sensor-shift task's copy already holds the touch rendered through its training sensor (and
    # the contacts, which unit_work renders through each test-time sensor).
    X = open_dataset(request["data"]).restrict(request["modalities"])
    train, test = np.asarray(request["train"], int), np.asarray(request["test"], int)
    y = np.full(len(X), -1, dtype=np.int64)  # test episodes have no target here: nobody gave it
    y[train] = np.asarray(request["y_train"], int)
    folds = [(np.asarray(a, int), np.asarray(b, int)) for a, b in request["folds"]]
    variants = [tuple(v) for v in request["variants"]]
    sensors = [tuple(s) for s in request["sensors"]]
    return unit_work(predictor, X, y, train, test, folds, request["metric"], variants, request.get("partial"), sensors)


def main(argv: list[str]) -> int:
    from graspbench.errors import GraspbenchError

    path = Path(argv[0])
    request = json.loads(path.read_text())
    try:
        answer = describe(request) if request["kind"] == "describe" else unit(request)
    except GraspbenchError as exc:
        print(f"{exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - the submission's own failure, reported as one line
        from graspbench.harness.limits import describe as describe_exc

        print(describe_exc(exc), file=sys.stderr)
        return 3
    (path.parent / "answer.json").write_text(json.dumps(answer, default=_plain))
    return 0


def _plain(value):
    import numpy as np

    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
