"""``graspbench publish``: push a validated dataset, with its card, to a Hugging Face Hub dataset repo.

The dataset is validated first, and given a card if it has none (graspbench's writer writes one;
an existing card is the author's and is uploaded as it is); the upload is
``huggingface_hub``'s ``create_repo`` + ``upload_folder``, then the tag LeRobot reads a dataset's
format version from (``v3.0``), as ``LeRobotDataset.push_to_hub`` does. Before any network: a
dataset that fails validation, a missing token or ``HF_HUB_OFFLINE`` is a one-line error.
"""

from __future__ import annotations

import os
from pathlib import Path

from graspbench.data.card import write_card
from graspbench.data.validate import validate
from graspbench.errors import DatasetError, GraspbenchError

IGNORE = ["*.recording/*", "*.writing/*", "*.tmp", ".cache/*"]


def publish(
    path: str | Path,
    repo_id: str,
    *,
    private: bool = False,
    token: str | None = None,
    message: str = "graspbench publish",
) -> str:
    """Upload ``path`` to the dataset repo ``repo_id``; returns the commit URL."""
    from huggingface_hub import HfApi, constants, get_token
    from huggingface_hub.errors import HfHubHTTPError, OfflineModeIsEnabled

    path = Path(path)
    problems = validate(path)
    if problems:
        raise DatasetError(f"{path}: not published, it fails validation: {problems[0]}")
    if constants.HF_HUB_OFFLINE:
        raise GraspbenchError(f"cannot publish {path} to {repo_id}: HF_HUB_OFFLINE is set")
    token = token or get_token()
    if not token:
        raise GraspbenchError(
            f"cannot publish {path} to {repo_id}: no Hugging Face token (`huggingface-cli login` or set HF_TOKEN)"
        )
    if not (path / "README.md").is_file():
        write_card(path, name=repo_id)
    from graspbench.data.lerobot_api import codebase_version

    api = HfApi(token=token)
    endpoint = os.environ.get("HF_ENDPOINT", constants.ENDPOINT)
    try:
        api.create_repo(repo_id, repo_type="dataset", private=private, exist_ok=True)
        commit = api.upload_folder(
            folder_path=path, repo_id=repo_id, repo_type="dataset", commit_message=message, ignore_patterns=IGNORE
        )
        api.create_tag(repo_id, tag=codebase_version(), repo_type="dataset", exist_ok=True)
    except OfflineModeIsEnabled:
        raise GraspbenchError(f"cannot publish {path} to {repo_id}: HF_HUB_OFFLINE is set") from None
    except HfHubHTTPError as exc:
        raise GraspbenchError(f"the Hub at {endpoint} refused {repo_id}: {str(exc).splitlines()[0]}") from None
    except OSError as exc:  # requests' ConnectionError is an OSError
        raise GraspbenchError(
            f"cannot reach the Hub at {endpoint} to publish {repo_id}: {type(exc).__name__}"
        ) from None
    return str(commit)


def publish_archive(path: str | Path, out: str | Path, *, dataset_id: str | None = None) -> dict:
    """Write the canonical archive of a validated dataset (``.tar.gz``) for an HTTP mirror, and the
    catalogue entry's ``source`` for it: the archive's sha256 and the dataset's content fingerprint.

    The members are in path order with fixed owners, modes and times, so the same dataset always
    gives the same archive bytes (and the same sha256). Recording side folders (``*.recording``)
    are left out.

    Parameters
    ----------
    path : str or Path
        The dataset root.
    out : str or Path
        The archive to write (``.tar.gz``); refused if it exists.
    dataset_id : str, optional
        The catalogue id the archive is for (the folder name inside it; default the root's name).

    Returns
    -------
    dict
        ``{"archive", "sha256", "fingerprint", "size_bytes", "source"}``; ``source`` is what a
        catalogue entry names (add the URL the archive is served from).
    """
    import gzip
    import hashlib
    import tarfile

    from graspbench.data.fingerprint import fingerprint

    path, out = Path(path), Path(out)
    problems = validate(path)
    if problems:
        raise DatasetError(f"{path}: not archived, it fails validation: {problems[0]}")
    if out.exists():
        raise DatasetError(f"{out}: already exists; graspbench never overwrites an archive")
    name = dataset_id or path.name
    tmp = out.with_name(out.name + ".tmp")
    with (
        open(tmp, "wb") as raw,
        gzip.GzipFile(filename="", fileobj=raw, mode="wb", mtime=0) as gz,  # no name, no time: the same bytes
        tarfile.open(fileobj=gz, mode="w", format=tarfile.PAX_FORMAT) as tar,
    ):
        for file in sorted(
            p for p in path.rglob("*") if p.is_file() and not any(x.endswith(".recording") for x in p.parts)
        ):
            info = tar.gettarinfo(str(file), arcname=f"{name}/{file.relative_to(path)}")
            info.uid = info.gid = 0
            info.uname = info.gname = ""
            info.mtime = 0
            info.mode = 0o644
            with open(file, "rb") as f:
                tar.addfile(info, f)
    tmp.replace(out)
    digest = hashlib.sha256(out.read_bytes()).hexdigest()
    return {
        "archive": str(out),
        "sha256": digest,
        "fingerprint": fingerprint(path),
        "size_bytes": out.stat().st_size,
        "source": {"url": "https://YOUR-MIRROR/" + out.name, "sha256": digest},
    }
