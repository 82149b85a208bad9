"""The :class:`Hand`: a validated hand spec with its URDF's joints, and the queries the planner asks of it.

Frames: W world (z up); B the hand base, i.e. the URDF root link, placed at ``X_WB`` (the mount pose for
a fixed base, the nominal palm pose for a floating one); T_i the tip frame of finger i. A contact at
point p with outward object normal n puts the tip frame's origin at p + r·n (r = ``tip_radius``).
"""

from __future__ import annotations

import fnmatch
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handplan.errors import HandError
from handplan.robot.hands._urdf import JointInfo, resolve_uri, resolved_urdf_xml

EFFORT_DEFAULT_KEY = "default"  # the key of effort_limits / pd_gains that applies to every other joint
SOURCE_URDF = "the URDF's <limit effort> (unverified)"  # where a limit the spec does not override comes from
SOURCE_NOT_GIVEN = "the spec's effort_limits (source not given: unverified)"


def _value(x: Any) -> Any:
    """A hashable form of a Hand field: arrays by shape and numbers, mappings as (key, value) in order."""
    if isinstance(x, np.ndarray):
        return (x.shape, tuple(x.ravel().tolist()))
    if isinstance(x, Mapping):
        return tuple((k, _value(v)) for k, v in x.items())
    if isinstance(x, tuple | list):
        return tuple(_value(v) for v in x)
    if isinstance(x, Path):
        return str(x)
    return x  # str, float, bool, JointInfo (a frozen dataclass of those)


def is_glob(key: str) -> bool:
    """Whether an effort_limits / pd_gains key is a glob pattern (``*``, ``?``, ``[``) rather than a name."""
    return any(c in key for c in "*?[")


