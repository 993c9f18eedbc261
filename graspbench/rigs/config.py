"""What a recording asks of a rig: the request every rig shares, and each rig's own declared options.

A rig is a frozen dataclass subclassing :class:`RigConfig` (LeRobot's per-device config style),
registered by name in the entry-point group ``graspbench.rigs``. Its fields are its options: each
becomes a flag of ``graspbench record --rig NAME`` (:func:`add_config_arguments`), typed and
documented from the field, so a new option is a new field and nothing else. Its ``record(request)``
records the :class:`RecordRequest` (what every rig is asked: where, how many, which seed and
objects, resume, progress) and returns the dataset path, or None when it only reported.

The flags are built by hand from the dataclass because LeRobot's own parser (draccus) parses a
whole program's configuration, not one argparse subcommand among others.

Examples
--------
>>> from dataclasses import dataclass
>>> @dataclass(frozen=True)
... class ToyRig(RigConfig):
...     speed: float = option(1.0, "how fast the toy moves")
>>> import argparse
>>> parser = argparse.ArgumentParser(prog="record")
>>> _ = add_config_arguments(parser, {"toy": ToyRig})
>>> config_from_args(ToyRig, parser.parse_args(["--speed", "2.5"]), "toy")
ToyRig(speed=2.5)
"""

from __future__ import annotations

import argparse
import types
import typing
from dataclasses import dataclass, field, fields
from pathlib import Path

from graspbench.errors import GraspbenchError


@dataclass(frozen=True)
class RecordRequest:
    """A recording, as every rig is asked for it.

    Parameters
    ----------
    out : Path or None
        The dataset folder to create (None only for a rig that just reports).
    episodes : int, optional
        Episodes to keep (None: the rig's default).
    seed : int
        The seed that, with the rig's options, determines the trials.
    objects : tuple of str
        The objects to record (a rig's own names, or mesh files where it takes them).
    resume : bool
        Continue an interrupted recording into ``out``.
    progress : bool
        Show progress on the terminal.
    """

    out: Path | None
    episodes: int | None = None
    seed: int = 0
    objects: tuple[str, ...] = ()
    resume: bool = False
    progress: bool = True


def option(default, help: str, *, negation: str | None = None, metavar: str | None = None):
    """A rig option: a dataclass field with the flag's help text (and, for a ``bool | None`` field,
    the name of the flag that sets it False, e.g. ``negation="unbalanced"``)."""
    if isinstance(default, list):
        default = tuple(default)  # immutable, so one default is safely shared
    return field(default=default, metadata={"help": help, "negation": negation, "metavar": metavar})


@dataclass(frozen=True)
class RigConfig:
    """Base of every rig's options; subclasses are frozen dataclasses whose fields are made with
    :func:`option`, and implement :meth:`record`."""

    def record(self, request: RecordRequest) -> Path | None:
        """Record ``request`` with these options; the dataset's path, or None when it only reported."""
        raise NotImplementedError(f"{type(self).__name__} does not implement record()")


def _kind(hint) -> tuple[type, bool, bool]:
    """(base type, is a tuple of it, may be None) of a field's type hint."""
    optional = False
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        optional = len(args) < len(typing.get_args(hint))
        hint = args[0]
    if typing.get_origin(hint) is tuple:
        return typing.get_args(hint)[0], True, optional
    return hint, False, optional


def _csv(kind: type):
    def parse(text: str) -> tuple:
        return tuple(kind(v) for v in text.split(",") if v)

    parse.__name__ = f"comma-separated {kind.__name__}"
    return parse


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def add_config_arguments(parser: argparse.ArgumentParser, configs: dict[str, type[RigConfig]]) -> dict[str, set[str]]:
    """Add every rig's options to ``parser``, one argument group per rig; returns option -> rigs.

    An option two rigs share is added once (both must give it the same type). Defaults are left
    out of the namespace (``argparse.SUPPRESS``), so :func:`config_from_args` can tell a flag given
    for another rig from one not given at all.
    """
    owners: dict[str, set[str]] = {}
    kinds: dict[str, tuple] = {}
    for rig, cls in configs.items():
        group = parser.add_argument_group(f"options of --rig {rig}")
        hints = typing.get_type_hints(cls)
        for f in fields(cls):
            kind = _kind(hints[f.name])
            owners.setdefault(f.name, set()).add(rig)
            if f.name in kinds:
                if kinds[f.name] != kind:
                    raise GraspbenchError(
                        f"rig {rig!r} option {f.name!r} has another type than the same option of "
                        f"{sorted(owners[f.name] - {rig})[0]!r}"
                    )
                continue
            kinds[f.name] = kind
            base, many, optional = kind
            help_text = f.metadata.get("help", "")
            default = f.default
            if base is bool and not many:
                group.add_argument(
                    _flag(f.name), dest=f.name, action="store_true", default=argparse.SUPPRESS, help=help_text
                )
                if f.metadata.get("negation"):
                    group.add_argument(
                        _flag(f.metadata["negation"]),
                        dest=f.name,
                        action="store_false",
                        default=argparse.SUPPRESS,
                        help=f"the opposite of {_flag(f.name)}",
                    )
                continue
            shown = ",".join(map(str, default)) if many else default
            group.add_argument(
                _flag(f.name),
                dest=f.name,
                type=_csv(base) if many else base,
                default=argparse.SUPPRESS,
                metavar=f.metadata.get("metavar"),
                help=f"{help_text} (default {shown})" if shown not in (None, "", ()) else help_text,
            )
    return owners


def config_from_args(
    cls: type[RigConfig], args: argparse.Namespace, rig: str, owners: dict[str, set[str]] | None = None
) -> RigConfig:
    """The options of rig ``cls`` given in ``args``; a flag of another rig only is an error naming it."""
    mine = {f.name for f in fields(cls)}
    for name, rigs in (owners or {}).items():
        if name not in mine and hasattr(args, name):
            raise GraspbenchError(f"{_flag(name)} is an option of --rig {', '.join(sorted(rigs))}, not of --rig {rig}")
    return cls(**{name: getattr(args, name) for name in mine if hasattr(args, name)})


def make_config(cls: type[RigConfig], rig: str, **options) -> RigConfig:
    """``cls(**options)``, with an unknown option a one-line error listing the rig's options."""
    known = [f.name for f in fields(cls)]
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise GraspbenchError(f"rig {rig!r} has no option {unknown[0]!r} (its options: {', '.join(known) or 'none'})")
    return cls(**options)
