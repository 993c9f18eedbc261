"""The contacts a recording felt, stored next to its LeRobot data so other sensors can be rendered.

A simulated recording keeps, per frame, what its pads touched before the sensor model turned it
into pressure (:class:`PadContacts`: each pad's normal force, the
pad-to-object gap under every texel of a touched pad, the contact points, and the state of the
noise generator before the frame's noise draw). They live in a side folder of the dataset,

    <root>/contacts/sensor.json              the tactile model the recording was rendered with
    <root>/contacts/episode_000000.npz       one file per episode, frames in order

outside LeRobot's ``data/`` (LeRobot's features cannot hold ragged per-frame contact lists) and
outside the dataset's fingerprint (they are a by-product of the same recording). Real rigs have
no such folder; the sensor-shift track (:mod:`graspbench.sensing.rerender`) needs it.

Examples
--------
>>> import numpy as np
>>> felt = [PadContacts(np.array([0.0, 1.5]), {1: np.array([np.nan, 1e-4])}, [[], [(0.0, 0.0, 1.5)]])]
>>> back = decode(encode(felt), pad_sizes=[2, 2])
>>> back[0].gaps[1].tolist(), back[0].points[1]
([nan, 0.0001], [(0.0, 0.0, 1.5)])
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspbench.errors import DatasetError


@dataclass
class PadContacts:
    """What the pads of a hand felt in one frame, before any sensor turned it into pressure.

    ``forces[k]`` is pad k's total normal force (N); ``gaps[k]`` its pad-to-object gap per texel
    (m, row-major, NaN where the ray hit nothing) for every touched pad; ``points[k]`` its contact
    points as ``(x_m, y_m, force_n)`` in the pad plane; ``noise_state`` the state of the noise
    generator before this frame's draw (None: no noise was drawn).
    """

    forces: np.ndarray
    gaps: dict[int, np.ndarray]
    points: list[list[tuple[float, float, float]]]
    noise_state: dict | None = None


CONTACTS_DIR = "contacts"
_MASK64 = (1 << 64) - 1


def _split128(v: int) -> tuple[int, int]:
    return v >> 64, v & _MASK64


def encode(felt: list[PadContacts]) -> dict[str, np.ndarray]:
    """One episode's frames as flat arrays (what :func:`write_episode` stores)."""
    n_pads = len(felt[0].forces) if felt else 0
    gap_frame, gap_pad, gap_texel, gap_m = [], [], [], []
    point_frame, point_pad, point = [], [], []
    noise = np.zeros((len(felt), 6), np.uint64)
    drawn = np.zeros(len(felt), bool)
    for t, frame in enumerate(felt):
        for k, gaps in frame.gaps.items():  # only the rays that hit: most texels of a touched pad see nothing
            hit = np.flatnonzero(np.isfinite(gaps))
            gap_frame.append(np.full(len(hit), t, np.int32))
            gap_pad.append(np.full(len(hit), k, np.int8))
            gap_texel.append(hit)
            gap_m.append(gaps[hit])
        for k, pts in enumerate(frame.points):
            for x, y, f in pts:
                point_frame.append(t), point_pad.append(k), point.append((x, y, f))
        if frame.noise_state is not None:
            state = frame.noise_state
            if state["bit_generator"] != "PCG64":
                raise ValueError(f"noise generator {state['bit_generator']}: only PCG64 states are stored")
            noise[t] = (
                *_split128(state["state"]["state"]),
                *_split128(state["state"]["inc"]),
                state["has_uint32"],
                state["uinteger"],
            )
            drawn[t] = True
    cat = lambda parts, dtype: np.concatenate(parts).astype(dtype) if parts else np.zeros(0, dtype)  # noqa: E731
    return {
        "forces": np.array([f.forces for f in felt], np.float64).reshape(len(felt), n_pads),
        "gap_frame": cat(gap_frame, np.int32),
        "gap_pad": cat(gap_pad, np.int8),
        "gap_texel": cat(gap_texel, np.int16),
        "gap_m": cat(gap_m, np.float64),
        "point_frame": np.asarray(point_frame, np.int32),
        "point_pad": np.asarray(point_pad, np.int8),
        "point": np.asarray(point, np.float64).reshape(-1, 3),
        "noise": noise,
        "noise_drawn": drawn,
    }


