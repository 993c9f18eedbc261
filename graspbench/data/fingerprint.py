"""The content fingerprint of a dataset: what tasks, records and the catalogue pin a dataset by.

It covers ``meta/info.json`` and every data file, by path relative to the root, so a copy anywhere
(a download, an extracted archive, a Hub snapshot) has the fingerprint of its original. The card,
statistics and episode index are left out: they are derived from those files.

Examples
--------
>>> from graspbench.data.synthetic import write_synthetic_dataset
>>> import tempfile, shutil, pathlib
>>> tmp = pathlib.Path(tempfile.mkdtemp())
>>> _ = write_synthetic_dataset(tmp / "a", n_episodes=4)
>>> _ = shutil.copytree(tmp / "a", tmp / "b")
>>> fingerprint(tmp / "a") == fingerprint(tmp / "b")
True
"""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path


def disk_state(root: Path) -> tuple:
    """What a dataset's bytes are identified by cheaply: the paths, sizes and mtimes of its metadata and data files."""
    files = [root / "meta" / "info.json", *sorted((root / "data").glob("chunk-*/file-*.parquet"))]
    return (str(root.resolve()), *((str(f), f.stat().st_mtime_ns, f.stat().st_size) for f in files))


def fingerprint(root: str | Path) -> str:
    """sha256 (first 16 hex digits) of ``meta/info.json`` and every data file, in path order.

    Hashed once per on-disk state (paths, sizes, mtimes): a run asks for it several times.
    """
    return _fingerprint(disk_state(Path(root)))


@lru_cache(maxsize=8)
def _fingerprint(state: tuple) -> str:
    root = Path(state[0])
    h = hashlib.sha256()
    for path in [root / "meta" / "info.json", *sorted((root / "data").rglob("*.parquet"))]:
        h.update(str(path.relative_to(root)).encode())
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    return h.hexdigest()[:16]


def content_digest(root: str | Path) -> str:
    """sha256 (first 16 hex digits) of what the data files hold, not how they are encoded.

    ``meta/info.json``, then for every data file in path order each column's name, Arrow type and
    values (lists flattened, strings joined by NUL). Two copies written from the same trials by
    different parquet writers (another pyarrow puts its version, page layout and statistics into
    the file) have different :func:`fingerprint` but the same content digest, which is how a
    regeneration tells "other trials" from "other encoding". Written here because no maintained
    library hashes a table's logical content (pyarrow compares tables but does not digest them).

    Examples
    --------
    >>> from graspbench.data.synthetic import write_synthetic_dataset
    >>> import tempfile, pathlib
    >>> ds = write_synthetic_dataset(pathlib.Path(tempfile.mkdtemp()) / "a", n_episodes=4)
    >>> len(content_digest(ds.root)), content_digest(ds.root) != fingerprint(ds.root)
    (16, True)
    """
    return _content(disk_state(Path(root)))


@lru_cache(maxsize=8)
def _content(state: tuple) -> str:
    import numpy as np
    import pyarrow as pa
    import pyarrow.parquet as pq

    root = Path(state[0])
    h = hashlib.sha256((root / "meta" / "info.json").read_bytes())
    for path in sorted((root / "data").rglob("*.parquet")):
        h.update(str(path.relative_to(root)).encode())
        table = pq.read_table(path)
        for name in table.column_names:
            values = table[name].combine_chunks()
            h.update(name.encode() + b"\0" + str(values.type).encode() + b"\0")
            h.update(np.packbits(values.is_valid().to_numpy(zero_copy_only=False)).tobytes())
            while pa.types.is_list(values.type) or pa.types.is_fixed_size_list(values.type):
                values = values.flatten()
            if pa.types.is_string(values.type) or pa.types.is_large_string(values.type):
                h.update("\0".join(v or "" for v in values.to_pylist()).encode())
            elif pa.types.is_integer(values.type) or pa.types.is_floating(values.type):
                h.update(np.ascontiguousarray(values.fill_null(0).to_numpy(zero_copy_only=False)).tobytes())
            else:  # booleans, bytes, structs, dictionaries (no recorder writes them; a lab's copy may)
                h.update(repr(values.to_pylist()).encode())
    return h.hexdigest()[:16]
