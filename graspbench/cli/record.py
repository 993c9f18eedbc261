"""``graspbench record --rig NAME ...``: record grasp trials into a dataset."""

from __future__ import annotations

from pathlib import Path

NAME = "record"
HELP = "record grasp trials with a rig (e.g. --rig pybullet --recipe sim-hierarchy) into a dataset"


def _csv(kind):
    return lambda text: tuple(kind(v) for v in text.split(",") if v)


def add_arguments(parser) -> None:
    parser.add_argument("--rig", required=True, help="registered rig, e.g. pybullet")
    parser.add_argument("--out", type=Path, help="dataset folder to create")
    parser.add_argument("--recipe", help="shipped recipe by name (newest version) or id (sim-hierarchy-v1), or a recipe .toml file; default sim-hierarchy-v1")
    parser.add_argument("--episodes", type=int, help="episodes to keep (default: the recipe's)")
    parser.add_argument("--thesis-size", action="store_true", help="record the recipe at the size the thesis used")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--objects", type=_csv(str), default=(), help="comma-separated objects (overrides the recipe)")
    parser.add_argument("--scales", type=_csv(float), default=(), help="comma-separated scales")
    parser.add_argument("--strategies", type=_csv(str), default=(), help="comma-separated strategies")
    bal = parser.add_mutually_exclusive_group()
    bal.add_argument("--balanced", dest="balanced", action="store_true", default=None,
                     help="keep equal numbers of stable and unstable episodes")
    bal.add_argument("--unbalanced", dest="balanced", action="store_false", help="keep trials as they come")
    parser.add_argument("--workers", type=int, default=1, help="parallel worker processes on this machine")
    parser.add_argument("--scheduler", help="Dask scheduler address (tcp://HOST:PORT) to run trials on a cluster")
    parser.add_argument("--resume", action="store_true", help="continue an interrupted recording into --out")
    parser.add_argument("--gui", action="store_true", help="show the simulation window (one worker)")
    parser.add_argument("--no-progress", dest="progress", action="store_false")
    parser.add_argument("--address", help="--rig net: HOST:PORT of the bridge in front of the hardware")
    parser.add_argument("--teleop", help="--rig net: who drives the trials (keyboard: this terminal's keys)")
    parser.add_argument("--token-file", help="--rig net: file with the bridge's token (else $GRASPBENCH_BRIDGE_TOKEN)")
    parser.add_argument("--fidelity", type=int, default=0, metavar="N",
                        help="print the rig's fidelity report on N trials of the recipe instead of recording")


def run(args) -> int:
    from graspbench.recording import RecordRequest, resolve_rig

    from graspbench.errors import GraspbenchError

    if args.out is None and not args.fidelity:
        raise GraspbenchError("--out is required (unless --fidelity N only reports)")
    record = resolve_rig(args.rig)
    request = RecordRequest(
        out=args.out, recipe=args.recipe, episodes=args.episodes, thesis_size=args.thesis_size, seed=args.seed, objects=args.objects,
        scales=args.scales, strategies=args.strategies, balanced=args.balanced, workers=args.workers,
        scheduler=args.scheduler, resume=args.resume, gui=args.gui, progress=args.progress, fidelity=args.fidelity,
        address=args.address, teleop=args.teleop, token_file=args.token_file,
    )
    out = record(request)
    if out is not None:
        print(f"recorded {out}")
    return 0
