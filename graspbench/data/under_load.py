"""Touch under load and each trial's drawn physics, kept next to a v4 recording's LeRobot data.

The thesis' predictors see the frames before the lift; the v4 rig also senses while the released
object hangs in the hand and through the first 1.5 cm of the lift (``TrialSettings.under_load``),
where the load that decides the lift acts on the pads. Those frames are kept apart from the
LeRobot frames, whose last frame stays the static pre-lift frame every task reads:

    <root>/under_load/frames.parquet    episode_index, phase ("hang" or "lift"), observation.state,
                                        observation.tactile.<pad> (flat, kPa), one row per frame
    <root>/outcomes/physics.parquet     episode_index and the trial's draw of recorders/pybullet_rig/
                                        variation.py (grip, friction, mass, com_drop, offset_m, ...)

Both are outside ``data/`` and the fingerprint, like ``contacts/``: by-products of the same
recording. ``physics`` is what the robot does not know (only the grip set point is commanded, and
that is in the episode as ``episode.grip_torque``): like every outcome it is never given to a
predictor; it says what a score could have drawn on.

Examples
--------
>>> import tempfile, numpy as np
>>> root = tempfile.mkdtemp()
>>> frames = [{"phase": "hang", "state": np.zeros(7), "tactile": {"p": np.ones((2, 3))}}]
>>> write(root, {4: frames}, {4: {"grip": 0.5, "offset_m": (0.01, 0.0)}})
>>> read(root)[["episode_index", "phase"]].values.tolist(), float(read_physics(root).loc[4, "grip"])
([[4, 'hang']], 0.5)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from graspbench.data import schema
from graspbench.errors import DatasetError

FRAMES = Path("under_load") / "frames.parquet"
PHYSICS = Path("outcomes") / "physics.parquet"
PHASES = ("hang", "lift")


def write(root: str | Path, frames: dict[int, list[dict]], physics: dict[int, dict] | None = None) -> None:
    """Write the under-load frames (episode index -> frames, each with ``phase``, ``state``,
    ``tactile``) and the trials' physics (episode index -> draw)."""
    root = Path(root)
    rows = []
    for episode, episode_frames in sorted(frames.items()):
        for f in episode_frames:
            row = {"episode_index": int(episode), "phase": f["phase"], schema.STATE: np.asarray(f["state"], np.float32)}
            for pad, image in f["tactile"].items():
                row[schema.tactile_key(pad)] = np.asarray(image, np.float32).reshape(-1)
            rows.append(row)
    if rows:
        (root / FRAMES).parent.mkdir(exist_ok=True)
        pd.DataFrame(rows).to_parquet(root / FRAMES, index=False)
    if physics:
        (root / PHYSICS).parent.mkdir(exist_ok=True)
        table = pd.DataFrame([{"episode_index": int(e), **d} for e, d in sorted(physics.items())])
        table.to_parquet(root / PHYSICS, index=False)


def _read(path: Path, what: str) -> pd.DataFrame | None:
    if not path.exists():
        return None
    try:
        return pd.read_parquet(path)
    except Exception as exc:  # a truncated or foreign file: say which
        raise DatasetError(f"{path}: unreadable {what} ({exc})") from None


def read(root: str | Path) -> pd.DataFrame:
    """The under-load frames, one row per frame in recording order; empty for a recording without them."""
    table = _read(Path(root) / FRAMES, "under-load frames")
    return pd.DataFrame(columns=["episode_index", "phase"]) if table is None else table


def read_physics(root: str | Path) -> pd.DataFrame:
    """Each trial's drawn physics by episode index; empty for a recording without variation."""
    table = _read(Path(root) / PHYSICS, "trial physics")
    return pd.DataFrame().rename_axis("episode_index") if table is None else table.set_index("episode_index")


def last_frames(root: str | Path, hand, phase: str) -> dict[int, dict]:
    """Per episode, its last under-load frame of ``phase``: ``{"state": (n,), "tactile": {pad: (rows, cols)}}``."""
    if phase not in PHASES:
        raise ValueError(f"phase {phase!r}: expected one of {', '.join(PHASES)}")
    table = read(root)
    table = table[table["phase"] == phase]
    out = {}
    for episode, rows in table.groupby("episode_index", sort=True):
        row = rows.iloc[-1]
        out[int(episode)] = {
            "state": np.asarray(row[schema.STATE], np.float32),
            "tactile": {
                p.name: np.asarray(row[schema.tactile_key(p.name)], np.float32).reshape(p.shape) for p in hand.pads
            },
        }
    return out
