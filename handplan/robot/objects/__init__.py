"""The objects a hand grasps: boxes, spheres, cylinders and triangle meshes.

Every shape is described in its own frame O (the *shape frame*): a :class:`Box` and a :class:`Cylinder`
are centred on O (the cylinder's axis is O's z), a :class:`Sphere` is centred on O, and a :class:`Mesh`
uses the coordinates of its file (times ``scale``) as O coordinates. The centre of mass ``com_O`` [m] is
a point in O; it defaults to the shape's volume centroid.

All shapes share the :class:`Shape` interface:

* ``signed_distance(p_OQ)`` [m], negative inside; ``project(p_OQ)`` the closest surface point;
  ``normal_at(p_OQ)`` the outward unit normal (the gradient of the signed distance);
* ``check_contacts(p_OC, tol)`` projects contact points onto the surface and raises :class:`ObjectError`
  for a contact farther than ``tol`` from it;
* ``mass`` [kg], ``com_O`` [m], ``inertia_O`` [kg·m²] (about the COM, O axes), ``volume`` [m³],
  ``bounding_radius`` [m];
* ``to_dict()`` / ``Shape.from_dict(d)`` / :func:`object_from_dict` for job files::

      {shape: box, size: [x, y, z], mass: 0.2, com: [0, 0, 0]}
      {shape: sphere, size: r}
      {shape: cylinder, size: [radius, length]}
      {shape: mesh, file: mug.obj, mass: 0.3, scale: 0.001}

The modules:

- :mod:`.shape` — the :class:`Shape` interface, :func:`object_from_dict` (each shape registers under its
  job-file name and parses its own keys);
- :mod:`.primitives` — :class:`Box`, :class:`Sphere`, :class:`Cylinder` in closed form;
- :mod:`.mesh` — :class:`Mesh` from a file, on the numpy kernels of ``_mesh_kernels`` (closest point on
  triangles, generalized winding number); pure numpy + trimesh, no spatial index or ray engine;
- ``_validate`` — the input checks, each raising :class:`~handplan.errors.ObjectError`.
"""

from __future__ import annotations

from handplan.robot.objects.mesh import MESH_FORMATS, Mesh, resolve_mesh_path
from handplan.robot.objects.primitives import Box, Cylinder, Sphere
from handplan.robot.objects.shape import DEFAULT_CONTACT_TOL, DEFAULT_MASS, SHAPES, Shape, object_from_dict

__all__ = [
    "DEFAULT_CONTACT_TOL",
    "DEFAULT_MASS",
    "MESH_FORMATS",
    "SHAPES",
    "Box",
    "Cylinder",
    "Mesh",
    "Shape",
    "Sphere",
    "object_from_dict",
    "resolve_mesh_path",
]
