"""The 3D scene of a plan in meshcat: the hand, the object, the forces and the theorem.

- :mod:`.drawing` — :func:`build_scene` draws a plan into a ``meshcat.Visualizer``: the hand (its
  meshes by ``_hand``, coloured by torque use), the object, contacts, force and weight arrows, the
  theorem's gravity line, friction cones, the ground and the camera; :mod:`.style` holds the node
  paths (:data:`NODES`), sizes and colours;
- :mod:`.page` — the static page: the commands recorded in process into one self-contained HTML file
  (:func:`scene_html`, :func:`write_scene_html`, :func:`scene_commands` to read them back);
- :mod:`.live` — the live view: meshcat's server bound to 127.0.0.1 in a child process (``_server``),
  :func:`start_live` / :class:`LiveScene`, :func:`serve_live` until Ctrl-C;
- :mod:`.viewing` — :func:`view`, the ``handplan view`` command: a result file as a page or live.

meshcat and pinocchio are imported only inside the functions that need them.
"""

from __future__ import annotations

from handplan.review.scene._server import LOOPBACK
from handplan.review.scene.drawing import SceneInfo, build_scene, nice_force_scale
from handplan.review.scene.live import SERVER_STOP_TIMEOUT, LiveScene, serve_live, start_live
from handplan.review.scene.page import scene_commands, scene_html, scene_page, write_scene_html
from handplan.review.scene.style import MIN_ARROW_LENGTH, NODES, usage_color
from handplan.review.scene.viewing import view

__all__ = [
    "LOOPBACK",
    "MIN_ARROW_LENGTH",
    "NODES",
    "SERVER_STOP_TIMEOUT",
    "LiveScene",
    "SceneInfo",
    "build_scene",
    "nice_force_scale",
    "scene_commands",
    "scene_html",
    "scene_page",
    "serve_live",
    "start_live",
    "usage_color",
    "view",
    "write_scene_html",
]