def decode(arrays, *, pad_sizes) -> list[PadContacts]:
    """The frames :func:`encode` flattened, exactly (float64 gaps and forces, the full generator state).

    ``pad_sizes`` are the recorded pads' texel counts, in the hand description's order.
    """
    forces = np.asarray(arrays["forces"])
    n_pads = len(pad_sizes)
    gap_frame, gap_pad, gap_texel, gap_m = arrays["gap_frame"], arrays["gap_pad"], arrays["gap_texel"], arrays["gap_m"]
    gap_bounds = np.searchsorted(gap_frame, np.arange(len(forces) + 1))
    point_frame, point_pad, point = arrays["point_frame"], arrays["point_pad"], arrays["point"]
    noise, drawn = arrays["noise"], arrays["noise_drawn"]
    out = []
    for t in range(len(forces)):
        a, b = gap_bounds[t], gap_bounds[t + 1]
        gaps = {}
        for k in np.flatnonzero(forces[t] > 0):  # a touched pad, even where none of its rays hit
            gaps[int(k)] = np.full(pad_sizes[k], np.nan)
        for k, texel, gap in zip(gap_pad[a:b], gap_texel[a:b], gap_m[a:b]):
            gaps[int(k)][texel] = gap
        points: list[list[tuple[float, float, float]]] = [[] for _ in range(n_pads)]
        for i in np.flatnonzero(point_frame == t):
            points[int(point_pad[i])].append(tuple(float(v) for v in point[i]))
        state = None
        if drawn[t]:
            s_hi, s_lo, i_hi, i_lo, has, value = (int(v) for v in noise[t])
            state = {
                "bit_generator": "PCG64",
                "state": {"state": (s_hi << 64) | s_lo, "inc": (i_hi << 64) | i_lo},
                "has_uint32": has,
                "uinteger": value,
            }
        out.append(PadContacts(forces[t].copy(), gaps, points, state))
    return out


def episode_path(root: str | Path, episode_index: int) -> Path:
    return Path(root) / CONTACTS_DIR / f"episode_{int(episode_index):06d}.npz"


def write_sensor(root: str | Path, params: dict) -> Path:
    """Record the parameters of the tactile model that rendered the stored frames (:func:`recorded_sensor`)."""
    path = Path(root) / CONTACTS_DIR / "sensor.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"format": 1, "tactile_model": dict(params)}, indent=2) + "\n")
    return path


def write_episode(root: str | Path, episode_index: int, arrays: dict[str, np.ndarray]) -> Path:
    """Store one episode's contacts (to a temporary name, then renamed: a kill leaves all or none)."""
    path = episode_path(root, episode_index)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as fh:
        np.savez(fh, **arrays)
    os.replace(tmp, path)
    return path


def has_contacts(root: str | Path) -> bool:
    return (Path(root) / CONTACTS_DIR / "sensor.json").is_file()


def recorded_sensor(root: str | Path) -> dict:
    """The parameters of the tactile model a recording was rendered with (what :func:`write_sensor` stored)."""
    path = Path(root) / CONTACTS_DIR / "sensor.json"
    if not path.is_file():
        raise DatasetError(
            f"{path}: missing; this dataset kept no contacts (only the PyBullet rig records them), "
            "so its tactile frames cannot be rendered through another sensor"
        )
    try:
        params = json.loads(path.read_text())["tactile_model"]
    except (ValueError, KeyError, TypeError) as exc:
        raise DatasetError(f"{path}: unreadable sensor description ({exc})") from None
    if not isinstance(params, dict):
        raise DatasetError(f"{path}: unreadable sensor description (tactile_model is not a table)")
    return params


def read_episode(root: str | Path, episode_index: int, *, pad_sizes, n_frames: int) -> list[PadContacts]:
    """One episode's contacts, checked to have one entry per stored frame."""
    path = episode_path(root, episode_index)
    try:
        with np.load(path) as z:
            felt = decode({k: z[k] for k in z.files}, pad_sizes=pad_sizes)
    except FileNotFoundError:
        raise DatasetError(f"{path}: missing; episode {episode_index} has no stored contacts") from None
    except (OSError, ValueError, KeyError) as exc:
        raise DatasetError(f"{path}: unreadable contacts of episode {episode_index} ({exc})") from None
    if len(felt) != n_frames:
        raise DatasetError(
            f"{path}: {len(felt)} frames of contacts for the {n_frames} frames of episode {episode_index}"
        )
    return felt