@dataclass(frozen=True, eq=False)
class Hand:
    """A validated hand: its URDF, fingertip frames, base and limits.

    Attributes:
        name: the hand's name.
        spec_path: absolute path of the spec YAML.
        urdf: absolute, resolved path of the URDF.
        fingers: finger names in the spec's fixed order.
        tip_frames: finger -> tip link (frame) name.
        tip_radius: fingertip sphere radius [m]; the tip frame's origin is the sphere's centre.
        floating: True when the base (URDF root) is free (not welded to W).
        X_WB: (4, 4) read-only pose of the URDF root in W: the mount (fixed) or nominal palm pose (floating).
        nominal_posture: joint -> nominal position [rad] or [m] (only the joints the spec lists).
        effort_overrides: joint name, glob pattern or ``default`` -> effort limit [N·m] or [N].
        package_map: ROS package name -> folder, for ``package://`` URIs (always has example-robot-data).
        description: free text.
        joints: the URDF's movable joints, in document order.
        finger_joints: finger -> movable joints on the path root -> tip, root first.
        links: every link name of the URDF.
        root_link: the URDF's root link (the base B).
        pad_normals: finger -> (3,) read-only unit vector in the tip frame along which a flat pad faces,
            for fingers whose spec gives one (flat-pad grippers); empty for spherical tips.
        pd_overrides: joint name, glob pattern or ``default`` -> (kp, kd) gains of the simulation's PD
            actuator, kp [N·m/rad] or [N/m], kd [N·m·s/rad] or [N·s/m]; see :meth:`pd_gains`.
        effort_source_overrides: joint name, glob pattern or ``default`` -> where that effort limit comes
            from (a datasheet's title or URL, or ``unverified: ...``); see :meth:`effort_source`.
        floor: the height [m] in W of the floor or table a fixed base stands on (the TriFinger's arena, an
            arm's table), or None: no moving link and no object may go below it.
        key: every field above in a hashable form. Hands compare and hash by it (by value): a spec
            loaded again unchanged is the same hand, so the per-process caches of the models built from
            a hand (``functools.lru_cache`` on the hand) reuse them.
    """

    name: str
    spec_path: Path
    urdf: Path
    fingers: tuple[str, ...]
    tip_frames: Mapping[str, str]
    tip_radius: float
    floating: bool
    X_WB: NDArray[np.float64]
    nominal_posture: Mapping[str, float]
    effort_overrides: Mapping[str, float]
    package_map: Mapping[str, Path]
    description: str
    joints: tuple[JointInfo, ...]
    finger_joints: Mapping[str, tuple[str, ...]]
    links: tuple[str, ...]
    root_link: str
    pad_normals: Mapping[str, NDArray[np.float64]]
    pd_overrides: Mapping[str, tuple[float, float]] = field(default_factory=lambda: MappingProxyType({}))
    effort_source_overrides: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    floor: float | None = None
    key: tuple[Any, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        key = tuple(_value(getattr(self, f.name)) for f in fields(self) if f.name != "key")
        object.__setattr__(self, "key", key)  # frozen: set once, here

    def __eq__(self, other: object) -> bool:
        return other is self or (isinstance(other, Hand) and other.key == self.key)

    def __hash__(self) -> int:
        return hash(self.key)

    # ---------------------------------------------------------------------------------------- queries
    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the movable joints, in URDF document order."""
        return tuple(j.name for j in self.joints)

    @property
    def base(self) -> str:
        """``'floating'`` or ``'fixed'``."""
        return "floating" if self.floating else "fixed"

    def joint(self, name: str) -> JointInfo:
        """Return the movable joint ``name``.

        Raises:
            HandError: the URDF has no movable joint of that name.
        """
        for j in self.joints:
            if j.name == name:
                return j
        raise HandError(
            f"hand {self.name!r} has no movable joint {name!r}; joints are: {', '.join(self.joint_names)}"
        )

    def tip_frame(self, finger: str) -> str:
        """Return the tip frame (link) of ``finger``.

        Raises:
            HandError: unknown finger (the message lists the hand's fingers).
        """
        try:
            return self.tip_frames[finger]
        except KeyError:
            raise HandError(
                f"unknown finger {finger!r} of hand {self.name!r}; fingers are: {', '.join(self.fingers)}"
            ) from None

    def check_fingers(self, fingers: Sequence[str]) -> tuple[str, ...]:
        """Validate a selection of fingers (no unknown, no repeated) and return it as a tuple.

        Raises:
            HandError: an unknown or repeated finger.
        """
        out = tuple(fingers)
        for f in out:
            self.tip_frame(f)
        dup = sorted({f for f in out if out.count(f) > 1})
        if dup:
            raise HandError(f"finger(s) {', '.join(map(repr, dup))} given more than once")
        return out

    def shared_joints(self, fingers: Sequence[str] | None = None) -> tuple[str, ...]:
        """Movable joints on the root -> tip path of more than one of ``fingers`` (default: all fingers).

        Empty for independent fingers (trifinger); the arm joints for a hand on an arm (ur5_allegro).
        """
        sel = self.fingers if fingers is None else self.check_fingers(fingers)
        seen: dict[str, int] = {}
        for f in sel:
            for j in self.finger_joints[f]:
                seen[j] = seen.get(j, 0) + 1
        return tuple(j for j in self.joint_names if seen.get(j, 0) > 1)

    def effort_limit(self, joint: str, urdf_limit: float | None = None) -> float:
        """Effort limit [N·m] (revolute) or [N] (prismatic) of ``joint``.

        The spec's override for the joint's exact name wins, then the first matching glob pattern, then
        the ``default`` override, then ``urdf_limit`` (the value a consumer read from its own model) or,
        when that is None, the URDF's ``<limit effort>``.

        Raises:
            HandError: ``joint`` is not a movable joint of the hand.
        """
        info = self.joint(joint)
        ov = self.effort_overrides
        if joint in ov:
            return float(ov[joint])
        for key, value in ov.items():
            if key != EFFORT_DEFAULT_KEY and is_glob(key) and fnmatch.fnmatchcase(joint, key):
                return float(value)
        if EFFORT_DEFAULT_KEY in ov:
            return float(ov[EFFORT_DEFAULT_KEY])
        return float(info.effort if urdf_limit is None else urdf_limit)

    def pd_gains(self, joint: str) -> tuple[float, float] | None:
        """The spec's (kp, kd) for ``joint``'s PD actuator in simulation, or None when the spec gives none.

        Precedence as for effort limits: the exact name, the first matching glob, then ``default``.

        Raises:
            HandError: ``joint`` is not a movable joint of the hand.
        """
        self.joint(joint)
        ov = self.pd_overrides
        if joint in ov:
            return ov[joint]
        for key, value in ov.items():
            if key != EFFORT_DEFAULT_KEY and is_glob(key) and fnmatch.fnmatchcase(joint, key):
                return value
        return ov.get(EFFORT_DEFAULT_KEY)

    def effort_source(self, joint: str) -> str:
        """Where ``joint``'s effort limit comes from (a datasheet, or ``unverified: ...``).

        The spec's ``effort_sources`` entry for it (exact name, first matching glob, ``default``), else
        :data:`SOURCE_NOT_GIVEN` when the spec overrides the limit, else :data:`SOURCE_URDF`.

        Raises:
            HandError: ``joint`` is not a movable joint of the hand.
        """
        self.joint(joint)
        src = self.effort_source_overrides
        if joint in src:
            return src[joint]
        for key, value in src.items():
            if key != EFFORT_DEFAULT_KEY and is_glob(key) and fnmatch.fnmatchcase(joint, key):
                return value
        if EFFORT_DEFAULT_KEY in src:
            return src[EFFORT_DEFAULT_KEY]
        ov = self.effort_overrides
        overridden = (
            joint in ov
            or EFFORT_DEFAULT_KEY in ov
            or any(is_glob(k) and fnmatch.fnmatchcase(joint, k) for k in ov)
        )
        return SOURCE_NOT_GIVEN if overridden else SOURCE_URDF

    def effort_sources(self) -> dict[str, str]:
        """Where each movable joint's effort limit comes from, by name (see :meth:`effort_source`)."""
        return {j: self.effort_source(j) for j in self.joint_names}

    def effort_limits(self) -> dict[str, float]:
        """Effort limit of every movable joint, by name ([N·m] or [N]; see :meth:`effort_limit`)."""
        return {j: self.effort_limit(j) for j in self.joint_names}

    def nominal_position(self, joint: str) -> float:
        """Nominal position [rad] or [m] of ``joint``: the spec's value, else 0 clipped into the limits."""
        info = self.joint(joint)
        if joint in self.nominal_posture:
            return float(self.nominal_posture[joint])
        return float(np.clip(0.0, info.lower, info.upper))

    def nominal_q(self, joint_order: Sequence[str] | None = None) -> NDArray[np.float64]:
        """Nominal positions of the joints in ``joint_order`` (default :attr:`joint_names`), shape (n,)."""
        order = self.joint_names if joint_order is None else tuple(joint_order)
        return np.array([self.nominal_position(j) for j in order], dtype=float)

    def position_limits(self, joint_order: Sequence[str] | None = None) -> tuple[NDArray, NDArray]:
        """Lower and upper position limits, each shape (n,), of the joints in ``joint_order``."""
        order = self.joint_names if joint_order is None else tuple(joint_order)
        infos = [self.joint(j) for j in order]
        return np.array([j.lower for j in infos]), np.array([j.upper for j in infos])

    def resolve_uri(self, uri: str) -> Path:
        """Resolve a URDF file reference (``package://``, ``file://``, absolute or URDF-relative) to a path.

        Raises:
            HandError: a ``package://`` URI of a package not in :attr:`package_map`.
        """
        return resolve_uri(uri, self.urdf.parent, self.package_map, self.urdf)

    def resolved_urdf_xml(self) -> str:
        """Return the URDF text with every mesh reference replaced by an absolute path.

        For tools that cannot be given a package map. The committed URDFs keep ``package://`` URIs.
        """
        return resolved_urdf_xml(self.urdf, self.package_map)

    def pinocchio_package_dirs(self) -> list[str]:
        """Folders to pass as Pinocchio's ``package_dirs`` so its ``package://`` lookups succeed.

        Pinocchio finds ``package://pkg/rel`` as ``<dir>/pkg/rel`` and a relative ``rel`` as ``<dir>/rel``,
        so this is the URDF's folder followed by the parent of each package folder (which must be named
        like its package; otherwise use :meth:`resolved_urdf_xml`).
        """
        dirs = [str(self.urdf.parent)]
        for p in self.package_map.values():
            if str(p.parent) not in dirs:
                dirs.append(str(p.parent))
        return dirs
