"""One simulated grasp trial: place the hand, preshape, close, record, test the outcome, label it.

1. The object stands at the origin, held by a fixture (a fixed constraint of limited force that
   stands in for the support surface and lets the fingers push the object a little).
2. The hand is placed by a :class:`~recorders.pybullet_rig.strategies.GraspPlan` (backed off along
   the approach until it does not overlap the object) and preshaped.
3. The flexion joints close with constant torques; frames are recorded at ``fps`` from the first
   hand-object contact until the joints are still (steady state) or ``close_s`` runs out.
4. The analytic quality of the steady-state contacts is computed (:mod:`.quality`).
5. The fixture lets go and the outcome test runs: ``"staged"`` (thesis 3.2.3 / 3.4.3: lift,
   transport, rotate +-120 deg about the approach, push; stable once "rotated" is reached) or
   ``"lift"`` (chapter 4: lift 5 cm; stable if the object neither slips nor rotates in the hand)
   or ``"tasks"`` (thesis 5.2.2: lift, horizontal transport Tr, then tilt about a horizontal axis to
   90 deg (R90) and on to 180 deg (R180); stable once transported). Its task labels: hand-over =
   Tr held; pouring = R90 held and the top of the object free of the hand; dishwashing = R180 held
   and the top free, "free" meaning the grasp does not approach from above (approach within 45 deg
   of straight down blocks the top). The thesis' further hand-over condition (enough of the object
   left uncovered to hand it over) is not modelled.
   Each stage holds while the object's drift and rotation relative to the hand stay below the
   thresholds; the continuous drift and rotation are kept, since labels near a threshold are fragile.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from graspbench.data.analytic import QualityThresholds
from graspbench.data.outcome import label_of
from graspbench.data.writer import EpisodeMeta
from graspbench.sensing.tactile_model import TactileModel, contact_loads
from recorders.pybullet_rig import quat
from recorders.pybullet_rig.grasp_plan import GraspPlan
from recorders.pybullet_rig.objects import ObjectSpec, create_body
from recorders.pybullet_rig.quality import grasp_quality
from recorders.pybullet_rig.ray_bounds import object_bound
from recorders.pybullet_rig.sim_hand import PALM_COM, SimHand

OBJECT_GROUP = 2  # collision filter group of the grasped object; pad rays see nothing else


@dataclass(frozen=True)
class PhysicsSettings:
    """Contact-accurate defaults: about 1 mm worst penetration on these objects."""

    dt: float = 1 / 500
    solver_iterations: int = 50
    fps: int = 50


@dataclass(frozen=True)
class OutcomeTest:
    kind: str = "staged"  # "staged", "lift" or "tasks"
    lift_m: float = 0.10
    transport_m: float = 0.15
    rotate_deg: float = 120.0
    push_n: float = 3.0
    max_drift_m: float = 0.02
    max_rotation_deg: float = 20.0
    # Where "moved in the hand" is measured: the object's centre of mass ("com", the v1/v2 recipes),
    # or the object point at the centroid of the hand's contacts when the test starts ("grasp"): slip
    # at the fingers, so that a large object pivoting by a few degrees (bounded by max_rotation_deg)
    # does not count as slip because its centre of mass is far from the fingers.
    drift_at: str = "com"
    settle_s: float = 0.0  # time the released object settles in the hand before the test (0: the v1 recipes)
    dishwashing_classes: tuple[str, ...] = ()  # "tasks": object classes that afford dishwashing; () any
    handover_free_m: float = 0.0  # "tasks": object height the hand must leave free for hand-over; 0 not checked

    def __post_init__(self):
        if self.kind not in ("staged", "lift", "tasks"):
            raise ValueError(f"outcome test kind {self.kind!r}: expected 'staged', 'lift' or 'tasks'")
        if self.drift_at not in ("com", "grasp"):
            raise ValueError(f"outcome test drift_at {self.drift_at!r}: expected 'com' or 'grasp'")
        object.__setattr__(self, "dishwashing_classes", tuple(self.dishwashing_classes))


@dataclass(frozen=True)
class TrialSettings:
    physics: PhysicsSettings = field(default_factory=PhysicsSettings)
    tactile: TactileModel = field(default_factory=TactileModel)
    outcome: OutcomeTest = field(default_factory=OutcomeTest)
    thresholds: QualityThresholds = field(default_factory=QualityThresholds)
    close_s: float = 1.2
    still_rad_s: float = 0.05  # steady state: every flexion joint slower than this for 0.1 s
    torques: tuple[float, ...] = (0.6, 0.35) * 3  # proximal, distal per finger (N.m)
    fixture_force_factor: float = 1.5  # fixture holds up to this many times the object's weight
    tracker_noise_m: float = 0.002  # object pose "as a tracker sees it"; 0 switches it off
    tracker_noise_deg: float = 1.0
    sensor_noise: bool = True
    sense: bool = True  # False: physics only (no tactile, no tracker, no frames kept)
    # Touch under load (v4): frames while the released object settles in the hand and through the
    # first ``under_load_lift_m`` of the lift, kept apart from the pre-lift frames (TrialResult.load_frames).
    under_load: bool = False
    under_load_lift_m: float = 0.015
    # Torsional friction from the contact patch (v4): when the fixture lets go, the object's spinning
    # friction becomes a soft finger's, (2/3) mu a for a disc of radius a under uniform pressure
    # (Howe & Cutkosky 1996), a from the compressed skin's area in the last pre-lift frame's contacts,
    # averaged over the touched pads (soft_finger_friction). PyBullet has one spinning coefficient per
    # body, so it is one per trial.
    soft_finger: bool = False


@dataclass
class TrialResult:
    frames: list[dict]
    meta: EpisodeMeta
    analytic_stable: bool
    contact: bool
    felt: list = field(default_factory=list)  # one PadContacts per frame (graspbench.data.contacts stores them)
    load_frames: list = field(default_factory=list)  # under load (TrialSettings.under_load), each with a "phase"
    load_felt: list = field(default_factory=list)  # their PadContacts
    physics: dict = field(default_factory=dict)  # the trial's drawn physics (variation.TrialPhysics), {} if none
    spinning_friction: float = float("nan")  # the soft finger's coefficient (soft_finger), NaN if unset
    lift_poses: dict = field(
        default_factory=dict
    )  # tracked poses before and after the lift (graspbench.data.lift_poses)


def _relative(hand_pose: np.ndarray, obj_pos, obj_orn) -> tuple[np.ndarray, np.ndarray]:
    """Object position and orientation in the wrist frame."""
    inv = quat.conj(hand_pose[3:])
    return quat.rotate(inv, np.asarray(obj_pos) - hand_pose[:3]), quat.mul(inv, np.asarray(obj_orn))


class _Sim:
    """A PyBullet world with one object and the hand."""

    def __init__(
        self,
        p,
        client,
        obj: ObjectSpec,
        plan: GraspPlan,
        settings: TrialSettings,
        object_orientation=(0.0, 0.0, 0.0, 1.0),
        object_position=(0.0, 0.0, 0.0),
    ):
        self.p, self.c, self.settings = p, client, settings
        ph = settings.physics
        p.resetSimulation(physicsClientId=client)
        p.setPhysicsEngineParameter(
            fixedTimeStep=ph.dt,
            numSolverIterations=ph.solver_iterations,
            deterministicOverlappingPairs=1,
            physicsClientId=client,
        )
        p.setGravity(0, 0, -9.81, physicsClientId=client)
        self.obj = create_body(p, client, obj, [float(x) for x in object_position], list(object_orientation))
        p.setCollisionFilterGroupMask(self.obj, -1, OBJECT_GROUP, 0xFFFF, physicsClientId=client)
        self.spec = obj
        mass = p.getDynamicsInfo(self.obj, -1, physicsClientId=client)[0]
        # The fixture holds the body where it was created: its centre of mass, which a com_offset moves
        # away from the geometric centre (at the origin for the v1-v3 recipes, so the same as before).
        com = [0, 0, 0] if not any(obj.com_offset) and not any(object_position) else list(self.object_pose()[0])
        self.fixture = p.createConstraint(
            self.obj,
            -1,
            -1,
            -1,
            p.JOINT_FIXED,
            [0, 0, 0],
            [0, 0, 0],
            com,
            childFrameOrientation=list(object_orientation),
            physicsClientId=client,
        )
        p.changeConstraint(
            self.fixture, maxForce=settings.fixture_force_factor * mass * 9.81 + 1.0, physicsClientId=client
        )
        self.mass = mass
        self.ray_bound = object_bound(p, client, self.obj)
        self.hand = SimHand(p, client, plan.wrist_position, plan.wrist_quaternion)
        self.hand.set_preshape(plan.preshape)
        self.steps_per_frame = max(1, round(1 / (ph.fps * ph.dt)))

    def step(self, n: int = 1):
        for _ in range(n):
            self.hand.reapply_torques()
            self.p.stepSimulation(physicsClientId=self.c)

    def in_contact(self) -> bool:
        return bool(self.p.getContactPoints(self.hand.id, self.obj, physicsClientId=self.c))

    def object_pose(self):
        """The body's pose as PyBullet keeps it: at its centre of mass."""
        return self.p.getBasePositionAndOrientation(self.obj, physicsClientId=self.c)

    def seen_pose(self):
        """The object's pose at its geometric centre, where a tracker sees it: the centre of mass of a
        partly filled container (a v4 variation) is not visible, so it must not show in the pose."""
        pos, orn = self.object_pose()
        if not any(self.spec.com_offset):
            return pos, orn  # v1-v3: the same numbers, untouched
        return tuple(np.asarray(pos) - quat.rotate(np.asarray(orn), np.asarray(self.spec.com_offset))), orn


