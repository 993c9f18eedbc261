"""Progress bars that show on a terminal only.

tqdm redraws its bar with carriage returns; written to a file or a pipe (a log, CI) those become
one line of thousands of characters. Every bar of graspbench and its rooms is made here, shown when
asked for and when stderr is a terminal (tqdm's ``disable=None``), silent otherwise.
"""

from __future__ import annotations


def progress_bar(iterable=None, *, enabled: bool = True, **options):
    """A :class:`tqdm.tqdm` over ``iterable`` (or a manual one), shown when ``enabled`` and stderr is a terminal."""
    from tqdm import tqdm

    return tqdm(iterable, disable=None if enabled else True, **options)
