"""What a recording asks of a rig, and how rigs are found (entry points in ``graspbench.rigs``).

Rigs are registered by name, as LeRobot registers robot types: ``--rig pybullet`` resolves the
entry point ``pybullet`` of the group ``graspbench.rigs`` to a callable ``record(request)`` that
returns the dataset path (or None when it only reported).
The core never imports a rig by name.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from graspbench.errors import RegistryError
from graspbench.registry import registered

RIG_GROUP = "graspbench.rigs"


@dataclass(frozen=True)
class RecordRequest:
    """A recording: what to record, where, and how to run it."""

    out: Path | None
    recipe: str | None = None
    episodes: int | None = None
    thesis_size: bool = False  # the recipe's thesis size instead of its default (when --episodes is not given)
    seed: int = 0
    objects: tuple[str, ...] = ()
    scales: tuple[float, ...] = ()
    strategies: tuple[str, ...] = ()
    balanced: bool | None = None  # None: the recipe's choice
    workers: int = 1
    scheduler: str | None = None  # address of a Dask scheduler, e.g. tcp://127.0.0.1:8786
    resume: bool = False
    gui: bool = False
    progress: bool = True
    fidelity: int = 0  # > 0: print the rig's fidelity report on that many trials instead of recording
    address: str | None = None  # HOST:PORT of a bridge (--rig net)
    teleop: str | None = None  # who drives a teleoperated rig, e.g. "keyboard"
    token_file: str | None = None  # the bridge's shared token (else $GRASPBENCH_BRIDGE_TOKEN)


def resolve_rig(name: str):
    rigs = registered(RIG_GROUP, "rig")
    if name not in rigs:
        raise RegistryError(f"unknown rig {name!r}; installed: {', '.join(rigs) or 'none'}")
    try:
        return rigs[name].load()
    except Exception as exc:
        raise RegistryError(f"rig {name!r}: loading {rigs[name].value} failed ({exc})") from exc


def work_folder(out: str | Path) -> Path:
    """Where a rig keeps a recording's finished trials until the dataset is written (``<out>.recording``)."""
    out = Path(out)
    return out.with_name(out.name + ".recording")


def record_once(rig: str, request: RecordRequest) -> Path:
    """The dataset of ``request``: recorded unless complete already; an interrupted recording resumes."""
    out = Path(request.out)
    if (out / "meta" / "info.json").is_file():
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    resolve_rig(rig)(replace(request, resume=work_folder(out).exists()))
    return out