def _place(sim: _Sim, wrist: np.ndarray, orientation) -> None:
    """Put the hand at ``wrist`` at once (no dynamics): the wrist target and the palm body itself."""
    sim.hand.move_wrist(wrist, orientation)
    com = wrist + quat.rotate(np.asarray(orientation), PALM_COM)
    sim.p.resetBasePositionAndOrientation(sim.hand.id, com.tolist(), list(orientation), physicsClientId=sim.c)


def _back_off(sim: _Sim, plan: GraspPlan, wrist=None) -> np.ndarray:
    """Move the wrist back along the approach until the hand does not overlap the object."""
    p, c = sim.p, sim.c
    wrist = np.asarray(plan.wrist_position if wrist is None else wrist, float)
    for _ in range(60):
        p.performCollisionDetection(physicsClientId=c)
        if not any(cp[8] < -1e-4 for cp in p.getClosestPoints(sim.hand.id, sim.obj, 0.0, physicsClientId=c)):
            break
        wrist = wrist - plan.approach * 0.002
        _place(sim, wrist, plan.wrist_quaternion)
    return wrist


def _approach_until_contact(sim: _Sim, plan: GraspPlan, step_m: float = 0.002, max_m: float = 0.3) -> np.ndarray:
    """The planner's execution (thesis 3.4.1): in along the approach until the hand touches, then back off."""
    p, c = sim.p, sim.c
    wrist = np.asarray(plan.wrist_position, float)
    for _ in range(int(max_m / step_m)):
        p.performCollisionDetection(physicsClientId=c)
        if p.getClosestPoints(sim.hand.id, sim.obj, 0.0, physicsClientId=c):
            break
        wrist = wrist + plan.approach * step_m
        _place(sim, wrist, plan.wrist_quaternion)
    wrist = wrist - plan.approach * plan.back_off_m
    _place(sim, wrist, plan.wrist_quaternion)
    return _back_off(sim, plan, wrist)


