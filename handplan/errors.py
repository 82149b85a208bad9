"""The one exception family of handplan.

Every error that handplan raises for bad input is a :class:`HandplanError`. Each subclass is also a
:class:`ValueError`, so callers that already catch ``ValueError`` keep working. A plan that merely fails
(unreachable, torque exceeded, friction infeasible) is *not* an exception: it is a result with a status and
a reason. Messages name the offending value and what would be accepted.
"""

from __future__ import annotations


class HandplanError(Exception):
    """Base class of every error handplan raises for bad input."""


class GraspError(HandplanError, ValueError):
    """The contacts, normals, mass, gravity or gravity direction do not describe a prehensile grasp."""


class HandError(HandplanError, ValueError):
    """A hand spec is missing, malformed, or names a finger, frame, joint or URDF that does not exist."""


class ObjectError(HandplanError, ValueError):
    """An object spec is malformed, or a contact point is not on the object's surface."""


class JobError(HandplanError, ValueError):
    """A job (YAML file, JSONL line or Python call) is malformed: wrong keys, types or values."""


class SimulationError(HandplanError, ValueError):
    """A plan cannot be simulated: it is not ok, or its hand, object or options are not supported."""
