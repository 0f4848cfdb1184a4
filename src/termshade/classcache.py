"""termshade's dataclasses, their generated methods compiled once and kept between runs.

:func:`dataclasses.dataclass` writes the source text of each class's ``__init__``,
``__repr__``, ``__eq__``, ``__setattr__``, ``__delattr__`` and ``__hash__`` and compiles
it with ``exec``: 1.6 ms for a frozen class of eight fields on this machine kind, 80 %
of it compiling. A command meets about 30 of termshade's classes before its first
picture (30-40 ms). :func:`dataclass` is :func:`dataclasses.dataclass` with that
compilation looked up first: the code object of each exact source text is kept in
``$XDG_CACHE_HOME/termshade/classes-<tag>-<hexversion>-<marshal>-<format>.marshal``
(marshal, as Python keeps its own ``.pyc`` files) and run as ``exec`` would run the
text. The text is compiled as :mod:`dataclasses` compiles it (no ``__future__`` flags
inherited), so the class is the same: fields, methods, annotations, signature,
defaults and behaviour (tested against plain dataclasses); only the compile is
skipped. Measured (the imports of the viewer and ``render``, 12 alternating runs):
median 95 ms -> 60 ms.

The text is the key, so an edited class compiles anew; entries of texts no longer met
stay in the file until it holds :data:`MAX_ENTRIES`, when it is rewritten with the
texts of the run that writes it. The file starts with :data:`MAGIC` and a CRC-32 of
the rest, checked before marshal reads it: a missing, unreadable, foreign or damaged
file is an empty cache; one that cannot be written is not kept. :func:`save` writes
what this process compiled (the command line calls it before its fast exit; otherwise
at exit).

While one of termshade's classes is made, the global name ``exec`` of the
:mod:`dataclasses` module is :func:`_exec` (one lock for termshade's own classes). A
class another thread makes in that moment goes through it too, and is compiled exactly
as without it, never from or into the cache; only texts of modules ``termshade`` and
``termshade.*`` made on the thread that holds the lock are. The switch
``TERMSHADE_CLASS_CACHE=0`` (:mod:`termshade.speedups`) compiles every class as
:mod:`dataclasses` does.
"""

from __future__ import annotations

import contextlib
import dataclasses
import marshal
import os
import sys
import threading
import zlib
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


FORMAT = 2
"""The file's own format (2: compiled without inheriting this module's ``__future__``
flags, which format 1 did, changing the methods' annotations)."""

MAGIC = b"termshade classes\n"
"""The file's first bytes, then the CRC-32 of the marshalled dict (4 bytes, big-endian)."""


def cache_path(env: dict[str, str] | os._Environ[str] = os.environ) -> str:
    """``$XDG_CACHE_HOME/termshade/classes-<tag>-<hexversion>-<marshal version>-<FORMAT>
    .marshal`` (``~/.cache`` when unset): the interpreter (``cpython-311``), its exact
    release (pre-releases change the bytecode under one tag) and marshal's version key
    the code format."""
    base = env.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    tag = sys.implementation.cache_tag or "python"
    name = f"classes-{tag}-{sys.hexversion:x}-{marshal.version}-{FORMAT}.marshal"
    return os.path.join(base, "termshade", name)


def _load(path: str) -> dict[str, CodeType]:
    """The kept code objects, or an empty dict for a missing or unusable file: its
    checksum is checked before marshal reads it (a damaged marshal stream can raise
    anything, or crash the interpreter)."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError:
        return {}
    head, body = data[: len(MAGIC) + 4], data[len(MAGIC) + 4 :]
    if head[: len(MAGIC)] != MAGIC or int.from_bytes(head[len(MAGIC) :], "big") != zlib.crc32(body):
        return {}
    try:
        kept = marshal.loads(body)
    except Exception:  # the checksum matched, yet marshal failed: an empty cache
        return {}
    if not isinstance(kept, dict):
        return {}
    return {k: v for k, v in kept.items() if isinstance(k, str) and isinstance(v, CodeType)}


def _compile(text: str) -> CodeType:
    """``text`` compiled as ``exec`` in :mod:`dataclasses` compiles it: without this
    module's ``from __future__`` flags (``dont_inherit``), or every annotation of the
    methods would be a string."""
    return compile(text, "<string>", "exec", dont_inherit=True)


def _code(text: str) -> CodeType:
    """The code object of ``text``, as ``exec(text)`` compiles it, from the cache."""
    global _kept, _compiled
    with _lock:
        if _kept is None:
            _kept = _load(cache_path())
        _used.add(text)
        code = _kept.get(text)
        if code is None:
            code = _kept[text] = _compile(text)
            if _compiled == 0:
                import atexit

                atexit.register(save)
            _compiled += 1
        return code


def _exec(source: Any, globals: Any = None, locals: Any = None) -> None:
    """``exec`` for :mod:`dataclasses`: the text of a class of termshade's, made on the
    thread that shadowed ``exec``, through the cache; any other (another thread's class
    made meanwhile) compiled exactly as dataclasses' own ``exec`` would."""
    if globals is None:  # exec's own default: the caller's namespaces
        caller = sys._getframe(1)
        globals, locals = caller.f_globals, caller.f_locals if locals is None else locals
    if isinstance(source, str):
        name = str(globals.get("__name__", ""))
        ours = name == "termshade" or name.startswith("termshade.")
        if ours and threading.get_ident() == _shadowed_exec.owner:
            source = _code(source)
        else:
            source = _compile(source)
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
        body = marshal.dumps(kept)
        try:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(tmp, "wb") as f:
                f.write(MAGIC + zlib.crc32(body).to_bytes(4, "big") + body)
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
    owner: int | None = None  # the thread whose classes are being made
    guard = threading.RLock()

    def __enter__(self) -> None:
        _shadowed_exec.guard.acquire()
        if _shadowed_exec.depth == 0:
            _shadowed_exec.owner = threading.get_ident()
            dataclasses.exec = _exec  # type: ignore[attr-defined]
        _shadowed_exec.depth += 1

    def __exit__(self, *exc: object) -> None:
        _shadowed_exec.depth -= 1
        if _shadowed_exec.depth == 0:
            del dataclasses.exec  # type: ignore[attr-defined]
            _shadowed_exec.owner = None
        _shadowed_exec.guard.release()
