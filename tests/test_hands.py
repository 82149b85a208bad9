"""The hand registry: every hand loads, parses in Drake and Pinocchio, and both agree on its kinematics."""

from __future__ import annotations

import dataclasses
import math
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml
from pydrake.geometry import Box
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import DiagramBuilder

from handplan.errors import HandError
from handplan.robot.hands import Hand, erd_share_dir, hand_names, load_hand, robots_dir

REPO = Path(__file__).resolve().parents[1]
EXAMPLE_SPEC = REPO / "examples" / "pincer" / "pincer.yaml"
KNOWN_GRASPS = yaml.safe_load((Path(__file__).parent / "data" / "known_grasps.yaml").read_text())
REQUIRED_HANDS = {"allegro_right", "trifinger", "panda", "ur5_allegro"}
ALL_HANDS = [*hand_names(), str(EXAMPLE_SPEC)]
FK_TOL = 1e-9  # Drake vs Pinocchio [m] and [-]
CONTACT_TOL = 1e-6  # known grasps: tip frame vs p + r n [m] (q stored to 1e-9 rad)
PENETRATION_TOL = 1e-4  # [m]
N_RANDOM_Q = 20
UNBOUNDED_RANGE = math.pi  # sample continuous / unbounded joints in [-pi, pi] [rad]


# --------------------------------------------------------------------------------------------- helpers
def _X(pose: dict) -> np.ndarray:
    return RigidTransform(RollPitchYaw(pose["rpy"]), pose["xyz"]).GetAsMatrix4()


def drake_plant(hand: Hand, scene_graph: bool = False, box=None):
    """Plant (and context) of the hand, its root welded at X_WB; optionally an anchored box (size, X_WO)."""
    builder = DiagramBuilder() if scene_graph else None
    if scene_graph:
        plant, sg = AddMultibodyPlantSceneGraph(builder, 0.0)
    else:
        plant, sg = MultibodyPlant(0.0), None
    parser = Parser(plant)
    for pkg, folder in hand.package_map.items():
        parser.package_map().Add(pkg, str(folder))
    (model,) = parser.AddModels(str(hand.urdf))
    X_WB = RigidTransform(hand.X_WB)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(hand.root_link, model), X_WB)
    if box is not None:
        size, X_WO = box
        plant.RegisterCollisionGeometry(
            plant.world_body(), RigidTransform(X_WO), Box(*size), "object", CoulombFriction(1.0, 1.0)
        )
    plant.Finalize()
    if scene_graph:
        diagram = builder.Build()
        root_ctx = diagram.CreateDefaultContext()
        return plant, model, sg, root_ctx, plant.GetMyContextFromRoot(root_ctx)
    return plant, model, None, None, plant.CreateDefaultContext()


def drake_movable_joints(plant, model) -> list[str]:
    return [
        plant.get_joint(j).name()
        for j in plant.GetJointIndices(model)
        if plant.get_joint(j).num_positions() > 0
    ]


def set_drake_q(plant, model, ctx, q: dict[str, float]) -> None:
    qv = plant.GetPositions(ctx)
    for name, v in q.items():
        qv[plant.GetJointByName(name, model).position_start()] = v
    plant.SetPositions(ctx, qv)


def pin_q(model, q: dict[str, float]) -> np.ndarray:
    qv = pin.neutral(model)
    for name, v in q.items():
        qv[model.joints[model.getJointId(name)].idx_q] = v
    return qv


def random_q(hand: Hand, rng: np.random.Generator) -> dict[str, float]:
    q = {}
    for j in hand.joints:
        lo = j.lower if math.isfinite(j.lower) else -UNBOUNDED_RANGE
        hi = j.upper if math.isfinite(j.upper) else UNBOUNDED_RANGE
        q[j.name] = float(rng.uniform(lo, hi))
    return q


# -------------------------------------------------------------------------------------------- registry
def test_registry_has_the_required_hands_and_names_match_files():
    assert REQUIRED_HANDS <= set(hand_names())
    for name in hand_names():
        assert load_hand(name).name == name
        assert (robots_dir() / f"{name}.yaml").is_file()
    assert (erd_share_dir() / "package.xml").is_file()


