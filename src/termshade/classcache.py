"""termshade's dataclasses, their generated methods compiled once and kept between runs.

:func:`dataclasses.dataclass` writes the source text of each class's ``__init__``,
``__repr__``, ``__eq__``, ``__setattr__``, ``__delattr__`` and ``__hash__`` and compiles
it with ``exec``: 1.6 ms for a frozen class of eight fields on this machine kind, 80 %
of it compiling. A command meets about 30 of termshade's classes before its first
picture (30-40 ms). :func:`dataclass` is :func:`dataclasses.dataclass` with that
compilation looked up first: the code object of each exact source text is kept in
``$XDG_CACHE_HOME/termshade/classes-<cache tag>-<marshal version>.marshal`` (marshal,
as Python keeps its own ``.pyc`` files) and run as ``exec`` would run the text. The
class is the same: same fields, methods, defaults and behaviour; only the compile is
skipped. Measured (the imports of the viewer and ``render``, 12 alternating runs):
median 95 ms -> 60 ms.

The text is the key, so an edited class compiles anew; entries of texts no longer met
stay in the file until it holds :data:`MAX_ENTRIES`, when it is rewritten with the
texts of the run that writes it. A missing, unreadable or foreign file is an empty
cache; one that cannot be written is not kept. :func:`save` writes what this process
compiled (the command line calls it before its fast exit; otherwise at exit).

The switch ``TERMSHADE_CLASS_CACHE=0`` (:mod:`termshade.speedups`) compiles every
class as :mod:`dataclasses` does. Only classes made through :func:`dataclass` use the
cache; ``dataclasses`` itself is not changed outside that call.
"""

from __future__ import annotations

import contextlib
import dataclasses
import marshal
import os
import sys
import threading
from types import CodeType
from typing import Any, TypeVar, dataclass_transform

from termshade import speedups

T = TypeVar("T")

MAX_ENTRIES = 2048
"""Entries kept in the file at most (termshade has about 200 methods)."""

_lock = threading.Lock()
_kept: dict[str, CodeType] | None = None  # loaded from the file when first needed
_used: set[str] = set()  # texts met in this process
_compiled = 0  # texts compiled in this process, not yet saved


def cache_path(env: dict[str, str] | os._Environ[str] = os.environ) -> str:
    """``$XDG_CACHE_HOME/termshade/classes-<tag>-<marshal version>.marshal`` (``~/.cache``
    when unset); the tag (``cpython-311``) and marshal's version key the code format."""
    base = env.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    tag = sys.implementation.cache_tag or "python"
    return os.path.join(base, "termshade", f"classes-{tag}-{marshal.version}.marshal")


def _load(path: str) -> dict[str, CodeType]:
    """The kept code objects, or an empty dict for a missing or unusable file."""
    try:
        with open(path, "rb") as f:
            kept = marshal.loads(f.read())
    except (OSError, EOFError, ValueError, TypeError):
        return {}
    if not isinstance(kept, dict):
        return {}
    return {k: v for k, v in kept.items() if isinstance(k, str) and isinstance(v, CodeType)}


def _code(text: str) -> CodeType:
    """The code object of ``text``, as ``exec(text)`` compiles it, from the cache."""
    global _kept, _compiled
    with _lock:
        if _kept is None:
            _kept = _load(cache_path())
        _used.add(text)
        code = _kept.get(text)
        if code is None:
            code = _kept[text] = compile(text, "<string>", "exec")
            if _compiled == 0:
                import atexit

                atexit.register(save)
            _compiled += 1
        return code


def _exec(source: Any, globals: Any = None, locals: Any = None) -> None:
    """``exec`` for :mod:`dataclasses`: source text through the cache, anything else as is."""
    if globals is None:  # exec's own default: the caller's namespaces
        caller = sys._getframe(1)
        globals, locals = caller.f_globals, caller.f_locals if locals is None else locals
    if isinstance(source, str) and str(globals.get("__name__", "")).startswith("termshade"):
        source = _code(source)  # a class of termshade's: others are compiled as always
    exec(source, globals, locals)


def save() -> bool:
    """Write the cache if this process compiled anything; returns whether it wrote.
    Errors (a cache folder that cannot be written) are ignored."""
    global _compiled
    with _lock:
        if not _compiled or _kept is None:
            return False
        kept = _kept if len(_kept) <= MAX_ENTRIES else {t: _kept[t] for t in _used}
        path = cache_path()
        tmp = f"{path}.{os.getpid()}.tmp"
        try:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(tmp, "wb") as f:
                f.write(marshal.dumps(kept))
            os.replace(tmp, path)
        except OSError:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            return False
        _compiled = 0
        return True


@dataclass_transform(field_specifiers=(dataclasses.field,))
def dataclass(cls: Any = None, /, **options: Any) -> Any:
    """:func:`dataclasses.dataclass` (same options), its methods' code from the cache."""

    def wrap(c: type[T]) -> type[T]:
        if not speedups.on(speedups.CLASS_CACHE):
            return dataclasses.dataclass(c, **options)
        with _shadowed_exec():
            return dataclasses.dataclass(c, **options)

    return wrap if cls is None else wrap(cls)


class _shadowed_exec:
    """While a class is made, ``exec`` in :mod:`dataclasses` is :func:`_exec` (a global
    of that module shadows the builtin; it is removed after, also on errors). Nested
    and concurrent uses are serialised by one re-entrant lock."""

    depth = 0
    guard = threading.RLock()

    def __enter__(self) -> None:
        _shadowed_exec.guard.acquire()
        if _shadowed_exec.depth == 0:
            dataclasses.exec = _exec  # type: ignore[attr-defined]
        _shadowed_exec.depth += 1

    def __exit__(self, *exc: object) -> None:
        _shadowed_exec.depth -= 1
        if _shadowed_exec.depth == 0:
            del dataclasses.exec  # type: ignore[attr-defined]
        _shadowed_exec.guard.release()
