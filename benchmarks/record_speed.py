"""Claims: the PyBullet recorder, at the contact-accurate settings (dt = 1/500 s, 50 solver
iterations), with tactile frames and writing to disk, runs at least 2.5 trials/s per core and at
least 80% of the physics-only rate of the same trials; two workers run at least 1.8x one; end to
end (trials, then the batched dataset write) at least 0.8 of the trial phase alone, the write at
most 20 % of the trial phase's time.

Measured side by side in one run on the same trials (sim-hierarchy, seed 0, trials 0..N-1):

- physics only: the trials without tactile sensing, tracker or frames, in this process;
- recorded: the recorder's own path in this process: trials with 50 Hz tactile frames,
  checkpointed to disk, then written into a LeRobot dataset in one batch
  (``GraspDatasetWriter.batched``) and validated; ``trials_per_s`` = N / (trial time + write
  time); importing lerobot (several seconds, once per recording) happens before the clock and is
  printed on its own;
- the same checkpoints written episode by episode through lerobot's ``save_episode`` alone (the
  same bytes: the fingerprints are compared), for the write's speed-up;
- two workers: the same checkpointed trials on a pool of two processes (spawned and warmed up
  before timing), against the one-process trial time.

    python benchmarks/record_speed.py [--trials 24]

Last line: ``trials_per_s=... physics_ratio=... two_worker_speedup=...`` plus the parts.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from multiprocessing import get_context
from pathlib import Path

from graspbench.data.fingerprint import fingerprint
from graspbench.rigs import RecordRequest
from recorders.pybullet_rig.config import PyBulletRigConfig
from recorders.pybullet_rig.recipes import get_recipe
from recorders.pybullet_rig.recorder import _write, run_and_save, simulate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=24)
    args = parser.parse_args()
    n = args.trials
    recipe = get_recipe("sim-hierarchy-v1")
    physics_only = replace(recipe.settings, sense=False)
    work = Path(tempfile.mkdtemp(prefix="graspbench-record-speed-"))
    try:
        simulate(recipe, 0, 0)  # load pybullet and build meshes before any clock starts
        start = time.perf_counter()
        import lerobot.datasets.lerobot_dataset  # noqa: F401  (once per recording, not per trial)

        t_import = time.perf_counter() - start

        start = time.perf_counter()
        for i in range(n):
            simulate(recipe, 0, i, settings=physics_only)
        t_physics = time.perf_counter() - start

        one = work / "one"
        one.mkdir()
        start = time.perf_counter()
        labels = [run_and_save(recipe, 0, i, str(one))[1] for i in range(n)]
        t_trials = time.perf_counter() - start

        request = RecordRequest(out=work / "dataset", progress=False)
        start = time.perf_counter()
        _write(work / "dataset", list(range(n)), one, recipe, request, PyBulletRigConfig())
        t_write = time.perf_counter() - start
        start = time.perf_counter()
        _write(work / "per-episode", list(range(n)), one, recipe, request, PyBulletRigConfig(), batched=False)
        t_write_each = time.perf_counter() - start
        same_bytes = fingerprint(work / "dataset") == fingerprint(work / "per-episode")

        two = work / "two"
        two.mkdir()
        with ProcessPoolExecutor(2, mp_context=get_context("spawn")) as pool:
            list(pool.map(run_and_save, [recipe] * 2, [0, 0], [n, n + 1], [str(work)] * 2))  # warm-up
            start = time.perf_counter()
            list(pool.map(run_and_save, [recipe] * n, [0] * n, range(n), [str(two)] * n))
            t_two = time.perf_counter() - start
    finally:
        shutil.rmtree(work, ignore_errors=True)

    physics_rate = n / t_physics
    recorded_rate = n / (t_trials + t_write)
    print(f"{n} trials of {recipe.id} (seed 0): {labels.count('stable')} stable, {labels.count('unstable')} unstable")
    print(f"physics only:                     {t_physics:7.2f} s  {physics_rate:.2f} trials/s")
    print(f"trials with tactile + checkpoint: {t_trials:7.2f} s  {n / t_trials:.2f} trials/s")
    print(f"batched dataset write + validate: {t_write:7.2f} s  {n / t_write:.2f} episodes/s")
    print(
        f"per-episode save_episode write:   {t_write_each:7.2f} s  {n / t_write_each:.2f} episodes/s "
        f"({'the same bytes' if same_bytes else 'OTHER BYTES'})"
    )
    print(f"two workers, trials + checkpoint: {t_two:7.2f} s  {n / t_two:.2f} trials/s")
    print(f"importing lerobot (once per run, not counted above): {t_import:.2f} s")
    print(
        f"trials_per_s={recorded_rate:.3f} physics_ratio={recorded_rate / physics_rate:.3f} "
        f"two_worker_speedup={t_trials / t_two:.3f} trial_phase_per_s={n / t_trials:.3f} "
        f"sensing_ratio={t_physics / t_trials:.3f} "
        f"physics_trials_per_s={physics_rate:.3f} write_episodes_per_s={n / t_write:.3f} "
        f"end_to_end_ratio={t_trials / (t_trials + t_write):.3f} write_share={t_write / t_trials:.3f} "
        f"batched_write_speedup={t_write_each / t_write:.3f} same_bytes={same_bytes} trials={n}"
    )


if __name__ == "__main__":
    main()
