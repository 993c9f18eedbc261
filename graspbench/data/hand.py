"""Hand descriptions: the tactile pads and joints a dataset was recorded with.

A dataset stores its hand description next to the data so that features (image moments, 3-D
pressure centroids through forward kinematics) can be computed without the rig that recorded it.

Examples
--------
>>> from graspbench.data.hand import sdh_hand
>>> hand = sdh_hand()
>>> [(p.name, p.shape) for p in hand.pads][:2]
[('finger1_proximal', (14, 6)), ('finger1_distal', (13, 6))]
>>> hand.n_joints
7
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from graspbench.errors import SchemaError


@dataclass(frozen=True)
class PadSpec:
    """One tactile array mounted on a hand link.

    The pad frame has its origin at the pad centre, x along the columns (across the finger),
    y along the rows (along the finger, row 0 nearest the joint) and z the outward surface normal.
    Readings are stored row-major as ``rows * cols`` float32 values in kPa.
    """

    name: str
    link: str
    rows: int
    cols: int
    pitch_m: float  # centre-to-centre texel distance
    texel_m: float  # side of the sensitive square of one texel
    range_kpa: float  # saturation pressure
    position: tuple[float, float, float]  # pad centre in the link frame, metres
    quaternion: tuple[float, float, float, float]  # pad frame in the link frame, (x, y, z, w)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.rows, self.cols)

    @property
    def size(self) -> int:
        return self.rows * self.cols


@dataclass(frozen=True)
class HandDescription:
    """Everything about a hand that a dataset's consumers need.

    Parameters
    ----------
    name : str
        Identifier of the hand model, for example ``"sdh"``.
    joint_names : tuple of str
        Names of the entries of ``observation.state``, in order (radians).
    pads : tuple of PadSpec
        The tactile arrays; each becomes a feature ``observation.tactile.<pad.name>``.
    urdf : str or None
        Where the URDF lives: a path relative to the dataset root, a ``package://`` path of an
        installed Python package, or None when the rig has none.
    """

    name: str
    joint_names: tuple[str, ...]
    pads: tuple[PadSpec, ...]
    urdf: str | None = None
    extra: dict = field(default_factory=dict)

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def pad_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.pads)

    def pad(self, name: str) -> PadSpec:
        for p in self.pads:
            if p.name == name:
                return p
        raise KeyError(f"hand {self.name!r} has no pad {name!r}; pads: {', '.join(self.pad_names)}")

    def to_dict(self) -> dict:
        d = asdict(self)
        d["joint_names"] = list(self.joint_names)
        d["pads"] = [asdict(p) | {"position": list(p.position), "quaternion": list(p.quaternion)} for p in self.pads]
        return d

    @classmethod
    def from_dict(cls, d: dict, *, source: str = "hand description") -> HandDescription:
        try:
            pads = tuple(
                PadSpec(
                    name=str(p["name"]),
                    link=str(p["link"]),
                    rows=int(p["rows"]),
                    cols=int(p["cols"]),
                    pitch_m=float(p["pitch_m"]),
                    texel_m=float(p["texel_m"]),
                    range_kpa=float(p["range_kpa"]),
                    position=tuple(float(v) for v in p["position"]),
                    quaternion=tuple(float(v) for v in p["quaternion"]),
                )
                for p in d["pads"]
            )
            hand = cls(
                name=str(d["name"]),
                joint_names=tuple(str(j) for j in d["joint_names"]),
                pads=pads,
                urdf=d.get("urdf"),
                extra=dict(d.get("extra") or {}),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise SchemaError(f"{source}: malformed hand description ({type(exc).__name__}: {exc})") from None
        if len(set(hand.pad_names)) != len(hand.pads):
            raise SchemaError(f"{source}: duplicate pad names in hand description")
        return hand


# Schunk SDH geometry: proximal links 86.5 mm and distal links 68.5 mm long; Weiss DSA 9205/9206 pads
# of 3.4 mm pitch, 14x6 on the proximal and 13x6 on the distal phalanges, 250 kPa range (thesis 2.3.1,
# 3.1). Joint order follows the thesis: six flexion joints, then the preshape ("7th joint") rotating
# fingers 1 and 3 about the palm normal.
_SDH_PITCH = 0.0034
_SDH_TEXEL = 0.0034
_SDH_RANGE_KPA = 250.0


def sdh_hand(urdf: str | None = None) -> HandDescription:
    """The Schunk-SDH-style three-finger hand of the thesis, with six tactile pads."""
    pads = []
    for finger in (1, 2, 3):
        for segment, rows, centre in (("proximal", 14, 0.0433), ("distal", 13, 0.0343)):
            link = f"finger{finger}_{segment}"
            pads.append(
                PadSpec(
                    name=link,
                    link=link,
                    rows=rows,
                    cols=6,
                    pitch_m=_SDH_PITCH,
                    texel_m=_SDH_TEXEL,
                    range_kpa=_SDH_RANGE_KPA,
                    # Pads sit on the inner face of the link, halfway along it; the link's x axis
                    # points towards the grasp centre and its z axis along the finger.
                    position=(0.0095, 0.0, centre),
                    # Pad z (normal) = link +x, pad y (rows) = link +z, pad x (cols) = link +y.
                    quaternion=(0.5, 0.5, 0.5, 0.5),
                )
            )
    joints = tuple(f"finger{f}_{s}" for f in (1, 2, 3) for s in ("proximal", "distal")) + ("preshape",)
    return HandDescription(name="sdh", joint_names=joints, pads=tuple(pads), urdf=urdf)
