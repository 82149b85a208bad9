"""The hand registry: one YAML spec per hand, resolved to a URDF and the frames handplan needs.

A hand spec (docs/hands.md) names a URDF, the fingers in a fixed order with the URDF link (frame) of each
fingertip, the fingertip sphere radius, whether the base is fixed or floating, and optional mount pose,
nominal posture and effort-limit overrides. :func:`load_hand` validates it against the URDF (parsed once
with ``xml.etree``) and returns an immutable :class:`Hand`.

This module imports only the standard library, numpy and PyYAML: Drake and Pinocchio consume a
:class:`Hand` (``hand.urdf``, ``hand.package_map``) but are never imported here.

Frames: W world (z up); B the hand base, i.e. the URDF root link, placed at ``X_WB`` (the mount pose for
a fixed base, the nominal palm pose for a floating one); T_i the tip frame of finger i. A contact at
point p with outward object normal n puts the tip frame's origin at p + r·n (r = ``tip_radius``).
"""

from __future__ import annotations

import fnmatch
import functools
import importlib.metadata
import importlib.resources
import math
import sys
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handplan.errors import HandError
from handplan.strict_yaml import load_yaml

__all__ = [
    "ERD_PACKAGE",
    "Hand",
    "JointInfo",
    "erd_share_dir",
    "hand_names",
    "load_hand",
    "robots_dir",
]

ERD_PACKAGE = "example-robot-data"  # ROS package name used in package:// URIs
ERD_DIST = "example-robot-data"  # PyPI distribution that installs it
ERD_SHARE_REL = Path("cmeel.prefix") / "share" / ERD_PACKAGE  # share folder inside site-packages
PACKAGE_URI = "package://"
FILE_URI = "file://"
MOVABLE_TYPES = ("revolute", "continuous", "prismatic")
UNSUPPORTED_TYPES = ("floating", "planar")
BASE_CHOICES = ("fixed", "floating")
EFFORT_DEFAULT_KEY = "default"
LIMIT_TOL = 1e-9  # nominal posture may exceed a joint limit by this much [rad] or [m]
UNIT_TOL = 1e-6  # allowed | ‖pad normal‖ − 1 | [-]
TIP_HINT_WORDS = ("tip", "pad", "finger", "distal", "contact")

SPEC_KEYS = {
    "name": "str",
    "urdf": "str (path relative to the spec's folder, or package://<pkg>/...)",
    "fingers": "mapping finger name -> tip link name",
    "tip_radius": "number >= 0 [m]",
    "base": "'fixed' or 'floating'",
    "mount": "mapping {xyz: [x, y, z] [m], rpy: [roll, pitch, yaw] [rad]}",
    "nominal_posture": "mapping joint name -> number [rad] or [m]",
    "effort_limits": "mapping joint name (or glob, or 'default') -> number > 0 [N·m] or [N]",
    "pad_normals": "mapping finger name -> [x, y, z] unit vector in the tip frame",
    "pd_gains": "mapping joint name (or glob, or 'default') -> [kp, kd], both >= 0 (simulation's PD actuators)",
    "packages": "mapping package name -> folder (relative to the spec's folder)",
    "description": "str",
}
REQUIRED_KEYS = ("name", "urdf", "fingers", "tip_radius", "base")


# --------------------------------------------------------------------------------------------- locations
def erd_share_dir() -> Path:
    """Return the installed example-robot-data share folder (the ROS package root, has package.xml).

    Found at run time from the ``example-robot-data`` distribution's files, falling back to the
    ``cmeel.prefix`` folder of each ``sys.path`` entry.

    Raises:
        HandError: example-robot-data is not installed.
    """
    return _erd_share_dir()