def _tracked(pos, orn, rng: np.random.Generator, settings: TrialSettings):
    """An object pose as the tracker sees it: position and orientation noise of the settings."""
    pos = np.asarray(pos) + rng.normal(0, settings.tracker_noise_m, 3)
    wobble = rng.normal(0, np.deg2rad(settings.tracker_noise_deg), 3)
    orn = quat.mul(quat.from_axis_angle(wobble, np.linalg.norm(wobble)), np.asarray(orn)) if wobble.any() else orn
    return pos, orn


def run_trial(
    p,
    client: int,
    obj: ObjectSpec,
    plan: GraspPlan,
    settings: TrialSettings,
    *,
    rng: np.random.Generator,
    seed: int,
    object_orientation=None,
    object_position=(0.0, 0.0, 0.0),
) -> TrialResult:
    """Run one trial in ``client`` and return its frames and episode fields.

    The object's geometric centre is at ``object_position`` (the origin, where every plan assumes
    it, unless a recipe's variation misplaces it), turned by ``object_orientation`` (a lying box;
    default: the plan's).
    """
    sim = _Sim(
        p,
        client,
        obj,
        plan,
        settings,
        plan.object_orientation if object_orientation is None else object_orientation,
        object_position,
    )
    wrist = _approach_until_contact(sim, plan) if plan.approach_until_contact else _back_off(sim, plan)
    sensor_rng = rng if settings.sensor_noise else None
    tracker = settings.tracker_noise_m > 0 or settings.tracker_noise_deg > 0
    felt: list = []

    def frame(into: list | None = None) -> dict:
        if not settings.sense:
            return {}
        pos, orn = sim.seen_pose()
        if tracker:
            pos, orn = _tracked(pos, orn, rng, settings)
        return {
            "tactile": sim.hand.sense(
                sim.obj,
                settings.tactile,
                sensor_rng,
                object_mask=OBJECT_GROUP,
                bound=sim.ray_bound,
                felt=felt if into is None else into,
            ),
            "state": sim.hand.joint_angles(),
            "wrist_pose": sim.hand.wrist_pose(),
            "object_pose": np.concatenate([pos, orn]),
            "action": sim.hand.action(),
        }

    # Close and record from first contact to steady state.
    sim.hand.close(np.asarray(settings.torques))
    frames: list[dict] = []
    steps = int(settings.close_s / settings.physics.dt)
    still = 0
    contact = False
    framed = -1  # step of the last recorded frame
    for step in range(steps):
        sim.step()
        contact = contact or sim.in_contact()
        if contact and step % sim.steps_per_frame == 0:
            frames.append(frame())
            framed = step
        moving = np.abs(sim.hand.joint_velocities()).max() > settings.still_rad_s
        still = 0 if moving else still + 1
        if step * settings.physics.dt > 0.2 and still * settings.physics.dt >= 0.1:
            break
    if framed != step:
        frames.append(frame())  # the final frame is the steady state itself, recorded even without contact
    contact = sim.in_contact()

    # Analytic quality from the steady-state contacts.
    cps = p.getContactPoints(sim.hand.id, sim.obj, physicsClientId=client)
    com = np.asarray(sim.object_pose()[0])
    points = np.array([cp[6] for cp in cps]) if cps else np.zeros((0, 3))
    normals = -np.array([cp[7] for cp in cps]) if cps else np.zeros((0, 3))  # into the object
    mu = obj.friction * 1.0
    quality = grasp_quality(points, normals, com, mu)
    analytic_stable = settings.thresholds.stable(quality)

    free_height = _free_height(sim, points, wrist) if settings.outcome.handover_free_m > 0 else np.inf
    manipulations: dict[str, bool] = {}  # which task manipulations held, filled by a "tasks" outcome test
    lift_poses: dict = {}
    spinning = float("nan")
    if settings.soft_finger and contact and felt:
        spinning = soft_finger_friction(felt[-1], sim.hand.description, obj.friction, settings.tactile)
        p.changeDynamics(sim.obj, -1, spinningFriction=spinning, physicsClientId=client)
    load_frames: list = []
    load_felt: list = []

    def under_load(phase: str) -> None:
        load_frames.append({**frame(load_felt), "phase": phase})

    stage, drift, rotation = (
        _outcome(
            sim,
            plan,
            wrist,
            settings.outcome,
            manipulations,
            lift_poses,
            under_load if settings.under_load and settings.sense else None,
            settings.under_load_lift_m,
        )
        if contact
        else ("reached", np.inf, np.inf)
    )
    if lift_poses and tracker:  # as the tracker saw them; a generator of its own leaves the trial's stream alone
        noise = np.random.default_rng([seed, 1])
        for key in ("object_before", "object_after"):
            lift_poses[key] = np.concatenate(_tracked(lift_poses[key][:3], lift_poses[key][3:], noise, settings))
    label = _label(stage, settings.outcome)
    meta = EpisodeMeta(
        object_id=obj.object_id,
        object_class=obj.object_class,
        object_scale=obj.scale,
        strategy=plan.strategy,
        level=plan.level,
        preshape=plan.preshape,
        approach=plan.approach,
        rig="pybullet",
        seed=seed,
        label=label,
        stage=stage,
        drift_m=float(min(drift, 1e3)),
        rotation_rad=float(min(rotation, 1e3)),
        quality=np.where(np.isfinite(quality), quality, 1e3).astype(np.float32),
        task_labels=(
            task_labels(manipulations, plan, obj.object_class, settings.outcome, free_height)
            if settings.outcome.kind == "tasks"
            else np.full(3, -1, np.int8)
        ),
    )
    return TrialResult(
        frames,
        meta,
        analytic_stable,
        contact,
        felt,
        load_frames=load_frames,
        load_felt=load_felt,
        spinning_friction=spinning,
        lift_poses=lift_poses,
    )