def test_hands_module_does_not_import_drake_or_pinocchio():
    code = (
        "import sys, handplan.robot.hands as h; h.load_hand('trifinger'); "
        "bad = [m for m in ('pydrake', 'pinocchio') if m in sys.modules]; assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=REPO)


def test_load_is_cached_and_name_equals_path():
    a = load_hand("trifinger")
    assert load_hand("trifinger") is a
    assert load_hand(robots_dir() / "trifinger.yaml") is a
    with pytest.raises(ValueError):
        a.X_WB[0, 0] = 2.0  # read-only


@pytest.mark.parametrize("ref", ALL_HANDS)
def test_hand_is_consistent(ref):
    hand = load_hand(ref)
    assert hand.urdf.is_absolute() and hand.urdf.is_file()
    assert len(hand.fingers) == len(set(hand.tip_frames.values())) >= 2
    for f in hand.fingers:
        assert hand.tip_frame(f) in hand.links
        assert hand.finger_joints[f], f"finger {f} moves no joint"
    np.testing.assert_allclose(hand.X_WB[:3, :3] @ hand.X_WB[:3, :3].T, np.eye(3), atol=1e-12)
    for j in hand.joints:
        assert j.lower <= hand.nominal_position(j.name) <= j.upper
        assert hand.effort_limit(j.name) > 0


# ----------------------------------------------------------------------------------- Drake & Pinocchio
@pytest.mark.parametrize("ref", ALL_HANDS)
def test_parses_in_drake_with_scene_graph_and_in_pinocchio(ref):
    hand = load_hand(ref)
    plant, model, sg, _, _ = drake_plant(hand, scene_graph=True)
    for f in hand.fingers:
        assert plant.HasFrameNamed(hand.tip_frame(f), model)
    assert sg.model_inspector().num_geometries() > 0
    drake_joints = drake_movable_joints(plant, model)
    assert sorted(drake_joints) == sorted(hand.joint_names)
    pmodel, cmodel, _ = pin.buildModelsFromUrdf(str(hand.urdf), package_dirs=hand.pinocchio_package_dirs())
    assert sorted(pmodel.names[1:]) == sorted(drake_joints)
    assert cmodel.ngeoms > 0
    for f in hand.fingers:
        assert pmodel.existFrame(hand.tip_frame(f))


@pytest.mark.parametrize("ref", ALL_HANDS)
def test_drake_fk_equals_pinocchio_fk(ref):
    hand = load_hand(ref)
    plant, model, _, _, ctx = drake_plant(hand)
    pmodel = pin.buildModelFromUrdf(str(hand.urdf))
    pdata = pmodel.createData()
    fids = {f: pmodel.getFrameId(hand.tip_frame(f)) for f in hand.fingers}
    rng = np.random.default_rng(7)
    for _ in range(N_RANDOM_Q):
        q = random_q(hand, rng)
        set_drake_q(plant, model, ctx, q)
        pin.framesForwardKinematics(pmodel, pdata, pin_q(pmodel, q))
        for f, fid in fids.items():
            X_WT_drake = plant.GetFrameByName(hand.tip_frame(f), model).CalcPoseInWorld(ctx).GetAsMatrix4()
            X_WT_pin = hand.X_WB @ pdata.oMf[fid].homogeneous
            np.testing.assert_allclose(X_WT_drake, X_WT_pin, atol=FK_TOL, err_msg=f"{ref} {f}")


@pytest.mark.parametrize("name", sorted(REQUIRED_HANDS))
def test_finger_joints_are_the_joints_that_move_the_tip(name):
    hand = load_hand(name)
    plant, model, _, _, ctx = drake_plant(hand)
    set_drake_q(plant, model, ctx, random_q(hand, np.random.default_rng(3)))
    for f in hand.fingers:
        frame = plant.GetFrameByName(hand.tip_frame(f), model)
        J = plant.CalcJacobianSpatialVelocity(
            ctx, JacobianWrtVariable.kQDot, frame, [0, 0, 0], plant.world_frame(), plant.world_frame()
        )  # (6, nq)
        moving = {
            n
            for n in hand.joint_names
            if np.linalg.norm(J[:, plant.GetJointByName(n, model).position_start()]) > 1e-12
        }
        assert moving == set(hand.finger_joints[f]), f


def test_shared_joints():
    assert load_hand("trifinger").shared_joints() == ()
    assert load_hand("allegro_right").shared_joints() == ()
    ur = load_hand("ur5_allegro")
    assert set(ur.shared_joints()) == {
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    }
    assert ur.shared_joints(["thumb"]) == ()


def test_effort_limits_override_placeholders():
    tri = load_hand("trifinger")
    for j in tri.joints:
        assert j.effort == 1000.0  # finger_edu's placeholder stays in the URDF ...
        assert tri.effort_limit(j.name) == pytest.approx(0.36)  # ... the platform's motor limit is used
        assert tri.effort_limit(j.name, urdf_limit=5.0) == pytest.approx(0.36)
    ur = load_hand("ur5_allegro")
    assert ur.effort_limit("shoulder_pan_joint") == 150.0 and ur.effort_limit("wrist_3_joint") == 28.0
    assert ur.effort_limit("wrist_3_joint", urdf_limit=20.0) == 20.0  # no override: the caller's value
    # the hand: the URDF's 15 N·m placeholder gives way to Wonik's v4 driver clip
    # (PWM_LIMIT_THUMB_NEAR / 1200 PWM per N·m)
    assert ur.effort_limit("joint_13.0") == pytest.approx(270.0 * 1.5 / 1200.0)
    pincer = load_hand(EXAMPLE_SPEC)
    assert pincer.effort_limit("left_proximal_joint") == 1.5
    assert pincer.effort_limit("left_distal_joint") == 0.8
    with pytest.raises(HandError, match="pinky_joint"):
        ur.effort_limit("pinky_joint")


# -------------------------------------------------------------------------------------- composed URDFs
def test_composed_urdfs_have_no_absolute_paths_and_are_up_to_date():
    urdfs = sorted(robots_dir().glob("*.urdf"))
    assert {u.name for u in urdfs} >= {"trifinger.urdf", "panda.urdf", "ur5_allegro.urdf"}, urdfs
    for urdf in urdfs:
        text = urdf.read_text()
        root = ET.fromstring(text)
        for elem in root.iter():
            for attr in ("filename",):
                value = elem.get(attr)
                if value is not None:
                    assert not Path(value).is_absolute() and "file://" not in value, (urdf.name, value)
                    assert value.startswith("package://example-robot-data/") or "://" not in value
        assert str(erd_share_dir()) not in text and "site-packages" not in text
    subprocess.run([sys.executable, str(REPO / "tools" / "compose.py"), "--check"], check=True)


def test_trifinger_layout_matches_the_platform():
    hand = load_hand("trifinger")
    plant, model, _, _, ctx = drake_plant(hand)
    bases = [
        plant.GetFrameByName(f"{f}_finger_upper_link", model).CalcPoseInWorld(ctx).translation()
        for f in hand.fingers
    ]
    for p in bases:  # upper joints 0.283 m above the arena floor, 45.5 mm off the vertical axis
        assert p[2] == pytest.approx(0.283) and np.hypot(p[0], p[1]) == pytest.approx(0.0455)
    angles = sorted(math.degrees(math.atan2(p[1], p[0])) % 360 for p in bases)
    np.testing.assert_allclose(np.diff(angles), [120.0, 120.0], atol=1e-9)


def test_trifinger_tips_can_meet_near_the_arena_centre():
    hand = load_hand("trifinger")
    plant, model, _, _, ctx = drake_plant(hand)
    set_drake_q(plant, model, ctx, KNOWN_GRASPS["trifinger"]["q"])
    tips = np.array(
        [
            plant.GetFrameByName(hand.tip_frame(f), model).CalcPoseInWorld(ctx).translation()
            for f in hand.fingers
        ]
    )  # (3, 3)
    centre = _X(KNOWN_GRASPS["trifinger"]["X_WO"])[:3, 3]  # the 6 cm cube's centre
    assert np.hypot(centre[0], centre[1]) < 0.02 and 0.0 < centre[2] < 0.1  # near the arena centre
    assert np.linalg.norm(tips - centre, axis=1).max() < 0.045  # every tip within 4.5 cm of it
    # ... and on three sides of it: the tips surround the centre (it lies inside their triangle in xy)
    a, b, c = tips[:, :2] - centre[:2]

    def cross2(u, v):
        return u[0] * v[1] - u[1] * v[0]

    cross = [cross2(b - a, -a), cross2(c - b, -b), cross2(a - c, -c)]
    assert all(x > 0 for x in cross) or all(x < 0 for x in cross)


# ---------------------------------------------------------------------------------------- known grasps
@pytest.mark.parametrize("name", sorted(KNOWN_GRASPS))
def test_known_grasp_reaches_its_contacts_without_penetration(name):
    g = KNOWN_GRASPS[name]
    hand = load_hand(name)
    if hand.floating:
        np.testing.assert_allclose(_X(g["X_WB"]), hand.X_WB, atol=1e-9)
    X_WO = _X(g["X_WO"])
    plant, model, sg, root_ctx, ctx = drake_plant(hand, scene_graph=True, box=(g["box"], X_WO))
    assert set(g["q"]) == set(hand.joint_names)
    for j, v in g["q"].items():
        info = hand.joint(j)
        assert info.lower <= v <= info.upper, j
    set_drake_q(plant, model, ctx, g["q"])
    for f, c in g["contacts"].items():
        p_O, n_O = np.array(c["p_O"], float), np.array(c["n_O"], float)
        # the contact lies on the box surface, n is that face's outward normal
        assert np.max(np.abs(p_O) - np.array(g["box"]) / 2) == pytest.approx(0.0, abs=1e-12)
        X_WT = plant.GetFrameByName(hand.tip_frame(f), model).CalcPoseInWorld(ctx).GetAsMatrix4()
        p_W_tip = X_WO[:3, :3] @ (p_O + hand.tip_radius * n_O) + X_WO[:3, 3]
        np.testing.assert_allclose(X_WT[:3, 3], p_W_tip, atol=CONTACT_TOL, err_msg=f)
        if f in hand.pad_normals:  # a flat pad faces into the object
            np.testing.assert_allclose(
                X_WT[:3, :3] @ hand.pad_normals[f], -X_WO[:3, :3] @ n_O, atol=CONTACT_TOL
            )
    query = sg.get_query_output_port().Eval(sg.GetMyContextFromRoot(root_ctx))
    inspector = query.inspector()
    worst = min(
        p.distance
        for p in query.ComputeSignedDistancePairwiseClosestPoints(0.01)
        if "object" in (inspector.GetName(p.id_A) + inspector.GetName(p.id_B))
    )
    assert worst > -PENETRATION_TOL


# ------------------------------------------------------------------------------------------- user hand
def test_user_hand_example_loads():
    hand = load_hand(str(EXAMPLE_SPEC))
    assert hand.name == "pincer" and hand.fingers == ("left", "right") and not hand.floating
    assert hand.package_map["pincer"] == EXAMPLE_SPEC.parent
    assert hand.finger_joints["left"] == ("left_proximal_joint", "left_distal_joint")
    assert hand.X_WB[2, 3] == pytest.approx(0.25)
    xml = hand.resolved_urdf_xml()
    meshes = [m.get("filename") for m in ET.fromstring(xml).iter("mesh")]
    assert meshes and all(Path(m).is_absolute() and Path(m).is_file() for m in meshes)


# ------------------------------------------------------------------------------------------- bad input
FINGER_EDU = "package://example-robot-data/robots/finger_edu_description/robots/finger_edu.urdf"
GOOD = {
    "name": "one_finger",
    "urdf": FINGER_EDU,
    "base": "fixed",
    "tip_radius": 0.0095,
    "fingers": {"f": "finger_tip_link"},
}


def write_spec(tmp_path: Path, text_or_dict, name="spec.yaml") -> Path:
    p = tmp_path / name
    text = text_or_dict if isinstance(text_or_dict, str) else yaml.safe_dump(text_or_dict, sort_keys=False)
    p.write_text(text)
    return p


def spec_with(tmp_path, **changes) -> Path:
    d = dict(GOOD)
    for k, v in changes.items():
        if v is None:
            d.pop(k)
        else:
            d[k] = v
    return write_spec(tmp_path, d)


def test_a_floor_is_for_a_fixed_base_and_the_registered_platforms_stand_on_one(tmp_path):
    assert load_hand(spec_with(tmp_path, floor=0.0)).floor == 0.0
    with pytest.raises(HandError, match="floating hand has none"):
        load_hand(spec_with(tmp_path, floor=0.0, base="floating"))
    # the TriFinger's arena, the tables the Panda and the UR5 are bolted to; the others have none
    floors = {name: load_hand(name).floor for name in hand_names()}
    assert {k for k, v in floors.items() if v is not None} == {"trifinger", "panda", "ur5_allegro"}
    assert all(floors[k] == 0.0 for k in ("trifinger", "panda", "ur5_allegro"))


def test_hands_compare_by_value_so_a_reloaded_spec_is_the_same_hand(tmp_path):
    # The models built from a hand (Pinocchio's, Drake's) are cached by the hand's value, not its identity.
    spec = spec_with(tmp_path)
    a = load_hand(spec)
    st = spec.stat()
    os.utime(spec, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))  # touched: load_hand reads it again
    b = load_hand(spec)
    assert b is not a and b == a and hash(b) == hash(a)
    assert dataclasses.replace(a, tip_radius=0.01) != a
    c = load_hand(spec_with(tmp_path, tip_radius=0.01))  # the same file, edited
    assert c.tip_radius == 0.01 and c != a


