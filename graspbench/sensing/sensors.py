"""Tactile sensor presets, and rendering a recording's stored contacts through any of them.

A :class:`SensorPreset` is a tactile model (:class:`~graspbench.sensing.tactile_model.TactileModel`:
response alpha/beta of eq. 3.10, skin, gain, non-linearity, noise, saturation, bit depth, dead
texels) plus the pad geometry: the texel pitch (the array keeps the recorded pad's physical size,
so a finer pitch has more texels) and a mounting error (the pad shifted and turned on its link).

:func:`render_episode` turns one episode's :class:`~graspbench.data.contacts.PadContacts` into
pressure images. With the recording's own model and geometry it runs exactly the rig's arithmetic
and reproduces the stored frames bit for bit (same indentation, same noise: the generator is
restored to its recorded state before each frame's draw). With another geometry, each pad's
indentation field, sampled by the recording's rays at its texel centres, is resampled bilinearly
at the new texel centres (held at the edge value out to the recorded pad's edge), and the pad's
force is shared over the resampled field, so the force
a pad reports does not depend on its pitch.

Examples
--------
>>> from graspbench.data.hand import sdh_hand
>>> sorted(PRESETS)[:3]
['coarse', 'dead', 'fine']
>>> [p.shape for p in preset_pads(PRESETS["fine"], sdh_hand().pads)][:2]
[(19, 8), (18, 8)]
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

import numpy as np

from graspbench.data.contacts import PadContacts
from graspbench.data.hand import PadSpec
from graspbench.errors import TaskError
from graspbench.sensing.tactile_model import (
    TactileModel,
    contact_loads,
    foundation_load,
    indentation,
    pad_load,
    proximity,
    share_force,
)


@dataclass(frozen=True)
class SensorPreset:
    """A tactile sensor: its model and pad geometry, with what it stands for."""

    name: str
    description: str
    model: TactileModel = field(default_factory=TactileModel)
    pitch_m: float | None = None  # None: the recorded pitch
    shift_mm: tuple[float, float] = (0.0, 0.0)  # pad centre moved on its link (x across, y along the finger)
    turn_deg: float = 0.0  # pad turned about its normal

    @property
    def same_geometry(self) -> bool:
        return self.pitch_m is None and self.shift_mm == (0.0, 0.0) and self.turn_deg == 0.0

    def to_dict(self) -> dict:
        d = asdict(self)
        d["shift_mm"] = list(self.shift_mm)
        return d


_WEISS = TactileModel()  # what the PyBullet rig records with: Weiss DSA-9205-like, 3.4 mm, 250 kPa, 12 bit
PRESETS: dict[str, SensorPreset] = {
    p.name: p
    for p in (
        SensorPreset(
            "thesis",
            "The thesis-calibrated model the PyBullet rig records with: Weiss DSA-9205-like pads, "
            "3.4 mm pitch, 250 kPa range, alpha 1, beta 0.1 (response radius 3 mm), 1.5 mm skin, 0.3 kPa "
            "noise, 12 bit.",
            _WEISS,
        ),
        SensorPreset(
            "coarse",
            "A coarser array of the same size: 5 mm pitch (4 x 10 and 4 x 9 texels), as cheaper resistive pads.",
            _WEISS,
            pitch_m=0.005,
        ),
        SensorPreset(
            "fine",
            "A finer array of the same size: 2.5 mm pitch (8 x 19 and 8 x 18 texels), as newer capacitive skins.",
            _WEISS,
            pitch_m=0.0025,
        ),
        SensorPreset(
            "soft",
            "A softer, thicker skin that spreads load wider: 3 mm skin, beta 0.04 (response radius "
            "4.9 mm instead of 3 mm).",
            replace(_WEISS, skin_m=0.003, beta=0.04),
        ),
        SensorPreset(
            "noisy",
            "A noisier, lower-resolution transducer: 2 kPa noise, 8 bit.",
            replace(_WEISS, noise_kpa=2.0, bits=8),
        ),
        SensorPreset(
            "nonlinear",
            "A transducer with a compressive, miscalibrated response: gain 1.3, exponent 0.6 "
            "(p -> 250 kPa (1.3 p / 250 kPa)^0.6), 120 kPa saturation.",
            replace(_WEISS, gain=1.3, exponent=0.6, saturation_kpa=120.0),
        ),
        SensorPreset(
            "dead",
            "A worn sensor: 5% of the texels dead (always zero), the same texels in every frame.",
            replace(_WEISS, dead_fraction=0.05, dead_seed=7),
        ),
        SensorPreset(
            "misaligned",
            "Pads mounted off their nominal place: shifted half a texel (1.7 mm) across "
            "and along the finger and turned 5 degrees.",
            _WEISS,
            shift_mm=(1.7, 1.7),
            turn_deg=5.0,
        ),
    )
}


def get_preset(name: str) -> SensorPreset:
    if name not in PRESETS:
        raise TaskError(f"unknown sensor preset {name!r}; presets: {', '.join(PRESETS)}")
    return PRESETS[name]


def preset_pads(preset: SensorPreset, pads) -> tuple[PadSpec, ...]:
    """The pads of a hand as ``preset`` builds them: same place and physical size, its pitch."""
    if preset.pitch_m is None:
        return tuple(pads)
    out = []
    for pad in pads:
        scale = pad.pitch_m / preset.pitch_m
        out.append(
            replace(
                pad,
                rows=max(1, round(pad.rows * scale)),
                cols=max(1, round(pad.cols * scale)),
                pitch_m=preset.pitch_m,
                texel_m=pad.texel_m / scale,
            )
        )
    return tuple(out)


def _centres(pad: PadSpec) -> tuple[np.ndarray, np.ndarray]:
    ys = (np.arange(pad.rows) - (pad.rows - 1) / 2) * pad.pitch_m
    xs = (np.arange(pad.cols) - (pad.cols - 1) / 2) * pad.pitch_m
    return np.meshgrid(xs, ys)


class _Resampler:
    """Maps one recorded pad onto the same pad of another geometry.

    Bilinear between the recorded texel centres, the outermost value held out to the recorded
    pad's edge (the skin there was pressed as its last texel was), zero beyond it.
    """

    def __init__(self, src: PadSpec, dst: PadSpec, shift_mm, turn_deg):
        c, s = np.cos(np.deg2rad(turn_deg)), np.sin(np.deg2rad(turn_deg))
        self.rot, self.shift = np.array([[c, -s], [s, c]]), np.asarray(shift_mm, float) / 1000
        x, y = _centres(dst)
        sx, sy = self.rot @ np.stack([x.ravel(), y.ravel()]) + self.shift[:, None]  # in the recorded pad's frame
        self.inside = (np.abs(sx) <= src.cols * src.pitch_m / 2) & (np.abs(sy) <= src.rows * src.pitch_m / 2)
        fi = np.clip(sy / src.pitch_m + (src.rows - 1) / 2, 0, src.rows - 1)
        fj = np.clip(sx / src.pitch_m + (src.cols - 1) / 2, 0, src.cols - 1)
        self.i0 = np.minimum(np.floor(fi).astype(int), max(src.rows - 2, 0))
        self.j0 = np.minimum(np.floor(fj).astype(int), max(src.cols - 2, 0))
        self.wi, self.wj = fi - self.i0, fj - self.j0
        self.i1, self.j1 = np.minimum(self.i0 + 1, src.rows - 1), np.minimum(self.j0 + 1, src.cols - 1)
        self.dst = dst

    def field(self, indent: np.ndarray) -> np.ndarray:
        i0, i1, j0, j1, wi, wj = self.i0, self.i1, self.j0, self.j1, self.wi, self.wj
        v = (
            (1 - wi) * (1 - wj) * indent[i0, j0]
            + (1 - wi) * wj * indent[i0, j1]
            + wi * (1 - wj) * indent[i1, j0]
            + wi * wj * indent[i1, j1]
        )
        return np.where(self.inside, v, 0.0).reshape(self.dst.shape)

    def point(self, x: float, y: float) -> tuple[float, float]:
        """A contact point of the recorded pad's plane in the new pad's frame."""
        return tuple(self.rot.T @ (np.array([x, y]) - self.shift))


def _loads(frame: PadContacts, src_pads, dst_pads, resamplers, model: TactileModel) -> list[np.ndarray]:
    skin_m = model.skin_m
    if resamplers is None:
        return contact_loads(frame, src_pads, skin_m, model)
    out = []
    for k, (src, dst, rs) in enumerate(zip(src_pads, dst_pads, resamplers)):
        force = frame.forces[k]
        if force <= 0:
            out.append(np.zeros(dst.shape))
            continue
        points = [(*rs.point(x, y), f) for x, y, f in frame.points[k]]
        if model.pressure == "foundation":  # the object's surface resampled, then the skin compressed
            # shifted so that texels of the new pad outside the recorded one (0 from field) read unreached
            floor = proximity(np.array([np.nan]), skin_m)[0]
            near = rs.field(proximity(frame.gaps[k], skin_m).reshape(src.shape) - floor) + floor
            out.append(foundation_load(dst, force, near, points, model))
            continue
        indent = rs.field(indentation(frame.gaps[k], skin_m).reshape(src.shape))
        if indent.sum() > 0:
            out.append(share_force(force, indent))
        else:
            out.append(pad_load(dst, force, indent, points))
    return out


def render_episode(
    felt: list[PadContacts],
    pads,
    preset: SensorPreset,
    *,
    model: TactileModel | None = None,
    seed: int = 0,
    shift_mm=None,
    turn_deg=None,
) -> list[np.ndarray]:
    """Pressure images of one episode through ``preset``: one ``(T, rows, cols)`` float32 array per pad.

    ``pads`` are the recorded pads. Noise is drawn from each frame's stored generator state, so a
    model with the recording's noise level draws the recording's noise. ``model``, ``shift_mm``
    and ``turn_deg`` override the preset's (domain randomisation draws them per episode). A frame
    recorded without noise state gets noise from a generator seeded by ``(seed, frame)``.
    """
    model = model or preset.model
    shift = preset.shift_mm if shift_mm is None else tuple(shift_mm)
    turn = preset.turn_deg if turn_deg is None else float(turn_deg)
    dst_pads = preset_pads(preset, pads)
    resamplers = None
    if not (preset.pitch_m is None and tuple(shift) == (0.0, 0.0) and turn == 0.0):
        resamplers = [_Resampler(s, d, shift, turn) for s, d in zip(pads, dst_pads)]
    images: list[list[np.ndarray]] = [[] for _ in pads]
    for t, frame in enumerate(felt):
        rng = None
        if model.noise_kpa > 0:
            rng = np.random.Generator(np.random.PCG64())
            if frame.noise_state is not None:
                rng.bit_generator.state = frame.noise_state
            else:
                rng = np.random.default_rng([seed, t])
        for k, image in enumerate(model.render_all(dst_pads, _loads(frame, pads, dst_pads, resamplers, model), rng)):
            images[k].append(image)
    return [
        np.stack(per_pad) if per_pad else np.zeros((0, *d.shape), np.float32) for per_pad, d in zip(images, dst_pads)
    ]