def soft_finger_friction(contacts, hand, friction: float, model: TactileModel) -> float:
    """The spinning friction coefficient (m) of a soft finger, (2/3) mu a, from one frame's contacts.

    a is the radius of a disc of the compressed skin's area (the texels that carry load in the
    pressure model, before the sensor's response blurs them and its noise is added), averaged over
    the pads that touch; mu is the object's coefficient times the hand's (1.0). A frame that
    touches nothing gives v3's constant, 0.005 m.
    """
    radii = []
    for pad, load in zip(hand.pads, contact_loads(contacts, hand.pads, model.skin_m, model)):
        touched = int((load > 0).sum())
        if touched:
            radii.append(np.sqrt(touched * pad.pitch_m**2 / np.pi))
    if not radii:
        return 0.005
    return float(2.0 / 3.0 * friction * np.mean(radii))


def _free_height(sim: _Sim, points: np.ndarray, wrist: np.ndarray) -> float:
    """How much of the object's height (its own z) the hand leaves uncovered, above or below it."""
    pos, orn = sim.seen_pose()  # the mesh's z is about its geometric centre
    inv = quat.conj(np.asarray(orn))
    covered = np.array([quat.rotate(inv, np.asarray(q) - pos)[2] for q in [*points, wrist]])
    z = sim.spec.mesh().vertices[:, 2] if sim.spec.shape != "urdf" else covered
    return float(max(z.max() - covered.max(), covered.min() - z.min(), 0.0))


