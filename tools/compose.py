"""Regenerate the composed URDFs of the hand registry from example-robot-data.

A build tool of the repository, not part of the installed package. Run it with the venv that ``make
install`` creates (handplan installed, for ``erd_share_dir``), from anywhere::

    .venv/bin/python tools/compose.py          # rewrites robots/*.urdf
    .venv/bin/python tools/compose.py --check  # exits 1 if a committed file is out of date

Outputs (committed in the repository's ``robots/`` folder, the hand registry; meshes stay
``package://example-robot-data/...`` URIs):

* ``trifinger.urdf`` -- three finger_edu fingers on one fixed base, arranged like the real TriFinger (edu)
  platform: each finger's base frame sits 45.5 mm from the arena's vertical axis, rotated by
  0/120/240 deg about z, its upper joint 0.283 m above the arena floor (the z = 0 plane of the root link
  ``base_link``). Links/joints are prefixed ``finger0_``, ``finger120_``, ``finger240_``.
* ``panda.urdf`` -- the Panda arm and hand, plus two fixed contact frames ``panda_leftfinger_pad`` and
  ``panda_rightfinger_pad`` at the centres of the rubber pads' inner faces (z axis = the pad's outward
  normal, i.e. pointing at the opposite pad); the joints' ROS ``<safety_controller>`` tags are dropped.
* ``ur5_allegro.urdf`` -- the UR5 (joint-limited variant) with the Allegro right hand rigidly mounted on its
  ``tool0`` flange (palm base on the flange, fingers pointing along tool0's z axis).

Collision meshes: Drake's SceneGraph accepts only .obj/.vtk/.gltf collision meshes (it uses their convex
hulls), and example-robot-data ships .stl ones, so every ``<collision>`` STL mesh is replaced by its convex
hull written as ``robots/meshes/<description>/<name>.obj`` and referenced by a path relative to the URDF
(Drake resolves it against the URDF's folder; Pinocchio against its ``package_dirs``, see
``Hand.pinocchio_package_dirs``). Visual meshes keep their ``package://example-robot-data/...`` URIs.
"""

from __future__ import annotations

import argparse
import math
import xml.etree.ElementTree as ET
from pathlib import Path

from handplan.robot.hands import erd_share_dir

ROBOTS = Path(__file__).resolve().parent.parent / "robots"  # the registry folder in this checkout
SCRIPT = "tools/compose.py"  # named in the generated files

ERD_PACKAGE = "example-robot-data"
FINGER_EDU_URDF = "robots/finger_edu_description/robots/finger_edu.urdf"
PANDA_URDF = "robots/panda_description/urdf/panda.urdf"
UR5_URDF = "robots/ur_description/urdf/ur5_joint_limited_robot.urdf"
ALLEGRO_URDF = "robots/allegro_hand_description/urdf/allegro_right_hand.urdf"

# TriFinger (edu) platform layout, from robot_properties_fingers' trifingeredu.urdf.xacro:
TRIFINGER_ANGLES_DEG = (0, 120, 240)
TRIFINGER_BASE_OFFSET = -(0.0195 + 0.006 + 0.02)  # [m] finger base frame from the arena axis, along x
TRIFINGER_BASE_HEIGHT = 0.283  # [m] upper-joint height above the arena floor (finger_edu's base_to_finger)
TRIFINGER_COLORS = {0: "0.6 0.0 0.0 1.0", 120: "0.0 0.6 0.0 1.0", 240: "0.0 0.0 0.6 1.0"}

# Allegro on the UR5 flange: the palm mesh spans z in [-0.095, 0.0017] m of palm_link, so palm_link sits
# PALM_BASE_DEPTH above its base plate; ADAPTER_THICKNESS of mounting plate between flange and palm.
PALM_BASE_DEPTH = 0.095  # [m]
ADAPTER_THICKNESS = 0.005  # [m]

PANDA_PAD_LINKS = {"panda_leftfinger": -1.0, "panda_rightfinger": +1.0}  # link -> sign of inward y


