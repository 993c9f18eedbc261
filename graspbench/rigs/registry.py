"""How rigs are found (entry points in ``graspbench.rigs``) and asked to record.

Rigs are registered by name, as LeRobot registers robot types: ``--rig pybullet`` resolves the
entry point ``pybullet`` of the group ``graspbench.rigs`` to a :class:`~graspbench.rigs.config.RigConfig`
subclass. The core never imports a rig by name.

Examples
--------
>>> sorted(rig_configs())  # doctest: +SKIP
['net', 'pybullet', 'synthetic']
"""

from __future__ import annotations

from pathlib import Path

from graspbench.errors import RegistryError
from graspbench.rigs.config import RecordRequest, RigConfig, make_config
from graspbench.utils.plugins import registered

RIG_GROUP = "graspbench.rigs"


def resolve_rig(name: str) -> type[RigConfig]:
    """The config class of the rig registered as ``name``."""
    rigs = registered(RIG_GROUP, "rig")
    if name not in rigs:
        raise RegistryError(f"unknown rig {name!r}; installed: {', '.join(rigs) or 'none'}")
    try:
        cls = rigs[name].load()
    except Exception as exc:
        raise RegistryError(f"rig {name!r}: loading {rigs[name].value} failed ({exc})") from exc
    if not (isinstance(cls, type) and issubclass(cls, RigConfig)):
        raise RegistryError(f"rig {name!r}: {rigs[name].value} is not a graspbench.rigs.RigConfig subclass")
    return cls


def rig_configs() -> dict[str, type[RigConfig]]:
    """Every installed rig's config class by name."""
    return {name: resolve_rig(name) for name in registered(RIG_GROUP, "rig")}


def rig_config(name: str, **options) -> RigConfig:
    """Rig ``name`` with ``options`` (its config's fields; an unknown one is an error)."""
    return make_config(resolve_rig(name), name, **options)


def work_folder(out: str | Path) -> Path:
    """Where a rig keeps a recording's finished trials until the dataset is written (``<out>.recording``)."""
    out = Path(out)
    return out.with_name(out.name + ".recording")


def record(
    rig: str,
    out: str | Path | None,
    *,
    episodes: int | None = None,
    seed: int = 0,
    objects: tuple[str, ...] = (),
    resume: bool = False,
    progress: bool = True,
    **options,
) -> Path | None:
    """Record with rig ``rig``: the shared request's fields by name, the rig's own ``options`` after them.

    Parameters
    ----------
    rig : str
        A registered rig (``graspbench record --help`` lists them and their options).
    out : str or Path or None
        The dataset folder to create.
    episodes, seed, objects, resume, progress
        The :class:`~graspbench.rigs.config.RecordRequest` every rig takes.
    **options
        The rig's options (its config's fields), e.g. ``recipe="sim-pose-v1", workers=2``.

    Returns
    -------
    Path or None
        The dataset, or None when the rig only reported.
    """
    request = RecordRequest(
        out=None if out is None else Path(out),
        episodes=episodes,
        seed=seed,
        objects=tuple(objects),
        resume=resume,
        progress=progress,
    )
    return rig_config(rig, **options).record(request)


def record_once(rig: str, out: str | Path, **kw) -> Path:
    """The dataset :func:`record` would write to ``out``: recorded unless complete already; an
    interrupted recording resumes."""
    out = Path(out)
    if (out / "meta" / "info.json").is_file():
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    record(rig, out, resume=work_folder(out).exists(), **kw)
    return out
