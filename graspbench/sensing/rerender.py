"""A dataset's episodes felt through another tactile sensor: the views the sensor-shift track scores.

:func:`with_sensor` returns a view of the same episodes whose ``observation.tactile.*`` frames are
rendered from the recording's stored contacts (:mod:`graspbench.data.contacts`) through a sensor
preset (:mod:`graspbench.sensing.sensors`) instead of read from the parquet files; everything else (joints,
poses, labels) is the recording's. Its hand description carries the preset's pads, so features see
the new array sizes. ``randomise=True`` draws a sensor per episode around the preset (domain
randomisation: response width, skin, gain, non-linearity, noise, bit depth, saturation, dead
texels, mounting error; the pitch stays the preset's, since a predictor reads arrays of one shape).

The same grasps are on both sides of a shift: the harness fits on the training episodes rendered
through sensor A and scores the test episodes rendered through sensor B, so no grasp is ever seen
in training under any sensor.

A rendered view pickles as (dataset on disk, preset, randomise, seed); a worker renders it once and
keeps it, as it keeps a dataset's columns.

Examples
--------
>>> import graspbench
>>> ds = graspbench.load("sim-hierarchy-v1")  # doctest: +SKIP
>>> fine = with_sensor(ds, "fine")  # doctest: +SKIP
>>> fine.tactile()["finger1_proximal"].shape  # doctest: +SKIP
(300, 19, 8)
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from graspbench.data import contacts, schema
from graspbench.data.dataset import GraspDataset, _reopen, _Store
from graspbench.data.fingerprint import disk_state
from graspbench.sensing.sensors import SensorPreset, get_preset, preset_pads, render_episode
from graspbench.sensing.tactile_model import TactileModel

RANDOMISED = "randomised"  # the training-sensor name of the domain-randomised track
_RENDERED: dict[tuple, _RenderedStore] = {}  # per process, like dataset._OPEN_STORES


def recorded_model(root) -> TactileModel:
    """The tactile model a recording's stored contacts were rendered with (``contacts/sensor.json``)."""
    return TactileModel.from_params(contacts.recorded_sensor(root))


def randomised_sensor(base: SensorPreset, rng: np.random.Generator) -> tuple[TactileModel, tuple[float, float], float]:
    """One sensor drawn around ``base``: its model, pad shift (mm) and turn (deg).

    The ranges cover every preset of :data:`graspbench.sensing.sensors.PRESETS` except the pitch.
    """
    model = replace(
        base.model,
        beta=float(rng.uniform(0.03, 0.15)),
        skin_m=float(rng.uniform(0.001, 0.0035)),
        gain=float(rng.uniform(0.7, 1.4)),
        exponent=float(rng.uniform(0.5, 1.1)),
        noise_kpa=float(rng.uniform(0.1, 2.5)),
        bits=int(rng.choice([8, 10, 12])),
        saturation_kpa=float(rng.uniform(100.0, 250.0)),
        dead_fraction=float(rng.uniform(0.0, 0.06)),
        dead_seed=int(rng.integers(1 << 30)),
    )
    return model, (float(rng.uniform(-2, 2)), float(rng.uniform(-2, 2))), float(rng.uniform(-6, 6))


class _RenderedStore(_Store):
    """A dataset store whose tactile columns are rendered through a sensor (see the module docstring)."""

    def __reduce__(self):
        if self.derived:  # pose noise applied on top: the columns travel whole
            return object.__reduce__(self)
        return _rendered, (disk_state(self.root), self.key)

    @classmethod
    def render(cls, base: _Store, key: tuple) -> _RenderedStore:
        preset_name, randomise, seed = key
        preset = get_preset(preset_name)
        store = object.__new__(cls)  # not copy.copy: see _Store.derive
        store.__dict__.update(base.__dict__)
        store.key = key
        recorded_pads = base.hand.pads
        store.hand = replace(base.hand, pads=preset_pads(preset, recorded_pads))
        recorded = recorded_model(base.root)  # a dataset without contacts fails here, naming the file
        # How the force is shared among texels is the recording's mechanics, not the sensor's: a v4
        # recording is rendered through every sensor by its skin's compression (foundation pressure).
        preset = replace(
            preset, model=replace(preset.model, pressure=recorded.pressure, modulus_pa=recorded.modulus_pa)
        )
        lengths = np.diff(base.offsets)
        per_pad: list[list[np.ndarray]] = [[] for _ in recorded_pads]
        for episode, n in zip(base.episode_index, lengths):
            felt = contacts.read_episode(
                base.root, int(episode), pad_sizes=[p.size for p in recorded_pads], n_frames=int(n)
            )
            options = {}
            if randomise:
                model, shift, turn = randomised_sensor(preset, np.random.default_rng([seed, int(episode)]))
                options = {"model": model, "shift_mm": shift, "turn_deg": turn}
            for k, images in enumerate(
                render_episode(felt, recorded_pads, preset, seed=seed * 1_000_003 + int(episode), **options)
            ):
                per_pad[k].append(images)
        tactile = {schema.tactile_key(p.name): np.concatenate(chunks) for p, chunks in zip(recorded_pads, per_pad)}
        store._columns = {**{k: v for k, v in base._columns.items() if k not in tactile}, **tactile}
        store.memo = {}  # features of the recorded frames do not hold here
        return store

    def columns(self, keys):
        # the tactile columns were rendered; any other column comes from disk, shared with the base store
        missing = [k for k in keys if k not in self._columns]
        if missing:
            self._columns.update(_reopen(disk_state(self.root)).columns(missing))
        return {k: self._columns[k] for k in keys}


def _rendered(state: tuple, key: tuple) -> _RenderedStore:
    if (state, key) not in _RENDERED:
        _RENDERED[(state, key)] = _RenderedStore.render(_reopen(state), key)
    return _RENDERED[(state, key)]


def with_sensor(view: GraspDataset, preset: str, *, randomise: bool = False, seed: int = 0) -> GraspDataset:
    """``view``'s episodes with tactile frames rendered through sensor ``preset`` (a preset name).

    Rendering covers the whole dataset once per process; views of it share the result.
    """
    get_preset(preset)
    store = view._store
    if isinstance(store, _RenderedStore):
        store = _reopen(disk_state(store.root))
    elif store.derived:
        raise TypeError("with_sensor renders a dataset on disk, not a derived view (pose noise comes after)")
    rendered = _rendered(disk_state(store.root), (preset, bool(randomise), int(seed)))
    return GraspDataset(rendered, view._pos, view.modalities)


def training_sensor(name: str) -> tuple[str, bool]:
    """``(preset, randomise)`` of a task's ``train_sensor``: a preset name, or ``"randomised"`` (around "thesis")."""
    return ("thesis", True) if name == RANDOMISED else (get_preset(name).name, False)