MESH_DIR = "meshes"  # collision hulls, relative to ROBOTS
HULL_DECIMALS = 6  # [m] written with micrometre resolution

_hulls: dict[str, str] = {}  # relative path -> OBJ text, filled while composing


def _hull_obj(uri: str) -> str:
    """Write-once the convex hull of an example-robot-data STL as OBJ text; return its relative path."""
    import trimesh  # only this dev script needs it

    rel = uri.removeprefix(f"package://{ERD_PACKAGE}/")
    parts = Path(rel).parts  # robots/<description>/meshes/.../<name>.stl
    out = f"{MESH_DIR}/{parts[1].removesuffix('_description')}/{Path(rel).stem}.obj"
    if out not in _hulls:
        hull = trimesh.load(erd_share_dir() / rel, force="mesh").convex_hull
        lines = [f"# convex hull of {uri} ({SCRIPT})"]
        lines += ["v " + " ".join(f"{c:.{HULL_DECIMALS}f}" for c in v) for v in hull.vertices]
        lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in hull.faces]
        _hulls[out] = "\n".join(lines) + "\n"
    return out


def _hull_collisions(robot: ET.Element) -> None:
    """Point every <collision> STL mesh of ``robot`` at its convex-hull OBJ."""
    for coll in robot.iter("collision"):
        for mesh in coll.iter("mesh"):
            uri = mesh.get("filename", "")
            if uri.lower().endswith(".stl"):
                mesh.set("filename", _hull_obj(uri))


def _fmt(values) -> str:
    return " ".join(f"{v:.12g}" if abs(v) > 1e-15 else "0" for v in values)


def _load(rel: str) -> ET.Element:
    return ET.parse(erd_share_dir() / rel).getroot()


def _header(root: ET.Element, sources: list[str]) -> str:
    _hull_collisions(root)
    ET.indent(root, space="  ")
    body = ET.tostring(root, encoding="unicode")
    src = ", ".join(f"package://{ERD_PACKAGE}/{s}" for s in sources)
    return (
        '<?xml version="1.0" ?>\n'
        f"<!-- Generated by {SCRIPT} from {src}. Do not edit; rerun the script. -->\n"
        f"{body}\n"
    )


def _rename(elem: ET.Element, links: dict[str, str], joints: dict[str, str]) -> None:
    """Rename links/joints (and parent/child/mimic references) in a copied <link> or <joint>."""
    if elem.tag == "link":
        elem.set("name", links[elem.get("name")])
    elif elem.tag == "joint":
        elem.set("name", joints[elem.get("name")])
        for tag in ("parent", "child"):
            e = elem.find(tag)
            e.set("link", links[e.get("link")])
        mimic = elem.find("mimic")
        if mimic is not None:
            mimic.set("joint", joints[mimic.get("joint")])


def compose_trifinger() -> str:
    """Compose three finger_edu fingers on a common fixed base, like the TriFinger (edu) platform."""
    src = _load(FINGER_EDU_URDF)
    robot = ET.Element("robot", name="trifinger")
    base = ET.SubElement(robot, "link", name="base_link")
    base.append(src.find("./link[@name='base_link']/inertial"))
    for angle in TRIFINGER_ANGLES_DEG:
        prefix = f"finger{angle}_"
        mat = ET.SubElement(robot, "material", name=f"{prefix}material")
        ET.SubElement(mat, "color", rgba=TRIFINGER_COLORS[angle])
        links = {e.get("name"): prefix + e.get("name") for e in src.findall("link")}
        joints = {e.get("name"): prefix + e.get("name") for e in src.findall("joint")}
        for elem in list(src.findall("link")) + list(src.findall("joint")):
            if elem.get("name") in ("base_link", "base_to_finger"):
                continue
            elem = _copy(elem)
            _rename(elem, links, joints)
            for m in elem.iter("material"):
                m.attrib = {"name": f"{prefix}material"}
                for child in list(m):
                    m.remove(child)
            robot.append(elem)
        a = math.radians(angle)
        j = ET.SubElement(robot, "joint", name=f"{prefix}base_to_finger", type="fixed")
        ET.SubElement(j, "parent", link="base_link")
        ET.SubElement(j, "child", link=links["finger_base_link"])
        r = TRIFINGER_BASE_OFFSET
        xyz = (r * math.cos(-a), r * math.sin(-a), TRIFINGER_BASE_HEIGHT)
        ET.SubElement(j, "origin", xyz=_fmt(xyz), rpy=_fmt((0.0, 0.0, -a)))
    return _header(robot, [FINGER_EDU_URDF])


