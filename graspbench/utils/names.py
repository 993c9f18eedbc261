""" "Did you mean" hints for a mistyped name (a task, a dataset, a predictor, a class)."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """``"; did you mean 'a' or 'b'?"`` for the known names closest to ``name`` (difflib's ratio of at
    least 0.6, at most three), or ``""`` when none is close.

    >>> did_you_mean("sim-hierarchy-L9", ["sim-hierarchy-L1", "sim-hierarchy-L2-box", "sim-pose-touch"])
    "; did you mean 'sim-hierarchy-L1' or 'sim-hierarchy-L2-box'?"
    >>> did_you_mean("zzz", ["adaboost", "svm"])
    ''
    """
    close = difflib.get_close_matches(name, sorted(set(known)), n=3, cutoff=0.6)
    if not close:
        return ""
    quoted = [repr(c) for c in close]
    return (
        "; did you mean "
        + (" or ".join(quoted) if len(quoted) < 3 else ", ".join(quoted[:-1]) + " or " + quoted[-1])
        + "?"
    )
