"""lerobot's per-episode statistics, the same numbers bit for bit, at a fraction of the cost.

lerobot 0.4.4's ``compute_episode_stats`` estimates each dimension's quantiles from a 5,000-bin
histogram (``RunningQuantileStats``): a ``np.histogram``, five ``np.cumsum`` over the bins and a
search, in Python, per dimension — about half of writing a graspbench episode (some 540
dimensions). For one batch those numbers follow from the sorted column alone: the cumulative
count at bin ``k`` is the number of values below the bin's upper edge, so the bin holding a
quantile is the first whose upper edge lies above the value of that rank, and the counts around
it are comparisons with the sorted column. This module computes them so for all columns at once,
with numpy's own ``linspace`` arithmetic evaluated at the edges it reads and lerobot's arithmetic
in lerobot's dtypes; images, videos and episodes of one frame go to lerobot's own function.
Written by hand because lerobot has no vectorised form; ``tests/recorders/test_batched_write.py``
holds it to ``compute_episode_stats`` bit for bit on recorded episodes and awkward columns.
"""

from __future__ import annotations

import numpy as np

BINS = 5000  # RunningQuantileStats' default num_quantile_bins


def episode_stats(episode: dict, features: dict, quantile_list: list[float] | None = None) -> dict:
    """What ``lerobot.datasets.compute_stats.compute_episode_stats(episode, features)`` returns."""
    from graspbench.data.lerobot_api import compute_episode_stats, default_quantiles

    quantiles = default_quantiles() if quantile_list is None else quantile_list
    out = {}
    for key, data in episode.items():
        dtype = features[key]["dtype"]
        if dtype == "string":
            continue
        # A column with NaN (an unobserved pose) goes to lerobot itself: its binned quantiles of
        # NaN are lerobot's own arithmetic, which no vectorised form needs to copy.
        if dtype in ("image", "video") or len(data) < 2 or not np.isfinite(np.asarray(data)).all():
            out.update(compute_episode_stats({key: data}, {key: features[key]}, quantile_list))
            continue
        out[key] = _vector_stats(np.asarray(data), quantiles)
    return out


class _Edges:
    """The bin edges ``np.linspace(start[i], stop[i], BINS + 1)`` of every column, computed only
    where they are read, with numpy's own arithmetic: edge k is ``k * step + start`` in the edges'
    dtype (``(k / BINS) * delta + start`` where a step is zero, numpy's path for gh-5437), the last
    edge is ``stop``."""

    def __init__(self, start: np.ndarray, stop: np.ndarray):
        self.dtype = np.result_type(start, stop, 1.0)
        self.start, self.stop = start.astype(self.dtype), stop.astype(self.dtype)
        self.delta = np.subtract(self.stop, self.start, dtype=self.dtype)
        self.step = self.delta / BINS
        self.zero = self.step == 0

    def at(self, k: np.ndarray) -> np.ndarray:
        kf = k.astype(self.dtype)
        edge = np.where(self.zero, kf / BINS * self.delta, kf * self.step) + self.start
        return np.where(k == BINS, self.stop, edge)

    def count_at_most(self, value: np.ndarray) -> np.ndarray:
        """Per column, how many edges are <= ``value`` (``searchsorted(edges, value, "right")``):
        guessed from the spacing, then moved to the exact edge."""
        span = np.where(self.zero, 1, self.step)
        guess = np.clip(np.floor((value - self.start) / span), 0, BINS).astype(np.int64)
        guess = np.where(self.zero, np.where(self.start <= value, BINS, 0), guess)
        for _ in range(16):
            down = (guess > 0) & (self.at(guess) > value)
            up = (guess < BINS) & (self.at(np.minimum(guess + 1, BINS)) <= value)
            if not (down.any() or up.any()):
                break
            guess = guess - down + up
        count = np.where(self.at(guess) <= value, guess + 1, 0)
        for i in np.flatnonzero(down | up):  # not settled (a denormal step): numpy's own edges
            edges = np.linspace(self.start[i], self.stop[i], BINS + 1)
            count[i] = np.searchsorted(edges, value[i], side="right")
        return count


def _vector_stats(array: np.ndarray, quantiles: list[float]) -> dict[str, np.ndarray]:
    batch = array.reshape(-1, 1) if array.ndim == 1 else array.reshape(-1, array.shape[-1])
    n = batch.shape[0]
    mean = np.mean(batch, axis=0)  # RunningQuantileStats' first update leaves these as they are
    mean_of_squares = np.mean(batch**2, axis=0)
    lo, hi = np.min(batch, axis=0), np.max(batch, axis=0)
    stats = {
        "min": lo.copy(),
        "max": hi.copy(),
        "mean": mean.copy(),
        "std": np.sqrt(np.maximum(0, mean_of_squares - mean**2)),
        "count": np.array([n]),
    }
    ranked = np.sort(batch, axis=0)
    edges = _Edges(lo - 1e-10, hi + 1e-10)  # each column's lerobot np.linspace, read where needed
    for q in quantiles:
        target = q * n
        # The bin holding the quantile is the first whose cumulative count (the values below its
        # upper edge; all n in the last bin) reaches the target: the first upper edge above the
        # value of rank ceil(target).
        value = ranked[max(int(np.ceil(target)), 1) - 1]
        zero = np.zeros(batch.shape[1], np.int64)
        idx = np.minimum(edges.count_at_most(value) - 1, BINS - 1) if target > 0 else zero
        low_edge, high_edge = edges.at(idx), edges.at(np.minimum(idx + 1, BINS))
        before = (ranked < low_edge).sum(axis=0).astype(float)
        upto = np.where(idx == BINS - 1, float(n), (ranked < high_edge).sum(axis=0))
        inside = upto - before
        fraction = (target - before) / np.where(inside == 0, 1, inside)
        interpolated = low_edge + fraction * (high_edge - low_edge)
        plain = (idx == 0) | (inside == 0)  # lerobot returns the bin's lower edge itself there
        # lerobot makes an array of per-dimension scalars: float64 once any is interpolated
        out = low_edge.copy() if plain.all() else np.where(plain, low_edge, interpolated)
        stats[f"q{int(q * 100):02d}"] = out
    if array.ndim == 1:  # lerobot keeps a scalar feature's statistics 1-D
        stats = {k: v if k == "count" else v.reshape(1) for k, v in stats.items()}
    return stats
