"""Grasp strategies of thesis 3.2.2, the planner of 3.4.1 and the exploration of 4.3.1.

A strategy turns an object and a random generator into a :class:`GraspPlan`: where the wrist goes,
which way the palm faces (its z axis is the approach direction, pointing at the centre of mass),
the roll about it, the preshape, and how the object stands. The hand is placed so that the palm
stands ``gap`` beyond the object's surface along the approach: larger gaps leave only the
fingertips on the object.

- ``spherical`` (levels 1-2): approach sampled uniformly on the unit sphere, preshape drawn from
  the three of figure 3.5 (7th joint 0, 60 or 90 deg).
- ``side`` (level 3, cylinders and bottles): approach 0-20 deg above the horizontal plane, parallel
  preshape (7th joint 0 deg), closing across the object's vertical axis.
- ``top`` (level 3): approach from above, ball preshape (7th joint 60 deg).
- ``box`` (level 3): approach in the plane of the world z axis and the box's longest horizontal
  axis (its longest axis when that is not vertical), from the side (0 deg) to straight down
  (90 deg), parallel preshape closing across the box's narrowest width.
- ``sphere`` (level 3): the sphere's own strategy, spherical approach with the ball or parallel preshape.
- ``planner`` (3.4.1): the next hypothesis of :mod:`.planner` for this object; the hand approaches
  until contact and backs off in the trial.
- ``explore`` (4.3.1): a grasp drawn around the object's initial grasp, the object standing or lying.
Level-3 finger joints: proximal in [-90, -70] deg, distal in [-10, 10] deg (thesis 3.2.2); each
strategy's preshapes (7th joint, deg) can be changed with the ``preshapes_deg`` option of a recipe.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from recorders.pybullet_rig.grasp_plan import PALM_TOP, GraspPlan, palm_frame, quat_from_matrix, support
from recorders.pybullet_rig.objects import ObjectSpec

PRESHAPES = {"parallel": 0.0, "ball": np.pi / 3, "opposed": np.pi / 2}


def _plan(obj: ObjectSpec, vertices, approach, closing, preshape, strategy, level, rng, gap_range, lateral_m):
    rotation = palm_frame(approach, closing)
    gap = rng.uniform(*gap_range)
    reach = support(vertices, -approach)
    offset = rotation[:, :2] @ rng.normal(0.0, lateral_m, 2)  # off-centre placement, in the palm plane
    wrist = -approach * (reach + gap + PALM_TOP) + offset
    return GraspPlan(strategy, level, approach, wrist, quat_from_matrix(rotation), preshape)


def _open_fingers(rng) -> np.ndarray:
    """Thesis 3.2.2: proximal joints in [-90, -70] deg (open wide), distal in [-10, 10] deg."""
    return np.deg2rad(np.concatenate([[rng.uniform(-90, -70), rng.uniform(-10, 10)] for _ in range(3)]))


def _pick_preshape(rng, preshapes_deg) -> float:
    return float(np.deg2rad(preshapes_deg[rng.integers(len(preshapes_deg))]))


def _any_direction(rng) -> tuple[np.ndarray, np.ndarray]:
    """An approach uniform on the unit sphere (towards the centre) and a random roll."""
    u = rng.normal(size=3)
    return -u / np.linalg.norm(u), rng.normal(size=3)


def spherical(
    obj: ObjectSpec, vertices: np.ndarray, rng: np.random.Generator, *, preshapes_deg=None, **kw
) -> GraspPlan:
    approach, closing = _any_direction(rng)
    if preshapes_deg is None:
        angle = PRESHAPES[("parallel", "ball", "opposed")[rng.integers(3)]]
    else:
        angle = _pick_preshape(rng, preshapes_deg)
    return _plan(obj, vertices, approach, closing, np.append(_open_fingers(rng), angle), "spherical", 1, rng, **kw)


def sphere(
    obj: ObjectSpec, vertices: np.ndarray, rng: np.random.Generator, *, preshapes_deg=(60, 0), **kw
) -> GraspPlan:
    approach, closing = _any_direction(rng)
    preshape = np.append(_open_fingers(rng), _pick_preshape(rng, preshapes_deg))
    return _plan(obj, vertices, approach, closing, preshape, "sphere", 3, rng, **kw)


def box(obj: ObjectSpec, vertices: np.ndarray, rng: np.random.Generator, *, preshapes_deg=(0,), **kw) -> GraspPlan:
    extents = np.ptp(vertices, axis=0)
    horizontal = np.argsort(extents[:2])[::-1]  # the box's own axes are the world's: it stands aligned
    longest = int(np.argmax(extents)) if np.argmax(extents) != 2 else int(horizontal[0])
    axis = np.eye(3)[longest] * rng.choice([-1.0, 1.0])
    elevation = rng.uniform(0, np.pi / 2)  # from the side along the long axis to straight down
    approach = -(np.cos(elevation) * axis + np.sin(elevation) * np.array([0.0, 0.0, 1.0]))
    closing = np.cross([0.0, 0.0, 1.0], axis)  # across the plane: the fingers span the narrow width
    preshape = np.append(_open_fingers(rng), _pick_preshape(rng, preshapes_deg))
    return _plan(obj, vertices, approach, closing, preshape, "box", 3, rng, **kw)


def side(obj: ObjectSpec, vertices: np.ndarray, rng: np.random.Generator, **kw) -> GraspPlan:
    azimuth = rng.uniform(0, 2 * np.pi)
    elevation = np.deg2rad(rng.uniform(0, 20))  # the hand sits above the horizon, pointing down to the COM
    approach = -np.array([np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth), np.sin(elevation)])
    closing = np.cross([0.0, 0.0, 1.0], approach)  # fingers close horizontally, across the vertical axis
    return _plan(
        obj, vertices, approach, closing, np.append(_open_fingers(rng), PRESHAPES["parallel"]), "side", 3, rng, **kw
    )


def top(obj: ObjectSpec, vertices: np.ndarray, rng: np.random.Generator, **kw) -> GraspPlan:
    tilt = np.deg2rad(rng.uniform(0, 10))
    azimuth = rng.uniform(0, 2 * np.pi)
    approach = -np.array([np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), np.cos(tilt)])
    roll = rng.uniform(0, 2 * np.pi)
    closing = np.array([np.cos(roll), np.sin(roll), 0.0])
    return _plan(
        obj, vertices, approach, closing, np.append(_open_fingers(rng), PRESHAPES["ball"]), "top", 3, rng, **kw
    )


def planner(
    obj: ObjectSpec,
    vertices: np.ndarray,
    rng: np.random.Generator,
    *,
    trial_round: int = 0,
    orientations=None,
    offsets_m=(0.0, 0.01, 0.02, 0.03),
    standoff_m: float = 0.1,
    back_off_m: float = 0.005,
    noise_m=(0.002, 0.002),
    **_,
) -> GraspPlan:
    """Hypothesis ``trial_round`` of the object's plan; ``noise_m`` = (low, high) of the per-axis
    standard deviation of the executed hand position (thesis 5.2.2: 0.4-1.1 cm on real executions)."""
    from recorders.pybullet_rig.planner import ORIENTATIONS, orientation, planned_grasps

    _, table = planned_grasps(obj, orientations=tuple(orientations or ORIENTATIONS), offsets=tuple(offsets_m))
    name, hyp, offset = table[trial_round % len(table)]
    q = orientation(name)
    rot = Rotation.from_quat(q)
    approach, closing = rot.apply(hyp.approach), rot.apply(hyp.closing)
    sigma = rng.uniform(*noise_m, size=3)
    target = rot.apply(hyp.face_centre) + rng.normal(0.0, sigma)
    wrist = target - approach * (standoff_m + PALM_TOP)
    preshape = np.append(np.deg2rad([-80.0, 0.0] * 3), PRESHAPES["parallel"])
    return GraspPlan(
        "planner",
        3,
        approach,
        wrist,
        quat_from_matrix(palm_frame(approach, closing)),
        preshape,
        object_orientation=tuple(q),
        approach_until_contact=True,
        back_off_m=back_off_m + offset,
    )


def explore(
    obj: ObjectSpec,
    vertices: np.ndarray,
    rng: np.random.Generator,
    *,
    initial=None,
    sigma_p_m: float = 0.01,
    kappa: float = 500.0,
    lying_fraction: float = 0.5,
    gap_m: float = 0.01,
    **_,
) -> GraspPlan:
    """A grasp from P(g_r | g_i) around the object's initial grasp (:mod:`.exploration`)."""
    from recorders.pybullet_rig.exploration import initial_grasp, object_pose, sample_grasp

    g_i = initial_grasp(obj, vertices, **((initial or {}).get(obj.name, {})), gap_m=gap_m)
    position, q_rel = sample_grasp(g_i, rng, sigma_p_m=sigma_p_m, kappa=kappa)
    q_obj = object_pose(g_i, rng, lying=rng.uniform() < lying_fraction)
    rot = Rotation.from_quat(q_obj)
    wrist_rot = rot * Rotation.from_quat(q_rel)
    approach = wrist_rot.as_matrix()[:, 2]
    preshape = np.append(np.deg2rad([-80.0, 0.0] * 3), PRESHAPES["parallel"])
    return GraspPlan(
        "explore", 3, approach, rot.apply(position), wrist_rot.as_quat(), preshape, object_orientation=tuple(q_obj)
    )


STRATEGIES = {
    "spherical": spherical,
    "side": side,
    "top": top,
    "box": box,
    "sphere": sphere,
    "planner": planner,
    "explore": explore,
}
_PLACED = ("spherical", "side", "top", "box", "sphere")  # strategies that place the palm a random gap off the surface


def plan_grasp(
    strategy: str,
    obj: ObjectSpec,
    vertices: np.ndarray,
    rng: np.random.Generator,
    *,
    gap_range=(0.0, 0.08),
    lateral_m: float = 0.015,
    trial_round: int = 0,
    options=None,
) -> GraspPlan:
    """Plan one grasp; ``options`` are the strategy's keyword options from the recipe."""
    try:
        fn = STRATEGIES[strategy]
    except KeyError:
        raise KeyError(f"unknown strategy {strategy!r}; known: {', '.join(STRATEGIES)}") from None
    options = dict(options or {})
    if strategy in _PLACED:  # a recipe may set their gap_range and lateral_m too
        return fn(obj, vertices, rng, **{"gap_range": gap_range, "lateral_m": lateral_m, **options})
    return fn(obj, vertices, rng, trial_round=trial_round, **options)