def test_good_single_finger_spec_loads(tmp_path):
    hand = load_hand(spec_with(tmp_path))
    assert hand.fingers == ("f",) and len(hand.joints) == 3


def test_unknown_hand_name_lists_registered():
    with pytest.raises(HandError, match="pinky_hand") as e:
        load_hand("pinky_hand")
    assert "trifinger" in str(e.value) and "allegro_right" in str(e.value)


def test_missing_spec_file(tmp_path):
    with pytest.raises(HandError, match="nowhere.yaml"):
        load_hand(tmp_path / "nowhere.yaml")


def test_malformed_yaml(tmp_path):
    p = write_spec(tmp_path, "name: [unclosed\nurdf: x\n")
    with pytest.raises(HandError, match="not valid YAML") as e:
        load_hand(p)
    assert str(p) in str(e.value)


@pytest.mark.parametrize(
    "key, value, needle",
    [
        ("tip_radius", "big", "big"),
        ("tip_radius", -0.01, "-0.01"),
        ("tip_radius", float("nan"), "nan"),
        ("fingers", ["finger_tip_link"], "fingers"),
        ("fingers", {}, "fingers"),
        ("name", 3, "name"),
        ("base", "welded", "welded"),
        ("mount", {"xyz": [0, 0]}, "mount.xyz"),
        ("mount", {"xyz": [0, 0, 0], "quat": [1, 0, 0, 0]}, "quat"),
        ("nominal_posture", {"elbow": 0.1}, "elbow"),
        ("nominal_posture", {"finger_base_to_upper_joint": 2.0}, "outside the joint limits"),
        ("nominal_posture", {"finger_base_to_upper_joint": "up"}, "up"),
        ("effort_limits", {"knuckle_joint": 0.3}, "knuckle_joint"),
        ("effort_limits", {"default": -1.0}, "-1.0"),
        ("effort_limits", {"thumb_*": 0.3}, "thumb_*"),
        ("pad_normals", {"f": [0, 0, 2]}, "unit"),
        ("pad_normals", {"g": [0, 0, 1]}, "'g'"),
        ("pd_gains", {"elbow": [1.0, 0.1]}, "elbow"),
        ("pd_gains", {"default": [1.0]}, "[kp, kd]"),
        ("pd_gains", {"default": [-1.0, 0.1]}, "-1.0"),
        ("pd_gains", {"default": [0.0, 0.0]}, "not both 0"),
        ("pd_gains", {"thumb_*": [1.0, 0.1]}, "thumb_*"),
        ("colour", "red", "colour"),
        ("urdf", None, "urdf"),
        ("floor", "low", "low"),
        ("floor", float("inf"), "finite"),
    ],
)
def test_bad_spec_values_name_the_offender(tmp_path, key, value, needle):
    with pytest.raises(HandError) as e:
        load_hand(spec_with(tmp_path, **{key: value}))
    assert needle in str(e.value)


