"""An operator's recording session: a person teleoperates grasp trials, the rig records them.

For every trial: the scene is reset to the next object (a simulated rig does it, with the hand at
a pre-grasp pose clear of the object; on hardware the operator does), the operator drives the
wrist to the object and closes the hand; recording starts at first contact and stops at steady
state (every joint slower than ``still_rad_s`` for 0.1 s), at ``fps`` frames per second by the
rig's clock (default the recipes' 50: a faster stream is resampled, each kept frame's stream
stamps go with the dataset). Then the outcome: the rig's own test where it has one (the simulated
rig lifts, transports, rotates and pushes), otherwise the operator presses the highest stage
reached (1-5); either way the label is the one rule of :mod:`graspbench.data.outcome` applied to
that stage (``outcome``, default the recipes' staged test: stable once at least rotated), and the
dataset records which rule labelled it. Then keep (k), discard (x) or redo (g).

The screen (a plain terminal) shows the wrist's position and approach relative to the tracked
object, the step size ([ and ] change it), the preshape, what became of each command (applied,
clipped at a workspace limit, refused by the rig), each pad's contact above ``contact_kpa`` (the
sensor noise stays blank), the label balance and each object's count per label, and a help line
(``?`` shows every key).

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
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from graspbench.data.outcome import STABLE_FROM, label_of, rule_text
from graspbench.data.writer import EpisodeMeta, GraspDatasetWriter
from graspbench.errors import GraspbenchError
from recorders.pybullet_rig import quat
from recorders.rig import CommandError, RigError
from recorders.teleop.keys import HELP_LINE, KEYS_TABLE

STAGE_KEYS = {"1": "reached", "2": "lifted", "3": "transported", "4": "rotated", "5": "pushed"}
BLOCKED_AFTER_S = 0.5  # a free wrist reaches a 32 mm step well within this (rig time)
PUSHED_M = 0.010  # the object's mean pose over 10 frames moved this far: pushed. The simulated tracker's
# noise is 2 mm an axis (TrialSettings.tracker_noise_m), 0.6 mm in a 10-frame mean: 10 mm is over 6 sd
TRACK_FRAMES = 10
PRESHAPES_DEG = (0.0, 60.0, 90.0)  # parallel, ball, the third of the thesis' preshapes
STEPS_M = (0.001, 0.002, 0.004, 0.008, 0.016, 0.032)  # the wrist step an operator picks with [ and ]
SHADES = " .:-=+*#%@"
STREAMS_DIR = "streams"  # <dataset>/streams/episode_NNNNNN.npz: per frame, when each stream's reading was taken


@dataclass
class SessionConfig:
    out: Path
    objects: tuple[str, ...] = ("cylinder@1.00",)
    per_object: int = 5
    fps: float = 50.0  # frames recorded per second of the rig's clock: the recipes' rate
    outcome: str = "staged"  # the outcome rule (graspbench.data.outcome), and the rig's test where it has one
    contact_kpa: float = 2.0  # contact: a texel above this (the pads' noise is 0.3 kPa sigma)
    still_rad_s: float = 0.05
    max_close_s: float = 3.0
    screen_every: int = 10  # redraw every this many control steps
    rig_name: str = "net"
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.outcome not in STABLE_FROM:
            raise GraspbenchError(f"outcome {self.outcome!r}: known {', '.join(STABLE_FROM)}")
        if not self.fps > 0:
            raise GraspbenchError(f"fps {self.fps}: must be positive")


class OperatorSession:
    """Drive ``robot`` (a :class:`~recorders.teleop.robot.GraspRigRobot`) with ``teleop`` (a LeRobot teleoperator)."""

    def __init__(self, robot, teleop, config: SessionConfig, screen=None):
        self.robot, self.teleop, self.config = robot, teleop, config
        self.screen = screen or _terminal_screen
        self.work = Path(str(config.out) + ".session")
        self.trials = self.work / "trials"
        self.message = ""
        self.fates: list[str] = []  # what became of the latest commands and keys, newest last
        self.preshape = 0
        self.show_keys = False
        self.quitting = False  # q pressed once: a second q ends the session
        # for "object pushed", per trial: the object's first readings (their mean is where it stood) and the latest
        self.object_first: list = []
        self.object_seen: deque = deque(maxlen=TRACK_FRAMES)
        self.object_at_start, self.pushed_reported = np.zeros(3), 0.0

    def _fate(self, *lines: str) -> None:
        self.fates = (self.fates + list(lines))[-3:]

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
        self.message = f"session over: {self._why_over(quit_)}; writing the dataset"
        self._draw(self.robot.frame, "-", "done")
        return self._write()

    def _why_over(self, quit_: bool) -> str:
        """Why the session ended, for its last screen (and the terminal it leaves behind)."""
        counts = ", ".join(f"{o} {n}" for o, n in sorted(self._counts().items())) or "none"
        if quit_:
            return f"ended with q, {len(self.kept)} trial(s) kept ({counts})"
        return (
            f"every object has its {self.config.per_object} trial(s) (--episodes is per object and counts what "
            f"{self.config.out} already holds: {counts}); raise --episodes to record more"
        )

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
        period = 1.0 / cfg.fps
        n = len(self.kept) + 1  # this trial's number if kept (a discard or a redo keeps the number)
        while True:  # a redo comes back here
            robot.reset_scene(obj)
            self.object_first, self.object_seen, self.pushed_reported = [], deque(maxlen=TRACK_FRAMES), 0.0
            frames, phase, still_s, step = [], "approach", 0.0, 0
            label = stage = None
            result: dict = {}
            closed_at = moved = ended = None
            self.preshape = 0
            self.message = (
                f"trial {n} on {obj}: drive the wrist to the object (w/s a/d r/f) until the pads are a few mm "
                "from it, p preshape, c close"
            )
            while True:
                action = self.teleop.get_action()
                keys = self._keys()
                if "q" in keys:
                    if self.quitting or keys.count("q") > 1:
                        return "quit"
                    self.quitting = True
                    self._fate(f"q: press q again to end the session (trial {n} is not kept; {len(self.kept)} kept)")
                elif keys:
                    self.quitting = False
                self._session_keys(keys)
                if phase == "approach" and "p" in keys:
                    self.preshape = (self.preshape + 1) % len(PRESHAPES_DEG)
                    action["preshape"] = float(np.deg2rad(PRESHAPES_DEG[self.preshape]))
                if phase in ("approach", "closing"):
                    robot.send_action(action)
                    self._fate(*robot.fates)
                    if any(f.startswith("wrist") and "not moved" not in f for f in robot.fates):  # applied or clipped
                        moved = None  # measured against the new command once the wrist had time to get there
                robot.get_observation()  # paced by the rig's stream, in every phase
                # once the outcome test is over the screen keeps the world as the test left it (an object
                # dropped with no floor under it would otherwise fall on, 100 m in 8 s)
                frame = ended if phase in ("label", "decide") and ended is not None else robot.frame
                step += 1
                if phase == "approach":
                    self._track_object(frame)
                    moved = self._blocked(frame, moved)
                if phase == "approach" and robot.closed:
                    phase, closed_at = "closing", frame.t
                    self.message = "closing: recording from first contact to steady state"
                elif phase == "closing":
                    touching = max(float(v.max()) for v in frame.tactile.values()) > cfg.contact_kpa
                    due = not frames or frame.t - frames[-1].t >= period - 1e-9  # resampled by the rig's clock
                    if (frames or touching) and due:
                        frames.append(frame)
                        if len(frames) >= 2:  # by the rig's clock: a frame lost on the way does not fake a fast joint
                            dt = max(frames[-1].t - frames[-2].t, 1e-6)
                            speed = np.abs(frames[-1].joints[:6] - frames[-2].joints[:6]).max() / dt
                            still_s = still_s + dt if speed < cfg.still_rad_s else 0.0
                    steady = bool(frames) and frames[-1].t - frames[0].t >= 0.2 and still_s >= 0.1
                    if steady or frame.t - closed_at > cfg.max_close_s:
                        if not frames:
                            phase, self.message = "decide", "no contact: g redo, x discard"
                        else:
                            phase = "outcome"
                elif phase == "outcome":
                    try:
                        result = robot.rig.send({"outcome": cfg.outcome})
                        robot.rig.drain()  # frames queued during the test show it under way
                        robot.get_observation()
                        ended = robot.frame  # the world as the test left it: what the decide screen shows
                        stage = result["stage"]
                        label = label_of(stage, cfg.outcome)
                        phase = "decide"
                        self.message = f"outcome test: {stage}, so {label}: k keep, x discard, g redo"
                    except CommandError:
                        phase = "label"
                        self.message = (
                            "label it: the highest stage reached, 1 reached 2 lifted 3 transported 4 rotated 5 pushed "
                            f"({rule_text(cfg.outcome)})"
                        )
                elif phase == "label":
                    if "k" in keys and not any(k in STAGE_KEYS for k in keys):
                        self._fate("k: press the stage reached first (1-5), then k")
                    for key in keys:
                        stage = STAGE_KEYS.get(key, stage)
                    if stage:
                        label = label_of(stage, cfg.outcome)
                        phase, self.message = "decide", f"{stage}, so {label}: k keep, x discard, g redo"
                elif phase == "decide":
                    typed = [STAGE_KEYS[k] for k in keys if k in STAGE_KEYS]
                    if typed and not frames:
                        self._fate(f"{typed[-1]}: trial {n} had no contact, nothing to label")
                    elif typed and not result:  # the operator's label: editable until kept
                        if typed[-1] != stage:
                            self._fate(f"stage {stage} -> {typed[-1]}, so {label_of(typed[-1], cfg.outcome)}")
                        stage, label = typed[-1], label_of(typed[-1], cfg.outcome)
                        self.message = f"{stage}, so {label}: k keep, x discard, g redo"
                    elif typed:
                        self._fate(f"{typed[-1]}: not changed, the rig's outcome test measured {stage}")
                    if "k" in keys and frames and label:
                        return frames, self._meta(obj, frames, label, stage, result)
                    if "k" in keys:
                        self._fate(f"k: trial {n} had no contact, nothing to keep (g redo, x discard)")
                    if "x" in keys:
                        self._fate(f"discarded trial {n}")
                        return None
                    if "g" in keys:
                        self._fate(f"redo trial {n}: a new scene on {obj}")
                        break
                if step % cfg.screen_every == 0 or phase in ("label", "decide") or keys:
                    self._draw(frame, obj, phase)

    def _track_object(self, frame) -> None:
        pose = np.asarray(frame.object_pose[:3], float)
        if len(self.object_first) < TRACK_FRAMES:
            self.object_first.append(pose)
            self.object_at_start = np.mean(self.object_first, axis=0)
        self.object_seen.append(pose)

    def _blocked(self, frame, moved):
        """Flag a move that did not do what it says (applied, but the hand is against something), once
        per command, half a second of rig time after it: the wrist short of where it was sent, or the
        object pushed from where it stood (the distance then stays put while the wrist moves on).
        ``moved`` is when the latest command was sent, None before its time is taken, False once checked."""
        if moved is None:
            return frame.t
        if moved is False or frame.t - moved < BLOCKED_AFTER_S:
            return moved
        gap = np.asarray(self.robot.wrist[:3], float) - np.asarray(frame.wrist_pose[:3], float)
        short = float(np.linalg.norm(gap))
        if len(self.object_seen) < TRACK_FRAMES:
            return moved  # not enough readings yet to tell a push from the tracker's noise
        pushed = float(np.linalg.norm(np.mean(self.object_seen, axis=0) - self.object_at_start))
        if short > max(0.5 * self.robot.config.step_m, 0.002):
            self._fate(f"wrist blocked: {short * 1000:.0f} mm short of where it was sent (against something?)")
        elif pushed > self.pushed_reported + PUSHED_M:
            self.pushed_reported = pushed
            self._fate(f"object pushed {pushed * 1000:.0f} mm from where it stood: the hand is against it")
        return False

    def _session_keys(self, keys: list[str]) -> None:
        """The keys that change the session, not the trial: the step size and the key list."""
        steps = list(STEPS_M)
        for key in keys:
            if key in "[]":
                now = min(range(len(steps)), key=lambda i: abs(steps[i] - self.robot.config.step_m))
                new = max(0, now - 1) if key == "[" else min(len(steps) - 1, now + 1)
                self.robot.config.step_m = steps[new]
                limit = " (the smallest)" if new == now == 0 else " (the largest)" if new == now else ""
                self._fate(f"step {steps[new] * 1000:g} mm{limit}")
            elif key == "?":
                self.show_keys = not self.show_keys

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
        self._fate(f"kept trial {len(self.kept)}: {meta.object_id} {meta.label}")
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
            "outcome_test": self.config.outcome,  # the rule every label follows (validate checks it)
            "fps": self.config.fps,
            **self.config.extra,
        }
        with GraspDatasetWriter.create(
            new,
            hand,
            repo_id=f"local/{out.name}",
            recorded=recorded,
            fps=int(self.config.fps),
            # the hand and the rig that moves it, as the batch recorder names them ("graspbench_sdh_pybullet"
            # through the simulated bridge): lerobot merges only datasets of one robot_type
            robot_type=f"graspbench_{hand.name}_{getattr(self.robot.rig, 'rig_name', None) or self.config.rig_name}",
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
        cfg = self.config
        counts: dict[str, dict[str, int]] = {}
        for o, label in self.kept:
            counts.setdefault(o, {}).setdefault(label, 0)
            counts[o][label] += 1
        labels = [label for _, label in self.kept]
        per_object = ", ".join(
            f"{o} {sum(counts.get(o, {}).values())}/{cfg.per_object} "
            f"({counts.get(o, {}).get('stable', 0)} stable, {counts.get(o, {}).get('unstable', 0)} unstable)"
            for o in cfg.objects
        )
        lines = [
            f"graspbench teleop | {cfg.rig_name} | trial on {obj} | phase: {phase}",
            f"kept {len(self.kept)}: stable {labels.count('stable')}, unstable {labels.count('unstable')} | "
            + per_object,
            _wrist_line(frame, self.robot.wrist),
            f"step {self.robot.config.step_m * 1000:g} mm ([ ] change) | preshape "
            f"{PRESHAPES_DEG[self.preshape]:g} deg (p next) | hand {'closed' if self.robot.closed else 'open'} | "
            f"labels: {rule_text(cfg.outcome)}",
            "last: " + (" | ".join(self.fates) if self.fates else "-"),
            "",
        ]
        pads = list(frame.tactile.items())
        rows = max(v.shape[0] for _, v in pads)
        width = {name: max(16, v.shape[1]) for name, v in pads}
        lines.append("  ".join(f"{name[:16]:<{width[name]}}" for name, v in pads))
        contact = {n: f"contact {float(v.max()):.0f} kPa" if v.max() > cfg.contact_kpa else "-" for n, v in pads}
        lines.append("  ".join(f"{contact[n]:<{width[n]}}" for n, _ in pads))
        for r in range(rows):
            cells = []
            for name, v in pads:
                row = v[r] if r < v.shape[0] else np.zeros(v.shape[1])
                cells.append(
                    "".join(
                        SHADES[min(int(x / 250 * (len(SHADES) - 1) + 0.999), len(SHADES) - 1)]
                        if x > cfg.contact_kpa
                        else " "
                        for x in row
                    ).ljust(width[name])
                )
            lines.append("  ".join(cells))
        lines += ["", self.message, HELP_LINE]
        if self.show_keys:
            lines += ["", KEYS_TABLE]
        self.screen(lines)


def _wrist_line(frame, commanded) -> str:
    """Where the wrist is told to be (what the keys move, world frame), and the wrist as measured
    relative to the tracked object: distance, and how far the approach (the palm's z axis) points
    off the object."""
    offset = np.asarray(frame.wrist_pose[:3], float) - np.asarray(frame.object_pose[:3], float)
    distance = float(np.linalg.norm(offset))
    approach = quat.rotate(np.asarray(frame.wrist_pose[3:], float), np.array([0.0, 0.0, 1.0]))
    off = float(np.degrees(np.arccos(np.clip(-offset @ approach / max(distance, 1e-9), -1.0, 1.0))))
    x, y, z = (float(v) for v in np.asarray(commanded, float)[:3])
    return (
        f"wrist x {x:+.3f} y {y:+.3f} z {z:+.3f} m | from the object {offset[0]:+.3f} {offset[1]:+.3f} "
        f"{offset[2]:+.3f} m, distance {distance:.3f} m, approach {off:.0f} deg off it"
    )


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
    from graspbench.data.lerobot_api import dataset_class, dataset_tools

    merged = Path(str(out) + ".merged")
    shutil.rmtree(merged, ignore_errors=True)
    LeRobotDataset = dataset_class()
    dataset_tools().merge_datasets(
        [LeRobotDataset(f"local/{out.name}", root=out), LeRobotDataset(f"local/{new.name}", root=new)],
        output_repo_id=f"local/{out.name}",
        output_dir=merged,
    )
    return merged


def _terminal_screen(lines: list[str]) -> None:
    print("\x1b[H\x1b[2J" + "\n".join(lines), flush=True)


def run_session(robot, teleop, config: SessionConfig, screen=None) -> Path | None:
    """Connect both, run the session, disconnect both (also on Ctrl-C: the kept trials are checkpointed)."""
    try:  # the operator's device first: without it nothing should move
        teleop.connect()
    except RuntimeError as exc:  # no terminal, no gamepad: say so in one line
        raise GraspbenchError(str(exc)) from None
    try:
        robot.connect()
    except BaseException:
        teleop.disconnect()
        raise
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
