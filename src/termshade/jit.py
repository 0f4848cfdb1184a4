"""numba set-up: where compiled kernels are cached.

Imported by ``termshade/__init__.py`` before any kernel is defined, because
numba fixes a kernel's cache location when the kernel is decorated.

Kernels are cached under ``<user cache>/termshade/numba/<key>``, where the key
hashes the package version and the bytes of every source file of the package.
This does two things numba's own in-tree cache does not:

- it works when the installed package directory is read-only (numba would
  otherwise try ``__pycache__`` next to the sources first), and
- it never mixes differently compiled variants: numba keys a cache entry by
  the kernel's own file only, so a kernel that inlines an ``@njit`` helper
  from another module would keep a stale copy after that module changes.
  Any change to any source file gives a new key, so a new cache.

A ``NUMBA_CACHE_DIR`` set by the user is respected as it is.

Kernels are declared with this module's :func:`njit`, which is numba's with a
disk cache that loads a compiled kernel without first preparing numba to
compile (see :class:`WarmCache`): a fresh process renders its first frame
about 0.12 s sooner.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba
from numba.core.caching import FunctionCache
from numba.core.runtime import rtsys

from termshade import __version__

_PACKAGE_DIR = Path(__file__).resolve().parent


def source_key(package_dir: Path = _PACKAGE_DIR) -> str:
    """Hash of the package version and all its ``.py`` files' contents.

    Returns
    -------
    str
        16 hex digits.
    """
    digest = hashlib.sha1(__version__.encode())
    for path in sorted(package_dir.rglob("*.py")):
        digest.update(str(path.relative_to(package_dir)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def user_cache_root(env: dict[str, str] | os._Environ[str] = os.environ) -> Path:
    """The per-user cache directory (``$XDG_CACHE_HOME`` or ``~/.cache``)."""
    base = env.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "termshade" / "numba"


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
        return True
    except OSError:
        return False


def choose_cache_dir(env: dict[str, str] | os._Environ[str] = os.environ) -> Path | None:
    """The directory for numba's cache, or None to keep the user's own setting.

    Falls back to a directory in the system's temporary directory when the
    user cache directory cannot be written.
    """
    if env.get("NUMBA_CACHE_DIR"):
        return None
    key = source_key()
    for root in (user_cache_root(env), Path(tempfile.gettempdir()) / f"termshade-{os.getuid()}"):
        path = root / key
        if _writable(path):
            return path
    return None


def cache_is_cold() -> bool:
    """True when no compiled kernel is cached yet for this version of the sources.

    Only meaningful for the cache this module chose; a user's own
    ``NUMBA_CACHE_DIR`` counts as warm when it holds any index file.
    """
    root = numba.config.CACHE_DIR
    if not root or not os.path.isdir(root):
        return True
    return next(Path(root).rglob("*.nbi"), None) is None


class _Loader(FunctionCache):
    """numba's per-function disk cache, minus the compiler set-up on a hit.

    numba's ``Cache.load_overload`` refreshes the target context before every
    look-up. The first refresh imports and registers everything numba can
    compile (linalg, random, typed containers, jitclass, ...): 0.2 s on a
    2 GHz machine, needed to compile a function but not to link one that is
    already compiled. Here a hit only initialises the runtime (NRT, whose
    symbols the cached object code links against) and loads. A miss, or a
    load that fails, takes numba's own path, which refreshes; the compiler
    refreshes the contexts itself as well (``CompilerBase.__init__``).
    """

    def load_overload(self, sig: Any, target_context: Any) -> Any:
        rtsys.initialize(target_context)
        try:
            data = self._load_overload(sig, target_context)
        except Exception:  # a stale or foreign entry: numba's path decides
            data = None
        if data is not None:
            return data
        return super().load_overload(sig, target_context)


class WarmCache:
    """The disk cache of one kernel: a :class:`_Loader`, made when first used.

    numba makes a kernel's cache when the kernel is decorated (it finds the
    cache directory and the index file's name: 0.15 ms); of the 77 kernels a
    frame uses about ten, so making it on first use saves 10-20 ms at import.
    """

    def __init__(self, py_func: Callable[..., Any]) -> None:
        self._py_func = py_func
        self._loader: _Loader | None = None

    def _real(self) -> _Loader:
        if self._loader is None:
            self._loader = _Loader(self._py_func)
        return self._loader

    def load_overload(self, sig: Any, target_context: Any) -> Any:
        return self._real().load_overload(sig, target_context)

    def __getattr__(self, name: str) -> Any:  # save_overload, flush, cache_path, ...
        if name.startswith("__") or name in ("_py_func", "_loader"):
            raise AttributeError(name)
        return getattr(self._real(), name)


def njit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """``numba.njit(**options)``; with ``cache=True`` the cache is a :class:`WarmCache`."""
    def decorate(func: Callable[..., Any]) -> Any:
        dispatcher = numba.njit(**{**options, "cache": False})(func)
        if options.get("cache") and hasattr(dispatcher, "py_func"):  # not NUMBA_DISABLE_JIT
            dispatcher._cache = WarmCache(dispatcher.py_func)
        return dispatcher
    return decorate


def configure() -> None:
    """Point numba's cache at :func:`choose_cache_dir` (idempotent)."""
    path = choose_cache_dir()
    if path is not None:
        numba.config.CACHE_DIR = str(path)


configure()
