"""matplotlib for files: pyplot on the Agg backend, so figures render where there is no screen."""

from __future__ import annotations


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend (imported on first use: the CLI starts without it).

    Returns
    -------
    module
        ``matplotlib.pyplot``.
    """
    import matplotlib

    matplotlib.use("Agg")  # files only: no screen on the machines this runs on
    import matplotlib.pyplot as plt

    return plt
