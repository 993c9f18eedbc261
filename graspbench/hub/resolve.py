"""``graspbench.load``: a dataset by local folder, catalogue name, archive URL or Hub repo, opened.

A local folder opens directly (:func:`graspbench.data.dataset.open_dataset`); anything else is
fetched on first use by :func:`graspbench.hub.download.download` and read from the cache after.

Examples
--------
>>> import graspbench
>>> ds = graspbench.load("sim-hierarchy-v1")  # doctest: +SKIP
>>> ds.episodes[["object_class", "strategy", "label"]].head()  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from graspbench.data.dataset import GraspDataset, open_dataset
from graspbench.errors import DatasetError
from graspbench.hub.catalogue import close_names, find_entry
from graspbench.hub.download import download, is_url


def load(name_or_path: str | Path, *, modalities: Iterable[str] | None = None) -> GraspDataset:
    """Open a graspbench dataset: a local folder, or a catalogued name / URL / ``hf://`` repo it downloads.

    Parameters
    ----------
    name_or_path : str or Path
        The dataset root (the folder holding ``meta/`` and ``data/``); or a name from
        ``graspbench datasets``, an archive URL or ``hf://owner/name``, fetched on first use and
        read from the cache afterwards.
    modalities : iterable of str, optional
        Restrict what the returned view can read (see :mod:`graspbench.data.modalities`).

    Returns
    -------
    GraspDataset
        A view of every episode of the dataset.
    """
    path = Path(name_or_path).expanduser()
    if not path.is_dir():
        spec = str(name_or_path)
        if not (find_entry(spec) or is_url(spec) or spec.startswith("hf://")):
            raise DatasetError(
                f"{path}: no dataset directory here, and not a catalogued name{close_names(spec)} "
                "(`graspbench datasets`)"
            )
        path = download(spec, progress=False)
    return open_dataset(path, modalities=modalities)
