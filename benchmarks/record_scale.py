"""Recording at scale, measured: a balanced sim-hierarchy-v3 recording on two local workers (wall
time, peak memory, size on disk, the batched write's share), the same trials on a Dask cluster on
loopback with one and with two workers, and from those the projected wall time of the thesis size
(``thesis_episodes`` of the recipe) on two local workers and on a 64-worker cluster.

    python benchmarks/record_scale.py [--episodes 312] [--dask-episodes 78]

The projection assumes what the measured runs show: the time per kept episode stays flat with the
recording's size (each object x scale x strategy cell keeps its own first stable and unstable
trials, so a larger recording runs more of the same trials), and a cluster scales with the measured
two-versus-one efficiency applied per doubling. Last line: ``key=value`` pairs.
"""

from __future__ import annotations

import argparse
import math
import resource
import shutil
import tempfile
import time
from pathlib import Path

from graspbench.rigs import record
from recorders.pybullet_rig.recipes import get_recipe

RECIPE = "sim-hierarchy-v3"


def _size(root: Path) -> int:
    return sum(p.stat().st_size for p in root.rglob("*") if p.is_file())


def _record(out: Path, episodes: int, **kw) -> float:
    start = time.perf_counter()
    record("pybullet", out, episodes=episodes, seed=0, progress=False, recipe=RECIPE, **kw)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=312, help="the local run (a multiple of 78: 39 cells x 2)")
    parser.add_argument("--dask-episodes", type=int, default=78, help="each Dask run")
    args = parser.parse_args()
    from distributed import LocalCluster

    thesis = get_recipe(RECIPE).thesis_episodes
    work = Path(tempfile.mkdtemp(prefix="graspbench-record-scale-"))
    try:
        t_local = _record(work / "local", args.episodes, workers=2)
        size = _size(work / "local")
        peak_mb = (
            max(
                resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
                resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss,
            )
            / 1024
        )
        t_dask = {}
        for n in (1, 2):
            with LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
            ) as cluster:
                t_dask[n] = _record(work / f"dask{n}", args.dask_episodes, scheduler=cluster.scheduler_address)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    per_episode = t_local / args.episodes
    efficiency = t_dask[1] / (2 * t_dask[2])  # of a doubling: 1.0 would halve the time
    doublings = math.log2(64)
    t_64 = t_dask[1] / args.dask_episodes * thesis / (64 * efficiency**doublings)
    print(f"{RECIPE}, seed 0, balanced per object x scale x strategy")
    print(f"two local workers, {args.episodes} episodes: {t_local:.0f} s ({per_episode:.2f} s per kept episode)")
    print(
        f"  peak memory of one process {peak_mb:.0f} MB, {size / 1e6:.1f} MB on disk "
        f"({size / args.episodes / 1e3:.0f} kB/episode)"
    )
    print(f"Dask on loopback, {args.dask_episodes} episodes: 1 worker {t_dask[1]:.0f} s, 2 workers {t_dask[2]:.0f} s")
    print(f"  two-versus-one efficiency {efficiency:.2f}")
    print(
        f"thesis size ({thesis} episodes): two local workers {per_episode * thesis / 3600:.1f} h, "
        f"{size / args.episodes * thesis / 1e9:.1f} GB; 64 Dask workers {t_64 / 3600:.2f} h "
        f"(efficiency {efficiency:.2f} per doubling)"
    )
    print(
        f"local_s={t_local:.1f} episodes={args.episodes} s_per_episode={per_episode:.3f} peak_mb={peak_mb:.0f} "
        f"disk_mb={size / 1e6:.1f} dask1_s={t_dask[1]:.1f} dask2_s={t_dask[2]:.1f} dask_efficiency={efficiency:.3f} "
        f"thesis_local_h={per_episode * thesis / 3600:.2f} thesis_64_workers_h={t_64 / 3600:.3f}"
    )


if __name__ == "__main__":
    main()
