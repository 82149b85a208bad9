"""Inverse kinematics: a hand configuration whose fingertips meet the contacts at the required attitude.

Drake (``pydrake``) is imported here only, on first use. One :class:`DrakeHandModel` is built per hand (and
object collision geometry): a ``MultibodyPlant`` + ``SceneGraph`` diagram holding the hand URDF and a
**free object body** O, with its contexts and the optimization programs built once and reused; a solve
only updates constraint bounds and the initial guess.

The problem :func:`solve_ik` solves, in the decision variables q (hand joints, the palm's free pose for a
floating hand, the object's free pose)::

    p_O(T_i)(q) = p_i + r·n_i            for each finger i   (tip centre in the object frame O)
    R_OT_i(q) a_i = −n_i                 for flat-pad fingers (pad normal a_i in T_i faces the contact)
    R_WO(q) g_O = −ẑ_W                   (the object's gravity direction points down; yaw free)
    q_lower ≤ q ≤ q_upper,  |ζ| = 1      (joint limits, mimic couplings, unit quaternions ζ)
    minimize  Σ w (q_j − q_nominal,j)²   (posture cost over the hand's movable joints)

The gravity condition is imposed as two homogeneous quadratic equalities in the object's quaternion
(``(R(ζ) g_O)_x = (R(ζ) g_O)_y = 0`` times |ζ|², plus ``z < 0``), which is exact and well conditioned,
where an angle-between-vectors bound near zero angle has a vanishing gradient. For a floating hand the
world's rotation about the vertical is a symmetry of the problem, so the object's pose is fixed (at
``X_WO_fixed``, or at ``p_WO`` with the minimal rotation taking g_O to −ẑ) and the palm moves. A flat
pad's direction is a second position constraint on the point ``PAD_AXIS_LENGTH_M·a_i`` of T_i; it is
added only when the positions alone leave it off (for a parallel gripper they nearly fix it, and the
redundant rows slow the solver down).

The Jacobian stage (``_jacobian``, compiled in ``_reach_kernel``) comes first: a Levenberg–Marquardt
solve of the same tips and pads by the hand's joint tree (Pinocchio's placements and axes), the
attitude exact by construction (R_WO = R_z(ψ) R0), joint limits kept by projection and mimic joints
following their parents, from the first attempt's start and up to three restarts (its own random
stream); ~0.02–0.04 ms a start. It serves every hand: a separable one (the TriFinger) with the object's
pose fixed is solved one finger at a time, each finger from up to 32 starts of its own joints; a fixed
base that chooses where the object is moves the object's yaw and position too, the stage started at the
nominal posture with the object fitted to its tips (not at ``q_seed``: the stage has no posture cost).
What it reaches is verified and measured exactly as below; a clean one is the
answer (``solver`` "LM"). With the object's pose fixed (and a hand not solved finger by finger), one
that penetrates is handed to the collision re-solve (SNOPT) once: at once when it is at most 5 mm
inside, else the least deep after the stage's other starts. Then, or when it reaches nothing, the
program's restarts run as they would without it (same starts, same random numbers). The stage does not
minimize the posture cost: its answer is where its damped steps from the start end, verified and measured
like any other.

Strategy of the program: the first attempt starts at the nominal posture (or ``q_seed``) with the object placed to fit
the nominal fingertips (a yaw-only Procrustes fit for a fixed base; a Kabsch fit of the palm for a
floating hand); seeded restarts perturb the joints (the later half uniformly within the limits) and the
object yaw. A fixed-base hand whose fingers share no joint (the TriFinger) with the object pose fixed
separates exactly into one small problem per finger, solved one at a time. With the object free, the
joint problem moves the object and converges far more often than fingers solved against a guessed object
pose, so there the per-finger solve is only the fall-back.

No penetration: each configuration that reaches the contacts is measured (Drake's signed distances,
the pairs taken nearest first by box bounds until none left can be nearer: ``_pair_bounds``, ``clearance``)
against the object's collision geometry and against itself (every pair of hand geometries whose bodies
are not joined by a joint and do not already overlap in the hand's zero or nominal pose; this filter is
computed once per model). A configuration with any geometry more than :data:`PENETRATION_TOLERANCE_M`
inside the object or inside another link is re-solved (``collision=True``) with a signed-distance
bound on each pair that is inside or close (Drake ``DistanceConstraint``s, an active set grown over a
few rounds): warm-started at it, or, when a restart lands on a configuration already tried, from that
restart's perturbed start. If that fails too, the next restart is tried, within the restart budget.
The contact tips are held to the same rule: their geometry touches the object at the contact (signed
distance 0 for a tip sphere of radius ``tip_radius`` at the tip frame) and no part of it may be deeper
than the tolerance (finger_edu's tip is the end of its lower link's mesh, whose shaft must stay out).
Two tip spheres whose targets are closer than 2·``tip_radius`` fail before any solve. When every
configuration found penetrates, the result fails with a reason naming the deepest pair and its depth.

Every result is verified by forward kinematics of the returned configuration (tips, attitude, pads,
joint limits) and by the penetration measurement before it is reported as a success, whatever the
solver's exit status.

The parts: :mod:`~handplan.robot.ik.geometry` (the object's :class:`CollisionGeometry` and the one shape →
geometry converter), :mod:`~handplan.robot.ik.model` (the :class:`DrakeHandModel`),
:mod:`~handplan.robot.ik.cache` (one model per hand and geometry, by value),
:mod:`~handplan.robot.ik.clearance` (signed distances of a configuration), :mod:`~handplan.robot.ik.solve`
(:func:`solve_ik`) and :mod:`~handplan.robot.ik.result` (:class:`IKResult`, the tolerances); internals:
``_program`` (the reusable programs and the solver), ``_task`` (one solve's data, its FK check),
``_jacobian`` and ``_reach_kernel`` (the Jacobian stage), ``_restarts`` (the restart strategy),
``_resolve`` (the collision re-solve) and ``_pair_bounds`` (the clearance's box bounds).
"""

from __future__ import annotations

from handplan.robot.ik._jacobian import REACH_SOLVER_NAME, warm_up
from handplan.robot.ik.cache import MODEL_CACHE_SIZE, clear_model_cache, get_hand_model, model_cache_info
from handplan.robot.ik.clearance import PENETRATION_TOLERANCE_M, Clearance
from handplan.robot.ik.geometry import CollisionGeometry, as_collision_geometry
from handplan.robot.ik.model import DrakeHandModel
from handplan.robot.ik.result import (
    ATTITUDE_TOLERANCE_RAD,
    PAD_ANGLE_TOLERANCE_RAD,
    TIP_TOLERANCE_M,
    IKResult,
)
from handplan.robot.ik.solve import solve_ik

__all__ = [
    "ATTITUDE_TOLERANCE_RAD",
    "MODEL_CACHE_SIZE",
    "PAD_ANGLE_TOLERANCE_RAD",
    "PENETRATION_TOLERANCE_M",
    "REACH_SOLVER_NAME",
    "TIP_TOLERANCE_M",
    "Clearance",
    "CollisionGeometry",
    "DrakeHandModel",
    "IKResult",
    "as_collision_geometry",
    "clear_model_cache",
    "get_hand_model",
    "model_cache_info",
    "solve_ik",
    "warm_up",
]
