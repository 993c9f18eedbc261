"""Claim: turning a 10,000-episode dataset into a per-episode final-frame feature matrix with
graspbench runs at least half as fast as reading the same parquet columns with pyarrow alone.

The dataset is written by lerobot (125 synthetic episodes through GraspDatasetWriter, then 80
copies merged with lerobot's ``aggregate_datasets``) and cached in ``benchmarks/.cache``. Both sides
start cold in the same process state (fresh reader, OS page cache warm for both), alternate, and
are repeated; the medians are compared.

    python benchmarks/load_speed.py [--repeats 7]

Last line: ``ratio=<graspbench rate / pyarrow rate> ...``.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import time
import warnings
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

import graspbench
from graspbench.data import schema
from graspbench.data.synthetic import write_synthetic_dataset

CACHE = Path(__file__).parent / ".cache"
BASE_EPISODES, COPIES = 125, 80


def build_dataset() -> Path:
    root = CACHE / f"load_speed-{BASE_EPISODES * COPIES}"
    if (root / ".complete").exists():
        return root
    from lerobot.datasets.aggregate import aggregate_datasets

    shutil.rmtree(root, ignore_errors=True)
    base = CACHE / "load_speed-base"
    shutil.rmtree(base, ignore_errors=True)
    CACHE.mkdir(parents=True, exist_ok=True)
    print(f"building the benchmark dataset once: {BASE_EPISODES} episodes x {COPIES} copies (a few minutes)")
    write_synthetic_dataset(base, n_episodes=BASE_EPISODES, seed=1, frames=(5, 15), progress=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        aggregate_datasets(
            repo_ids=[f"local/load_speed_{i}" for i in range(COPIES)],
            aggr_repo_id="local/load_speed",
            roots=[base] * COPIES,
            aggr_root=root,
        )
    shutil.rmtree(base)
    (root / ".complete").touch()
    return root


def feature_columns(hand) -> list[str]:
    return [schema.tactile_key(p) for p in hand.pad_names] + [schema.STATE]


def with_pyarrow(root: Path, columns: list[str]) -> int:
    """Reading the columns the feature matrix needs, and nothing else."""
    files = sorted((root / "data").glob("chunk-*/file-*.parquet"))
    rows = 0
    for path in files:
        rows += pq.read_table(path, columns=columns + ["episode_index"]).num_rows
    return rows


def with_graspbench(root: Path) -> np.ndarray:
    """The per-episode final-frame matrix: every pad's pressures and the joint angles."""
    ds = graspbench.load(root)
    frames = ds.final_frames(feature_columns(ds.hand))
    return np.concatenate([a.reshape(len(ds), -1) for a in frames.values()], axis=1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()

    root = build_dataset()
    ds = graspbench.load(root)
    n_episodes, n_frames = len(ds), int(ds.lengths.sum())
    columns = feature_columns(ds.hand)
    X = with_graspbench(root)
    assert X.shape == (n_episodes, sum(p.size for p in ds.hand.pads) + ds.hand.n_joints)
    with_pyarrow(root, columns)  # warm the page cache for both sides

    t_gb, t_pa = [], []
    for _ in range(args.repeats):
        start = time.perf_counter()
        with_pyarrow(root, columns)
        t_pa.append(time.perf_counter() - start)
        start = time.perf_counter()
        with_graspbench(root)
        t_gb.append(time.perf_counter() - start)
    gb, pa_ = statistics.median(t_gb), statistics.median(t_pa)
    print(f"dataset: {n_episodes} episodes, {n_frames} frames, feature matrix {X.shape}")
    print(f"pyarrow read of {len(columns) + 1} columns: median {pa_ * 1000:.1f} ms over {args.repeats} runs")
    print(f"graspbench load -> final-frame matrix:  median {gb * 1000:.1f} ms over {args.repeats} runs")
    print(
        f"ratio={pa_ / gb:.3f} graspbench_ms={gb * 1000:.1f} pyarrow_ms={pa_ * 1000:.1f} "
        f"episodes={n_episodes} frames={n_frames} repeats={args.repeats}"
    )


if __name__ == "__main__":
    main()
