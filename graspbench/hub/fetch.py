"""Fetching one file over HTTP(S) or ``file://``: resumable, with a progress bar and a checksum.

Bytes go to ``<dest>.part``. A dropped connection is retried from where it stopped with an HTTP
``Range`` request (a server that ignores ranges sends the whole file again, which is detected by
its 200 status and restarts the part); a run killed part-way leaves the ``.part`` for the next run
to continue. ``dest`` appears only once every byte is there and, when a sha256 is given, it
matches; a mismatch deletes the part and raises, so a bad download never stays behind. The
standard library's ``urllib`` does the HTTP: ``huggingface_hub`` covers Hub repos (see
:mod:`graspbench.hub.download`), this covers the plain archive URLs of the catalogue.
"""

from __future__ import annotations

import hashlib
import http.client
import shutil
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path

from graspbench.errors import DatasetError

CHUNK = 1 << 16
_DROPPED = (http.client.IncompleteRead, ConnectionError, TimeoutError, urllib.error.URLError, OSError)


def sha256_of(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def fetch(
    url: str, dest: Path, *, sha256: str | None = None, retries: int = 3, timeout: float = 30, progress: bool = True
) -> Path:
    """Download ``url`` to ``dest`` (resuming ``dest.part``), check ``sha256``, return ``dest``."""
    dest = Path(dest)
    dest.parent.mkdir(parents=True, exist_ok=True)
    part = dest.with_name(dest.name + ".part")
    if urllib.parse.urlsplit(url).scheme == "file":
        source = Path(urllib.request.url2pathname(urllib.parse.urlsplit(url).path))
        if not source.is_file():
            raise DatasetError(f"{url}: no such file")
        shutil.copyfile(source, part)
    else:
        for attempt in range(retries + 1):
            try:
                _http_get(url, part, timeout, progress)
                break
            except _DROPPED as exc:
                if isinstance(exc, urllib.error.HTTPError):
                    raise DatasetError(f"{url}: HTTP {exc.code} {exc.reason}") from None
                if attempt == retries:
                    have = part.stat().st_size if part.exists() else 0
                    raise DatasetError(
                        f"{url}: download cut off after {have} bytes ({exc}); "
                        f"run the download again to resume from {part}"
                    ) from None
    if sha256 is not None:
        got = sha256_of(part)
        if got != sha256:
            part.unlink()
            raise DatasetError(
                f"{url}: sha256 {got[:16]}... does not match the expected {sha256[:16]}...; the download was deleted"
            )
    part.replace(dest)
    return dest


def _http_get(url: str, part: Path, timeout: float, progress: bool) -> None:
    from graspbench.utils.progress import progress_bar

    have = part.stat().st_size if part.exists() else 0
    request = urllib.request.Request(url, headers={"Range": f"bytes={have}-"} if have else {})
    try:
        response = urllib.request.urlopen(request, timeout=timeout)
    except urllib.error.HTTPError as exc:
        if exc.code == 416 and have:  # nothing left after `have`: the part is already whole
            return
        raise
    with response:
        if response.status == 206:
            mode, start = "ab", have
        else:  # 200: the server sent the whole file, so the part starts over
            mode, start = "wb", 0
        length = response.headers.get("Content-Length")
        total = start + int(length) if length is not None else None
        with (
            open(part, mode) as f,
            progress_bar(
                total=total,
                initial=start,
                unit="B",
                unit_scale=True,
                desc=Path(urllib.parse.urlsplit(url).path).name,
                enabled=progress,
            ) as bar,
        ):
            got = start
            for block in iter(lambda: response.read(CHUNK), b""):
                f.write(block)
                got += len(block)
                bar.update(len(block))
        if total is not None and got < total:  # the server closed the connection early
            raise http.client.IncompleteRead(b"", total - got)
