"""graspbench download: real archives over a real HTTP server on loopback, file://, the Hub's offline cache."""

from __future__ import annotations

import hashlib
import io
import json
import os
import re
import subprocess
import sys
import tarfile
from pathlib import Path

import pytest

import graspbench
from graspbench.data.fingerprint import fingerprint
from graspbench.errors import DatasetError
from graspbench.hub.download import download
from graspbench.hub.fetch import fetch
from tests.conftest import tree_digest
from tests.graspbench.hub.loopback_server import LoopbackServer


def _tar_gz(root: Path, top: str = "grasps") -> bytes:
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        tar.add(root, arcname=top)
    return buf.getvalue()


@pytest.fixture(scope="module")
def archive(synthetic_root) -> bytes:
    return _tar_gz(synthetic_root)


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv("GRASPBENCH_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


@pytest.fixture
def server():
    with LoopbackServer() as s:
        yield s


def _catalogue(tmp_path, monkeypatch, **entry) -> None:
    path = tmp_path / "catalogue.json"
    path.write_text(json.dumps([{"name": "lab-grasps", "version": 1, "description": "test archive", **entry}]))
    monkeypatch.setenv("GRASPBENCH_CATALOGUE", str(path))


def _nothing_left(cache: Path, name: str = "lab-grasps-v1") -> None:
    datasets = cache / "datasets"
    assert not (datasets / name).exists()
    assert not list(datasets.glob("*.extracting")) if datasets.exists() else True
    downloads = cache / "downloads"
    assert not downloads.exists() or not [p for p in downloads.rglob("*") if p.is_file()]


def test_a_catalogued_archive_downloads_checks_and_is_then_served_offline(
    archive, synthetic_root, server, cache, tmp_path, monkeypatch
):
    server.files["/grasps.tar.gz"] = archive
    _catalogue(
        tmp_path,
        monkeypatch,
        source={"url": server.url + "/grasps.tar.gz", "sha256": hashlib.sha256(archive).hexdigest()},
        fingerprint=fingerprint(synthetic_root),
    )
    path = download("lab-grasps", progress=False)
    assert path == cache / "datasets" / "lab-grasps-v1"
    ds = graspbench.load(path)
    assert len(ds) == len(graspbench.load(synthetic_root)) and fingerprint(path) == fingerprint(synthetic_root)
    card = (path / "README.md").read_text()
    assert "kind: `downloaded`" in card and server.url in card
    assert [p.name for p in (cache / "downloads").rglob("*") if p.is_file()] == []  # archive dropped once extracted

    server.stop()
    before = len(server.log)
    assert download("lab-grasps", progress=False) == path
    assert len(graspbench.load("lab-grasps")) == len(ds)  # load(NAME) reads the cache
    assert len(server.log) == before, "the second download touched the network"


def test_load_by_name_downloads_on_first_use(archive, server, cache, tmp_path, monkeypatch):
    server.files["/grasps.tar.gz"] = archive
    _catalogue(
        tmp_path,
        monkeypatch,
        source={"url": server.url + "/grasps.tar.gz", "sha256": hashlib.sha256(archive).hexdigest()},
    )
    assert len(graspbench.load("lab-grasps-v1")) == 36
    assert len(server.log) == 1


def test_a_connection_dropped_half_way_is_resumed_with_a_range_request(archive, server, cache):
    server.files["/grasps.tar.gz"] = archive
    server.drops["/grasps.tar.gz"] = 1
    path = download(server.url + "/grasps.tar.gz", progress=False)
    assert len(graspbench.load(path)) == 36
    ranges = [r for _, _, r in server.log]
    assert ranges[0] is None and ranges[1] == f"bytes={len(archive) // 2}-", server.log


def test_a_download_cut_off_resumes_in_the_next_run(archive, server, cache, tmp_path):
    server.files["/grasps.tar.gz"] = archive
    server.drops["/grasps.tar.gz"] = 1
    dest = tmp_path / "dl" / "grasps.tar.gz"
    with pytest.raises(DatasetError, match="cut off after .* run the download again to resume"):
        fetch(server.url + "/grasps.tar.gz", dest, retries=0, progress=False)
    part = dest.with_name("grasps.tar.gz.part")
    assert not dest.exists() and part.stat().st_size == len(archive) // 2
    fetch(server.url + "/grasps.tar.gz", dest, sha256=hashlib.sha256(archive).hexdigest(), retries=0, progress=False)
    assert dest.read_bytes() == archive and not part.exists()
    assert server.log[-1][2] == f"bytes={len(archive) // 2}-"


def test_a_corrupt_archive_is_rejected_and_nothing_is_left(archive, server, cache, tmp_path, monkeypatch):
    corrupt = bytearray(archive)
    corrupt[len(corrupt) // 2] ^= 0xFF
    server.files["/grasps.tar.gz"] = bytes(corrupt)
    _catalogue(
        tmp_path,
        monkeypatch,
        source={"url": server.url + "/grasps.tar.gz", "sha256": hashlib.sha256(archive).hexdigest()},
    )
    with pytest.raises(DatasetError, match="sha256 .* does not match .* deleted"):
        download("lab-grasps", progress=False)
    _nothing_left(cache)

    # Without a checksum to catch it, extraction does; the half-extracted folder goes too.
    truncated = archive[: len(archive) * 2 // 3]
    server.files["/truncated.tar.gz"] = truncated
    with pytest.raises(DatasetError, match="not a readable tar or zip archive"):
        download(server.url + "/truncated.tar.gz", progress=False)
    assert not list((cache / "datasets").glob("*")) if (cache / "datasets").exists() else True
    _nothing_left(cache)


def test_a_fingerprint_mismatch_leaves_no_dataset(archive, server, cache, tmp_path, monkeypatch):
    server.files["/grasps.tar.gz"] = archive
    _catalogue(tmp_path, monkeypatch, source={"url": server.url + "/grasps.tar.gz"}, fingerprint="0" * 16)
    with pytest.raises(DatasetError, match="fingerprint .* does not match the catalogue's 0000"):
        download("lab-grasps", progress=False)
    _nothing_left(cache)


def _evil(kind: str) -> bytes:
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        info = tarfile.TarInfo("grasps/meta/info.json")
        info.size = 2
        tar.addfile(info, io.BytesIO(b"{}"))
        if kind == "traversal":
            info = tarfile.TarInfo("grasps/../../evil.txt")
            info.size = 4
            tar.addfile(info, io.BytesIO(b"evil"))
        else:
            info = tarfile.TarInfo("grasps/passwd")
            info.type, info.linkname = tarfile.SYMTYPE, "../../../../etc/passwd"
            tar.addfile(info)
    return buf.getvalue()


@pytest.mark.parametrize("kind, message", [("traversal", "outside the dataset folder"), ("symlink", "points outside")])
def test_an_archive_reaching_outside_its_folder_is_rejected(kind, message, server, cache):
    server.files["/evil.tar.gz"] = _evil(kind)
    with pytest.raises(DatasetError, match=message):
        download(server.url + "/evil.tar.gz", progress=False)
    assert not (cache / "evil.txt").exists() and not (cache.parent / "evil.txt").exists()
    assert not (cache / "datasets").exists() or not list((cache / "datasets").iterdir())


def test_a_file_url_and_a_target_folder(archive, cache, tmp_path):
    (tmp_path / "grasps.tar.gz").write_bytes(archive)
    path = download((tmp_path / "grasps.tar.gz").as_uri(), to=tmp_path / "mine", progress=False)
    assert path == tmp_path / "mine" and len(graspbench.load(path)) == 36


def test_bad_specs_are_one_line_errors(cache, tmp_path):
    with pytest.raises(DatasetError, match="not a catalogued dataset, a URL"):
        download("no such thing", progress=False)
    with pytest.raises(DatasetError, match="not published yet; .*--regenerate"):
        download("sim-hierarchy", progress=False)
    (tmp_path / "occupied").mkdir()
    (tmp_path / "occupied" / "notes.txt").write_text("mine")
    with pytest.raises(DatasetError, match="exists and is not a dataset"):
        download((tmp_path / "x.tar.gz").as_uri(), to=tmp_path / "occupied", progress=False)
    assert (tmp_path / "occupied" / "notes.txt").read_text() == "mine"


def _hub_cache(hub: Path, repo: str, dataset: Path) -> str:
    """A Hub cache as huggingface_hub lays it out: blobs, a snapshot of symlinks, refs/main."""
    commit = hashlib.sha1(repo.encode()).hexdigest()
    folder = hub / f"datasets--{repo.replace('/', '--')}"
    for path in sorted(dataset.rglob("*")):
        if path.is_file():
            data = path.read_bytes()
            blob = folder / "blobs" / hashlib.sha256(data).hexdigest()
            blob.parent.mkdir(parents=True, exist_ok=True)
            blob.write_bytes(data)
            link = folder / "snapshots" / commit / path.relative_to(dataset)
            link.parent.mkdir(parents=True, exist_ok=True)
            link.symlink_to(os.path.relpath(blob, link.parent))
    (folder / "refs").mkdir()
    (folder / "refs" / "main").write_text(commit)
    return commit


def _cli(*args, env):
    return subprocess.run(
        [sys.executable, "-m", "graspbench.cli.main", *args],
        capture_output=True,
        text=True,
        env={**os.environ, **env},
        timeout=300,
    )


def test_the_hub_path_runs_from_huggingface_hubs_offline_cache(synthetic_root, tmp_path):
    hub = tmp_path / "hf" / "hub"
    commit = _hub_cache(hub, "lab/grasps", synthetic_root)
    env = {"HF_HOME": str(tmp_path / "hf"), "HF_HUB_OFFLINE": "1", "GRASPBENCH_CACHE": str(tmp_path / "cache")}
    done = _cli("download", "lab/grasps", "--no-progress", env=env)
    assert done.returncode == 0, done.stderr
    path = Path(done.stdout.strip().splitlines()[-1])
    assert path == hub / "datasets--lab--grasps" / "snapshots" / commit
    ds = graspbench.load(path)
    assert len(ds) == 36 and fingerprint(path) == fingerprint(synthetic_root)

    copied = _cli("download", "hf://lab/grasps", "--to", str(tmp_path / "copy"), "--no-progress", env=env)
    assert copied.returncode == 0, copied.stderr
    assert fingerprint(tmp_path / "copy") == fingerprint(synthetic_root)
    assert "hf://lab/grasps" in (tmp_path / "copy" / "meta" / "graspbench_source.json").read_text()

    catalogue = tmp_path / "catalogue.json"
    catalogue.write_text(
        json.dumps(
            [
                {
                    "name": "lab-hub",
                    "version": 1,
                    "description": "on the Hub",
                    "source": {"hub": "lab/grasps", "revision": "main"},
                }
            ]
        )
    )
    listed = _cli("datasets", env={**env, "GRASPBENCH_CATALOGUE": str(catalogue)})
    assert listed.returncode == 0 and re.search(r"lab-hub-v1 .* cached\n  hf://lab/grasps@main", listed.stdout), (
        listed.stdout
    )

    missing = _cli("download", "lab/elsewhere", env=env)
    assert missing.returncode == 2 and "not in the local Hub cache" in missing.stderr
    assert len(missing.stderr.strip().splitlines()) == 1


def test_publish_stops_with_a_clear_error_and_changes_nothing(synthetic_root, dataset_copy, tmp_path):
    before = tree_digest(dataset_copy)
    no_token = _cli(
        "publish", str(dataset_copy), "--repo-id", "lab/grasps", env={"HF_HOME": str(tmp_path / "hf"), "HF_TOKEN": ""}
    )
    assert no_token.returncode == 2 and "no Hugging Face token" in no_token.stderr
    offline = _cli(
        "publish", str(dataset_copy), "--repo-id", "lab/grasps", env={"HF_HUB_OFFLINE": "1", "HF_TOKEN": "hf_x"}
    )
    assert offline.returncode == 2 and "HF_HUB_OFFLINE is set" in offline.stderr
    with LoopbackServer() as hub:  # as far as the network: the Hub API's first request arrives and is refused
        hub.status = 503
        refused = _cli(
            "publish",
            str(dataset_copy),
            "--repo-id",
            "lab/grasps",
            env={"HF_ENDPOINT": hub.url, "HF_TOKEN": "hf_x", "HF_HUB_OFFLINE": "0"},
        )
    assert refused.returncode == 2 and f"the Hub at {hub.url} refused lab/grasps" in refused.stderr, refused.stderr
    assert ("POST", "/api/repos/create", None) in hub.log
    assert tree_digest(dataset_copy) == before

    (dataset_copy / "meta" / "info.json").write_text("{")
    broken = _cli("publish", str(dataset_copy), "--repo-id", "lab/grasps", env={"HF_TOKEN": "hf_x"})
    assert broken.returncode == 2 and "fails validation" in broken.stderr


def test_the_catalogue_lists_entries_and_refuses_a_name_defined_twice(tmp_path, monkeypatch, capsys):
    from graspbench.cli.main import main

    monkeypatch.setenv("GRASPBENCH_CACHE", str(tmp_path / "empty-cache"))  # not this machine's own cache
    assert main(["datasets"]) == 0
    assert "sim-hierarchy-v1" in capsys.readouterr().out
    assert main(["info", "sim-hierarchy"]) == 0
    assert "not downloaded" in capsys.readouterr().out
    _catalogue(tmp_path, monkeypatch, name="sim-hierarchy")
    assert main(["datasets"]) == 2
    assert "sim-hierarchy-v1 is already defined by graspbench" in capsys.readouterr().err
    (tmp_path / "catalogue.json").write_text('[{"name": "x"}]')
    assert main(["datasets"]) == 2
    assert "catalogue.json: not a dataset entry" in capsys.readouterr().err
