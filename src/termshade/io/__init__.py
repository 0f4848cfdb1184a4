"""Loading meshes: files (OBJ, PLY, STL, OFF, glTF/GLB) and built-in models.

:func:`load_mesh` is the entry point for a scene's ``model.source``:

- a string that is exactly a built-in name (``cube``, ``prism``, ``sphere``,
  ``torus``, ``teapot``, ``tux``, ``triangle``) is that built-in model, even if a file
  of that name exists in the current directory (such a file has no
  extension, so it could not be read anyway); write ``./teapot`` to mean a
  file;
- anything else, and every :class:`os.PathLike`, is a path read by
  :func:`read_mesh`, which chooses the reader by the extension.
"""

from __future__ import annotations

import os
from typing import Any, TypeGuard

from termshade.errors import MeshError
from termshade.io import meshcache
from termshade.io.builtin import BUILTIN_NAMES, builtin_mesh
from termshade.mesh import Mesh

_LAZY = {
    "KNOWN_EXTENSIONS": "termshade.io.formats",
    "read_mesh": "termshade.io.formats",
    "read_obj": "termshade.io.obj",
}


def __getattr__(name: str) -> Any:
    """The readers, imported when first used: a mesh loaded from its kept copy
    (:mod:`.meshcache`) needs none of them."""
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "BUILTIN_NAMES",
    "KNOWN_EXTENSIONS",
    "builtin_mesh",
    "check_source",
    "load_mesh",
    "read_mesh",
    "read_obj",
    "is_builtin",
]


def is_builtin(source: str | os.PathLike[str]) -> TypeGuard[str]:
    """True when ``source`` names a built-in model (see the module docstring)."""
    return isinstance(source, str) and source in BUILTIN_NAMES


def load_mesh(source: str | os.PathLike[str], **builtin_params) -> Mesh:
    """A built-in model or a mesh file.

    Parameters
    ----------
    source : str or os.PathLike
        A built-in name or a path.
    **builtin_params
        Parameters of a built-in model (e.g. ``sides=8`` for ``prism``).

    Raises
    ------
    MeshError
        When the file cannot be read, or parameters are given for a file.
    """
    if is_builtin(source):
        return builtin_mesh(source, **builtin_params)
    if builtin_params:
        names = ", ".join(sorted(builtin_params))
        raise MeshError(f"parameters ({names}) apply only to built-in models", source)
    check_source(source)
    path = os.fspath(source)
    kept = meshcache.lookup(path)
    if kept is not None:
        return kept
    from termshade.io.formats import read_mesh

    return read_mesh(source)


def check_source(source: str | os.PathLike[str]) -> None:
    """Nothing for a built-in name or a path that is not a directory; else the
    :class:`MeshError` :func:`load_mesh` would raise (``no such file``, ``is a directory``),
    without reading anything.

    Raises
    ------
    MeshError
    """
    if is_builtin(source):
        return
    path = os.fspath(source)
    if not os.path.lexists(path):
        raise MeshError(_not_found(path), source)
    if os.path.isdir(path):
        raise MeshError("is a directory", source)


def _not_found(path: str) -> str:
    """``no such file`` and, for a bare word, the built-ins it may have meant."""
    if os.sep in path or os.path.splitext(path)[1]:
        return "no such file"
    import difflib

    close = difflib.get_close_matches(path, BUILTIN_NAMES, n=1, cutoff=0.7)
    hint = f"; did you mean {close[0]}?" if close else ""
    return f"no such file or built-in model (built-ins: {', '.join(BUILTIN_NAMES)}){hint}"
