"""``graspbench record --rig pybullet``: run trials in parallel, survive interruption, write the dataset.

Every finished trial is checkpointed at once as ``<out>.recording/trials/<index>.npz`` (written to a
temporary name and renamed, so a kill leaves either a whole trial or none). Trials are numbered
and fully determined by (recipe, seed, index), so workers may finish them in any order and
``--resume`` re-runs exactly the missing ones. Selection only ever looks at the longest run of
consecutive finished indices, so the kept episodes do not depend on the number of workers or on
interruptions: unbalanced keeps trials ``0..N-1``; balanced keeps the first N/2 stable and N/2
unstable trials in index order. Trials in which the hand never touched the object are not kept.
When the selection is complete the dataset is written through lerobot in index order into a
temporary folder, validated, and renamed to ``--out``; then the checkpoints are removed.

Trials run in this process (``--workers 1``), in a local process pool, or on a Dask cluster
(``--scheduler tcp://HOST:PORT``).
"""

from __future__ import annotations

import contextlib
import itertools
import json
import logging
import os
import shutil
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, replace
from multiprocessing import get_context
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from graspbench.data import contacts, lift_poses, under_load
from graspbench.data.validate import validate
from graspbench.data.writer import EpisodeMeta, GraspDatasetWriter
from graspbench.errors import DatasetError, GraspbenchError
from graspbench.rigs import RecordRequest, work_folder
from graspbench.utils.provenance import recording_environment
from recorders.pybullet_rig import kernels
from recorders.pybullet_rig.recipes import FILE_SUFFIXES, Recipe, get_recipe
from recorders.pybullet_rig.sim_hand import hand_description
from recorders.pybullet_rig.strategies import plan_grasp

if TYPE_CHECKING:  # the config imports this module when it records
    from recorders.pybullet_rig.config import PyBulletRigConfig

log = logging.getLogger(__name__)
DEFAULT_RECIPE = "sim-hierarchy-v3"  # pinned: most current tasks' dataset (60 balanced episodes: 41 s, 2 workers)
_CLIENT: dict[str, int] = {}


def _client(gui: bool = False) -> int:
    import pybullet as p

    key = "gui" if gui else "direct"
    if key not in _CLIENT:
        _CLIENT[key] = p.connect(p.GUI if gui else p.DIRECT)
    return _CLIENT[key]


def simulate(recipe: Recipe, seed: int, index: int, *, gui: bool = False, settings=None, perturb_m: float = 0.0):
    """Run trial ``index`` of ``recipe`` with ``seed``; returns the :class:`TrialResult`.

    ``perturb_m`` moves the planned wrist by that much along x before the trial starts: the chaos
    ceiling's perturbation (:mod:`recorders.pybullet_rig.hold_rates`), a recording never sets it."""
    import dataclasses

    import pybullet as p

    from recorders.pybullet_rig.trial import run_trial

    obj, strategy, rng = recipe.trial(index, seed)
    plan = plan_grasp(
        strategy, obj, obj.mesh().vertices, rng, trial_round=recipe.round(index), options=recipe.options.get(strategy)
    )
    if perturb_m:
        plan = dataclasses.replace(plan, wrist_position=np.asarray(plan.wrist_position, float) + [perturb_m, 0.0, 0.0])
    settings = settings or recipe.settings
    trial_seed = int(seed) * 1_000_003 + index
    if recipe.variation is None:
        return run_trial(p, _client(gui), obj, plan, settings, rng=rng, seed=trial_seed)
    # The plan above was made for the nominal object at the nominal pose; the trial runs on this
    # trial's physics, where the object really lies (recorders.pybullet_rig.variation).
    physics = recipe.variation.sample(trial_seed, recipe.combos[index % len(recipe.combos)][0])
    position, orientation = physics.placement(plan.object_orientation)
    torques = physics.torques(settings.torques)  # commanded: the episode stores them
    result = run_trial(
        p,
        _client(gui),
        physics.object(obj, orientation),
        plan,
        dataclasses.replace(settings, torques=physics.delivered(torques)),
        rng=rng,
        seed=trial_seed,
        object_orientation=orientation,
        object_position=position,
    )
    result.physics = physics.to_dict()
    result.meta = dataclasses.replace(result.meta, grip_torque=np.asarray(torques, np.float32))
    return result


