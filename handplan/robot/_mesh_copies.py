"""Mesh files converted to another format once, cached in a per-user temporary folder.

Drake's proximity engine reads OBJ but not STL collision meshes; meshcat's viewer draws a DAE in the
materials inside it, ignoring the one sent with it. Both get a converted copy (trimesh; DAE through
pycollada), written once per source path, modification time and size.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path


def converted_copy(src: Path, suffix: str) -> Path:
    """A copy of the mesh file ``src`` as ``suffix`` (``".obj"`` or ``".stl"``): made on first use, then reused.

    Concurrent processes never read a half-written file (each writes its own temporary file, then renames).

    Raises:
        OSError: ``src`` cannot be read. ValueError: another suffix, or (from trimesh) not a mesh it loads.
    """
    if suffix not in (".obj", ".stl"):
        raise ValueError(f"converted_copy writes .obj or .stl, not {suffix!r}")
    import trimesh

    stat = src.stat()
    key = hashlib.sha1(f"{src.resolve()}:{stat.st_mtime_ns}:{stat.st_size}".encode()).hexdigest()[:16]
    folder = Path(tempfile.gettempdir()) / f"handplan-meshes-{os.getuid()}"
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / f"{src.stem}-{key}{suffix}"
    if not out.exists():
        mesh = trimesh.load(src, force="mesh")
        tmp = out.with_suffix(f".{os.getpid()}.tmp")
        if suffix == ".obj":
            tmp.write_text(
                trimesh.exchange.obj.export_obj(mesh, include_normals=False, include_texture=False)
            )
        else:
            tmp.write_bytes(trimesh.exchange.stl.export_stl(mesh))
        tmp.replace(out)
    return out