def _copy(elem: ET.Element) -> ET.Element:
    return ET.fromstring(ET.tostring(elem))


def compose_panda() -> str:
    """Compose the Panda with fixed contact frames at the centres of the two pads' inner faces."""
    robot = _load(PANDA_URDF)
    for joint in robot.findall("joint"):  # ROS controller settings, not part of the model (Drake warns)
        for sc in joint.findall("safety_controller"):
            joint.remove(sc)
    for link_name, inward_y in PANDA_PAD_LINKS.items():
        link = robot.find(f"./link[@name='{link_name}']")
        # The rubber pad is the finger's highest collision box.
        boxes = [c for c in link.findall("collision") if c.find("geometry/box") is not None]
        pad = max(boxes, key=lambda c: float(c.find("origin").get("xyz").split()[2]))
        ox, oy, oz = (float(v) for v in pad.find("origin").get("xyz").split())
        sy = float(pad.find("geometry/box").get("size").split()[1])
        p_face = (ox, oy + inward_y * sy / 2.0, oz)  # centre of the inner face
        name = f"{link_name}_pad"
        frame = ET.SubElement(robot, "link", name=name)
        j = ET.SubElement(robot, "joint", name=f"{name}_joint", type="fixed")
        ET.SubElement(j, "parent", link=link_name)
        ET.SubElement(j, "child", link=name)
        # Rotate about x so the frame's z axis points along inward_y (out of the pad, at the other pad).
        ET.SubElement(j, "origin", xyz=_fmt(p_face), rpy=_fmt((-inward_y * math.pi / 2.0, 0.0, 0.0)))
        del frame
    return _header(robot, [PANDA_URDF])


def compose_ur5_allegro() -> str:
    """Compose the UR5 with the Allegro right hand fixed on its tool0 flange."""
    arm = _load(UR5_URDF)
    hand = _load(ALLEGRO_URDF)
    robot = ET.Element("robot", name="ur5_allegro")
    for src, drop in ((arm, {"world", "world_joint"}), (hand, set())):
        for elem in src:
            if elem.tag in ("link", "joint", "material") and elem.get("name") not in drop:
                robot.append(_copy(elem))
    j = ET.SubElement(robot, "joint", name="tool0_to_palm", type="fixed")
    ET.SubElement(j, "parent", link="tool0")
    ET.SubElement(j, "child", link="palm_link")
    ET.SubElement(j, "origin", xyz=_fmt((0.0, 0.0, PALM_BASE_DEPTH + ADAPTER_THICKNESS)), rpy="0 0 0")
    return _header(robot, [UR5_URDF, ALLEGRO_URDF])


OUTPUTS = {
    "trifinger.urdf": compose_trifinger,
    "panda.urdf": compose_panda,
    "ur5_allegro.urdf": compose_ur5_allegro,
}


def main(argv: list[str] | None = None) -> int:
    """Write (or with ``--check`` verify) every composed URDF; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="verify instead of writing")
    args = parser.parse_args(argv)
    stale = []
    _hulls.clear()
    texts = {name: make() for name, make in OUTPUTS.items()}
    texts.update(sorted(_hulls.items()))
    for name, text in texts.items():
        path = ROBOTS / name
        if args.check:
            if not path.exists() or path.read_text() != text:
                stale.append(name)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
            print(f"wrote {path}")
    if stale:
        print(f"out of date (run {SCRIPT}):", ", ".join(stale))
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