def test_pd_gains_follow_the_effort_limits_precedence(tmp_path):
    gains = {
        "default": [1.0, 0.1],
        "finger_*_to_middle_joint": [2.0, 0.2],
        "finger_base_to_upper_joint": [3.0, 0.3],
    }
    hand = load_hand(spec_with(tmp_path, pd_gains=gains))
    assert hand.pd_gains("finger_base_to_upper_joint") == (3.0, 0.3)  # exact name first
    assert hand.pd_gains("finger_upper_to_middle_joint") == (2.0, 0.2)  # then a glob
    assert hand.pd_gains("finger_middle_to_lower_joint") == (1.0, 0.1)  # then default
    assert load_hand(spec_with(tmp_path)).pd_gains("finger_base_to_upper_joint") is None
    with pytest.raises(HandError, match="knuckle"):
        hand.pd_gains("knuckle")


def test_unknown_joint_message_lists_valid_joints(tmp_path):
    with pytest.raises(HandError) as e:
        load_hand(spec_with(tmp_path, nominal_posture={"elbow": 0.1}))
    assert "finger_upper_to_middle_joint" in str(e.value)


def test_missing_urdf(tmp_path):
    with pytest.raises(HandError, match="no_such_hand.urdf"):
        load_hand(spec_with(tmp_path, urdf="no_such_hand.urdf"))


