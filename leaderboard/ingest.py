"""What runs inside the sandbox for one submission: ``python -m leaderboard.ingest REQUEST.json``.

The request names the predictor spec, the tasks (shipped ids or task files), the dataset, the split
store (already holding every task's splits: the sandbox sees it read-only) and a scratch folder,
the only place this process writes to. It resolves the predictor (importing the submitted code
happens here, never in the parent), checks its card, runs :func:`graspbench.check_predictor`, then
the harness per task, and leaves ``<scratch>/<n>.json`` records and ``<scratch>/code.json`` (which
files the predictor's code came from). Any error ends it with one line on stderr and exit code 2.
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


def main(argv: list[str]) -> int:
    from graspbench import load
    from graspbench.errors import GraspbenchError
    from graspbench.harness.evaluate import evaluate
    from graspbench.harness.tasks import Task
    from graspbench.predictors.checks import check_predictor
    from graspbench.predictors.contract import predictor_card
    from graspbench.predictors.registry import resolve_predictor

    request = json.loads(Path(argv[0]).read_text())
    scratch = Path(request["scratch"])
    try:
        cls = resolve_predictor(request["predictor"])
        card = predictor_card(cls)
        problems = card.problems() + [f"card.{k} is empty" for k in ("authors", "license") if not getattr(card, k)]
        if problems:
            raise GraspbenchError(f"{request['predictor']}: incomplete card: {'; '.join(problems)}")
        (scratch / "code.json").write_text(
            json.dumps({"class": f"{cls.__module__}:{cls.__qualname__}", "files": _code_files(cls)})
        )
        check_data = load(request["check_data"]) if request.get("check_data") else None
        report = check_predictor(cls(), check_data, raise_on_failure=False)
        if not report.ok:
            first = next(r for r in report.results if r.status == "failed")
            raise GraspbenchError(f"{request['predictor']}: check_predictor failed: {first.name}: {first.detail}")
        dataset = load(request["data"])
        for i, task in enumerate(request["tasks"]):
            evaluate(
                cls(),
                Task.from_dict(task),
                dataset,
                out=scratch / f"{i}.json",
                repeats=request["repeats"],
                jobs=request["jobs"],
                time_limit=request["fold_time_limit"],
                memory_limit_mb=request["fold_memory_limit_mb"],
                split_store=request["split_store"],
                progress=request.get("progress", False),
            )
    except GraspbenchError as exc:
        print(f"{exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
