"""The tactile sensor model of the thesis (eq. 3.9-3.10) and the sensor effects of a real pad.

PyBullet reports at most four contact points per link pair, so pressing a flat face on a pad
would read as four blobs. Instead the contact patch is sampled per texel: a ray through every
texel centre along the pad normal (``rayTestBatch``, restricted to the grasped object) measures
the gap between the pad surface and the object; texels whose gap is below the skin thickness are
indented by ``skin - gap``. The pad's total normal force, from PyBullet's contact points on the
pad face, is shared among the indented texels in proportion to their indentation (an elastic
skin), and each texel's share is spread over the array by the thesis' isotropic response

    h(x, y) = (f . n) max(alpha / (1 + x^2 + y^2) - beta, 0)        (x, y in mm, eq. 3.10)

integrated over every texel by the rectangle method (eq. 3.9). Then gain, saturation at the pad's
range, Gaussian noise and quantisation to the sensor's bit depth.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.signal import convolve2d

from graspbench.hand import PadSpec


@dataclass(frozen=True)
class TactileModel:
    """Parameters of the simulated pad. Defaults stand for a Weiss DSA-9205-like pad."""

    alpha: float = 1.0  # eq. 3.10; with beta, the response vanishes at r = sqrt(alpha/beta - 1) mm
    beta: float = 0.1
    skin_m: float = 0.0015  # gap under which a texel feels the object
    gain: float = 1.0
    saturation_kpa: float | None = None  # None: the pad's range
    bits: int = 12
    noise_kpa: float = 0.3
    subsamples: int = 4  # rectangle-method samples per texel side (eq. 3.9)

    def response(self, pitch_m: float, texel_m: float) -> np.ndarray:
        return _response(self.alpha, self.beta, pitch_m, texel_m, self.subsamples)

    def render_all(self, pads, texel_forces: list[np.ndarray], rng: np.random.Generator | None) -> list[np.ndarray]:
        """:meth:`render` for every pad of a hand at once: one noise draw and one quantisation pass."""
        pressures = [self._spread(pad, f) for pad, f in zip(pads, texel_forces)]
        flat = np.concatenate([q.ravel() for q in pressures])
        if rng is not None and self.noise_kpa > 0:
            flat = flat + rng.normal(0.0, self.noise_kpa, flat.shape)
        tops, step, bounds = _ranges(tuple(pads), self.saturation_kpa, self.bits)
        flat = np.minimum(np.maximum(flat, 0.0), tops)
        flat = (np.round(flat / step) * step).astype(np.float32)
        return [flat[a:b].reshape(pad.shape) for pad, (a, b) in zip(pads, bounds)]

    def _spread(self, pad: PadSpec, texel_forces: np.ndarray) -> np.ndarray:
        if not texel_forces.any():  # most pads touch nothing most of the time: skip the convolution
            return np.zeros(texel_forces.shape)
        kernel = self.response(pad.pitch_m, pad.texel_m)
        return convolve2d(texel_forces, kernel, mode="same") / (pad.pitch_m**2) / 1000.0 * self.gain  # N/m^2 -> kPa

    def render(self, pad: PadSpec, texel_forces: np.ndarray, rng: np.random.Generator | None) -> np.ndarray:
        """Pressure image in kPa (``(rows, cols)``, float32) of point forces (N) at texel centres."""
        pressure = self._spread(pad, texel_forces)
        if rng is not None and self.noise_kpa > 0:
            pressure = pressure + rng.normal(0.0, self.noise_kpa, pressure.shape)
        top = self.saturation_kpa if self.saturation_kpa is not None else pad.range_kpa
        pressure = np.clip(pressure, 0.0, top)
        step = top / (2**self.bits - 1)
        return (np.round(pressure / step) * step).astype(np.float32)


@lru_cache(maxsize=32)
def _ranges(pads: tuple[PadSpec, ...], saturation_kpa: float | None, bits: int):
    """Per-texel saturation and quantisation step of a hand's pads side by side, and each pad's slice."""
    tops = np.concatenate([np.full(pad.size, saturation_kpa or pad.range_kpa) for pad in pads])
    ends = np.cumsum([pad.size for pad in pads])
    return tops, tops / (2**bits - 1), list(zip(ends - [pad.size for pad in pads], ends))


@lru_cache(maxsize=32)
def _response(alpha: float, beta: float, pitch_m: float, texel_m: float, n: int) -> np.ndarray:
    """Fraction of a unit point force at a texel centre read by each texel around it (sums to 1)."""
    radius_mm = np.sqrt(max(alpha / beta - 1.0, 0.0)) if beta > 0 else 10.0
    pitch_mm, texel_mm = pitch_m * 1000, texel_m * 1000
    half = int(np.ceil(radius_mm / pitch_mm)) + 1
    offs = (np.arange(n) + 0.5) / n * texel_mm - texel_mm / 2
    kernel = np.zeros((2 * half + 1, 2 * half + 1))
    for i, dy in enumerate(range(-half, half + 1)):
        for j, dx in enumerate(range(-half, half + 1)):
            y = dy * pitch_mm + offs[:, None]
            x = dx * pitch_mm + offs[None, :]
            kernel[i, j] = np.maximum(alpha / (1 + x**2 + y**2) - beta, 0).sum()
    return kernel / kernel.sum()


def texel_grid(pad: PadSpec) -> np.ndarray:
    """Texel centres in the pad frame, ``(rows, cols, 3)``: x across the pad, y along it, z = 0."""
    ys = (np.arange(pad.rows) - (pad.rows - 1) / 2) * pad.pitch_m
    xs = (np.arange(pad.cols) - (pad.cols - 1) / 2) * pad.pitch_m
    grid = np.zeros((pad.rows, pad.cols, 3))
    grid[..., 0] = xs[None, :]
    grid[..., 1] = ys[:, None]
    return grid


def indentation(gaps: np.ndarray, skin_m: float) -> np.ndarray:
    """Skin indentation per texel from the pad-to-object gap (NaN = nothing in reach)."""
    return np.where(np.isfinite(gaps), np.clip(skin_m - gaps, 0.0, None), 0.0)


def share_force(force_n: float, indent: np.ndarray) -> np.ndarray:
    """The pad's normal force shared among texels in proportion to indentation."""
    total = indent.sum()
    if total <= 0 or force_n <= 0:
        return np.zeros_like(indent)
    return force_n * indent / total
