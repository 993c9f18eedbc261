"""The tactile sensor model of the thesis (eq. 3.9-3.10) and the sensor effects of a real pad.

It lives in the core, not in the rig, because it is applied twice: by the PyBullet rig while it
records, and by the sensor-shift track (:mod:`graspbench.sensing.rerender`) when it renders the stored
contacts of a recording through another sensor. Both call :func:`texel_loads` and
:meth:`TactileModel.render_all`, so rendering a recording with its own model repeats the rig's
arithmetic exactly.

PyBullet reports at most four contact points per link pair, so pressing a flat face on a pad
would read as four blobs. Instead the contact patch is sampled per texel: a ray through every
texel centre along the pad normal measures the gap between the pad surface and the object;
texels whose gap is below the skin thickness are indented by ``skin - gap``. The pad's total
normal force, from PyBullet's contact points on the pad face, is shared among the indented
texels in proportion to their indentation (an elastic skin), and each texel's share is spread
over the array by the thesis' isotropic response

    h(x, y) = (f . n) max(alpha / (1 + x^2 + y^2) - beta, 0)        (x, y in mm, eq. 3.10)

integrated over every texel by the rectangle method (eq. 3.9). Then gain, an optional power-law
non-linearity of the transducer, Gaussian noise, saturation at the pad's range, quantisation to
the sensor's bit depth, and optionally dead texels that always read zero.

Examples
--------
>>> from graspbench.data.hand import sdh_hand
>>> pad = sdh_hand().pads[0]
>>> load = np.zeros(pad.shape); load[7, 3] = 1.0  # 1 N on one texel
>>> image = TactileModel(noise_kpa=0.0).render_all([pad], [load], None)[0]
>>> round(float(image.sum()) * pad.pitch_m**2 * 1000, 2)  # kPa summed over texel areas: the force
1.0
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from functools import lru_cache

import numpy as np
from scipy.signal import convolve2d

from graspbench.data.contacts import PadContacts
from graspbench.data.hand import PadSpec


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
    exponent: float = 1.0  # transducer non-linearity: p -> top * (p / top) ** exponent (1: linear)
    dead_fraction: float = 0.0  # share of texels that read zero, drawn once per sensor from dead_seed
    dead_seed: int = 0
    # How a pad's force is shared among its texels: "indentation" (v1-v3 recordings) in proportion to
    # the geometric indentation, so the image is geometry times one number; "foundation" (v4) by the
    # skin's compression as an elastic foundation (:func:`foundation_load`), so the patch grows with
    # the force and the centre of pressure is the engine's.
    pressure: str = "indentation"
    # The skin as an elastic foundation (foundation pressure only): Young's modulus of the pad's
    # rubber. No datasheet gives the DSA 9205's; 1.1 MPa is Gent's (1958) relation for a Shore A 30
    # silicone rubber, a soft sensor skin (an assumption, stated in docs/datasets.md). The layer's
    # thickness is skin_m.
    modulus_pa: float = 1.1e6

    def __post_init__(self):
        if self.pressure not in ("indentation", "foundation"):
            raise ValueError(f"tactile pressure {self.pressure!r}: expected 'indentation' or 'foundation'")

    def to_params(self) -> dict:
        """The parameters as a plain table (what a recording stores in ``contacts/sensor.json``)."""
        return asdict(self)

    @classmethod
    def from_params(cls, params: dict) -> TactileModel:
        """A model from stored parameters; keys of a newer graspbench that this one lacks are ignored."""
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in params.items() if k in known})

    def response(self, pitch_m: float, texel_m: float) -> np.ndarray:
        return _response(self.alpha, self.beta, pitch_m, texel_m, self.subsamples)

    def render_all(self, pads, texel_forces: list[np.ndarray], rng: np.random.Generator | None) -> list[np.ndarray]:
        """Pressure images in kPa (float32) of every pad of a hand from point forces (N) at texel centres.

        One noise draw and one quantisation pass for all pads together.
        """
        pressures = [self._spread(pad, f) for pad, f in zip(pads, texel_forces)]
        flat = np.concatenate([q.ravel() for q in pressures])
        tops, step, bounds = _ranges(tuple(pads), self.saturation_kpa, self.bits)
        if self.exponent != 1.0:
            flat = tops * (np.maximum(flat, 0.0) / tops) ** self.exponent
        if rng is not None and self.noise_kpa > 0:
            flat = flat + rng.normal(0.0, self.noise_kpa, flat.shape)
        flat = np.minimum(np.maximum(flat, 0.0), tops)
        flat = (np.round(flat / step) * step).astype(np.float32)
        if self.dead_fraction > 0:
            flat[_dead(tuple(pads), self.dead_fraction, self.dead_seed)] = 0.0
        return [flat[a:b].reshape(pad.shape) for pad, (a, b) in zip(pads, bounds)]

    def _spread(self, pad: PadSpec, texel_forces: np.ndarray) -> np.ndarray:
        if not texel_forces.any():  # most pads touch nothing most of the time: skip the convolution
            return np.zeros(texel_forces.shape)
        kernel = self.response(pad.pitch_m, pad.texel_m)
        return convolve2d(texel_forces, kernel, mode="same") / (pad.pitch_m**2) / 1000.0 * self.gain  # N/m^2 -> kPa


@lru_cache(maxsize=32)
def _ranges(pads: tuple[PadSpec, ...], saturation_kpa: float | None, bits: int):
    """Per-texel saturation and quantisation step of a hand's pads side by side, and each pad's slice."""
    tops = np.concatenate([np.full(pad.size, saturation_kpa or pad.range_kpa) for pad in pads])
    ends = np.cumsum([pad.size for pad in pads])
    return tops, tops / (2**bits - 1), list(zip(ends - [pad.size for pad in pads], ends))


@lru_cache(maxsize=32)
def _dead(pads: tuple[PadSpec, ...], fraction: float, seed: int) -> np.ndarray:
    """Flat indices of the dead texels of one sensor (fixed for its life, like a real pad's)."""
    total = sum(pad.size for pad in pads)
    rng = np.random.default_rng([seed, total])
    return np.sort(rng.choice(total, size=int(round(fraction * total)), replace=False))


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


def nearest_texel(pad: PadSpec, x_m: float, y_m: float) -> tuple[int, int]:
    """(row, col) of the texel nearest a point of the pad plane, clipped to the array."""
    r = int(np.clip(np.round(y_m / pad.pitch_m + (pad.rows - 1) / 2), 0, pad.rows - 1))
    col = int(np.clip(np.round(x_m / pad.pitch_m + (pad.cols - 1) / 2), 0, pad.cols - 1))
    return r, col


def pad_load(pad: PadSpec, force_n: float, indent: np.ndarray, points) -> np.ndarray:
    """Point forces (N) at the texel centres of one touched pad.

    ``indent`` is the skin indentation per texel; ``points`` the pad's contact points as
    ``(x_m, y_m, force_n)`` in the pad plane. The force is shared over the indentation; when
    nothing is indented (an edge grazing the pad between rays) each contact goes on its nearest texel.
    """
    if indent.sum() > 0:
        return share_force(force_n, indent)
    load = np.zeros(pad.shape)
    for x, y, force in points:
        load[nearest_texel(pad, x, y)] += force
    return load


def contact_loads(contacts: PadContacts, pads, skin_m: float, model: TactileModel | None = None) -> list[np.ndarray]:
    """Point forces at the texel centres of every pad (zeros for untouched pads) from one frame's contacts.

    ``model`` chooses how a pad's force is shared (its ``pressure``); None: by indentation, as v1-v3.
    """
    foundation = model is not None and model.pressure == "foundation"
    out = []
    for k, pad in enumerate(pads):
        if contacts.forces[k] <= 0:
            out.append(np.zeros(pad.shape))
        elif foundation:
            out.append(
                foundation_load(
                    pad,
                    contacts.forces[k],
                    proximity(contacts.gaps[k], skin_m).reshape(pad.shape),
                    contacts.points[k],
                    model,
                )
            )
        else:
            out.append(
                pad_load(
                    pad,
                    contacts.forces[k],
                    indentation(contacts.gaps[k], skin_m).reshape(pad.shape),
                    contacts.points[k],
                )
            )
    return out


RAY_REACH_M = 0.004  # how far beyond the pad surface the rig's rays look (sim_hand.sense)


def proximity(gaps: np.ndarray, skin_m: float) -> np.ndarray:
    """Where the undeformed skin surface would be crossed by the object, per texel: ``skin - gap`` (m;
    positive: the object is inside the skin's outline). NaN gaps (nothing within the rays' reach)
    read as just beyond that reach, so only an implausibly deep approach could compress them."""
    return np.where(np.isfinite(gaps), skin_m - gaps, skin_m - RAY_REACH_M - 1e-3)


def contact_centre(points, force_n: float) -> np.ndarray | None:
    """The force-weighted centre of a pad's contact points (m, pad plane), None without points."""
    if not points:
        return None
    pts = np.asarray(points, float)
    w = pts[:, 2]
    if w.sum() <= 0:
        return None
    return (pts[:, :2] * w[:, None]).sum(0) / w.sum()


def foundation_load(
    pad: PadSpec,
    force_n: float,
    proximity_m: np.ndarray,
    points,
    model: TactileModel,
    *,
    tilt_weight: float = 1e-2,
) -> np.ndarray:
    """Point forces (N) at the texel centres of one pad from the skin's compression (elastic foundation).

    The skin is a layer of thickness ``model.skin_m`` and modulus ``model.modulus_pa`` on the rigid
    link, each texel a spring of stiffness ``k = E A / h`` (the Winkler elastic foundation, Johnson,
    *Contact Mechanics*, 1985, 5.9; the layer's Poisson stiffening is left out). A rigid engine
    does not say how deep the object sinks into the skin, only the pad's total normal force and,
    through its contact points, where it acts. So the object's surface is moved rigidly into the
    skin, ``d + a x + b y`` (an approach and two small tilts), until the springs carry that force
    with that centre of pressure: texel ``i`` compresses by ``max(0, proximity_i + d + a x_i + b y_i)``.
    A light touch compresses the nearest texels only; a hard one spreads over the patch.

    ``(d, a, b)`` minimises the springs' energy minus the work of the force, a convex piecewise
    quadratic (the equations above are its gradient), by Newton's method with backtracking, written
    here because it is 3 unknowns per pad and frame. A small penalty on the tilts keeps it bounded
    when the contact centre lies outside the texels the object can reach (then the tilt grows only
    so far, and the centre is matched as closely as the patch allows). The total force is always
    conserved exactly; the centre of pressure to within a fraction of a millimetre on reachable
    loads (tests/graspbench/sensing/test_foundation.py). Without any contact point the geometric
    centre of the reachable texels stands for it; where no texel is within the skin's thickness
    of the object (an edge grazing the pad between rays) each contact goes on its nearest texel,
    as :func:`pad_load`.
    """
    s_all = np.asarray(proximity_m, float).reshape(-1) * 1000.0  # mm
    reach = s_all > (model.skin_m - RAY_REACH_M - 1e-3) * 1000.0 + 1e-9  # texels whose ray saw the object
    if not reach.any():
        return pad_load(pad, force_n, np.zeros(pad.shape), points)
    grid = texel_grid(pad).reshape(-1, 3)[reach, :2] * 1000.0  # mm
    s = s_all[reach]
    if s.max() < 0:  # no texel where the object is within the skin (an edge grazing between rays): as pad_load
        return pad_load(pad, force_n, np.zeros(pad.shape), points)
    centre = contact_centre(points, force_n)
    target = grid.mean(0) if centre is None else centre * 1000.0
    k = model.modulus_pa * pad.pitch_m**2 / model.skin_m / 1000.0  # N per mm: each spring carries pitch^2 of skin
    v = np.column_stack([np.ones(len(s)), grid - target])  # moments about the target centre
    f = force_n / k  # mm of compression summed over texels
    # the penalty grows with the force, so the centre of pressure's error (penalty x tilt / force) does not
    # grow as the force falls: at most tilt_weight x pitch x tilt
    reg = tilt_weight * f * (pad.pitch_m * 1000.0) * np.diag([0.0, 1.0, 1.0])

    def energy(z):
        u = np.maximum(s + v @ z, 0.0)
        return 0.5 * (u @ u) - f * z[0] + 0.5 * z @ reg @ z

    # Start: no tilt, the approach that carries the force with the n closest texels compressed,
    # sum(s_i + d) = f over them, for the largest n whose last texel is compressed.
    order = np.sort(s)[::-1]
    approach = (f - np.cumsum(order)) / np.arange(1, len(order) + 1)
    n = np.flatnonzero(order + approach > 0)[-1]
    z = np.array([approach[n], 0.0, 0.0])
    for _ in range(50):
        u = s + v @ z
        on = u > 0
        grad = v[on].T @ u[on] - np.array([f, 0.0, 0.0]) + reg @ z
        hess = v[on].T @ v[on] + reg + 1e-12 * np.eye(3)
        step = np.linalg.solve(hess, grad)
        if np.abs(step).max() < 1e-10:
            break
        e0, t = energy(z), 1.0
        while energy(z - t * step) > e0 - 0.25 * t * (grad @ step) and t > 1e-6:
            t *= 0.5
        z = z - t * step
    loads = np.zeros(pad.size)
    loads[reach] = k * np.maximum(s + v @ z, 0.0)
    total = loads.sum()
    if total <= 0:
        return pad_load(pad, force_n, np.zeros(pad.shape), points)
    return (loads * (force_n / total)).reshape(pad.shape)  # exact to rounding: the d-equation holds
