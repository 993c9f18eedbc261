"""The leaderboard room: accepting, isolating, scoring, signing, verifying and rendering submissions,
and the records it has filed.

Code: :mod:`leaderboard.submit` (the trusted scoring side of a submission), :mod:`leaderboard.ingest`
(the ingestion program the submission runs in), :mod:`leaderboard.sandbox` (bubblewrap),
:mod:`leaderboard.signing` (digests and Ed25519 signatures), :mod:`leaderboard.audit` (``verify``,
``rescore``), :mod:`leaderboard.site` (the static page), :mod:`leaderboard.refresh` (the maintainers'
shipped records), and the commands ``submit`` and ``leaderboard`` (:mod:`leaderboard.commands`).

Data, beside the code::

    leaderboard/keys.json                                   the public keys this leaderboard trusts
    leaderboard/records/<task>-v<N>/<predictor>-<version>.json.gz   the filed, signed records
    leaderboard/tasks/<task>-v<N>.json                      definitions of tasks graspbench does not ship

Imports graspbench only; graspbench finds its commands through entry points.
"""

from pathlib import Path as _Path

# The shipped records' folder: `submit` never files there by default, and there only records on the
# reference data of their task's dataset (graspbench/hub/references.json).
SHIPPED_BOARD = _Path(__file__).resolve().parent


def is_shipped_board(folder) -> bool:
    """Whether ``folder`` is the shipped leaderboard's folder (this package's own) or inside it."""
    folder = _Path(folder).resolve()
    return folder == SHIPPED_BOARD or SHIPPED_BOARD in folder.parents