def _save(path: Path, result) -> None:
    frames = result.frames
    arrays = {f"tactile.{pad}": np.stack([f["tactile"][pad] for f in frames]) for pad in frames[0]["tactile"]}
    for key in ("state", "wrist_pose", "object_pose", "action"):
        arrays[key] = np.stack([np.asarray(f[key], np.float32) for f in frames])
    arrays.update({f"felt.{k}": v for k, v in contacts.encode(result.felt).items()})
    arrays.update({f"lift.{k}": np.asarray(v, np.float64) for k, v in result.lift_poses.items()})
    # under load (v4): kept apart from the pre-lift frames; a teleoperated trial has none
    loaded = [f for f in getattr(result, "load_frames", ()) if f]
    if loaded:
        arrays.update(
            {f"load.tactile.{pad}": np.stack([f["tactile"][pad] for f in loaded]) for pad in loaded[0]["tactile"]}
        )
        arrays["load.state"] = np.stack([np.asarray(f["state"], np.float32) for f in loaded])
        arrays["load.phase"] = np.array([f["phase"] for f in loaded])
    if getattr(result, "physics", None):
        arrays["physics"] = np.array(json.dumps(result.physics))
    meta = {k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v) for k, v in asdict(result.meta).items()}
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as fh:
        np.savez(fh, meta=json.dumps(meta), analytic_stable=result.analytic_stable, contact=result.contact, **arrays)
        fh.flush()
        os.fsync(fh.fileno())
    tmp.replace(path)


def _load_frames(z) -> list[dict]:
    """The under-load frames of a checkpoint (none before v4)."""
    if "load.state" not in z.files:
        return []
    tactile = {k[len("load.tactile.") :]: z[k] for k in z.files if k.startswith("load.tactile.")}
    state, phase = z["load.state"], z["load.phase"]
    return [
        {"phase": str(phase[t]), "state": state[t], "tactile": {pad: arr[t] for pad, arr in tactile.items()}}
        for t in range(len(state))
    ]


def load_trial(path: Path) -> tuple[list[dict], EpisodeMeta, dict]:
    with np.load(path) as z:
        meta = json.loads(str(z["meta"]))
        # each z[key] inflates the whole array from the zip again: read every array once
        tactile = {k[len("tactile.") :]: z[k] for k in z.files if k.startswith("tactile.")}
        series = {key: z[key] for key in ("state", "wrist_pose", "object_pose", "action")}
        extra = {
            "analytic_stable": bool(z["analytic_stable"]),
            "contact": bool(z["contact"]),
            "felt": {k[len("felt.") :]: z[k] for k in z.files if k.startswith("felt.")},
            "lift_poses": {k[len("lift.") :]: z[k] for k in z.files if k.startswith("lift.")},
            "physics": json.loads(str(z["physics"])) if "physics" in z.files else {},
            "load_frames": _load_frames(z),
        }
    frames = [
        {"tactile": {pad: arr[t] for pad, arr in tactile.items()}, **{key: arr[t] for key, arr in series.items()}}
        for t in range(len(series["state"]))
    ]
    return frames, EpisodeMeta(**meta), extra


def run_and_save(recipe: Recipe, seed: int, index: int, trials_dir: str) -> tuple[int, str, bool, float]:
    """Worker entry point: one trial, checkpointed. Returns (index, label, contact, seconds)."""
    kernels.require()
    start = time.perf_counter()
    try:
        result = simulate(recipe, seed, index)
    except Exception as exc:  # a physics failure skips this trial instead of stalling the recording
        Path(trials_dir, f"{index:07d}.failed").write_text(f"{type(exc).__name__}: {exc}\n")
        return index, "failed", False, time.perf_counter() - start
    _save(Path(trials_dir, f"{index:07d}.npz"), result)
    return index, result.meta.label, result.contact, time.perf_counter() - start


def _scan(trials: Path) -> dict[int, str]:
    """Finished trials: index -> label, or "skip" for failed or contact-free trials."""
    done: dict[int, str] = {}
    for path in trials.glob("*.failed"):
        done[int(path.stem)] = "skip"
    for path in trials.glob("*.npz"):
        try:
            with np.load(path) as z:
                done[int(path.stem)] = json.loads(str(z["meta"]))["label"] if bool(z["contact"]) else "skip"
        except Exception:  # a checkpoint cut short by a crash of the disk, not of us: redo it
            path.unlink()
    return done