def test_unknown_package(tmp_path):
    with pytest.raises(HandError, match="my_robot_pkg"):
        load_hand(spec_with(tmp_path, urdf="package://my_robot_pkg/urdf/hand.urdf"))


def test_finger_frame_not_a_link(tmp_path):
    with pytest.raises(HandError, match="fingertip_link") as e:
        load_hand(spec_with(tmp_path, fingers={"f": "fingertip_link"}))
    assert "finger_tip_link" in str(e.value)  # the links that look like tips are listed


def test_duplicate_finger_names(tmp_path):
    text = (
        f"name: dup\nurdf: {FINGER_EDU}\nbase: fixed\ntip_radius: 0.01\n"
        "fingers:\n  f: finger_tip_link\n  f: finger_lower_link\n"
    )
    with pytest.raises(HandError, match="'f'"):
        load_hand(write_spec(tmp_path, text))


def test_duplicate_finger_frames(tmp_path):
    with pytest.raises(HandError, match="finger_tip_link"):
        load_hand(spec_with(tmp_path, fingers={"a": "finger_tip_link", "b": "finger_tip_link"}))


def test_missing_mesh(tmp_path):
    src = (erd_share_dir() / FINGER_EDU.removeprefix("package://example-robot-data/")).read_text()
    bad = src.replace("meshes/lower_link.stl", "meshes/lower_link_v2.stl", 1)
    (tmp_path / "finger.urdf").write_text(bad)
    with pytest.raises(HandError, match="lower_link_v2.stl"):
        load_hand(spec_with(tmp_path, urdf="finger.urdf"))
