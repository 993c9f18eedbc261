"""The sensor-shift track in one command: every baseline trained on one sensor, tested on every other.

    python -m experiments.sensor_shift [--data PATH] [--out docs/sensorshift] [--jobs 2]

Thesis 6.1: classifiers trained on simulated grasps did not classify real ones, most likely
because the simulated tactile output did not match the real sensors. Here the same grasps of the
``sim-hierarchy`` recipe are felt through every sensor preset of :mod:`graspbench.sensing.sensors` (the
recording's stored contacts rendered again, :mod:`graspbench.sensing.rerender`). For each training
sensor A (and for sensors randomised per training episode) the harness runs task
``sim-sensor-shift-<A>``: the grasps of the training folds felt through A, the held-out grasps
through every sensor B, scored by the same fitted model. All the tasks draw the same splits.

Predictors, chosen to compare the feature choices: AdaBoost and the SVM on raw moments with the
joints (chapter 3), the SVM on normalised central moments with the joints, the SVM on raw moments
in metric units (mm from the pad centre, pressure times texel area: not the thesis' choice, added
to see whether the pitch shift is a matter of units), KLR on central moments alone (chapter 4's
tactile kernel). The HMM and the GRU are left out for time (the GRU reads raw
arrays and cannot take another array size at all).

Writes ``table.md`` (accuracy train x test per predictor, the drop from A->A to A->B, and what
randomisation does), ``table.json``, ``sensor-shift.png`` and the result records under ``records/``
(a record is reused when its dataset fingerprint and task match; rerunning only redraws).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

PREDICTORS = ("adaboost", "svm-raw", "svm-central", "svm-metric", "klr-central")
_ABOUT = {
    "adaboost": "AdaBoost, raw moments + joints",
    "svm-raw": "SVM, raw moments + joints",
    "svm-central": "SVM, central moments + joints",
    "svm-metric": "SVM, raw moments in mm and N + joints",
    "klr-central": "KLR, central moments",
}


def make_predictor(name: str):
    from baselines.adaboost import AdaBoostStability
    from baselines.klr import KLRStability
    from baselines.svm import SVMStability

    return {
        "adaboost": lambda: AdaBoostStability(),
        "svm-raw": lambda: SVMStability(),
        "svm-central": lambda: SVMStability(representation="central"),
        "svm-metric": lambda: SVMStability(units="metric"),
        "klr-central": lambda: KLRStability(variant="tactile"),
    }[name]()


def shift_tasks(presets=None, **protocol):
    """The shipped ``sim-sensor-shift-*`` tasks (or, for tests, the same over fewer presets and folds)."""
    from graspbench.harness.tasks import SensorShift, get_task
    from graspbench.sensing.rerender import RANDOMISED
    from graspbench.sensing.sensors import PRESETS

    presets = list(presets or PRESETS)
    out = []
    for a in (*presets, RANDOMISED):
        task = get_task(f"sim-sensor-shift-{a}")
        if protocol or presets != list(PRESETS):
            task = replace(
                task,
                protocol={**task.protocol.to_dict(), **protocol},
                sensor_shift=SensorShift(task.sensor_shift.train, tuple(presets)),
            )
        out.append(task)
    return out


def _accuracy(record: dict, variant: str | None = None) -> tuple[float, float]:
    s = (record["variant_summary"][variant] if variant else record["summary"])[""]["accuracy"]
    return float(s["mean"]), float(s["std"])


def run(data=None, out="docs/sensorshift", jobs=2, predictors=PREDICTORS, tasks=None, progress=True) -> Path:
    from graspbench.data.fingerprint import fingerprint
    from graspbench.harness.evaluate import evaluate
    from graspbench.harness.tasks import resolve_data
    from graspbench.sensing.rerender import RANDOMISED

    tasks = tasks or shift_tasks()
    out = Path(out)
    (out / "records").mkdir(parents=True, exist_ok=True)
    dataset = data if hasattr(data, "restrict") else resolve_data(tasks[0], data)
    tests = list(tasks[0].sensor_shift.test)
    rows = {}
    for name in predictors:
        acc = {}
        for task in tasks:
            path = out / "records" / f"{task.name}-{name}.json"
            record = json.loads(path.read_text()) if path.exists() else None
            if (
                record is None
                or record["dataset"]["fingerprint"] != fingerprint(dataset.root)
                or record["task"]["protocol"] != task.protocol.to_dict()
            ):
                record = evaluate(make_predictor(name), task, dataset, out=path, jobs=jobs, progress=progress)
            trained = task.sensor_shift.train
            acc[trained] = {b: _accuracy(record, None if b == trained else f"sensor_{b}") for b in tests}
            failed = sum(u["status"] != "ok" for u in record["units"])
            if failed:
                acc[trained]["failed_units"] = failed
        rows[name] = acc
    table = {
        "dataset": {"path": str(dataset.root), "fingerprint": fingerprint(dataset.root), "episodes": len(dataset)},
        "sensors": tests,
        "randomised": RANDOMISED,
        "accuracy": rows,
        "repeats": {n: _repeats(out, tasks[0], n) for n in predictors},
    }
    (out / "table.json").write_text(json.dumps(table, indent=1))
    (out / "table.md").write_text(table_markdown(table))
    _figure(table, out / "sensor-shift.png")
    return out / "table.md"


def _repeats(out: Path, task, name: str) -> int:
    record = json.loads((out / "records" / f"{task.name}-{name}.json").read_text())
    return int(record["splits"]["repeats"])


def drops(table: dict, name: str) -> np.ndarray:
    """``(train, test)`` accuracy drop from in-domain (B -> B) to A -> B, trained sensors in table order."""
    acc, sensors = table["accuracy"][name], table["sensors"]
    home = np.array([acc[b][b][0] for b in sensors])
    return np.array([[home[j] - acc[a][b][0] for j, b in enumerate(sensors)] for a in (*sensors, table["randomised"])])


def table_markdown(table: dict) -> str:
    sensors, r = table["sensors"], table["randomised"]
    lines = [
        f"Dataset `{Path(table['dataset']['path']).name}` (fingerprint {table['dataset']['fingerprint']}, "
        f"{table['dataset']['episodes']} episodes). Accuracy, mean over the outer folds of "
        + ", ".join(f"{n}: {k} repeat(s) x 5 folds" for n, k in table["repeats"].items())
        + ". Rows: the sensor the grasps were felt through in training; columns: in testing.",
        "",
    ]
    summary = [
        "| predictor | in-domain (A->A), mean | mean drop A->B (B != A) | worst A->B drop | "
        "randomised -> B, mean drop vs B->B | thesis -> B, mean drop |",
        "|---|---|---|---|---|---|",
    ]
    for name, acc in table["accuracy"].items():
        d = drops(table, name)
        off = d[: len(sensors)][~np.eye(len(sensors), dtype=bool)]
        worst = np.unravel_index(
            np.argmax(np.where(np.eye(len(sensors), dtype=bool), -np.inf, d[: len(sensors)])), (len(sensors),) * 2
        )
        thesis = d[sensors.index("thesis")] if "thesis" in sensors else np.full(len(sensors), np.nan)
        summary.append(
            f"| {_ABOUT.get(name, name)} | {np.mean([acc[b][b][0] for b in sensors]):.3f} | {off.mean():+.3f} | "
            f"{d[worst]:+.3f} ({sensors[worst[0]]} -> {sensors[worst[1]]}) | {d[-1].mean():+.3f} | "
            f"{np.mean([x for j, x in enumerate(thesis) if sensors[j] != 'thesis']):+.3f} |"
        )
    lines += [
        "### Summary (drop = accuracy on B when trained on B, minus when trained on A; positive is worse)",
        "",
        *summary,
        "",
    ]
    for name, acc in table["accuracy"].items():
        lines += [
            f"### {_ABOUT.get(name, name)}",
            "",
            "| train \\ test | " + " | ".join(sensors) + " |",
            "|---|" + "---|" * len(sensors),
        ]
        for a in (*sensors, r):
            cells = [f"**{acc[a][b][0]:.3f}**" if a == b else f"{acc[a][b][0]:.3f}" for b in sensors]
            note = f" ({acc[a]['failed_units']} failed units)" if acc[a].get("failed_units") else ""
            lines.append(f"| {a}{note} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def _figure(table: dict, path: Path) -> None:
    from graspbench.utils.plotting import pyplot

    plt = pyplot()
    names, sensors = list(table["accuracy"]), table["sensors"]
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 4.6), squeeze=False)
    for i, (ax, name) in enumerate(zip(axes[0], names)):
        d = drops(table, name)
        im = ax.imshow(d, cmap="RdBu_r", vmin=-0.3, vmax=0.3)
        ax.set_xticks(range(len(sensors)), sensors, rotation=60, ha="right", fontsize=7)
        ax.set_yticks(range(len(sensors) + 1), [*sensors, table["randomised"]] if i == 0 else [], fontsize=7)
        ax.set_title(_ABOUT.get(name, name), fontsize=9)
        ax.set_xlabel("test sensor B", fontsize=8)
        for r in range(d.shape[0]):
            for c in range(d.shape[1]):
                ax.text(c, r, f"{d[r, c]:+.2f}", ha="center", va="center", fontsize=5.5)
    axes[0][0].set_ylabel("training sensor A", fontsize=8)
    fig.colorbar(im, ax=axes[0].tolist(), shrink=0.7, label="accuracy drop, B->B minus A->B")
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="a sim-hierarchy dataset with contacts (default: the cached sim-hierarchy-v1)")
    parser.add_argument("--out", default="docs/sensorshift", help="folder for records, table and figure")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument(
        "--predictor", action="append", choices=PREDICTORS, help=f"default: all of {', '.join(PREDICTORS)}"
    )
    args = parser.parse_args(argv)
    table = run(data=args.data, out=args.out, jobs=args.jobs, predictors=args.predictor or PREDICTORS)
    print(table.read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
