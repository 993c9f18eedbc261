"""An operator's recording session: a person teleoperates grasp trials, the rig records them.

For every trial: the scene is reset to the next object (a simulated rig does it; on hardware the
operator does), the operator drives the wrist to the object and closes the hand; recording starts
at first contact and stops at steady state (every joint slower than ``still_rad_s`` for 0.1 s).
Then the outcome: the rig's own test where it has one (it lifts and its tracker sees the drift),
otherwise the operator presses the highest stage reached (1-5) and stable/unstable (y/n). Then
keep (k), discard (x) or redo (g). The screen shows the pads live, the label balance and the trial
count against the target per object.

What survives what: every kept trial is checkpointed at once (``<out>.session/trials/*.npz``,
written to a temporary name and renamed: a kill leaves it whole or absent); a trial in progress
is never half-kept. Sensors arrive at their own rates (the tracker slower than the pads); each frame
holds every stream's latest reading, and when each was taken goes with the dataset, in
``<out>/streams/episode_NNNNNN.npz`` (the frame time, each stream's stamp, and the alignment
error: the oldest stream's age). The dataset is written when the session ends (all objects at their target,
or q), through lerobot, into a temporary folder that is validated before it replaces anything:
a new ``--out`` is created; an existing one gets the new episodes appended (lerobot's
``merge_datasets``), the old copy kept until the merged one is valid. A session that was killed
is resumed by the next one on the same ``--out``, its checkpoints included.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from graspbench.data.writer import EpisodeMeta, GraspDatasetWriter
from graspbench.errors import GraspbenchError
from recorders.pybullet_rig import quat
from recorders.rig import CommandError, RigError

STAGE_KEYS = {"1": "reached", "2": "lifted", "3": "transported", "4": "rotated", "5": "pushed"}
PRESHAPES_DEG = (0.0, 60.0, 90.0)  # parallel, ball, the third of the thesis' preshapes
SHADES = " .:-=+*#%@"
STREAMS_DIR = "streams"  # <dataset>/streams/episode_NNNNNN.npz: per frame, when each stream's reading was taken


@dataclass
class SessionConfig:
    out: Path
    objects: tuple[str, ...] = ("cylinder@1.00",)
    per_object: int = 5
    fps: float = 100.0
    outcome: str = "lift"  # the rig's outcome test, where it has one
    contact_kpa: float = 2.0  # first contact: any texel above this
    still_rad_s: float = 0.05
    max_close_s: float = 3.0
    screen_every: int = 10  # redraw every this many control steps
    rig_name: str = "net"
    extra: dict = field(default_factory=dict)


class OperatorSession:
    """Drive ``robot`` (a :class:`~recorders.teleop.robot.GraspRigRobot`) with ``teleop`` (a LeRobot teleoperator)."""

    def __init__(self, robot, teleop, config: SessionConfig, screen=None):
        self.robot, self.teleop, self.config = robot, teleop, config
        self.screen = screen or _terminal_screen
        self.work = Path(str(config.out) + ".session")
        self.trials = self.work / "trials"
        self.message = ""

    # --- the session ---------------------------------------------------------------------------
    def run(self) -> Path | None:
        self.trials.mkdir(parents=True, exist_ok=True)
        self.kept = self._resumed()
        quit_ = False
        while not quit_ and self._next_object() is not None:
            obj = self._next_object()
            outcome = self._trial(obj)
            if outcome == "quit":
                quit_ = True
            elif outcome is not None:
                self._checkpoint(outcome)
        self.message = "session over: writing the dataset"
        self._draw(self.robot.frame, "-", "done")
        return self._write()

    def _next_object(self) -> str | None:
        counts = self._counts()
        short = [o for o in self.config.objects if counts.get(o, 0) < self.config.per_object]
        return min(short, key=lambda o: counts.get(o, 0)) if short else None

    def _counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for obj, _ in self.kept:
            out[obj] = out.get(obj, 0) + 1
        return out

    def _keys(self) -> list[str]:
        keys, q = [], self.teleop.misc_keys_queue
        while not q.empty():
            keys.append(q.get_nowait())
        return keys

    # --- one trial -----------------------------------------------------------------------------
    def _trial(self, obj: str):
        """The kept trial ``(frames, meta)``, None (discarded), or "quit"."""
        robot, cfg = self.robot, self.config
        while True:  # a redo comes back here
            robot.reset_scene(obj)
            preshape, frames, phase, still_s, step = 0, [], "approach", 0.0, 0
            label = stage = None
            result: dict = {}
            closing_steps = 0
            self.message = f"trial on {obj}: drive the wrist to the object (w/s a/d r/f), p preshape, c close"
            while True:
                action = self.teleop.get_action()
                keys = self._keys()
                if "q" in keys:
                    return "quit"
                if phase == "approach" and "p" in keys:
                    preshape = (preshape + 1) % len(PRESHAPES_DEG)
                    action["preshape"] = float(np.deg2rad(PRESHAPES_DEG[preshape]))
                if phase in ("approach", "closing"):
                    robot.send_action(action)
                robot.get_observation()
                frame = robot.frame
                step += 1
                if phase == "approach" and robot.closed:
                    phase = "closing"
                    self.message = "closing: recording from first contact to steady state"
                elif phase == "closing":
                    closing_steps += 1
                    touching = max(float(v.max()) for v in frame.tactile.values()) > cfg.contact_kpa
                    if frames or touching:
                        frames.append(frame)
                    if len(frames) >= 2:  # by the rig's clock: a frame lost on the way does not fake a fast joint
                        dt = max(frames[-1].t - frames[-2].t, 1e-6)
                        speed = np.abs(frames[-1].joints[:6] - frames[-2].joints[:6]).max() / dt
                        still_s = still_s + dt if speed < cfg.still_rad_s else 0.0
                    steady = bool(frames) and frames[-1].t - frames[0].t >= 0.2 and still_s >= 0.1
                    if steady or closing_steps > cfg.max_close_s * cfg.fps:
                        if not frames:
                            phase, self.message = "decide", "no contact: g redo, x discard"
                        else:
                            phase = "outcome"
                elif phase == "outcome":
                    try:
                        result = robot.rig.send({"outcome": cfg.outcome})
                        label, stage = result["label"], result["stage"]
                        phase, self.message = "decide", f"outcome test: {stage}, {label}: k keep, x discard, g redo"
                    except CommandError:
                        phase, self.message = "label", "label it: 1-5 highest stage reached, y stable / n unstable"
                elif phase == "label":
                    for key in keys:
                        stage = STAGE_KEYS.get(key, stage)
                        label = {"y": "stable", "n": "unstable"}.get(key, label)
                    if label and stage:
                        phase, self.message = "decide", f"{stage}, {label}: k keep, x discard, g redo"
                elif phase == "decide":
                    if "k" in keys and frames and label:
                        return frames, self._meta(obj, frames, label, stage, result)
                    if "x" in keys:
                        return None
                    if "g" in keys:
                        break
                if step % cfg.screen_every == 0 or phase in ("label", "decide"):
                    self._draw(frame, obj, phase)

    def _meta(self, obj: str, frames, label: str, stage: str, result: dict) -> EpisodeMeta:
        name, _, scale = obj.partition("@")
        try:
            size = float(scale or 1.0)
        except ValueError:  # an operator's own name for an object ("mug@blue"): no scale in it
            size = 1.0
        first = frames[0]
        approach = quat.rotate(np.asarray(first.wrist_pose[3:], float), np.array([0.0, 0.0, 1.0]))
        return EpisodeMeta(
            object_id=obj,
            object_class=name,
            object_scale=size,
            strategy="teleop",
            level=3,
            preshape=np.asarray(first.joints, np.float32),
            approach=approach,
            rig=self.config.rig_name,
            seed=0,
            label=label,
            stage=stage,
            drift_m=float(result.get("drift_m", np.nan)),
            rotation_rad=float(result.get("rotation_rad", np.nan)),
        )

    # --- what survives -------------------------------------------------------------------------
    def _resumed(self) -> list[tuple[str, str]]:
        """(object, label) of every trial already kept: in ``--out`` and in the checkpoints of a killed session."""
        from recorders.pybullet_rig.recorder import load_trial

        for path in self.trials.glob("*.tmp"):
            path.unlink()  # a checkpoint cut short by a kill: that trial was not kept
        for path in self.trials.glob("*.streams"):
            if not path.with_suffix(".npz").exists():
                path.unlink()  # its trial's checkpoint never landed
        kept = []
        if self.config.out.exists():
            import graspbench

            existing = graspbench.load(self.config.out).episodes
            kept = list(zip(existing.object_id, existing.label))
        return kept + [(m.object_id, m.label) for m in (load_trial(p)[1] for p in sorted(self.trials.glob("*.npz")))]

    def _checkpoint(self, trial) -> None:
        from recorders.pybullet_rig.recorder import _save

        frames, meta = trial
        n = len(list(self.trials.glob("*.npz")))
        _atomic_npz(self.trials / f"{n:05d}.streams", _stream_times(frames))  # first: the .npz marks the trial kept
        rows = [
            {
                "tactile": f.tactile,
                "state": f.joints,
                "wrist_pose": f.wrist_pose,
                "object_pose": f.object_pose,
                "action": _action(f),
            }
            for f in frames
        ]
        _save(
            self.trials / f"{n:05d}.npz",
            SimpleNamespace(frames=rows, meta=meta, analytic_stable=False, contact=True, felt=[], lift_poses={}),
        )
        self.kept.append((meta.object_id, meta.label))
        self.message = f"kept: {meta.object_id} {meta.label} ({len(self.kept)} trials)"

    def _write(self) -> Path | None:
        import graspbench
        from recorders.pybullet_rig.recorder import load_trial

        checkpoints = sorted(self.trials.glob("*.npz"))
        out = self.config.out
        if not checkpoints:
            shutil.rmtree(self.work, ignore_errors=True)
            return out if out.exists() else None
        new = Path(str(out) + ".new")
        shutil.rmtree(new, ignore_errors=True)
        hand = self.robot.rig.describe()
        recorded = {
            "rig": self.config.rig_name,
            "teleoperated": True,
            "objects": list(self.config.objects),
            **self.config.extra,
        }
        with GraspDatasetWriter.create(
            new,
            hand,
            repo_id=f"local/{out.name}",
            recorded=recorded,
            fps=int(self.config.fps),
            robot_type=f"graspbench_{self.config.rig_name}",
        ) as writer:
            for path in checkpoints:
                frames, meta, _ = load_trial(path)
                for frame in frames:
                    writer.add_frame(**frame)
                writer.save_episode(meta)
        target, first = new, 0
        if out.exists():
            target, first = _merged(out, new), len(graspbench.load(out))
            if (out / STREAMS_DIR).is_dir():
                shutil.copytree(out / STREAMS_DIR, target / STREAMS_DIR, dirs_exist_ok=True)
        for i, path in enumerate(checkpoints):
            times = path.with_suffix(".streams")
            if times.exists():
                (target / STREAMS_DIR).mkdir(exist_ok=True)
                shutil.copyfile(times, target / STREAMS_DIR / f"episode_{first + i:06d}.npz")
        from graspbench.data.validate import validate

        problems = [p for p in validate(target) if "only one class" not in p.message]
        if problems:
            raise GraspbenchError(
                f"{target}: the session's dataset fails validation: {problems[0]}; "
                f"the trials are still in {self.trials}"
            )
        if out.exists():
            old = Path(str(out) + ".old")
            out.replace(old)
            target.replace(out)
            shutil.rmtree(old)
        else:
            target.replace(out)
        shutil.rmtree(new, ignore_errors=True)
        shutil.rmtree(self.work)
        return out

    # --- the screen ----------------------------------------------------------------------------
    def _draw(self, frame, obj: str, phase: str) -> None:
        counts = self._counts()
        labels = [label for _, label in self.kept]
        lines = [
            f"graspbench teleop | {self.config.rig_name} | trial on {obj} | phase: {phase}",
            f"kept {len(self.kept)}: stable {labels.count('stable')}, unstable {labels.count('unstable')} | "
            + ", ".join(f"{o} {counts.get(o, 0)}/{self.config.per_object}" for o in self.config.objects),
            "",
        ]
        pads = list(frame.tactile.items())
        rows = max(v.shape[0] for _, v in pads)
        lines.append("  ".join(f"{name[:12]:<{max(12, v.shape[1])}}" for name, v in pads))
        for r in range(rows):
            cells = []
            for _, v in pads:
                row = v[r] if r < v.shape[0] else np.zeros(v.shape[1])
                cells.append(
                    "".join(
                        SHADES[min(int(x / 250 * (len(SHADES) - 1) + 0.999), len(SHADES) - 1)] if x > 0.5 else " "
                        for x in row
                    ).ljust(max(12, v.shape[1]))
                )
            lines.append("  ".join(cells))
        lines += ["", self.message]
        self.screen(lines)


def _stream_times(frames) -> dict[str, np.ndarray]:
    """Each frame's time, each stream's reading time, and the alignment error (what STREAMS_DIR keeps)."""
    out = {"t": np.array([f.t for f in frames]), "alignment_error_s": np.array([f.alignment_error() for f in frames])}
    for stream in sorted({k for f in frames for k in f.stamps}):
        out[f"stamp.{stream}"] = np.array([f.stamps.get(stream, np.nan) for f in frames])
    return out


def _atomic_npz(path: Path, arrays: dict) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as fh:
        np.savez(fh, **arrays)
    tmp.replace(path)


def _action(frame) -> np.ndarray:
    """The joint command a frame was recorded under: the flexion closing target (as the sim rig) and the preshape."""
    return np.append(np.full(6, 1.6), frame.joints[6]).astype(np.float32)


def _merged(out: Path, new: Path) -> Path:
    from lerobot.datasets.dataset_tools import merge_datasets
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    merged = Path(str(out) + ".merged")
    shutil.rmtree(merged, ignore_errors=True)
    merge_datasets(
        [LeRobotDataset(f"local/{out.name}", root=out), LeRobotDataset(f"local/{new.name}", root=new)],
        output_repo_id=f"local/{out.name}",
        output_dir=merged,
    )
    return merged


def _terminal_screen(lines: list[str]) -> None:
    print("\x1b[H\x1b[2J" + "\n".join(lines), flush=True)


def run_session(robot, teleop, config: SessionConfig, screen=None) -> Path | None:
    """Connect both, run the session, disconnect both (also on Ctrl-C: the kept trials are checkpointed)."""
    robot.connect()
    teleop.connect()
    try:
        return OperatorSession(robot, teleop, config, screen).run()
    except RigError as exc:
        raise GraspbenchError(
            f"{exc}; the trials kept so far are in {Path(str(config.out) + '.session')} "
            f"and the next session on {config.out} resumes from them"
        ) from None
    except KeyboardInterrupt:
        raise GraspbenchError(
            f"interrupted; the trials kept so far are in {Path(str(config.out) + '.session')} "
            f"and the next session on {config.out} resumes from them"
        ) from None
    finally:
        teleop.disconnect()
        try:
            robot.disconnect()
        except Exception:  # a bridge already gone
            pass
