"""``graspbench download``: a dataset by catalogue name, Hub repo id or URL, into a checked local copy.

- A **catalogue name** (``sim-hierarchy-v1``) resolves through :mod:`graspbench.hub.catalogue` to its
  source, pinned revision and fingerprint.
- A **Hub repo id** (``owner/name`` or ``hf://owner/name``) goes through ``huggingface_hub``'s
  ``snapshot_download``, so ``HF_ENDPOINT``, ``HF_HOME``, ``HF_HUB_CACHE`` and ``HF_HUB_OFFLINE``
  mean what they mean for every Hub user, and its cache is the cache.
- A **URL** (``https://``, ``http://``, ``file://``) of a tar or zip archive is fetched resumably
  (:mod:`graspbench.hub.fetch`), checked against its sha256 when the catalogue gives one, extracted
  safely (:mod:`graspbench.hub.archives`) and kept, extracted, under the cache
  (``$GRASPBENCH_CACHE``, default ``~/.cache/graspbench``) at ``datasets/<id>``.

Nothing half-done is left where a dataset is expected: an archive is extracted into a sibling
``.extracting`` folder, its content fingerprint checked, and only then renamed into place. A second
download of the same thing finds the copy and touches no network. ``--regenerate`` rebuilds a
catalogued simulated dataset from its recipe with its rig instead (an interrupted regeneration
resumes), and the copy's card says which of the two happened.

Examples
--------
>>> is_url("file:///tmp/x.tar.gz"), is_repo_id("lab/grasps"), is_repo_id("./lab/grasps")
(True, True, False)
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import re
import shutil
import urllib.parse
from pathlib import Path

from graspbench.data.card import note_source, read_source, write_card
from graspbench.data.fingerprint import content_digest, fingerprint
from graspbench.errors import DatasetError
from graspbench.hub.archives import dataset_root, extract
from graspbench.hub.catalogue import DatasetEntry, close_names, find_entry
from graspbench.hub.fetch import fetch

log = logging.getLogger(__name__)
CACHE_ENV = "GRASPBENCH_CACHE"
_REPO_ID = re.compile(r"^[A-Za-z0-9][\w.-]*/[\w.-]+$")


def cache_root() -> Path:
    return Path(os.environ.get(CACHE_ENV) or Path.home() / ".cache" / "graspbench")


def is_url(spec: str) -> bool:
    return urllib.parse.urlsplit(spec).scheme in ("http", "https", "file")


def is_repo_id(spec: str) -> bool:
    return spec.startswith("hf://") or (bool(_REPO_ID.match(spec)) and not Path(spec).exists())


def cached_copy(name: str) -> Path | None:
    """Where a catalogued dataset already sits in the cache, or None."""
    entry = find_entry(name)
    if entry is None:
        return None
    path = cache_root() / "datasets" / entry.id
    if _complete(path):
        return path
    if "hub" in entry.source:  # a Hub dataset lives in the Hub's own cache
        from huggingface_hub import snapshot_download

        try:
            path = Path(
                snapshot_download(
                    entry.source["hub"],
                    repo_type="dataset",
                    revision=entry.source.get("revision"),
                    local_files_only=True,
                )
            )
        except Exception:  # noqa: BLE001 - not in the Hub cache, whatever the reason
            return None
        return path if _complete(path) else None
    return None


def _complete(path: Path) -> bool:
    return (path / "meta" / "info.json").is_file()


def _check_fingerprint(path: Path, want: str | None, what: str) -> None:
    if want is not None and (got := fingerprint(path)) != want:
        raise DatasetError(f"{what}: content fingerprint {got} does not match the catalogue's {want}")


def download(
    spec: str,
    *,
    revision: str | None = None,
    to: str | Path | None = None,
    regenerate: bool = False,
    workers: int = 2,
    progress: bool = True,
) -> Path:
    """Fetch (or regenerate) a dataset into a checked local copy.

    Parameters
    ----------
    spec : str
        A catalogue name or id, a Hub repo id (``owner/name`` or ``hf://owner/name``) or an archive URL.
    revision : str, optional
        A Hub revision (branch, tag or commit).
    to : str or Path, optional
        A folder of its own for the copy (default: the cache).
    regenerate : bool
        Record a catalogued simulated dataset from its recipe instead of downloading it.
    workers : int
        Simulation workers for ``regenerate``.
    progress : bool
        Show progress.

    Returns
    -------
    Path
        The dataset folder, which :func:`graspbench.load` opens.
    """
    entry = find_entry(spec)
    if entry is not None:
        here = _target(to, entry.id)
        if _complete(here) and not regenerate:  # downloaded or regenerated before: no network
            if read_source(here).get("origin", {}).get("kind") != "regenerated":  # a recording has its own bytes
                _check_fingerprint(here, entry.fingerprint, str(here))
            return here
        if regenerate:
            return _regenerate(entry, to, workers, progress)
        if not entry.published:
            raise DatasetError(
                f"{entry.id} is not published yet; `graspbench download {entry.id} --regenerate` "
                f"records it with the {entry.recipe.get('rig', '?')} rig from recipe "
                f"{entry.recipe.get('recipe', '?')}"
            )
        source = dict(entry.source)
        if "hub" in source:
            return _from_hub(source["hub"], revision or source.get("revision"), to, entry)
        if revision:
            raise DatasetError(
                f"{entry.id}: --revision applies to Hub datasets; this one is an archive at {source['url']}"
            )
        return _from_url(source["url"], source.get("sha256"), to, entry.id, entry, progress)
    if regenerate:
        raise DatasetError(f"{spec}: --regenerate needs a catalogued dataset with a recipe")
    if is_url(spec):
        key = "url-" + hashlib.sha256(spec.encode()).hexdigest()[:16]
        return _from_url(spec, None, to, key, None, progress)
    if is_repo_id(spec):
        return _from_hub(spec.removeprefix("hf://"), revision, to, None)
    raise DatasetError(
        f"{spec}: not a catalogued dataset, a URL (https://, http://, file://) or a Hub repo id "
        f"(owner/name){close_names(spec)}; `graspbench datasets` lists the catalogue"
    )


def _unoccupied(target: Path) -> Path:
    if target.exists() and not _complete(target):
        raise DatasetError(f"{target}: exists and is not a dataset; graspbench will not write into it")
    return target


def _target(to, key: str) -> Path:
    return _unoccupied(Path(to) if to else cache_root() / "datasets" / key)


def _from_url(url: str, sha256: str | None, to, key: str, entry: DatasetEntry | None, progress: bool) -> Path:
    target = _target(to, key)
    if _complete(target):  # the cache: no network
        _check_fingerprint(target, entry and entry.fingerprint, str(target))
        return target
    name = Path(urllib.parse.urlsplit(url).path).name or "archive"
    archive = cache_root() / "downloads" / key / name
    fetch(url, archive, sha256=sha256, progress=progress)
    staging = target.with_name(target.name + ".extracting")
    shutil.rmtree(staging, ignore_errors=True)  # an extraction cut short: the archive is still there
    try:
        extract(archive, staging)
        root = dataset_root(staging, url)
        _check_fingerprint(root, entry and entry.fingerprint, url)
    except DatasetError:
        shutil.rmtree(staging, ignore_errors=True)
        archive.unlink(missing_ok=True)  # a bad archive is not worth keeping, a good one is re-fetched
        raise
    target.parent.mkdir(parents=True, exist_ok=True)
    root.replace(target)
    shutil.rmtree(staging, ignore_errors=True)
    archive.unlink()
    note_source(
        target,
        origin={
            "kind": "downloaded",
            "from": url,
            "sha256": sha256 or "not given",
            "catalogue": entry.id if entry else "not catalogued",
            "fingerprint": fingerprint(target),
        },
    )
    write_card(target, name=entry.id if entry else None, description=entry.description if entry else "")
    return target


def _from_hub(repo_id: str, revision: str | None, to, entry: DatasetEntry | None) -> Path:
    from huggingface_hub import snapshot_download
    from huggingface_hub.errors import HfHubHTTPError, LocalEntryNotFoundError, OfflineModeIsEnabled

    what = f"{repo_id}@{revision or 'main'}"
    target = _unoccupied(Path(to)) if to else None
    if target is not None and _complete(target):
        _check_fingerprint(target, entry and entry.fingerprint, str(target))
        return target
    try:  # into the Hub cache, which is the cache for Hub datasets (and the offline copy)
        path = Path(snapshot_download(repo_id, repo_type="dataset", revision=revision))
    except (LocalEntryNotFoundError, OfflineModeIsEnabled) as exc:
        raise DatasetError(
            f"{what}: not in the local Hub cache and the Hub cannot be reached "
            f"({type(exc).__name__}; HF_HUB_OFFLINE={os.environ.get('HF_HUB_OFFLINE', 'unset')})"
        ) from None
    except (HfHubHTTPError, OSError, ValueError) as exc:
        raise DatasetError(f"{what}: {type(exc).__name__}: {str(exc).splitlines()[0]}") from None
    if not _complete(path):
        raise DatasetError(f"{what}: the repo holds no LeRobot dataset (no meta/info.json)")
    _check_fingerprint(path, entry and entry.fingerprint, what)
    if target is None:
        return path  # the snapshot itself, read-only by convention
    staging = target.with_name(target.name + ".copying")
    shutil.rmtree(staging, ignore_errors=True)
    shutil.copytree(path, staging)  # the snapshot's symlinks into blobs become files
    staging.replace(target)
    note_source(
        target,
        origin={
            "kind": "downloaded",
            "from": f"hf://{repo_id}",
            "revision": revision or "main",
            "commit": path.name,
            "catalogue": entry.id if entry else "not catalogued",
            "fingerprint": fingerprint(target),
        },
    )
    return target


def _regenerate(entry: DatasetEntry, to, workers: int, progress: bool) -> Path:
    from graspbench.rigs import record_once

    recipe = entry.recipe
    if not recipe:
        raise DatasetError(f"{entry.id}: no recipe; it can only be downloaded")
    target = _target(to, entry.id)
    if _complete(target):
        return target
    record_once(
        recipe["rig"],
        target,
        episodes=recipe.get("episodes"),
        seed=recipe.get("seed", 0),
        progress=progress,
        recipe=recipe["recipe"],
        workers=workers,
    )
    got = fingerprint(target)
    note_source(
        target,
        origin={
            "kind": "regenerated",
            "catalogue": entry.id,
            "recipe": recipe,
            "published_fingerprint": entry.fingerprint or "none (not published)",
            "reference_fingerprint": (reference_of(entry.id) or {}).get("fingerprint", "none"),
            "fingerprint": got,
        },
    )
    write_card(target, name=entry.id, description=entry.description)
    line = regeneration_difference(entry.id, target)
    if line:
        log.warning(line)
    return target


REFERENCES = Path(__file__).with_name("references.json")


def reference_of(dataset_id: str) -> dict | None:
    """The maintainers' reference recording of a catalogue dataset: its fingerprint and the
    environment it was recorded in (``graspbench/hub/references.json``), or None."""
    try:
        return json.loads(REFERENCES.read_text()).get(dataset_id)
    except FileNotFoundError:
        return None


def reference_copies(dataset_id: str) -> list[dict]:
    """Every copy of a catalogue dataset the maintainers have recorded as its reference, newest
    first (the entry of ``references.json`` and its ``previous`` chain); empty without one."""
    copies, ref = [], reference_of(dataset_id)
    while ref:
        if ref.get("fingerprint"):
            copies.append({k: v for k, v in ref.items() if k != "previous"})
        ref = ref.get("previous")
    return copies


def reference_generation(dataset_id: str, fingerprint: str, content: str | None = None) -> int | None:
    """Which reference copy of ``dataset_id`` a copy is (0: the current reference, 1: the one before,
    ...), or None when it is none of them: the same bytes (fingerprint), or the same content digest
    where both sides have one (the same trials and values in other parquet bytes are the same data)."""
    for generation, ref in enumerate(reference_copies(dataset_id)):
        if fingerprint == ref["fingerprint"] or (content and content == ref.get("content")):
            return generation
    return None


def reference_standing(dataset_id: str, root: Path) -> dict:
    """How a local copy stands against the dataset's reference: the fields a result record's
    ``dataset`` block keeps (``name``, ``fingerprint``, ``content``, ``reference``: the generation
    of :func:`reference_generation`, None when it is not reference data)."""
    fp, content = fingerprint(root), content_digest(root)
    return {
        "name": dataset_id,
        "fingerprint": fp,
        "content": content,
        "reference": reference_generation(dataset_id, fp, content),
    }


def describe_generation(dataset_id: str, generation: int | None) -> str:
    """Words for a reference generation: "the reference data of X", "the previous reference copy
    of X (recorded ...)", or "not the reference data of X"."""
    if generation is None:
        copies = reference_copies(dataset_id)
        return f"not the reference data of {dataset_id}" + ("" if copies else f" ({dataset_id} has no reference copy)")
    if generation == 0:
        return f"the reference data of {dataset_id}"
    copies = reference_copies(dataset_id)
    if generation >= len(copies):  # a claim made against a longer chain than today's
        return f"a reference copy of {dataset_id} no longer listed ({generation} back)"
    return f"an earlier reference copy of {dataset_id} ({generation} back: {copies[generation]['fingerprint']})"


def regeneration_difference(dataset_id: str, root: Path) -> str | None:
    """One line when a regenerated copy's bytes differ from the reference recording's, naming what
    differs in the environment and what follows; None when they agree or there is no reference."""
    ref = reference_of(dataset_id)
    if not ref:
        return None
    got = fingerprint(root)
    if got == ref["fingerprint"]:
        return None
    from graspbench.data.card import read_source
    from graspbench.utils.provenance import environment_differences

    here = read_source(root).get("recorded", {}).get("environment", {})
    if not ref.get("environment"):
        diffs = ["the reference recording kept none to compare with"]
    elif not here:
        diffs = ["this copy recorded none"]
    else:
        diffs = environment_differences(ref["environment"], here)
    env = "; ".join(diffs) or "no difference graspbench can see"
    if ref.get("content") and content_digest(root) == ref["content"]:
        return (
            f"{dataset_id}: regenerated fingerprint {got} differs from the reference recording's {ref['fingerprint']} "
            f"but its content is the same (content digest {ref['content']}): the same trials and values, encoded "
            f"by another parquet writer (environment: {env}); splits are the same, records pinned to "
            f"{ref['fingerprint']} cannot be verified byte for byte on this copy"
        )
    return (
        f"{dataset_id}: regenerated fingerprint {got} differs from the reference recording's {ref['fingerprint']} "
        f"(environment: {env}); records pinned to "
        f"{ref['fingerprint']} cannot be verified on this copy, and where trials held otherwise, tasks draw "
        f"other splits"
    )
