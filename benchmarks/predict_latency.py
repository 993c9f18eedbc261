"""Claims: per-grasp prediction latency from the raw final frame to a probability is under 1 ms for
every one-shot baseline (thesis: under 10 ms), and under 5 ms for the two-HMM classifier on a
100-frame sequence (thesis: under 50 ms); KLR's fit time grows near-linearly in n past the Nystroem
threshold.

Latency is measured per grasp: a fitted predictor is asked for one episode at a time (a one-episode
view of the dataset, so feature extraction from the raw frames is included), median over grasps.
The one-shot predictors are fitted on a synthetic dataset written by lerobot (the inputs' values do
not change the cost); the HMM on synthetic episodes of 100 frames. KLR fit times are taken at
n = 500, 2,000 and 8,000 on feature arrays with the thesis' layout; the exponent is the slope of
log(time) against log(n) between 2,000 and 8,000 (past the default threshold of 2,000).

    python benchmarks/predict_latency.py

Last line: ``oneshot_ms_max=... hmm_ms=... klr_growth=...``.
"""

from __future__ import annotations

import shutil
import statistics
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from baselines.adaboost import AdaBoostStability
from baselines.hmm import HMMStability
from baselines.klr import KernelLogisticRegression, KLRStability
from baselines.svm import SVMStability
from graspbench.data.synthetic import write_synthetic_dataset


def per_grasp_ms(predictor, ds, n: int = 60) -> float:
    times = []
    for i in range(n):
        one = ds[[i % len(ds)]]
        start = time.perf_counter()
        predictor.predict_proba(one)
        times.append(time.perf_counter() - start)
    return 1000 * statistics.median(times)


def main() -> None:
    warnings.simplefilter("ignore")
    work = Path(tempfile.mkdtemp(prefix="graspbench-latency-"))
    try:
        oneshot = write_synthetic_dataset(work / "oneshot", n_episodes=80, seed=0, frames=(3, 6))
        long = write_synthetic_dataset(work / "long", n_episodes=40, seed=1, frames=(100, 100))
        y, y_long = oneshot.labels, long.labels
        results = {}
        for name, est in (("adaboost", AdaBoostStability()), ("svm", SVMStability()), ("klr", KLRStability())):
            view = oneshot.restrict(est.modalities())
            est.fit(view, y)
            results[name] = per_grasp_ms(est, view)
        hmm = HMMStability()
        hmm_view = long.restrict(hmm.modalities())
        hmm.fit(hmm_view, y_long)
        hmm_ms = per_grasp_ms(hmm, hmm_view, n=40)

        rng = np.random.default_rng(0)
        fit_s = {}
        data = {}
        for n in (500, 2000, 8000):
            X = np.concatenate(
                [
                    rng.normal(size=(n, 30)),
                    rng.normal(0, 0.05, (n, 3)),
                    rng.normal(size=(n, 4)),
                    rng.uniform(0, 3, (n, 1)),
                ],
                axis=1,
            )
            X[:, 33:37] /= np.linalg.norm(X[:, 33:37], axis=1, keepdims=True)
            data[n] = X, (X[:, 0] + rng.normal(0, 1, n) > 0).astype(int)
        for backend in ("numpy", "torch"):
            for n, (X, yy) in data.items():
                start = time.perf_counter()
                # Threshold below 2000 so that 2000 and 8000 are both past it (exact at 2000 costs O(n^3)).
                KernelLogisticRegression(
                    sigma_t=5.0, sigma_p=0.05, sigma_o=4.0, nystroem_threshold=1999, backend=backend
                ).fit(X, yy)
                fit_s[backend, n] = time.perf_counter() - start
        X, yy = data[2000]
        start = time.perf_counter()
        KernelLogisticRegression(sigma_t=5.0, sigma_p=0.05, sigma_o=4.0).fit(X, yy)  # exact, n = threshold
        exact_2000 = time.perf_counter() - start
        growth = np.log(fit_s["numpy", 8000] / fit_s["numpy", 2000]) / np.log(4)
    finally:
        shutil.rmtree(work, ignore_errors=True)

    for name, ms in results.items():
        print(f"{name:9s} one-shot, raw final frame -> probability: {ms:.3f} ms per grasp (median)")
    print(f"hmm       100-frame sequence -> probability:        {hmm_ms:.3f} ms per grasp (median)")
    for backend in ("numpy", "torch"):
        print(
            f"klr fit ({backend}, Nystroem, 500 landmarks): "
            + ", ".join(f"n={n}: {fit_s[backend, n]:.2f} s" for n in data)
        )
    print(f"klr fit, exact Newton at n=2000 (numpy): {exact_2000:.2f} s")
    print(
        f"oneshot_ms_max={max(results.values()):.3f} hmm_ms={hmm_ms:.3f} klr_growth={growth:.3f} "
        + " ".join(f"{k}_ms={v:.3f}" for k, v in results.items())
        + " "
        + " ".join(f"klr_fit_s_{b}_{n}={s:.3f}" for (b, n), s in fit_s.items())
        + f" klr_exact_fit_s_2000={exact_2000:.3f}"
    )


if __name__ == "__main__":
    main()
