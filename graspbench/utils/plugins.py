"""Plug-ins found through entry points (predictors, rigs, commands), never imported by name.

One group per kind of plug-in; a name registered twice by different distributions is an error
naming both, rather than one silently shadowing the other (lm-evaluation-harness, Gymnasium).
"""

from __future__ import annotations

from importlib.metadata import EntryPoint, entry_points

from graspbench.errors import RegistryError


def origin(ep: EntryPoint) -> str:
    """Where an entry point comes from: its target and the distribution that registers it."""
    dist = getattr(ep, "dist", None)
    return f"{ep.value} (from {dist.name if dist else 'unknown distribution'})"


def registered(group: str, what: str) -> dict[str, EntryPoint]:
    """Entry points of ``group`` by name; raises ``RegistryError`` on a name registered twice."""
    found: dict[str, EntryPoint] = {}
    for ep in entry_points(group=group):
        other = found.get(ep.name)
        if other is not None and other.value != ep.value:
            raise RegistryError(
                f"{what} name collision: {ep.name!r} is registered by {origin(other)} and by {origin(ep)}"
            )
        found[ep.name] = ep
    return dict(sorted(found.items()))
