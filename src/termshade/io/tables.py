"""Arrays termshade computes at run time and keeps between runs: a palette's colour pairs.

The 256- and 16-colour outputs compute each grid node's pair of palette colours
the first time a frame meets it (:mod:`termshade.output.palette`), about 16 ms
in a first frame. The command and the viewer keep what they computed in
``$XDG_CACHE_HOME/termshade/tables/<source key>/<name>.npy`` (the key of
:func:`termshade.jit.source_key`, so that changed code never reads old
tables) and start the next run from it. Files are written through a rename;
one that does not load, or does not fit, is ignored. ``TERMSHADE_TABLE_CACHE=0``
turns it off (:mod:`termshade.speedups`).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from typing import Protocol

import numpy as np

from termshade import speedups

#: Largest table kept, in bytes.
TABLE_MAX = 1 << 22


def folder(env: dict[str, str] | os._Environ[str] = os.environ) -> str:
    """``$XDG_CACHE_HOME/termshade/tables/<source key>`` (``~/.cache`` when unset)."""
    from termshade import jit

    return os.path.join(jit.cache_home(env), "tables", jit.source_key())


def _path(name: str) -> str:
    if not name or any(c not in "abcdefghijklmnopqrstuvwxyz0123456789-._" for c in name.lower()):
        raise ValueError(f"a table name is letters, digits and -._, got {name!r}")
    return os.path.join(folder(), f"{name}.npy")


def load(name: str) -> np.ndarray | None:
    """The kept table ``name``, or None (none kept, or it does not load)."""
    try:
        with open(_path(name), "rb") as file:
            return np.load(file, allow_pickle=False)
    except (OSError, ValueError, EOFError):
        return None


def save(name: str, table: np.ndarray) -> bool:
    """Keep ``table`` as ``name``; False when it is too large or cannot be written."""
    table = np.ascontiguousarray(table)
    if table.nbytes > TABLE_MAX:
        return False
    path = _path(name)
    where, file = os.path.split(path)
    part = os.path.join(where, f".{file}.{os.getpid()}")
    try:
        os.makedirs(where, exist_ok=True)
        with open(part, "wb") as out:
            np.save(out, table, allow_pickle=False)
        os.replace(part, path)
        return True
    except OSError:
        return False
    finally:
        with contextlib.suppress(OSError):
            os.unlink(part)


class PairCache(Protocol):
    """What :func:`kept_pairs` needs of a palette (:class:`termshade.output.palette.Palette`)."""

    @property
    def pairs_key(self) -> str: ...

    def pairs(self) -> np.ndarray: ...

    def add_pairs(self, pairs: np.ndarray) -> int: ...


@contextlib.contextmanager
def kept_pairs(palette: PairCache | None) -> Iterator[None]:
    """Within the block, ``palette`` starts from the colour pairs a run before kept,
    and at its end keeps those the block added (nothing for None)."""
    if palette is None or not speedups.on(speedups.TABLE_CACHE):
        yield
        return
    kept = load(palette.pairs_key)
    if kept is not None:
        with contextlib.suppress(ValueError):  # another palette's, or damaged: not used
            palette.add_pairs(kept)
    before = int(np.count_nonzero(palette.pairs()))
    try:
        yield
    finally:
        now = palette.pairs()
        if np.count_nonzero(now) > before:
            save(palette.pairs_key, now)


__all__ = ["TABLE_MAX", "PairCache", "folder", "kept_pairs", "load", "save"]
