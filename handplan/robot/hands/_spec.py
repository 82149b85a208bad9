"""Reading a hand spec (``robots/<name>.yaml``, docs/hands.md) and checking it against its URDF.

Every check names the spec, the key and the value, and says what is accepted; a spec that passes becomes
an immutable :class:`~handplan.robot.hands.Hand`.
"""

from __future__ import annotations

import fnmatch
import math
from collections.abc import Sequence
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handplan.core.rotations import rotation_from_rpy
from handplan.errors import HandError
from handplan.robot.hands._hand import EFFORT_DEFAULT_KEY, Hand, is_glob
from handplan.robot.hands._urdf import ERD_PACKAGE, JointInfo, erd_share_dir, read_urdf, resolve_uri
from handplan.strict_yaml import load_yaml

BASE_CHOICES = ("fixed", "floating")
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
    "effort_sources": "mapping joint name (or glob, or 'default') -> str: where that effort limit comes from",
    "pad_normals": "mapping finger name -> [x, y, z] unit vector in the tip frame",
    "pd_gains": "mapping joint name (or glob, or 'default') -> [kp, kd], both >= 0 (simulation's PD actuators)",
    "packages": "mapping package name -> folder (relative to the spec's folder)",
    "floor": "number [m]: the height in W of a floor or table that no moving link and no object may go below",
    "description": "str",
}
REQUIRED_KEYS = ("name", "urdf", "fingers", "tip_radius", "base")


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


def _tip_like(links: Sequence[str]) -> list[str]:
    hint = [ln for ln in links if any(w in ln.lower() for w in TIP_HINT_WORDS)]
    return hint or list(links)


def build_hand(path: Path) -> Hand:
    """Read the spec at ``path`` and check it against its URDF.

    Raises:
        HandError: a malformed spec, a missing URDF or mesh, an unknown link or joint (the message names
            the value and what is accepted).
    """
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

    floor = None
    if spec.get("floor") is not None:
        floor = _as_number(path, "floor", spec["floor"])
        if not math.isfinite(floor):
            raise HandError(f"hand spec {path}: 'floor' must be a finite height [m] in W, got {floor!r}")
        if base != "fixed":
            raise HandError(
                f"hand spec {path}: 'floor' ({floor!r} m) is for a fixed base standing on it (an arena, a "
                "table); a floating hand has none: drop it"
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
    urdf = resolve_uri(urdf_ref, spec_dir, package_map, path)
    if not urdf.is_file():
        raise HandError(f"hand spec {path}: URDF file not found: {urdf} (from urdf: {urdf_ref!r})")
    tree = read_urdf(urdf.resolve(), package_map)
    urdf, links, joints = tree.path, tree.links, tree.joints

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
            if is_glob(key):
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

    sources: dict[str, str] = {}
    for key, value in _as_mapping(path, "effort_sources", spec.get("effort_sources", {})).items():
        if key != EFFORT_DEFAULT_KEY:
            if is_glob(key):
                if not any(fnmatch.fnmatchcase(j, key) for j in joint_names):
                    raise HandError(
                        f"hand spec {path}: effort_sources pattern {key!r} matches no movable joint of "
                        f"{urdf.name}; joints are: {', '.join(joint_names)}"
                    )
            else:
                _check_joint("effort_sources", key)
        sources[key] = _as_str(path, f"effort_sources.{key}", value).strip()

    gains: dict[str, tuple[float, float]] = {}
    for key, value in _as_mapping(path, "pd_gains", spec.get("pd_gains", {})).items():
        if key != EFFORT_DEFAULT_KEY:
            if is_glob(key):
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
        X_WB[:3, :3] = rotation_from_rpy(_as_vec3(path, "mount.rpy", mount.get("rpy", [0.0, 0.0, 0.0])))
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
    finger_joints = {finger: tree.movable_path(frame) for finger, frame in tip_frames.items()}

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
        joints=joints,
        finger_joints=MappingProxyType(finger_joints),
        links=links,
        root_link=tree.root_link,
        pad_normals=MappingProxyType(pad_normals),
        pd_overrides=MappingProxyType(gains),
        effort_source_overrides=MappingProxyType(sources),
        floor=floor,
    )
