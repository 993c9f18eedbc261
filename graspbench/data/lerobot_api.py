"""The one place graspbench reaches into lerobot, and every difference between the lerobot lines it runs on.

graspbench is tested with lerobot 0.4.4 (Python 3.11) and 0.7.x (Python 3.12). Both write and read
the same dataset format (codebase v3.0), with the same ``LeRobotDataset.create / add_frame /
save_episode / finalize`` calls and the same ``dataset_tools``. What moved between them:

- 0.7 split ``LeRobotDataset`` into a reader and a ``DatasetWriter``
  (``lerobot.datasets.dataset_writer``); ``save_episode`` now looks up ``compute_episode_stats``,
  ``embed_images`` and ``write_info`` there, and ``write_stats`` in ``dataset_metadata``.
  :func:`save_episode_module` names the module holding the names the fast paths of
  :mod:`graspbench.data.writer` replace; the batched writer's path exists for 0.4.4 only, and on
  0.7 it saves episode by episode (the same files, slower).
- ``CODEBASE_VERSION`` moved from ``lerobot_dataset`` to ``dataset_metadata`` (0.7 still re-exports it).

Every import is made inside a function: importing lerobot pulls torch (seconds), and most of
graspbench (loading, features, the harness) never needs it. The robots' and teleoperators' base
classes, which ``recorders.teleop`` subclasses at import, are the same in both lines and are
imported there directly.
"""

from __future__ import annotations

import functools
from importlib.metadata import version
from types import ModuleType

from packaging.version import Version


@functools.cache
def lerobot_version() -> Version:
    """The installed lerobot's version."""
    return Version(version("lerobot"))


def is_lerobot_07() -> bool:
    """Whether the installed lerobot has 0.7's split reader and writer."""
    return lerobot_version() >= Version("0.7")


def dataset_class():
    """``lerobot.datasets.lerobot_dataset.LeRobotDataset`` (the same class and calls in both lines)."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset


def codebase_version() -> str:
    """The dataset format version lerobot writes (``"v3.0"`` in both lines)."""
    if is_lerobot_07():
        from lerobot.datasets.dataset_metadata import CODEBASE_VERSION
    else:
        from lerobot.datasets.lerobot_dataset import CODEBASE_VERSION
    return CODEBASE_VERSION


def compute_episode_stats(episode: dict, features: dict, quantile_list: list[float] | None = None) -> dict:
    """lerobot's own per-episode statistics."""
    from lerobot.datasets.compute_stats import compute_episode_stats as compute

    return compute(episode, features, quantile_list)


def default_quantiles() -> list[float]:
    """The quantiles lerobot's statistics store."""
    from lerobot.datasets.compute_stats import DEFAULT_QUANTILES

    return list(DEFAULT_QUANTILES)


def suppress_progress_bars():
    """lerobot's context manager that silences datasets' progress bars."""
    from lerobot.utils.utils import SuppressProgressBars

    return SuppressProgressBars()


def save_episode_module() -> ModuleType:
    """The module whose globals ``save_episode`` reads ``compute_episode_stats``, ``embed_images``,
    ``write_info`` and (0.4.4 only) ``write_stats`` from."""
    if is_lerobot_07():
        import lerobot.datasets.dataset_writer as module
    else:
        import lerobot.datasets.lerobot_dataset as module
    return module


def dataset_tools() -> ModuleType:
    """``lerobot.datasets.dataset_tools`` (``merge_datasets``, ``split_dataset``, ``delete_episodes``)."""
    import lerobot.datasets.dataset_tools as module

    return module
