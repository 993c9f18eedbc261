"""Pictures of a dataset a person looks at before using it (``graspbench show``).

- :func:`episode_figure`: one episode's six tactile images at evenly spaced moments from first
  contact to the frame before the lift (thesis figure 3.3), its joint angles over time, and the
  wrist and object positions over time.
- :func:`summary_figure`: where the hand was relative to the object at the end of the grasp, as
  heat maps over azimuth and elevation in the object's frame, for stable and for unstable grasps
  apart (in the spirit of thesis figure 4.7), with the counts in the titles.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspbench.data import schema
from graspbench.errors import DatasetError
from graspbench.utils.plotting import pyplot


def _figure(*size):
    plt = pyplot()
    return plt, plt.figure(figsize=size, layout="constrained")


def _position(ds, episode_index: int) -> int:
    hits = np.flatnonzero(ds.episode_index == episode_index)
    if not len(hits):
        raise DatasetError(
            f"{ds.root}: no episode {episode_index} (episodes {ds.episode_index.min()}-{ds.episode_index.max()})"
        )
    return int(hits[0])


def episode_figure(ds, episode_index: int, out: str | Path, snapshots: int = 6) -> Path:
    """Write the picture of one episode to ``out`` (PNG or SVG by suffix)."""
    one = ds[_position(ds, episode_index)]
    meta = one.episodes.iloc[0]
    pads = ds.hand.pads
    frames = {p.name: one.sequence(schema.tactile_key(p.name)).split()[0] for p in pads}
    n = len(next(iter(frames.values())))
    moments = np.unique(np.linspace(0, n - 1, min(snapshots, n)).round().astype(int))
    vmax = max(float(max(f.max() for f in frames.values())), 1e-6)
    plt, fig = _figure(1.2 * len(moments) + 4, 1.3 * len(pads) + 3.5)
    grid = fig.add_gridspec(len(pads) + 2, len(moments), height_ratios=[1] * len(pads) + [1.6, 1.6])
    image = None
    for r, pad in enumerate(pads):
        for c, t in enumerate(moments):
            ax = fig.add_subplot(grid[r, c])
            image = ax.imshow(frames[pad.name][t].reshape(pad.rows, pad.cols), vmin=0, vmax=vmax, cmap="inferno")
            ax.set_xticks([]), ax.set_yticks([])
            if c == 0:
                ax.set_ylabel(pad.name, fontsize=7)
            if r == 0:
                ax.set_title(f"t = {t / ds.fps:.2f} s", fontsize=8)
    fig.colorbar(image, ax=fig.axes, shrink=0.6, label="pressure (kPa)")
    time = np.arange(n) / ds.fps
    joints = fig.add_subplot(grid[len(pads), :])
    for name, series in zip(ds.hand.joint_names, one.sequence(schema.STATE).split()[0].T):
        joints.plot(time, series, label=name)
    joints.set_ylabel("joint angle (rad)"), joints.legend(fontsize=6, ncol=4)
    poses = fig.add_subplot(grid[len(pads) + 1, :], sharex=joints)
    for key, style in ((schema.WRIST_POSE, "-"), (schema.OBJECT_POSE, "--")):
        xyz = one.sequence(key).split()[0][:, :3]
        for axis, series in zip("xyz", xyz.T):
            poses.plot(time, series, style, label=f"{key.split('.')[-1]} {axis}")
    poses.set_xlabel("time (s)"), poses.set_ylabel("position (m)"), poses.legend(fontsize=6, ncol=6)
    fig.suptitle(
        f"episode {episode_index}: {meta['object_id']}, {meta['strategy']} grasp, {meta['label']} "
        f"(stage {meta['stage']})"
    )
    return _save(plt, fig, out)


def relative_directions(ds) -> tuple[np.ndarray, np.ndarray]:
    """Azimuth and elevation (degrees) of the wrist seen from the object, in the object's frame."""
    from scipy.spatial.transform import Rotation

    frames = ds.final_frames([schema.WRIST_POSE, schema.OBJECT_POSE])
    wrist, obj = frames[schema.WRIST_POSE], frames[schema.OBJECT_POSE]
    rel = Rotation.from_quat(obj[:, 3:]).inv().apply(wrist[:, :3] - obj[:, :3])
    rel /= np.linalg.norm(rel, axis=1, keepdims=True) + 1e-12
    return np.degrees(np.arctan2(rel[:, 1], rel[:, 0])), np.degrees(np.arcsin(np.clip(rel[:, 2], -1, 1)))


def summary_figure(ds, out: str | Path) -> Path:
    """Write the stable/unstable heat maps of hand directions relative to the object to ``out``."""
    azimuth, elevation = relative_directions(ds)
    labels = ds.labels
    plt, fig = _figure(11, 4)
    bins = [np.linspace(-180, 180, 25), np.linspace(-90, 90, 13)]
    counts = [np.histogram2d(azimuth[labels == k], elevation[labels == k], bins=bins)[0] for k in (1, 0)]
    vmax = max(c.max() for c in counts) or 1
    for i, (k, name) in enumerate(((1, "stable"), (0, "unstable"))):
        ax = fig.add_subplot(1, 2, i + 1)
        mesh = ax.pcolormesh(bins[0], bins[1], counts[i].T, vmin=0, vmax=vmax, cmap="viridis")
        ax.set_title(f"{name} grasps (n = {int((labels == k).sum())})")
        ax.set_xlabel("azimuth of the hand, object frame (deg)"), ax.set_ylabel("elevation (deg)")
    fig.colorbar(mesh, ax=fig.axes, label="grasps")
    fig.suptitle(f"{ds.root.name}: where the hand was relative to the object at the end of the grasp")
    return _save(plt, fig, out)


def _save(plt, fig, out) -> Path:
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
