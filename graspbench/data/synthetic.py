"""Small synthetic grasp datasets for I/O tests, contract checks and benchmarks of the loader.

These are not simulations: pressure blobs ramp up over a few frames and the label follows a hidden
noisy rule on contact strength and finger closure, so a predictor can learn something. Real data
comes from the rigs in ``recorders``. The datasets are still written by lerobot itself, through
:class:`~graspbench.data.writer.GraspDatasetWriter`.

Examples
--------
>>> from graspbench.data.synthetic import write_synthetic_dataset
>>> ds = write_synthetic_dataset("/tmp/gb-synth", n_episodes=8, seed=0)  # doctest: +SKIP
>>> len(ds)  # doctest: +SKIP
8
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspbench.data.dataset import GraspDataset, open_dataset
from graspbench.data.hand import HandDescription, sdh_hand
from graspbench.data.writer import EpisodeMeta, GraspDatasetWriter

OBJECTS = (("box", ("side",)), ("cylinder", ("side", "top")), ("sphere", ("spherical",)))
SCALES = (0.75, 1.0, 1.25)


def _blob(rng: np.random.Generator, rows: int, cols: int, strength: float) -> np.ndarray:
    """Pressure image of one contact: an isotropic bump as in eq. 3.10, clipped at zero."""
    cy, cx = rng.uniform(0, rows - 1), rng.uniform(0, cols - 1)
    y, x = np.mgrid[0:rows, 0:cols]
    alpha, beta = 1.0, 0.1
    image = strength * np.maximum(alpha / (1 + ((x - cx) ** 2 + (y - cy) ** 2) / 2.0) - beta, 0.0)
    return image.astype(np.float32)


def synthetic_episodes(
    n_episodes: int, seed: int = 0, hand: HandDescription | None = None, *, frames: tuple[int, int] = (3, 8)
):
    """Yield ``(frames, meta)`` pairs; ``frames`` is a list of keyword dicts for ``add_frame``."""
    hand = hand or sdh_hand()
    rng = np.random.default_rng(seed)
    for i in range(n_episodes):
        object_class, strategies = OBJECTS[i % len(OBJECTS)]
        strategy = strategies[rng.integers(len(strategies))]
        scale = SCALES[rng.integers(len(SCALES))]
        closure = rng.uniform(0.2, 1.2, size=6)
        preshape_angle = {"side": 0.0, "top": np.pi / 3, "spherical": np.pi / 3}[strategy]
        contact = rng.uniform(0, 1, size=len(hand.pads)) < 0.7
        strength = rng.uniform(5, 120, size=len(hand.pads)) * contact
        # Hidden rule: enough contact on several pads, and not too closed (closed = slipped off).
        score = strength.sum() / 300 + contact.sum() / 6 - 0.8 * closure.mean() + rng.normal(0, 0.25)
        label = "stable" if score > 0.9 else "unstable"
        n_frames = int(rng.integers(frames[0], frames[1] + 1))
        final_images = {p.name: _blob(rng, p.rows, p.cols, s) for p, s in zip(hand.pads, strength)}
        joints_final = np.concatenate([closure, [preshape_angle]])
        out = []
        for t in range(n_frames):
            ramp = (t + 1) / n_frames
            joints = joints_final * np.concatenate([np.full(6, ramp), [1.0]])
            out.append(
                {
                    "tactile": {k: v * ramp for k, v in final_images.items()},
                    "state": joints,
                    "wrist_pose": [0.0, 0.0, 0.2 - 0.05 * ramp, 0.0, 0.0, 0.0, 1.0],
                    "object_pose": [0.0, 0.0, 0.05 * scale, 0.0, 0.0, 0.0, 1.0],
                    "action": joints_final,
                }
            )
        approach = rng.normal(size=3)
        meta = EpisodeMeta(
            object_id=f"{object_class}@{scale:.2f}",
            object_class=object_class,
            object_scale=scale,
            strategy=strategy,
            level=1 if strategy == "spherical" else 3,
            preshape=np.concatenate([np.zeros(6), [preshape_angle]]),
            approach=approach / np.linalg.norm(approach),
            rig="synthetic",
            seed=seed * 1_000_003 + i,
            label=label,
            stage="pushed" if label == "stable" else "lifted",
            drift_m=float(rng.uniform(0, 0.005) if label == "stable" else rng.uniform(0.02, 0.1)),
            rotation_rad=float(rng.uniform(0, 0.05) if label == "stable" else rng.uniform(0.2, 1.5)),
        )
        yield out, meta


def write_synthetic_dataset(
    root: str | Path, n_episodes: int = 24, seed: int = 0, *, frames: tuple[int, int] = (3, 8), progress: bool = False
) -> GraspDataset:
    """Write ``n_episodes`` synthetic episodes at ``root`` with lerobot and open the result (through
    the writer's batched block: the files per-episode saving writes, a few times faster)."""
    hand = sdh_hand()
    episodes = synthetic_episodes(n_episodes, seed, hand, frames=frames)
    if progress:
        from graspbench.utils.progress import progress_bar

        episodes = progress_bar(episodes, total=n_episodes, desc="writing episodes", unit="ep")
    recorded = {"rig": "synthetic (graspbench.data.synthetic, no physics)", "seed": seed, "episodes": n_episodes}
    with GraspDatasetWriter.create(root, hand, repo_id=f"local/{Path(root).name}", recorded=recorded) as writer:
        with writer.batched():  # nobody reads the dataset before it is finalised
            for frames_, meta in episodes:
                for frame in frames_:
                    writer.add_frame(**frame)
                writer.save_episode(meta)
    return open_dataset(root)
