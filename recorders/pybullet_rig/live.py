"""The PyBullet rig as a live :class:`~recorders.rig.Rig`: a world that moves when it is told to.

The batch recorder runs whole trials (:func:`~recorders.pybullet_rig.trial.run_trial`); this rig
instead holds one scene (an object standing at the origin on its fixture, the hand at a start
pose) and advances it one frame period per :meth:`LivePyBulletRig.read`, so a teleoperator, a
network bridge or a recording loop can drive it step by step exactly as it would drive hardware.
The object tracker runs at its own, lower rate (``tracker_hz``, a camera's), so frames carry an
object pose older than the touch and joints, as on the real rig; the frame's stamps say by how much.

Examples
--------
>>> with LivePyBulletRig() as rig:  # doctest: +SKIP
...     rig.send({"close": None})
...     frame = rig.read()
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from graspbench.data.hand import HandDescription
from recorders.pybullet_rig import quat
from recorders.pybullet_rig.grasp_plan import GraspPlan
from recorders.pybullet_rig.objects import thesis_object
from recorders.pybullet_rig.sim_hand import FLEXION, FLEXION_TARGET
from recorders.pybullet_rig.trial import OBJECT_GROUP, TrialSettings, _label, _outcome, _place, _Sim
from recorders.rig import CommandError, Limits, Rig, RigFrame, check_command

START_WRIST = (-0.16, 0.0, 0.0, *quat.from_axis_angle(np.array([0.0, 1.0, 0.0]), np.pi / 2))  # facing +x at the object
CLEARANCE_M = 0.01  # a trial starts where closing the hand, in any preshape, stays this far from the object
OPEN_FLEXION = (-1.4, 0.0) * 3


class LivePyBulletRig(Rig):
    """One PyBullet scene driven frame by frame (see the module docstring)."""

    rig_name = "pybullet"  # what moves the hand: datasets of this rig are robot_type graspbench_sdh_pybullet

    def __init__(
        self,
        *,
        obj: str = "cylinder@1.00",
        settings: TrialSettings | None = None,
        tracker_hz: float = 30.0,
        seed: int = 0,
        start_wrist=START_WRIST,
    ):
        self.settings = settings or TrialSettings()
        self.object_id, self.tracker_hz, self.seed = obj, tracker_hz, seed
        self.start_wrist = np.asarray(start_wrist, float)
        self.client = None
        self.sim = None
        self._limits: Limits | None = None

    # --- Rig -------------------------------------------------------------------------------------
    def connect(self) -> None:
        from recorders.pybullet_rig import require_pybullet

        p = require_pybullet()
        if self.client is None:
            self.p = p
            self.client = p.connect(p.DIRECT)
            self._reset(self.object_id)

    def disconnect(self) -> None:
        if self.client is not None:
            self.p.disconnect(self.client)
            self.client, self.sim = None, None

    def describe(self) -> HandDescription:
        from recorders.pybullet_rig.sim_hand import hand_description

        return hand_description()

    def limits(self) -> Limits:
        from graspbench.sensing.kinematics import joint_limits

        if self._limits is None:  # asked for at every command (by the bridge and by send): build it once
            self._limits = Limits(
                joints=joint_limits(self.describe()), workspace=((-0.5, -0.5, -0.2), (0.5, 0.5, 0.6)), max_torque=2.0
            )
        return self._limits

    def read(self) -> RigFrame:
        sim = self._live()
        sim.step(sim.steps_per_frame)
        self.time += sim.steps_per_frame * self.settings.physics.dt
        if self.time - self._tracked_at >= 1.0 / self.tracker_hz - 1e-9:
            self._track()
        self.seq += 1
        tactile = sim.hand.sense(
            sim.obj,
            self.settings.tactile,
            self.rng if self.settings.sensor_noise else None,
            object_mask=OBJECT_GROUP,
            bound=sim.ray_bound,
        )
        return RigFrame(
            seq=self.seq,
            t=self.time,
            tactile=tactile,
            joints=sim.hand.joint_angles(),
            wrist_pose=sim.hand.wrist_pose(),
            object_pose=self._tracked.copy(),
            stamps={"tactile": self.time, "joints": self.time, "wrist": self.time, "object": self._tracked_at},
        )

    def send(self, cmd: dict) -> dict:
        cmd = check_command(cmd, self.limits())
        ((kind, value),) = cmd.items()
        sim = self._live()
        hand = sim.hand
        if kind == "wrist":
            hand.move_wrist(value[:3], value[3:])
            self.wrist = np.asarray(value, float)
        elif kind == "preshape":
            for name in ("preshape", "preshape_mimic"):
                self.p.setJointMotorControl2(
                    hand.id,
                    hand.joints[name],
                    self.p.POSITION_CONTROL,
                    targetPosition=value,
                    force=20.0,
                    physicsClientId=self.client,
                )
            hand.preshape_angle = value
        elif kind == "close":
            hand.close(np.asarray(value if value is not None else self.settings.torques, float))
        elif kind == "open":
            hand.torques = np.zeros(6)
            for name, q in zip(
                (
                    "finger1_proximal",
                    "finger1_distal",
                    "finger2_proximal",
                    "finger2_distal",
                    "finger3_proximal",
                    "finger3_distal",
                ),
                OPEN_FLEXION,
            ):
                self.p.setJointMotorControl2(
                    hand.id,
                    hand.joints[name],
                    self.p.POSITION_CONTROL,
                    targetPosition=q,
                    force=5.0,
                    physicsClientId=self.client,
                )
        elif kind == "outcome":
            return self._outcome(value)
        elif kind == "reset":
            self._reset(str(value.get("object", self.object_id)))
        return {}

    # --- the scene -------------------------------------------------------------------------------
    def _live(self) -> _Sim:
        if self.sim is None:
            raise CommandError("the rig is not connected")
        return self.sim

    def _reset(self, object_id: str) -> None:
        name, _, scale = object_id.partition("@")
        try:
            obj = thesis_object(name, scale=float(scale or 1.0))
        except (KeyError, ValueError) as exc:
            raise CommandError(f"command reset: unknown object {object_id!r} ({exc})") from None
        self.object_id = object_id
        wrist = self.start_wrist
        approach = quat.rotate(wrist[3:], np.array([0.0, 0.0, 1.0]))
        plan = GraspPlan("teleop", 3, approach, wrist[:3], wrist[3:], np.array([*OPEN_FLEXION, 0.0]))
        self.sim = _Sim(self.p, self.client, obj, plan, self.settings)
        wrist = self._clear_of_object(wrist, approach)
        self.wrist, self.time, self.seq = wrist.copy(), 0.0, 0
        self.rng = np.random.default_rng([self.seed, len(object_id)])
        self._tracked_at = -np.inf
        self._track()
        self._outcome_done = False

    def _clear_of_object(self, wrist: np.ndarray, approach: np.ndarray) -> np.ndarray:
        """Back the hand off along its approach until closing it there, in any preshape, would grasp
        nothing: the fingers' sweep from open to their limit (seven postures each) stays
        CLEARANCE_M from the object. What an operator drives in from (the thesis' pre-grasp pose)."""
        p, sim, c = self.p, self.sim, self.client
        hand = sim.hand
        upper = np.array([p.getJointInfo(hand.id, hand.joints[n], physicsClientId=c)[9] for n in FLEXION])
        closed = np.minimum(FLEXION_TARGET, upper)
        opened = np.asarray(OPEN_FLEXION, float)
        position = np.asarray(wrist[:3], float).copy()
        for _ in range(100):
            _place(sim, position, wrist[3:])
            touches = False
            for preshape in np.deg2rad((0.0, 60.0, 90.0)):
                for alpha in np.linspace(0.0, 1.0, 7):
                    hand.set_preshape(np.append(opened + alpha * (closed - opened), preshape))
                    p.performCollisionDetection(physicsClientId=c)
                    if p.getClosestPoints(hand.id, sim.obj, CLEARANCE_M, physicsClientId=c):
                        touches = True
                        break
                if touches:
                    break
            if not touches:
                break
            position = position - approach * 0.005
        hand.set_preshape(np.append(opened, 0.0))
        return np.concatenate([position, wrist[3:]])

    def _track(self) -> None:
        pos, orn = self.sim.object_pose()
        s = self.settings
        pos = np.asarray(pos) + self.rng.normal(0, s.tracker_noise_m, 3) if s.tracker_noise_m > 0 else np.asarray(pos)
        self._tracked, self._tracked_at = np.concatenate([pos, orn]), self.time

    def _outcome(self, kind: str) -> dict:
        if self._outcome_done:
            raise CommandError("command outcome: this scene's object has already been tested; reset first")
        sim = self.sim
        wrist = sim.hand.wrist_pose()
        approach = quat.rotate(wrist[3:], np.array([0.0, 0.0, 1.0]))
        plan = GraspPlan("teleop", 3, approach, wrist[:3], wrist[3:], np.zeros(7))
        test = replace(self.settings.outcome, kind=kind)  # the rig's (or its recipe's) thresholds, the kind asked
        self._outcome_done = True
        stage, drift, rotation = _outcome(sim, plan, wrist[:3], test)
        return {
            "stage": stage,
            "label": _label(stage, test),
            "drift_m": float(min(drift, 1e3)),
            "rotation_rad": float(min(rotation, 1e3)),
        }
