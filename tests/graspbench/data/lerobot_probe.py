"""What one environment reads of a graspbench dataset, as JSON, for the cross-version test.

Run by ``test_cross_version.py`` with the *other* environment's interpreter (``./dev test`` names it
in ``GRASPBENCH_PEER_PYTHON``)::

    python lerobot_probe.py write ROOT      # a synthetic dataset written by this environment's lerobot
    python lerobot_probe.py read ROOT OUT   # what graspbench and lerobot read of ROOT, to OUT (JSON)

``read`` also runs lerobot's own ``delete_episodes`` on ROOT (into a scratch folder) and reads the result.
"""

from __future__ import annotations

import hashlib
import json
import sys
import tempfile
import warnings
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

import graspbench
from graspbench.data.lerobot_api import dataset_class, dataset_tools
from graspbench.data.synthetic import write_synthetic_dataset

N_EPISODES, SEED = 12, 3


def _plain(value):
    """JSON-able and exact: floats keep their repr, arrays become nested lists."""
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        return value.item()
    return value


def _digest(array: np.ndarray) -> str:
    array = np.ascontiguousarray(array)
    return f"{array.dtype}{array.shape}:" + hashlib.sha256(array.tobytes()).hexdigest()[:24]


def graspbench_view(root: Path) -> dict:
    """Frame values, per-episode columns, the hand description and the statistics, as graspbench reads them."""
    ds = graspbench.load(root)
    keys = [key for key in ds.info["features"] if key.startswith(("observation.", "action"))]
    episodes = ds.episodes
    episode_stats = pq.read_table(sorted((root / "meta" / "episodes").rglob("*.parquet"))).to_pydict()
    return {
        "hand": ds.hand.to_dict(),
        "lengths": ds.lengths.tolist(),
        "frames": {key: _digest(ds.sequence(key).values) for key in keys},
        "episodes": {column: _plain(episodes[column].to_numpy()) for column in episodes.columns},
        "stats": json.loads((root / "meta" / "stats.json").read_text()),
        "episode_stats": {k: _plain(v) for k, v in episode_stats.items() if k.startswith("stats/")},
        "validate": graspbench.validate(root),
    }


def lerobot_view(root: Path) -> dict:
    """What lerobot's own reader and tools make of the dataset."""
    LeRobotDataset = dataset_class()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lr = LeRobotDataset(f"local/{root.name}", root=root)
        items = {}
        for i in (0, len(lr) // 2, len(lr) - 1):
            item = lr[i]
            items[str(i)] = {k: _digest(v.numpy()) for k, v in sorted(item.items()) if hasattr(v, "numpy")}
        with tempfile.TemporaryDirectory() as scratch:
            out = Path(scratch) / "deleted"
            dataset_tools().delete_episodes(lr, [0, 5], output_dir=out, repo_id="local/deleted")
            after = graspbench.load(out)
            deleted = {"episodes": len(after), "object_id": _plain(after.episodes["object_id"].to_numpy())}
            deleted["validate"] = graspbench.validate(out)
    return {"frames": lr.meta.total_frames, "episodes": lr.meta.total_episodes, "items": items, "deleted": deleted}


def main(argv: list[str]) -> None:
    if argv[0] == "write":
        write_synthetic_dataset(Path(argv[1]), n_episodes=N_EPISODES, seed=SEED)
    elif argv[0] == "read":
        root = Path(argv[1])
        view = {
            "lerobot": version("lerobot"),
            "graspbench": graspbench_view(root),
            "lerobot_reader": lerobot_view(root),
        }
        Path(argv[2]).write_text(json.dumps(view, indent=1, sort_keys=True))
    else:
        raise SystemExit(f"usage: {Path(__file__).name} write ROOT | read ROOT OUT")


if __name__ == "__main__":
    main(sys.argv[1:])
