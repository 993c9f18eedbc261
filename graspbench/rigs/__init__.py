"""Rigs: what records datasets, found by name and asked through a request every rig shares.

Owns the shared :class:`RecordRequest`, the :class:`RigConfig` base each rig's options subclass,
the flags ``graspbench record`` builds from them, and finding rigs by entry point
(``graspbench.rigs``). The rigs themselves live in ``recorders``, but for the synthetic one
(:mod:`graspbench.rigs.synthetic`), which writes the core's own synthetic episodes.

May import: graspbench.data, graspbench.errors, graspbench.utils.
"""

from graspbench.rigs.config import RecordRequest, RigConfig, option
from graspbench.rigs.registry import record, record_once, resolve_rig, rig_config, rig_configs, work_folder

__all__ = [
    "RecordRequest",
    "RigConfig",
    "option",
    "record",
    "record_once",
    "resolve_rig",
    "rig_config",
    "rig_configs",
    "work_folder",
]
