"""The SDH-style hand in PyBullet: loading, wrist motion through a constraint, joints, pad sensing.

The hand's base is a free body held by a ``JOINT_FIXED`` constraint that the rig moves with
``changeConstraint`` (a teleported fixed base grasps far worse). PyBullet puts a free base at its
centre of mass, so the constraint's pivot is the wrist flange, offset from it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspbench.data.contacts import PadContacts
from graspbench.data.hand import HandDescription, sdh_hand
from graspbench.sensing.tactile_model import TactileModel, contact_loads, texel_grid
from recorders.pybullet_rig import quat
from recorders.pybullet_rig.ray_bounds import RayBound

ASSET = Path(__file__).parent / "assets" / "sdh.urdf"
URDF_POINTER = "package://recorders/pybullet_rig/assets/sdh.urdf"
FLEXION = tuple(f"finger{f}_{s}" for f in (1, 2, 3) for s in ("proximal", "distal"))
PALM_COM = np.array([0.0, 0.0, 0.02])  # palm inertial origin in the wrist frame (assets/sdh.urdf)
FLEXION_TARGET = 1.6  # close towards the joint limit; the torque limit decides where the fingers stop


def hand_description() -> HandDescription:
    """The hand description stored with every dataset the PyBullet rig records."""
    return sdh_hand(urdf=URDF_POINTER)


class SimHand:
    """One hand in one PyBullet client."""

    def __init__(self, p, client: int, wrist_position, wrist_quaternion, *, wrist_force: float = 500.0):
        self.p, self.client = p, client
        self.description = hand_description()
        com = np.asarray(wrist_position) + quat.rotate(np.asarray(wrist_quaternion, float), PALM_COM)
        self.id = p.loadURDF(
            str(ASSET),
            com.tolist(),
            list(wrist_quaternion),
            useFixedBase=False,
            flags=p.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=client,
        )
        self.joints: dict[str, int] = {}
        self.links: dict[str, int] = {}
        for j in range(p.getNumJoints(self.id, physicsClientId=client)):
            info = p.getJointInfo(self.id, j, physicsClientId=client)
            self.joints[info[1].decode()] = j
            self.links[info[12].decode()] = j
        self.wrist_force = wrist_force
        self.constraint = p.createConstraint(
            self.id,
            -1,
            -1,
            -1,
            p.JOINT_FIXED,
            [0, 0, 0],
            parentFramePosition=(-PALM_COM).tolist(),
            childFramePosition=list(wrist_position),
            childFrameOrientation=list(wrist_quaternion),
            physicsClientId=client,
        )
        p.changeConstraint(self.constraint, maxForce=wrist_force, physicsClientId=client)
        for link in self.links.values():
            p.changeDynamics(self.id, link, lateralFriction=1.0, physicsClientId=client)
        self._pad_links = [self.links[pad.link] for pad in self.description.pads]
        self._grids = [texel_grid(pad).reshape(-1, 3) for pad in self.description.pads]
        # pad placement on its link: constant, so built once rather than at every frame
        self._pad_offsets = [
            (np.asarray(pad.position), quat.matrix(np.asarray(pad.quaternion))) for pad in self.description.pads
        ]
        self.torques = np.zeros(6)

    # --- commands --------------------------------------------------------------------------------
    def set_preshape(self, angles: np.ndarray) -> None:
        """Put the fingers at ``angles`` (six flexion values, then the preshape joint) instantly."""
        p, c = self.p, self.client
        for name, q in zip(FLEXION, angles[:6]):
            p.resetJointState(self.id, self.joints[name], float(q), physicsClientId=c)
        for name in ("preshape", "preshape_mimic"):
            p.resetJointState(self.id, self.joints[name], float(angles[6]), physicsClientId=c)
            p.setJointMotorControl2(
                self.id,
                self.joints[name],
                p.POSITION_CONTROL,
                targetPosition=float(angles[6]),
                force=20.0,
                physicsClientId=c,
            )
        self.preshape_angle = float(angles[6])
        self.hold_open()

    def hold_open(self) -> None:
        for name in FLEXION:
            self.p.setJointMotorControl2(
                self.id,
                self.joints[name],
                self.p.VELOCITY_CONTROL,
                targetVelocity=0,
                force=5.0,
                physicsClientId=self.client,
            )

    def close(self, torques: np.ndarray) -> None:
        """Close every flexion joint with a constant torque (N.m), as the SDH's current-limited grasp."""
        p, c = self.p, self.client
        self.torques = np.asarray(torques, float)
        for name in FLEXION:  # free the default velocity motors so torque control acts alone
            p.setJointMotorControl2(self.id, self.joints[name], p.VELOCITY_CONTROL, force=0, physicsClientId=c)
        p.setJointMotorControlArray(
            self.id,
            [self.joints[n] for n in FLEXION],
            p.TORQUE_CONTROL,
            forces=self.torques.tolist(),
            physicsClientId=c,
        )

    def reapply_torques(self) -> None:
        """PyBullet clears torque commands after each step."""
        self.p.setJointMotorControlArray(
            self.id,
            [self.joints[n] for n in FLEXION],
            self.p.TORQUE_CONTROL,
            forces=self.torques.tolist(),
            physicsClientId=self.client,
        )

    def move_wrist(self, position, quaternion) -> None:
        self.p.changeConstraint(
            self.constraint, list(position), list(quaternion), maxForce=self.wrist_force, physicsClientId=self.client
        )

    # --- readings ----------------------------------------------------------------------------------
    def joint_angles(self) -> np.ndarray:
        states = self.p.getJointStates(
            self.id, [self.joints[n] for n in (*FLEXION, "preshape")], physicsClientId=self.client
        )
        return np.array([s[0] for s in states])

    def joint_velocities(self) -> np.ndarray:
        states = self.p.getJointStates(self.id, [self.joints[n] for n in FLEXION], physicsClientId=self.client)
        return np.array([s[1] for s in states])

    def action(self) -> np.ndarray:
        return np.append(np.full(6, FLEXION_TARGET), self.preshape_angle)

    def wrist_pose(self) -> np.ndarray:
        pos, orn = self.p.getBasePositionAndOrientation(self.id, physicsClientId=self.client)
        wrist = np.asarray(pos) - quat.rotate(np.asarray(orn), PALM_COM)
        return np.concatenate([wrist, orn])

    def pad_frames(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """World pose of every pad: origin and rotation matrix (columns = pad axes)."""
        out = []
        states = self.p.getLinkStates(
            self.id, self._pad_links, computeForwardKinematics=True, physicsClientId=self.client
        )
        for (position, pad_rot), state in zip(self._pad_offsets, states):
            link_pos, link_rot = np.asarray(state[4]), quat.matrix(np.asarray(state[5]))
            out.append((link_pos + link_rot @ position, link_rot @ pad_rot))
        return out

    def sense(
        self,
        obj: int,
        model: TactileModel,
        rng: np.random.Generator | None,
        *,
        object_mask: int,
        bound: RayBound | None = None,
        felt: list | None = None,
    ) -> dict[str, np.ndarray]:
        """Pressure images (kPa) of every pad touching ``obj``; untouched pads read noise only.

        ``bound`` (:func:`~recorders.pybullet_rig.ray_bounds.object_bound` of ``obj``) skips the rays
        that cannot reach it; the images are the same without it, only slower. When ``felt`` is a
        list, the frame's :class:`~graspbench.data.contacts.PadContacts` is appended to it: what
        the sensor-shift track renders through other sensor models.
        """
        p, c = self.p, self.client
        pads = self.description.pads
        frames = self.pad_frames()
        forces = np.zeros(len(pads))
        points: list[list[tuple[float, float, float]]] = [[] for _ in pads]
        for contact in p.getContactPoints(self.id, obj, physicsClientId=c):
            link, force = contact[3], contact[9]
            if force <= 0 or link not in self._pad_links:
                continue
            pos_on_hand, normal_on_obj = np.asarray(contact[5]), np.asarray(contact[7])
            k = self._pad_links.index(link)
            origin, rot = frames[k]
            local = rot.T @ (pos_on_hand - origin)
            pad = pads[k]
            # Any contact on the link's inner face, pushing along the pad normal, loads the skin: a rigid
            # link touches at its ends, but a skin spreads that load over wherever it is indented.
            on_face = (
                abs(local[0]) <= pad.cols * pad.pitch_m / 2 + 2e-3
                and abs(local[2]) < 3e-3
                and rot[:, 2] @ normal_on_obj < -0.5
            )
            if on_face:
                forces[k] += force
                points[k].append((float(local[0]), float(local[1]), float(force)))
        gaps: dict[int, np.ndarray] = {}
        touched = np.flatnonzero(forces > 0)
        if len(touched):
            back, front = 0.004, 0.004  # rays start inside the link and end beyond the skin
            starts, ends = [], []
            for k in touched:
                origin, rot = frames[k]
                centres = origin + self._grids[k] @ rot.T
                normal = rot[:, 2]
                starts.append(centres - back * normal)
                ends.append(centres + front * normal)
            starts, ends = np.concatenate(starts), np.concatenate(ends)
            if bound is None:
                cast = np.arange(len(starts))
            else:
                cast = np.flatnonzero(
                    bound.candidates(starts, ends, *p.getBasePositionAndOrientation(obj, physicsClientId=c))
                )
            fractions = np.full(len(starts), np.nan)
            if len(cast):
                hits = p.rayTestBatch(
                    starts[cast].tolist(), ends[cast].tolist(), collisionFilterMask=object_mask, physicsClientId=c
                )
                fractions[cast] = [h[2] if h[0] == obj else np.nan for h in hits]
            offset = 0
            for k in touched:
                n = pads[k].size
                gaps[int(k)] = -back + fractions[offset : offset + n] * (back + front)
                offset += n
        noise_state = rng.bit_generator.state if felt is not None and rng is not None and model.noise_kpa > 0 else None
        contacts = PadContacts(forces, gaps, points, noise_state)
        if felt is not None:
            felt.append(contacts)
        return dict(
            zip(
                self.description.pad_names,
                model.render_all(pads, contact_loads(contacts, pads, model.skin_m, model), rng),
            )
        )