@functools.cache
def _erd_share_dir() -> Path:
    candidates: list[Path] = []
    try:
        dist = importlib.metadata.distribution(ERD_DIST)
    except importlib.metadata.PackageNotFoundError:
        dist = None
    if dist is not None:
        candidates.append(Path(str(dist.locate_file(ERD_SHARE_REL))))
    candidates += [Path(p) / ERD_SHARE_REL for p in sys.path if p]
    candidates.append(Path(sys.prefix) / "share" / ERD_PACKAGE)
    for c in candidates:
        if (c / "package.xml").is_file():
            return c.resolve()
    raise HandError(
        f"the {ERD_PACKAGE!r} package is not installed (looked for {ERD_SHARE_REL} in site-packages "
        f"and {Path(sys.prefix) / 'share' / ERD_PACKAGE}); install it with `pip install {ERD_DIST}`"
    )


def robots_dir() -> Path:
    """Return the registry folder holding the hand specs (``<name>.yaml``) and composed URDFs.

    It is the installed package ``handplan.robots`` (the repository's top-level ``robots/``); in a source
    checkout that is not installed, the ``robots/`` folder next to the ``handplan`` package.
    """
    return _robots_dir()


@functools.cache
def _robots_dir() -> Path:
    try:
        folder = Path(str(importlib.resources.files("handplan.robots")))
        if folder.is_dir():
            return folder
    except ModuleNotFoundError:
        pass
    folder = Path(__file__).resolve().parents[2] / "robots"
    if not folder.is_dir():
        raise HandError(f"the hand registry folder is missing: {folder}")
    return folder


def hand_names() -> list[str]:
    """Return the names of the registered hands (the ``robots/*.yaml`` specs), sorted."""
    return sorted(p.stem for p in robots_dir().glob("*.yaml"))


# ------------------------------------------------------------------------------------------------ types
@dataclass(frozen=True)
class JointInfo:
    """A movable URDF joint.

    Attributes:
        name: joint name.
        type: ``revolute``, ``continuous`` or ``prismatic``.
        parent: parent link.
        child: child link.
        lower: lower position limit [rad] or [m] (−inf when the URDF gives none, e.g. continuous).
        upper: upper position limit [rad] or [m] (+inf when none).
        effort: the URDF's effort limit [N·m] or [N] (+inf when none); see :meth:`Hand.effort_limit`.
        axis: joint axis in the child frame, unit 3-vector.
        mimic: the joint this one mimics (URDF ``<mimic>``), or None; ``q = multiplier·q_mimic + offset``.
        multiplier: mimic multiplier [-].
        offset: mimic offset [rad] or [m].
    """

    name: str
    type: str
    parent: str
    child: str
    lower: float
    upper: float
    effort: float
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    mimic: str | None = None
    multiplier: float = 1.0
    offset: float = 0.0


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
            if key != EFFORT_DEFAULT_KEY and _is_glob(key) and fnmatch.fnmatchcase(joint, key):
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
            if key != EFFORT_DEFAULT_KEY and _is_glob(key) and fnmatch.fnmatchcase(joint, key):
                return value
        return ov.get(EFFORT_DEFAULT_KEY)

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
        return _resolve_uri(uri, self.urdf.parent, self.package_map, self.urdf)

    def resolved_urdf_xml(self) -> str:
        """Return the URDF text with every mesh reference replaced by an absolute path.

        For tools that cannot be given a package map. The committed URDFs keep ``package://`` URIs.
        """
        root = ET.parse(self.urdf).getroot()
        for mesh in root.iter("mesh"):
            mesh.set("filename", str(self.resolve_uri(mesh.get("filename", ""))))
        return ET.tostring(root, encoding="unicode")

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


# ------------------------------------------------------------------------------------------------ loading
def load_hand(name_or_path: str | Path) -> Hand:
    """Load and validate a hand.

    Args:
        name_or_path: a registered hand's name (see :func:`hand_names`), or the path of a spec YAML.
            A string containing a path separator or ending in ``.yaml``/``.yml`` is a path.

    Returns:
        The validated :class:`Hand` (cached per resolved spec path and file modification time).

    Raises:
        HandError: unknown name, missing or malformed spec, missing URDF or mesh, unknown link or joint,
            bad tip radius, duplicate fingers (the message names the offending value).
    """
    path = _spec_path(name_or_path)
    st = path.stat()
    return _load_cached(path, st.st_mtime_ns, st.st_size)