def task_labels(
    held: dict[str, bool],
    plan: GraspPlan,
    object_class: str = "",
    test: OutcomeTest | None = None,
    free_height: float = np.inf,
) -> np.ndarray:
    """(hand-over, pouring, dishwashing) from the manipulations held and the geometric constraints.

    The top is free when the grasp does not come from above the object (its own up, turned by the
    plan's object orientation); hand-over needs ``test.handover_free_m`` of the height free;
    dishwashing only counts for ``test.dishwashing_classes`` (any class when empty).
    """
    test = test or OutcomeTest(kind="tasks")
    approach = np.asarray(plan.approach, float) / np.linalg.norm(plan.approach)
    up = quat.rotate(np.asarray(plan.object_orientation, float), np.array([0.0, 0.0, 1.0]))
    top_free = approach @ up > -np.sqrt(0.5)  # not approaching from above the object's top
    dishwasher = not test.dishwashing_classes or object_class in test.dishwashing_classes
    return np.array(
        [
            held.get("Tr", False) and free_height >= test.handover_free_m,
            held.get("R90", False) and top_free,
            held.get("R180", False) and top_free and dishwasher,
        ],
        np.int8,
    )


STAGES_IN_ORDER = ("reached", "lifted", "transported", "rotated", "pushed")


def _label(stage: str, test: OutcomeTest) -> str:
    return label_of(stage, test.kind)  # the one rule every rig labels by (graspbench.data.outcome)