def quotas(groups: list[tuple], n: int) -> dict[tuple, dict[str, int]]:
    """Stable and unstable episodes each balance group keeps: n/2 pairs shared out in group order."""
    pairs, extra = divmod(n // 2, len(groups))
    out = {g: {"stable": pairs + (i < extra), "unstable": pairs + (i < extra)} for i, g in enumerate(groups)}
    out[groups[0]]["stable"] += n % 2
    return out


def select(done: dict[int, str], n: int, balanced: bool, group=None, groups=((),)) -> tuple[list[int] | None, int]:
    """Kept indices once the selection is complete (else None), and the length of the finished prefix.

    ``group(index)`` names the balance group of a trial among ``groups`` (default: one for all).
    """
    prefix = 0
    while prefix in done:
        prefix += 1
    if not balanced:
        kept = [i for i in range(prefix) if done[i] != "skip"][:n]
        return (kept if len(kept) == n else None), prefix
    group = group or (lambda i: ())
    need = quotas(list(groups), n)
    picked = {g: {"stable": [], "unstable": []} for g in need}
    for i in range(prefix):
        label, g = done[i], group(i)
        if label in picked[g] and len(picked[g][label]) < need[g][label]:
            picked[g][label].append(i)
    complete = all(len(picked[g][k]) == need[g][k] for g in need for k in need[g])
    return (sorted(i for g in picked.values() for k in g.values() for i in k) if complete else None), prefix


def _next_batch(
    done: dict[int, str], n: int, balanced: bool, prefix: int, width: int, group=None, groups=((),)
) -> list[int]:
    if balanced:
        group = group or (lambda i: ())
        need = quotas(list(groups), n)
        size = width
        for g, quota in need.items():
            mine = [done[i] for i in range(prefix) if group(i) == g]
            share = max(len(mine) / max(prefix, 1), 1 / (4 * len(need))) if prefix >= 8 else 1 / len(need)
            counts = {k: mine.count(k) for k in quota}
            deficit = max(quota[k] - counts[k] for k in quota)
            rate = min(max(counts[k] / max(len(mine), 1), 0.05) for k in quota) if len(mine) >= 8 else 0.5
            size = max(size, int(np.ceil(deficit / rate / share)))
        size = int(np.clip(size, width, 20 * width))
    else:
        size = max(n - sum(done[i] != "skip" for i in range(prefix)), width)
    batch, i = [], prefix
    while len(batch) < size:
        if i not in done:
            batch.append(i)
        i += 1
    return batch


def group_indices(recipe: Recipe, g: tuple, start: int = 0):
    """The trial indices of balance group ``g``, in order (a group's combinations recur every round)."""
    n = len(recipe.combos)
    members = [c for c in range(n) if recipe.group(c) == g]
    k = start
    while True:
        for c in members:
            yield k * n + c
        k += 1


def select_per_group(done: dict[int, str], n: int, recipe: Recipe, groups: list[tuple]):
    """The per-group selection (a recipe's ``selection = "per_group"``): within every balance group,
    its first quota of stable and of unstable trials in the group's own index order, looking only at
    the group's finished prefix. Kept indices once every group is complete (else None), and per
    group (its finished prefix length, whether it is complete).

    Like the whole-recording prefix it does not depend on workers or interruptions, but a group
    that rarely fails (or holds) no longer holds every other group's trials back.
    """
    need = quotas(list(groups), n)
    kept, state = [], {}
    for g in need:
        picked = {"stable": [], "unstable": []}
        walked = 0
        for i in group_indices(recipe, g):
            if i not in done:
                break
            walked += 1
            label = done[i]
            if label in picked and len(picked[label]) < need[g][label]:
                picked[label].append(i)
            if all(len(picked[k]) == need[g][k] for k in picked):
                break
        full = all(len(picked[k]) == need[g][k] for k in picked)
        state[g] = (walked, full)
        kept += picked["stable"] + picked["unstable"]
    complete = all(full for _, full in state.values())
    return (sorted(kept) if complete else None), state


def _next_batch_per_group(done, n, recipe, groups, state, width) -> list[int]:
    """The next trials of every incomplete group: about as many as its deficit needs at its rates."""
    need = quotas(list(groups), n)
    batch = []
    for g, (walked, full) in state.items():
        if full:
            continue
        mine = [done[i] for i in itertools.islice(group_indices(recipe, g), walked)]
        deficit = max(need[g][k] - mine.count(k) for k in need[g])
        rate = min(max(mine.count(k) / max(len(mine), 1), 0.05) for k in need[g]) if len(mine) >= 8 else 0.5
        size = int(np.clip(np.ceil(deficit / rate), 2, 4 * width))
        added = 0
        for i in itertools.islice(group_indices(recipe, g), walked, None):
            if added >= size:
                break
            if i not in done:
                batch.append(i)
                added += 1
    return sorted(batch)


class _Progress:
    """trials/s and the running label balance; the total is open (balanced runs stop when both classes are full)."""

    def __init__(self, enabled: bool):
        from graspbench.utils.progress import progress_bar

        self.bar = progress_bar(unit="trial", desc="trials", enabled=enabled, dynamic_ncols=True)
        self.start, self.ran = time.perf_counter(), 0

    def update(self, done: dict[int, str]) -> None:
        self.ran += 1
        labels = list(done.values())
        rate = self.ran / max(time.perf_counter() - self.start, 1e-9)
        self.bar.set_postfix_str(
            f"{rate:.2f} trials/s, stable {labels.count('stable')}, unstable "
            f"{labels.count('unstable')}, skipped {labels.count('skip')}",
            refresh=False,
        )
        self.bar.update()

    def close(self) -> None:
        self.bar.close()


def effective_recipe(request: RecordRequest, config: PyBulletRigConfig) -> Recipe:
    try:
        recipe = get_recipe(config.recipe or DEFAULT_RECIPE)
    except (KeyError, ValueError) as exc:
        raise DatasetError(str(exc).strip("'\"")) from None
    files = [o for o in request.objects if o.lower().endswith(FILE_SUFFIXES)]
    if files:  # the user's own objects: every file at every scale with every strategy asked for
        missing = [f for f in files if not Path(f).is_file()]
        if missing:
            raise DatasetError(f"{missing[0]}: no such object file")
        combos = [
            (str(Path(f).resolve()), s, st)
            for st in (config.strategies or ("spherical",))
            for s in (config.scales or (1.0,))
            for f in files
        ]
        return replace(recipe, name=f"{recipe.name}+files", combos=tuple(combos))
    if request.objects or config.scales or config.strategies:
        combos = [
            c
            for c in recipe.combos
            if (not request.objects or c[0] in request.objects)
            and (not config.scales or c[1] in config.scales)
            and (not config.strategies or c[2] in config.strategies)
        ]
        if not combos:
            raise DatasetError(
                f"recipe {recipe.id}: no (object, scale, strategy) left after the "
                "--objects/--scales/--strategies filters"
            )
        recipe = replace(recipe, combos=tuple(combos))
    return recipe


def _manifest(recipe: Recipe, request: RecordRequest, n: int, balanced: bool) -> dict:
    return {
        "recipe": recipe.id,
        "combos": [list(c) for c in recipe.combos],
        "seed": request.seed,
        "episodes": n,
        "balanced": balanced,
        "settings": repr(recipe.settings),
        **({"variation": repr(recipe.variation)} if recipe.variation is not None else {}),
        # checkpoints made on other kernels would mix two computations in one dataset
        "kernels": kernels.environment(),
    }


def episode_count(recipe: Recipe, request: RecordRequest, config: PyBulletRigConfig) -> int:
    """``--episodes``, else the thesis' size with ``--thesis-size``, else the recipe's default."""
    if request.episodes:
        return request.episodes
    return recipe.thesis_episodes if config.thesis_size and recipe.thesis_episodes else recipe.default_episodes


def record(request: RecordRequest, config: PyBulletRigConfig) -> Path | None:
    """Record a dataset as ``request`` and ``config`` say (see the module docstring)."""
    recipe = effective_recipe(request, config)
    if request.out is None:
        raise DatasetError("--out is required (unless --fidelity N only reports)")
    n = episode_count(recipe, request, config)
    balanced = recipe.balanced if config.balanced is None else config.balanced
    if n < 1 or (balanced and n < 2):
        raise DatasetError(f"--episodes {n}: need at least {2 if balanced else 1}")
    out = Path(request.out)
    work = work_folder(out)
    trials = work / "trials"
    manifest = _manifest(recipe, request, n, balanced)
    if out.exists():
        raise DatasetError(f"{out}: already exists; graspbench never records into an existing dataset")
    if work.exists():
        if not request.resume:
            raise DatasetError(f"{work}: an interrupted recording is here; pass --resume to continue it, or remove it")
        old = json.loads((work / "manifest.json").read_text())
        changed = [k for k in manifest if old.get(k) != manifest[k]]
        if changed:
            raise DatasetError(f"{work}: --resume with a different {changed[0]} ({old.get(changed[0])!r} was recorded)")
    elif request.resume:
        raise DatasetError(f"{out}: nothing to resume (no {work.name} next to it)")
    else:
        trials.mkdir(parents=True)
        (work / "manifest.json").write_text(json.dumps(manifest, indent=2))

    done = _scan(trials)
    progress = _Progress(request.progress)
    workers = 1 if config.gui else max(1, config.workers)
    try:
        kept = _run(recipe, request, config, n, balanced, trials, done, progress, workers)
    finally:
        progress.close()
    path = _write(out, kept, trials, recipe, request, config)
    shutil.rmtree(work)
    _say_if_it_differs(recipe, request, n, path)
    return path


def _say_if_it_differs(recipe: Recipe, request: RecordRequest, n: int, path: Path) -> None:
    """One line when this is a catalogue dataset's recording and its bytes differ from the reference's."""
    from graspbench.hub.catalogue import entries
    from graspbench.hub.download import regeneration_difference

    for entry in entries().values():
        r = entry.recipe
        if (r.get("rig"), r.get("recipe"), r.get("episodes"), r.get("seed", 0)) == (
            "pybullet",
            recipe.id,
            n,
            request.seed,
        ) and not request.objects:
            line = regeneration_difference(entry.id, path)
            if line:
                log.warning(line)


def balance_groups(recipe: Recipe) -> list[tuple]:
    """The recipe's balance groups in the order its combinations first name them."""
    return list(dict.fromkeys(recipe.group(i) for i in range(len(recipe.combos))))


def _short_group(done, n, prefix, recipe, groups) -> str:
    need = quotas(groups, n)
    for g, quota in need.items():
        labels = [done[i] for i in range(prefix) if recipe.group(i) == g]
        for k in quota:
            if labels.count(k) < quota[k]:
                where = f" of {', '.join(map(str, g))}" if g else ""
                return f"{k} trials{where} ({labels.count(k)} of {quota[k]})"
    return "of one class"


def _run(recipe, request, config, n, balanced, trials, done, progress, workers) -> list[int]:
    # The trials run on the pinned kernels (recorders/pybullet_rig/kernels.py): in this process where it
    # already computes on them (any AVX2 CPU), otherwise in worker processes started with the pins.
    with kernels.pins():
        return _run_pinned(recipe, request, config, n, balanced, trials, done, progress, workers)


def _run_pinned(recipe, request, config, n, balanced, trials, done, progress, workers) -> list[int]:
    groups = balance_groups(recipe)
    inline = kernels.in_process(workers, gui=config.gui)
    per_group = balanced and recipe.selection == "per_group"
    executor = None
    client = None
    try:
        while True:
            if per_group:
                kept, state = select_per_group(done, n, recipe, groups)
                if kept is not None:
                    return kept
                need = quotas(list(groups), n)
                for g, (walked, full) in state.items():
                    if not full and walked > 50 * max(need[g].values()) + 100:
                        where = ", ".join(map(str, g))
                        raise DatasetError(
                            f"gave up after {walked} trials of {where}: too few of one class for "
                            f"{need[g]['stable']} stable and {need[g]['unstable']} unstable"
                        )
                batch = _next_batch_per_group(done, n, recipe, groups, state, 2 * workers)
            else:
                kept, prefix = select(done, n, balanced, recipe.group, groups)
                if kept is not None:
                    return kept
                if prefix > 50 * n + 100:
                    short = _short_group(done, n, prefix, recipe, groups)
                    raise DatasetError(f"gave up after {prefix} trials: too few {short} for a balanced set of {n}")
                batch = _next_batch(done, n, balanced, prefix, 2 * workers, recipe.group, groups)
            if config.scheduler:
                if client is None:
                    from distributed import Client

                    client = Client(config.scheduler)
                futures = client.map(
                    run_and_save,
                    [recipe] * len(batch),
                    [request.seed] * len(batch),
                    batch,
                    [str(trials)] * len(batch),
                    pure=False,
                )
                from distributed import as_completed as dask_completed

                results = (f.result() for f in dask_completed(futures))
            elif not inline:
                if executor is None:
                    executor = ProcessPoolExecutor(workers, mp_context=get_context("spawn"))
                futures = [executor.submit(run_and_save, recipe, request.seed, i, str(trials)) for i in batch]
                results = (f.result() for f in as_completed(futures))
            else:
                if config.gui:
                    _client(gui=True)
                results = (_inline(recipe, request, config, i, trials) for i in batch)
            for index, label, contact, _ in results:
                done[index] = label if contact and label != "failed" else "skip"
                progress.update(done)
    finally:
        if executor is not None:
            executor.shutdown(cancel_futures=True)
        if client is not None:
            client.close()


def _inline(recipe, request, config, index, trials):
    if config.gui:
        start = time.perf_counter()
        result = simulate(recipe, request.seed, index, gui=True)
        _save(trials / f"{index:07d}.npz", result)
        return index, result.meta.label, result.contact, time.perf_counter() - start
    return run_and_save(recipe, request.seed, index, str(trials))


def _write(
    out: Path,
    kept: list[int],
    trials: Path,
    recipe: Recipe,
    request: RecordRequest,
    config: PyBulletRigConfig,
    *,
    batched: bool = True,
) -> Path:
    """The checkpointed trials ``kept`` as the dataset ``out``, through a ``.writing`` folder renamed
    when complete. ``batched=False`` saves episode by episode as lerobot alone would (the same
    bytes, slower: kept for the tests and the benchmark that compare the two)."""
    tmp = out.with_name(out.name + ".writing")
    shutil.rmtree(tmp, ignore_errors=True)  # a write cut short: the checkpoints are still there
    from graspbench import __version__
    from graspbench.utils.progress import progress_bar

    recorded = {
        "rig": "pybullet",
        "recipe": recipe.id,
        "seed": request.seed,
        "episodes": len(kept),
        "balanced": recipe.balanced if config.balanced is None else config.balanced,
        "trials_run": len(_scan(trials)),
        "graspbench": __version__,
        "outcome_test": recipe.settings.outcome.kind,
        "environment": recording_environment(),
        "kernels": kernels.trials_ran_on(gui=config.gui),
        "about": recipe.description,
    }
    with GraspDatasetWriter.create(
        tmp,
        hand_description(),
        repo_id=f"local/{out.name}",
        recorded=recorded,
        fps=recipe.settings.physics.fps,
        robot_type="graspbench_sdh_pybullet",
        optional=("grip_torque",) if recipe.variation is not None else (),
    ) as writer:
        contacts.write_sensor(tmp, recipe.settings.tactile.to_params())
        without_contacts = 0
        poses = {}
        loaded, physics = {}, {}
        with writer.batched() if batched else contextlib.nullcontext():
            for episode, index in enumerate(
                progress_bar(kept, desc="writing episodes", unit="ep", enabled=request.progress)
            ):
                frames, meta, extra = load_trial(trials / f"{index:07d}.npz")
                if extra["lift_poses"]:
                    poses[episode] = extra["lift_poses"]
                if extra["load_frames"]:
                    loaded[episode] = extra["load_frames"]
                if extra["physics"]:
                    physics[episode] = extra["physics"]
                for frame in frames:
                    writer.add_frame(**frame)
                writer.save_episode(meta)
                if extra["felt"]:
                    contacts.write_episode(tmp, episode, extra["felt"])
                else:  # a checkpoint of a graspbench from before contacts were kept (a resumed recording)
                    without_contacts += 1
    if poses:
        lift_poses.write(tmp, poses)
    if loaded or physics:
        under_load.write(tmp, loaded, physics)
    if without_contacts:
        log.warning(
            "%s: %d trials were checkpointed without contacts; the dataset keeps none, so the "
            "sensor-shift track cannot render it",
            out,
            without_contacts,
        )
        shutil.rmtree(tmp / contacts.CONTACTS_DIR)
    problems = validate(tmp)
    one_class = [p for p in problems if "only one class" in p.message]
    if one_class:  # an unbalanced recording may hold one class; it is data all the same, so keep it
        log.warning(
            "%s: %s; `graspbench validate` refuses it until both classes are recorded", out, one_class[0].message
        )
    problems = [p for p in problems if p not in one_class]
    if problems:
        raise GraspbenchError(f"{tmp}: the recorded dataset fails validation: {problems[0]}")
    tmp.replace(out)
    return out
