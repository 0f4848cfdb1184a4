"""Which implementation runs the pipeline: the compiled numba kernels or the plain
numpy twins of :mod:`termshade.plain`.

Both give the same frames (tested to the tolerance of the GL reference
comparison; coverage identical). The numba kernels are several times faster
on large meshes and images, but a fresh install has to compile them first
(about a minute, done by :mod:`termshade.warmup` in a background process) and
even a warm start pays for importing numba. So, with ``TERMSHADE_KERNELS``
unset or ``auto``:

- numba runs once the background compile has finished (:func:`ready`) and
  either the front end asked for it (:func:`prefer_numba`: the viewer, once it
  has loaded the kernels), or a stage of this process already ran on numba by
  itself (:data:`_RAN`: a large file's reader, so numba's import is paid), or the
  work is larger than its stage's limit:
  :data:`PLAIN_MAX_TRIANGLES` for parsing a file (the plain readers are slow),
  :data:`PLAIN_MAX_RENDER` for drawing (importing numba and loading the
  kernels, about 0.6 s, costs more than the plain path drawing a mesh of a
  million triangles, as one loaded from :mod:`termshade.io.meshcache`);
- otherwise the plain numpy path runs.

``TERMSHADE_KERNELS=numba`` always uses numba (compiling in this process if
the cache lacks a kernel); ``TERMSHADE_KERNELS=plain`` never imports numba.
A front end may pin the choice for its process with :func:`use`.
"""

from __future__ import annotations

import importlib
import os
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import ModuleType
from typing import TYPE_CHECKING, Any

from termshade import jit

if TYPE_CHECKING:
    from pathlib import Path

CHOICES = ("auto", "numba", "plain")

#: Largest mesh the plain path takes in ``auto`` when numba is not running yet:
#: up to here a new process draws its first frame sooner without importing numba.
PLAIN_MAX_TRIANGLES = 200_000

#: Largest mesh the plain path draws in ``auto`` while numba is not loaded: the
#: 1.1 M-triangle scan-like bunny, its mesh kept on disk, drew its first 160x48
#: frame in 0.65-0.83 s on the plain path and 1.01 s on numba (warm, one run).
PLAIN_MAX_RENDER = 2_000_000

#: The background compiler writes this file into the cache directory when every
#: kernel is compiled and cached.
COMPLETE = "compiled"

_PINNED: list[str] = []
_PREFER: list[bool] = []
_LOCAL = threading.local()


def setting(env: dict[str, str] | os._Environ[str] = os.environ) -> str:
    """The user's ``TERMSHADE_KERNELS`` (``auto`` when unset or unknown)."""
    value = env.get("TERMSHADE_KERNELS", "auto").strip().lower() or "auto"
    return value if value in CHOICES else "auto"


def use(choice: str) -> None:
    """Pin this process to ``"numba"``, ``"plain"`` or back to ``"auto"``."""
    if choice not in CHOICES:
        raise ValueError(f"kernels: {choice!r} is not one of {CHOICES}")
    _PINNED[:] = [] if choice == "auto" else [choice]


def prefer_numba() -> None:
    """In ``auto``, run every mesh on numba from now on, once it is :func:`ready`
    (the viewer calls this when it has loaded the kernels)."""
    _PREFER[:] = [True]


@contextmanager
def forced(choice: str) -> Iterator[None]:
    """Within the block, this thread runs on ``choice`` whatever else is set."""
    if choice not in ("numba", "plain"):
        raise ValueError(f"kernels: {choice!r} is not 'numba' or 'plain'")
    before = getattr(_LOCAL, "choice", None)
    _LOCAL.choice = choice
    try:
        yield
    finally:
        _LOCAL.choice = before


def on_numba(job: Callable[[], Any]) -> Any:
    """``job()`` on numba in this thread (a rehearsal that loads the real job's kernels)."""
    with forced("numba"):
        return job()


def state_dir() -> Path | None:
    """The cache directory of this version's kernels (None: nothing can be written)."""
    return jit.cache_dir()


def ready() -> bool:
    """True when the background compile finished for this version of the sources."""
    path = jit.cache_dir_name()  # a string: every start asks, pathlib is not imported
    return path is not None and os.path.isfile(os.path.join(path, COMPLETE))


def compiled(triangles: int = 0, limit: int = PLAIN_MAX_TRIANGLES) -> bool:
    """Should work on ``triangles`` triangles run on numba? ``limit``: the most the
    plain path takes while numba is not loaded (:data:`PLAIN_MAX_RENDER` for drawing)."""
    choice = _choice()
    if choice != "auto":
        return choice == "numba"
    return ready() and (bool(_PREFER) or bool(_RAN) or triangles > limit)


def _choice() -> str:
    """This thread's choice: forced (:func:`forced`), else pinned (:func:`use`), else the
    setting (``TERMSHADE_KERNELS``)."""
    return getattr(_LOCAL, "choice", None) or (_PINNED[0] if _PINNED else setting())


_RAN: list[bool] = []
"""True once a stage chose numba by itself in ``auto`` (a large file's reader): numba's
import is then paid, and the later stages take the kernels at any size (a 1.1M-triangle
OBJ opened for the first time, 160x48: 0.97 -> 0.79 s). A forced choice (the viewer's
loader thread, a rehearsal) does not count: the viewer switches when its loader is done."""


def _chosen(triangles: int, limit: int) -> bool:
    """:func:`compiled`, remembering (:data:`_RAN`) an ``auto`` choice of numba."""
    yes = compiled(triangles, limit)
    if yes and _choice() == "auto":
        _RAN[:] = [True]
    return yes


def name(triangles: int = 0) -> str:
    """``"numba"`` or ``"numpy"``: what :func:`compiled` picks, for a status line."""
    return "numba" if compiled(triangles) else "numpy"


def module(
    compiled_module: ModuleType, triangles: int = 0, limit: int = PLAIN_MAX_TRIANGLES
) -> ModuleType:
    """``compiled_module`` when :func:`compiled`, else its numpy twin: the module of
    :mod:`termshade.plain` of the same name without a leading underscore
    (``termshade.raster`` -> ``termshade.plain.raster``, ``termshade.io._objparse``
    -> ``termshade.plain.objparse``), imported when first needed."""
    if _chosen(triangles, limit):
        return compiled_module
    name = compiled_module.__name__.rpartition(".")[2].lstrip("_")
    return importlib.import_module(f"termshade.plain.{name}")


def pick(kernel: Callable[..., Any], twin: str, triangles: int = 0) -> Callable[..., Any]:
    """``kernel`` when :func:`compiled`, else its numpy twin ``"module:function"`` in
    :mod:`termshade.plain` (imported when first needed: the twins import the
    modules that call them, for their constants)."""
    if _chosen(triangles, PLAIN_MAX_TRIANGLES):
        return kernel
    module, _, function = twin.partition(":")
    return getattr(importlib.import_module(f"termshade.plain.{module}"), function)
