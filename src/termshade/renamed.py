"""Old names of renamed dataclass fields, still accepted with a DeprecationWarning.

A renamed field keeps its old name in two ways: a read-only property on the
class (defined in the class body, so that it is documented where the field
is), and the :func:`old_keyword` decorator, which makes the constructor and
``dataclasses.replace`` accept the old keyword.
"""

from __future__ import annotations

import dataclasses
import functools
import sys
import warnings
from collections.abc import Callable
from typing import Any, TypeVar

T = TypeVar("T")


def warn_renamed(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn that ``old`` is deprecated in favour of ``new`` (DeprecationWarning).

    The default ``stacklevel`` points at the caller of the function that calls
    this one (a property's reader).
    """
    warnings.warn(f"{old} is deprecated; use {new}", DeprecationWarning, stacklevel=stacklevel)


def _from_replace(frame: Any) -> bool:
    """True when ``frame`` runs in :mod:`dataclasses` (``replace`` building a copy)."""
    return frame is not None and frame.f_code.co_filename == dataclasses.__file__


def old_keyword(old: str, new: str) -> Callable[[type[T]], type[T]]:
    """Class decorator: the dataclass's ``__init__`` also accepts ``old=`` for ``new=``.

    ``Cls(old=x)`` is ``Cls(new=x)`` with a DeprecationWarning; giving both is
    a TypeError. ``dataclasses.replace(obj, old=x)`` works too: it passes every
    field, ``new`` among them, so when the caller is ``replace`` the old keyword
    wins (``replace(obj, old=x, new=y)`` therefore takes x).
    """

    def decorate(cls: type[T]) -> type[T]:
        init = cls.__init__

        @functools.wraps(init)
        def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
            if old in kwargs:
                caller: Any = sys._getframe(1)  # a frame, then its callers (None at the end)
                if new in kwargs and not _from_replace(caller):
                    raise TypeError(
                        f"{cls.__name__}() got both {old!r} (the old name) "
                        f"and {new!r}; use only {new!r}"
                    )
                level = 2  # the first frame outside dataclasses.replace
                while _from_replace(caller):
                    caller, level = caller.f_back, level + 1
                warn_renamed(f"{cls.__name__}({old}=...)", f"{new}=...", stacklevel=level + 1)
                kwargs[new] = kwargs.pop(old)
            init(self, *args, **kwargs)

        cls.__init__ = __init__  # type: ignore[method-assign]
        return cls

    return decorate