def _outcome(
    sim: _Sim,
    plan: GraspPlan,
    wrist: np.ndarray,
    test: OutcomeTest,
    manipulations: dict[str, bool] | None = None,
    lift_poses: dict | None = None,
    record=None,
    record_lift_m: float = 0.015,
) -> tuple[str, float, float]:
    """Run the outcome test; returns the highest stage held and the worst drift and rotation.

    A ``"tasks"`` test also records in ``manipulations`` which of Tr, R90 and R180 held; every test
    records in ``lift_poses`` the object and wrist poses before and after the lift. ``record(phase)``,
    when given, is called at the recording's frame rate while the released object settles
    (``"hang"``) and until the wrist has risen by ``record_lift_m`` (``"lift"``).
    """
    done = {} if manipulations is None else manipulations
    p, c, dt = sim.p, sim.c, sim.settings.physics.dt
    p.removeConstraint(sim.fixture, physicsClientId=c)
    every = sim.steps_per_frame
    if test.settle_s > 0:
        # The thesis compares poses before and after the lift with the object resting on a table until
        # then; here it first settles in the hand as the fixture goes (torque-driven fingers push it until
        # they balance), so that settling is not counted as slip.
        settle = int(test.settle_s / dt)
        if record is None:
            sim.step(settle)
        else:
            for i in range(1, settle + 1):
                sim.step()
                if i % every == 0:
                    record("hang")
    hand_pose = sim.hand.wrist_pose()
    anchor = np.zeros(3)  # the object point whose motion in the hand is the drift, in the object's frame
    if test.drift_at == "grasp":
        cps = p.getContactPoints(sim.hand.id, sim.obj, physicsClientId=c)
        if cps:
            obj_pos, obj_orn = sim.object_pose()
            centroid = np.mean([cp[6] for cp in cps], axis=0)
            anchor = quat.rotate(quat.conj(np.asarray(obj_orn)), centroid - np.asarray(obj_pos))

    def anchored(hand, obj_pos, obj_orn):
        point = np.asarray(obj_pos) + quat.rotate(np.asarray(obj_orn), anchor)
        return _relative(hand, point, obj_orn)

    ref_pos, ref_rot = anchored(hand_pose, *sim.object_pose())
    worst = [0.0, 0.0]
    q0 = np.asarray(plan.wrist_quaternion, float)

    def held() -> bool:
        pos, rot = anchored(sim.hand.wrist_pose(), *sim.object_pose())
        worst[0] = max(worst[0], float(np.linalg.norm(pos - ref_pos)))
        worst[1] = max(worst[1], quat.angle(quat.mul(quat.conj(ref_rot), rot)))
        return worst[0] <= test.max_drift_m and worst[1] <= np.deg2rad(test.max_rotation_deg)

    def move(to_pos, to_rot: np.ndarray, seconds: float, start_pos, start_rot: np.ndarray, lift=None) -> bool:
        n = max(1, int(seconds / dt))
        for i in range(1, n + 1):
            s = i / n
            s = s * s * (3 - 2 * s)  # smooth start and stop
            sim.hand.move_wrist(start_pos + (to_pos - start_pos) * s, quat.slerp(start_rot, to_rot, s))
            sim.step()
            if lift is not None and i % every == 0 and (to_pos - start_pos)[2] * s <= record_lift_m + 1e-9:
                lift("lift")
            if i % 10 == 0 and not held():
                return False
        sim.step(int(0.15 / dt))  # settle
        return held()

    def poses() -> tuple[np.ndarray, np.ndarray]:
        return np.concatenate(sim.seen_pose()), sim.hand.wrist_pose()  # as the tracker sees it

    before = poses()
    up = wrist + np.array([0, 0, 0.05 if test.kind == "lift" else test.lift_m])
    lifted = move(up, q0, 0.5, wrist, q0, record)
    if lift_poses is not None:
        after = poses()
        lift_poses.update(object_before=before[0], wrist_before=before[1], object_after=after[0], wrist_after=after[1])
    if not lifted:
        return "reached", *worst
    if test.kind == "lift":
        return "lifted", *worst
    side = np.cross(plan.approach, [0, 0, 1.0])
    side = side / np.linalg.norm(side) if np.linalg.norm(side) > 1e-6 else np.array([1.0, 0, 0])
    there = up + side * test.transport_m
    if not move(there, q0, 0.5, up, q0):
        return "lifted", *worst
    if test.kind == "tasks":
        done["Tr"] = True
        tilt = np.cross(side, [0.0, 0.0, 1.0])  # horizontal, across the transport: the pouring axis
        tilt = tilt / np.linalg.norm(tilt) if np.linalg.norm(tilt) > 1e-6 else np.array([0.0, 1.0, 0])
        r90 = quat.mul(quat.from_axis_angle(tilt, np.pi / 2), q0)
        r180 = quat.mul(quat.from_axis_angle(tilt, np.pi), q0)
        done["R90"] = move(there, r90, 0.6, there, q0)
        done["R180"] = done["R90"] and move(there, r180, 0.6, there, r90)
        return ("rotated" if done["R180"] else "transported"), *worst
    axis = plan.approach / np.linalg.norm(plan.approach)
    turned = quat.mul(quat.from_axis_angle(axis, np.deg2rad(test.rotate_deg)), q0)
    back = quat.mul(quat.from_axis_angle(axis, -np.deg2rad(test.rotate_deg)), q0)
    # +120 deg and back, then -120 deg and back: each leg short enough for slerp to take the intended way.
    legs = ((q0, turned, 0.5), (turned, q0, 0.4), (q0, back, 0.5), (back, q0, 0.4))
    if not all(move(there, b, seconds, there, a) for a, b, seconds in legs):
        return "transported", *worst
    direction = np.cross(axis, [0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    direction /= np.linalg.norm(direction)
    for _ in range(int(0.2 / dt)):
        p.applyExternalForce(
            sim.obj, -1, (direction * test.push_n).tolist(), sim.object_pose()[0], p.WORLD_FRAME, physicsClientId=c
        )
        sim.step()
    sim.step(int(0.15 / dt))
    return ("pushed" if held() else "rotated"), *worst