def _spec_path(name_or_path: str | Path) -> Path:
    if isinstance(name_or_path, Path):
        p = name_or_path
    elif isinstance(name_or_path, str):
        looks_like_path = (
            "/" in name_or_path or "\\" in name_or_path or name_or_path.endswith((".yaml", ".yml"))
        )
        if not looks_like_path:
            p = robots_dir() / f"{name_or_path}.yaml"
            if not p.is_file():
                raise HandError(
                    f"unknown hand {name_or_path!r}; registered hands are: {', '.join(hand_names())} "
                    "(or give the path of a spec YAML)"
                )
            return p.resolve()
        p = Path(name_or_path)
    else:
        raise HandError(f"a hand is a registered name or a spec path, got {type(name_or_path).__name__}")
    p = p.expanduser()
    if not p.is_absolute():
        p = p.absolute()
    if not p.is_file():
        raise HandError(f"hand spec file not found: {p}")
    return p.resolve()


@functools.lru_cache(maxsize=64)
def _load_cached(path: Path, _mtime_ns: int, _size: int) -> Hand:
    return _build(path)


def _read_spec(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise HandError(f"cannot read hand spec {path}: {e}") from None
    data = load_yaml(text, source=f"hand spec {path}", error=HandError)
    if not isinstance(data, dict):
        raise HandError(f"hand spec {path} must be a YAML mapping of keys, got {type(data).__name__}")
    unknown = [k for k in data if k not in SPEC_KEYS]
    if unknown:
        raise HandError(
            f"hand spec {path}: unknown key(s) {', '.join(map(repr, unknown))}; "
            f"accepted keys are: {', '.join(SPEC_KEYS)}"
        )
    missing = [k for k in REQUIRED_KEYS if k not in data]
    if missing:
        raise HandError(f"hand spec {path}: missing required key(s) {', '.join(missing)}")
    return data


def _type_error(path: Path, key: str, value: Any) -> HandError:
    return HandError(f"hand spec {path}: {key!r} must be {SPEC_KEYS[key.split('.')[0]]}, got {value!r}")


def _as_str(path: Path, key: str, value: Any) -> str:
    if not isinstance(value, str) or not value.strip():
        raise _type_error(path, key, value)
    return value


def _as_number(path: Path, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise HandError(f"hand spec {path}: {key!r} must be a number, got {value!r}")
    return float(value)


def _as_vec3(path: Path, key: str, value: Any) -> NDArray[np.float64]:
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise HandError(f"hand spec {path}: {key!r} must be a list of 3 numbers, got {value!r}")
    out = np.array([_as_number(path, key, v) for v in value])
    if not np.all(np.isfinite(out)):
        raise HandError(f"hand spec {path}: {key!r} must be finite, got {value!r}")
    return out


def _as_mapping(path: Path, key: str, value: Any) -> dict:
    if not isinstance(value, dict):
        raise _type_error(path, key, value)
    for k in value:
        if not isinstance(k, str):
            raise HandError(f"hand spec {path}: the keys of {key!r} must be names (str), got {k!r}")
    return value


def _rpy_to_R(rpy: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation matrix of URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)), shape (3, 3)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _is_glob(key: str) -> bool:
    return any(c in key for c in "*?[")


def _resolve_uri(uri: str, base_dir: Path, package_map: Mapping[str, Path], urdf: Path) -> Path:
    if uri.startswith(PACKAGE_URI):
        pkg, _, rel = uri[len(PACKAGE_URI) :].partition("/")
        if pkg not in package_map:
            raise HandError(
                f"{urdf}: {uri!r} names ROS package {pkg!r}, which is not known; known packages: "
                f"{', '.join(sorted(package_map))} (add it under 'packages:' in the spec)"
            )
        return package_map[pkg] / rel
    if uri.startswith(FILE_URI):
        return Path(uri[len(FILE_URI) :])
    p = Path(uri)
    return p if p.is_absolute() else base_dir / p


def _parse_urdf(urdf: Path) -> ET.Element:
    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as e:
        raise HandError(f"URDF {urdf} is not valid XML: {e}") from None
    if root.tag != "robot":
        raise HandError(f"URDF {urdf}: the root element must be <robot>, got <{root.tag}>")
    return root


def _float_attr(elem: ET.Element | None, attr: str, default: float) -> float:
    value = None if elem is None else elem.get(attr)
    return default if value is None else float(value)


def _req_attr(elem: ET.Element | None, attr: str, what: str, urdf: Path) -> str:
    value = None if elem is None else elem.get(attr)
    if value is None:
        raise HandError(f"URDF {urdf}: {what} lacks the attribute {attr!r}")
    return value


def _joint_infos(root: ET.Element, urdf: Path) -> tuple[list[JointInfo], dict[str, str], dict[str, str]]:
    """Movable joints, and child link -> parent link and child link -> joint name for every joint."""
    joints: list[JointInfo] = []
    parent_of: dict[str, str] = {}
    joint_of: dict[str, str] = {}
    for j in root.findall("joint"):
        name = _req_attr(j, "name", "a <joint>", urdf)
        jtype = _req_attr(j, "type", f"joint {name!r}", urdf)
        parent = _req_attr(j.find("parent"), "link", f"the <parent> of joint {name!r}", urdf)
        child = _req_attr(j.find("child"), "link", f"the <child> of joint {name!r}", urdf)
        parent_of[child] = parent
        joint_of[child] = name
        if jtype in UNSUPPORTED_TYPES:
            raise HandError(
                f"URDF {urdf}: joint {name!r} has type {jtype!r}; supported: fixed, "
                f"{', '.join(MOVABLE_TYPES)}"
            )
        if jtype not in MOVABLE_TYPES:
            continue
        lim = j.find("limit")
        if jtype == "continuous":
            lower, upper = -math.inf, math.inf
        else:
            lower, upper = _float_attr(lim, "lower", -math.inf), _float_attr(lim, "upper", math.inf)
        axis_e = j.find("axis")
        if axis_e is None:
            axis = np.eye(3)[0]  # the URDF default
        else:
            xyz = _req_attr(axis_e, "xyz", f"the <axis> of {name!r}", urdf)
            axis = np.array([float(v) for v in xyz.split()])
        axis = axis / np.linalg.norm(axis)
        mimic = j.find("mimic")
        joints.append(
            JointInfo(
                name=name,
                type=jtype,
                parent=parent,
                child=child,
                lower=lower,
                upper=upper,
                effort=_float_attr(lim, "effort", math.inf),
                axis=(float(axis[0]), float(axis[1]), float(axis[2])),
                mimic=None if mimic is None else _req_attr(mimic, "joint", f"the <mimic> of {name!r}", urdf),
                multiplier=_float_attr(mimic, "multiplier", 1.0),
                offset=_float_attr(mimic, "offset", 0.0),
            )
        )
    return joints, parent_of, joint_of


def _tip_like(links: Sequence[str]) -> list[str]:
    hint = [ln for ln in links if any(w in ln.lower() for w in TIP_HINT_WORDS)]
    return hint or list(links)


def _build(path: Path) -> Hand:
    spec = _read_spec(path)
    spec_dir = path.parent

    name = _as_str(path, "name", spec["name"])
    description = _as_str(path, "description", spec["description"]) if "description" in spec else ""

    base = spec["base"]
    if base not in BASE_CHOICES:
        raise HandError(f"hand spec {path}: 'base' must be 'fixed' or 'floating', got {base!r}")

    tip_radius = _as_number(path, "tip_radius", spec["tip_radius"])
    if not math.isfinite(tip_radius) or tip_radius < 0.0:
        raise HandError(
            f"hand spec {path}: 'tip_radius' must be a finite number >= 0 [m], got {tip_radius!r}"
        )

    package_map: dict[str, Path] = {ERD_PACKAGE: erd_share_dir()}
    for pkg, folder in _as_mapping(path, "packages", spec.get("packages", {})).items():
        folder = _as_str(path, f"packages.{pkg}", folder)
        p = Path(folder).expanduser()
        p = (p if p.is_absolute() else spec_dir / p).resolve()
        if not p.is_dir():
            raise HandError(f"hand spec {path}: package {pkg!r} folder not found: {p}")
        package_map[pkg] = p

    urdf_ref = _as_str(path, "urdf", spec["urdf"])
    urdf = _resolve_uri(urdf_ref, spec_dir, package_map, path)
    if not urdf.is_file():
        raise HandError(f"hand spec {path}: URDF file not found: {urdf} (from urdf: {urdf_ref!r})")
    urdf = urdf.resolve()
    root = _parse_urdf(urdf)

    links = [_req_attr(ln, "name", "a <link>", urdf) for ln in root.findall("link")]
    joints, parent_of, joint_of = _joint_infos(root, urdf)
    roots = [ln for ln in links if ln not in parent_of]
    if len(roots) != 1:
        raise HandError(f"URDF {urdf} must be one tree with one root link, found roots: {roots}")
    root_link = roots[0]

    for mesh in root.iter("mesh"):
        uri = mesh.get("filename", "")
        mesh_path = _resolve_uri(uri, urdf.parent, package_map, urdf)
        if not mesh_path.is_file():
            raise HandError(f"URDF {urdf}: mesh {uri!r} does not resolve to an existing file ({mesh_path})")

    # fingers (ordered), duplicate names are caught by the YAML loader, duplicate frames here
    fingers_spec = _as_mapping(path, "fingers", spec["fingers"])
    if not fingers_spec:
        raise HandError(f"hand spec {path}: 'fingers' must name at least one finger")
    tip_frames: dict[str, str] = {}
    link_set = set(links)
    for finger, frame in fingers_spec.items():
        frame = _as_str(path, f"fingers.{finger}", frame)
        if frame not in link_set:
            raise HandError(
                f"hand spec {path}: finger {finger!r} names frame {frame!r}, which is not a link of "
                f"{urdf.name}; links that look like tips: {', '.join(_tip_like(links))}"
            )
        if frame in tip_frames.values():
            other = next(f for f, fr in tip_frames.items() if fr == frame)
            raise HandError(
                f"hand spec {path}: fingers {other!r} and {finger!r} name the same frame {frame!r}"
            )
        tip_frames[finger] = frame
    fingers = tuple(tip_frames)

    joint_names = [j.name for j in joints]
    by_name = {j.name: j for j in joints}

    def _check_joint(key: str, joint: str) -> JointInfo:
        if joint not in by_name:
            raise HandError(
                f"hand spec {path}: {key} names joint {joint!r}, which is not a movable joint of "
                f"{urdf.name}; joints are: {', '.join(joint_names)}"
            )
        return by_name[joint]

    nominal: dict[str, float] = {}
    for joint, value in _as_mapping(path, "nominal_posture", spec.get("nominal_posture", {})).items():
        info = _check_joint("nominal_posture", joint)
        v = _as_number(path, f"nominal_posture.{joint}", value)
        if not (info.lower - LIMIT_TOL <= v <= info.upper + LIMIT_TOL):
            raise HandError(
                f"hand spec {path}: nominal_posture {joint!r} = {v!r} is outside the joint limits "
                f"[{info.lower}, {info.upper}]"
            )
        nominal[joint] = v

    efforts: dict[str, float] = {}
    for key, value in _as_mapping(path, "effort_limits", spec.get("effort_limits", {})).items():
        if key != EFFORT_DEFAULT_KEY:
            if _is_glob(key):
                if not any(fnmatch.fnmatchcase(j, key) for j in joint_names):
                    raise HandError(
                        f"hand spec {path}: effort_limits pattern {key!r} matches no movable joint of "
                        f"{urdf.name}; joints are: {', '.join(joint_names)}"
                    )
            else:
                _check_joint("effort_limits", key)
        v = _as_number(path, f"effort_limits.{key}", value)
        if not (v > 0.0) or math.isnan(v):
            raise HandError(f"hand spec {path}: effort_limits {key!r} must be > 0, got {v!r}")
        efforts[key] = v

    gains: dict[str, tuple[float, float]] = {}
    for key, value in _as_mapping(path, "pd_gains", spec.get("pd_gains", {})).items():
        if key != EFFORT_DEFAULT_KEY:
            if _is_glob(key):
                if not any(fnmatch.fnmatchcase(j, key) for j in joint_names):
                    raise HandError(
                        f"hand spec {path}: pd_gains pattern {key!r} matches no movable joint of "
                        f"{urdf.name}; joints are: {', '.join(joint_names)}"
                    )
            else:
                _check_joint("pd_gains", key)
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise HandError(f"hand spec {path}: pd_gains {key!r} must be [kp, kd], got {value!r}")
        kp, kd = (_as_number(path, f"pd_gains.{key}", v) for v in value)
        if not (math.isfinite(kp) and math.isfinite(kd) and kp >= 0.0 and kd >= 0.0 and kp + kd > 0.0):
            raise HandError(
                f"hand spec {path}: pd_gains {key!r} must be finite, >= 0 and not both 0, got {value!r}"
            )
        gains[key] = (kp, kd)

    X_WB = np.eye(4)
    if "mount" in spec:
        mount = _as_mapping(path, "mount", spec["mount"])
        extra = [k for k in mount if k not in ("xyz", "rpy")]
        if extra:
            raise HandError(f"hand spec {path}: unknown mount key(s) {extra}; accepted: xyz, rpy")
        X_WB[:3, 3] = _as_vec3(path, "mount.xyz", mount.get("xyz", [0.0, 0.0, 0.0]))
        X_WB[:3, :3] = _rpy_to_R(_as_vec3(path, "mount.rpy", mount.get("rpy", [0.0, 0.0, 0.0])))
    X_WB.flags.writeable = False

    pad_normals: dict[str, NDArray[np.float64]] = {}
    for finger, vec in _as_mapping(path, "pad_normals", spec.get("pad_normals", {})).items():
        if finger not in tip_frames:
            raise HandError(
                f"hand spec {path}: pad_normals names unknown finger {finger!r}; "
                f"fingers are: {', '.join(fingers)}"
            )
        n_T = _as_vec3(path, f"pad_normals.{finger}", vec)
        if abs(np.linalg.norm(n_T) - 1.0) > UNIT_TOL:
            raise HandError(f"hand spec {path}: pad_normals {finger!r} must be a unit vector, got {vec!r}")
        n_T.flags.writeable = False
        pad_normals[finger] = n_T

    # movable joints on each root -> tip path
    finger_joints: dict[str, tuple[str, ...]] = {}
    movable = set(joint_names)
    for finger, frame in tip_frames.items():
        chain: list[str] = []
        link = frame
        while link in parent_of:
            j = joint_of[link]
            if j in movable:
                chain.append(j)
            link = parent_of[link]
        finger_joints[finger] = tuple(reversed(chain))

    return Hand(
        name=name,
        spec_path=path,
        urdf=urdf,
        fingers=fingers,
        tip_frames=MappingProxyType(tip_frames),
        tip_radius=tip_radius,
        floating=base == "floating",
        X_WB=X_WB,
        nominal_posture=MappingProxyType(nominal),
        effort_overrides=MappingProxyType(efforts),
        package_map=MappingProxyType(package_map),
        description=description.strip(),
        joints=tuple(joints),
        finger_joints=MappingProxyType(finger_joints),
        links=tuple(links),
        root_link=root_link,
        pad_normals=MappingProxyType(pad_normals),
        pd_overrides=MappingProxyType(gains),
    )
