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
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numba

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


def configure() -> None:
    """Point numba's cache at :func:`choose_cache_dir` (idempotent)."""
    path = choose_cache_dir()
    if path is not None:
        numba.config.CACHE_DIR = str(path)


configure()
