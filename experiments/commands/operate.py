"""``graspbench operate --rig pybullet --predictor P``: the closed loop of thesis algorithms 1 and 2.

Calibration trains each predictor on ``--train`` (a recording, by default the catalogue's
``sim-hierarchy-v3``); operation records ``--scenes`` fresh scenes with the rig (recipe
``--recipe``, seed ``--seed``: trials the training recording never ran), up to ``--max-attempts``
grasps each, and replays the loop for the open loop, every predictor gating the lift at
``--threshold`` (and swept over thresholds) and the oracle (:mod:`experiments.closed_loop`).
Writes ``closed_loop.json``, ``closed_loop.md`` and ``tradeoff.png`` to ``--out``; the scenes'
recording stays in ``<out>/scenes`` and is reused (or resumed) by the next run.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

NAME = "operate"
HELP = "closed loop: grasp, predict stability before lifting, lift only trusted grasps; drops per 100 lifts"


def add_arguments(parser) -> None:
    parser.add_argument("--rig", required=True, help="registered rig, e.g. pybullet")
    parser.add_argument("--predictor", required=True, help="comma-separated entry-point names or path/to/file.py:Class")
    parser.add_argument("--train", default="sim-hierarchy-v3", help="training recording: path or catalogue name")
    parser.add_argument("--recipe", default="sim-hierarchy-v3", help="the rig's recipe for the scenes")
    parser.add_argument("--scenes", type=int, default=100, help="scenes to operate on")
    parser.add_argument("--max-attempts", type=int, default=5, help="grasps per scene before giving up")
    parser.add_argument("--threshold", type=float, default=0.5, help="lift when P(stable) >= this")
    parser.add_argument("--seed", type=int, default=1000, help="the scenes' seed (not the training recording's)")
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--out", type=Path, required=True, help="folder for the scenes, the table and the plot")
    parser.add_argument("--no-progress", dest="progress", action="store_false")


def _scenes(args) -> Path:
    from graspbench.rigs import record_once

    return record_once(
        args.rig,
        args.out / "scenes",
        episodes=args.scenes * args.max_attempts,
        seed=args.seed,
        progress=args.progress,
        recipe=args.recipe,
        balanced=False,
        workers=args.workers,
    )


def operate(args) -> dict:
    from experiments import closed_loop
    from graspbench import load
    from graspbench.harness.plots import plot_tradeoff
    from graspbench.predictors.registry import make_predictor

    args.out.mkdir(parents=True, exist_ok=True)
    train = load(args.train)
    scenes_ds = load(_scenes(args))
    scenes = closed_loop.scenes_of(scenes_ds.episodes, args.max_attempts)
    holds_all = scenes_ds.labels == 1
    holds = [holds_all[s] for s in scenes]
    policies = {
        "open loop": closed_loop.replay(holds, holds, threshold=None).to_dict(),
        "oracle": closed_loop.replay(holds, holds, threshold=None, oracle=True).to_dict(),
    }
    curves, chosen = {}, {}
    thresholds = np.round(np.linspace(0.05, 0.95, 19), 2)
    for spec in args.predictor.split(","):
        predictor = make_predictor(spec)
        model, chosen[spec] = closed_loop.calibrate(predictor, train)
        p = closed_loop.stable_probability(model, scenes_ds)
        per_scene = [p[s] for s in scenes]
        policies[f"{spec} gating"] = closed_loop.replay(per_scene, holds, threshold=args.threshold).to_dict()
        curves[spec] = closed_loop.sweep(per_scene, holds, thresholds)
    result = {
        "train": str(train.root),
        "scenes": str(scenes_ds.root),
        "recipe": args.recipe,
        "seed": args.seed,
        "n_scenes": len(scenes),
        "max_attempts": args.max_attempts,
        "threshold": args.threshold,
        "params": chosen,
        "policies": policies,
        "sweep": curves,
    }
    (args.out / "closed_loop.json").write_text(json.dumps(result, indent=2) + "\n")
    plot_tradeoff(
        curves, {k: v for k, v in policies.items() if k in ("open loop", "oracle")}, args.out / "tradeoff.png"
    )
    (args.out / "closed_loop.md").write_text(_table(result))
    return result


def _table(result: dict) -> str:
    lines = [
        f"Closed loop on {result['n_scenes']} scenes (recipe {result['recipe']}, seed {result['seed']}, up to "
        f"{result['max_attempts']} grasps each); gating lifts when P(stable) >= {result['threshold']}; "
        f"predictors trained on {result['train']}.",
        "",
        "| policy | grasps | lifts | drops | drops / 100 lifts | grasps / successful lift | scenes unsolved |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, r in result["policies"].items():
        lines.append(
            f"| {name} | {r['attempts']} | {r['lifts']} | {r['drops']} | {r['drops_per_100_lifts']:.1f} "
            f"| {r['attempts_per_success']:.2f} | {r['unsolved']} |"
        )
    return "\n".join(lines) + "\n"


def run(args) -> int:
    result = operate(args)
    print(_table(result), end="")
    print(f"wrote {args.out / 'closed_loop.json'}, {args.out / 'closed_loop.md'}, {args.out / 'tradeoff.png'}")
    return 0
