"""Extracting a dataset archive (tar, tar.gz/bz2/xz, zip) without letting it write outside its folder.

Every member is checked before anything is written: no absolute path, no ``..`` that climbs out, no
link whose target lands outside, no device or FIFO. A tar is then extracted with the standard
library's ``"data"`` filter as a second guard. The archive may hold the dataset at its top level
(``meta/``, ``data/``) or inside one folder; :func:`dataset_root` finds it.
"""

from __future__ import annotations

import posixpath
import tarfile
import zipfile
from pathlib import Path

from graspbench.errors import DatasetError


def _inside(name: str) -> bool:
    norm = posixpath.normpath(name)
    return not (name.startswith(("/", "\\")) or norm == ".." or norm.startswith("../") or ":" in name.split("/")[0])


def _check_tar(archive: Path, tar: tarfile.TarFile) -> None:
    for m in tar.getmembers():
        if not _inside(m.name):
            raise DatasetError(f"{archive}: member {m.name!r} would be written outside the dataset folder")
        if m.issym() or m.islnk():
            target = m.linkname if m.islnk() else posixpath.join(posixpath.dirname(m.name), m.linkname)
            if m.linkname.startswith("/") or not _inside(target):
                raise DatasetError(f"{archive}: link {m.name!r} -> {m.linkname!r} points outside the dataset folder")
        elif not (m.isfile() or m.isdir()):
            raise DatasetError(f"{archive}: member {m.name!r} is a device or FIFO, not dataset content")


def extract(archive: Path, dest: Path) -> None:
    """Extract ``archive`` into the new folder ``dest`` after checking every member."""
    archive, dest = Path(archive), Path(dest)
    try:
        if zipfile.is_zipfile(archive):
            with zipfile.ZipFile(archive) as z:
                bad = [n for n in z.namelist() if not _inside(n)]
                if bad:
                    raise DatasetError(f"{archive}: member {bad[0]!r} would be written outside the dataset folder")
                dest.mkdir(parents=True)
                z.extractall(dest)
            return
        with tarfile.open(archive) as tar:
            _check_tar(archive, tar)
            dest.mkdir(parents=True)
            tar.extractall(dest, filter="data")
    except (tarfile.TarError, zipfile.BadZipFile, EOFError, OSError) as exc:
        raise DatasetError(f"{archive}: not a readable tar or zip archive ({exc})") from None


def dataset_root(folder: Path, source: str) -> Path:
    """The folder holding ``meta/info.json``: ``folder`` itself or its only subfolder."""
    if (folder / "meta" / "info.json").is_file():
        return folder
    subs = [p for p in folder.iterdir() if p.is_dir()]
    if len(subs) == 1 and (subs[0] / "meta" / "info.json").is_file():
        return subs[0]
    raise DatasetError(f"{source}: the archive holds no dataset (no meta/info.json at its top or in its one folder)")
