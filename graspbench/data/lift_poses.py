"""The tracked poses before and after the lift (thesis 4.3.1), kept next to a recording's LeRobot data.

Chapter 4 labels a grasp by comparing the tracked object pose before the lift with the one after
it; the frames hold the first (every frame's ``observation.object_pose``), this side table the
pair, as the tracker saw them (with the recording's tracker noise), "after" being the end of the
lift motion wherever the object is then (in the hand, or fallen):

    <root>/outcomes/lift_poses.parquet   episode_index, object_before, object_after,
                                          wrist_before, wrist_after (x, y, z, qx, qy, qz, qw)

It is outside ``data/`` and the fingerprint, like ``contacts/``: a by-product of the same recording.

Examples
--------
>>> import tempfile, numpy as np
>>> root = tempfile.mkdtemp()
>>> pose = np.array([0, 0, 0, 0, 0, 0, 1.0])
>>> write(root, {3: {"object_before": pose, "object_after": pose, "wrist_before": pose, "wrist_after": pose}})
>>> read(root).index.tolist()
[3]
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from graspbench.errors import DatasetError

FILE = Path("outcomes") / "lift_poses.parquet"
COLUMNS = ("object_before", "object_after", "wrist_before", "wrist_after")


def write(root: str | Path, poses: dict[int, dict[str, np.ndarray]]) -> None:
    """Write the lift poses of the episodes in ``poses`` (episode index -> the four poses)."""
    rows = [
        {"episode_index": int(e), **{k: np.asarray(p[k], np.float32).tolist() for k in COLUMNS}}
        for e, p in sorted(poses.items())
    ]
    path = Path(root) / FILE
    path.parent.mkdir(exist_ok=True)
    pd.DataFrame(rows, columns=["episode_index", *COLUMNS]).to_parquet(path, index=False)


def read(root: str | Path) -> pd.DataFrame:
    """The lift poses by episode index; an empty table for a dataset recorded without them."""
    path = Path(root) / FILE
    if not path.exists():
        return pd.DataFrame(columns=list(COLUMNS)).rename_axis("episode_index")
    try:
        return pd.read_parquet(path).set_index("episode_index")
    except Exception as exc:  # a truncated or foreign file: say which
        raise DatasetError(f"{path}: unreadable lift poses ({exc})") from None
