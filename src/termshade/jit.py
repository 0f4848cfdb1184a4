"""numba set-up: lazy kernels, and where compiled kernels are cached.

Kernels are declared with this module's :func:`njit`. Declaring one does not
import numba: it makes a :class:`Kernel`, which becomes numba's dispatcher the
first time any kernel is called (:func:`activate`). A process that only runs
the plain numpy pipeline (:mod:`termshade.plain`) never imports numba, which
costs about as much as numpy and Pillow together.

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

A cached kernel loads without first preparing numba to compile
(:class:`WarmCache`). That leans on numba internals; :func:`warm_cache_fits`
checks them (names and parameters), and without them (or with
``TERMSHADE_WARM_CACHE=0``) kernels use numba's own ``cache=True``, silently.
"""

from __future__ import annotations

import contextlib
import inspect
import os
import sys
import threading
import zlib
from collections.abc import Callable
from functools import lru_cache, update_wrapper
from typing import TYPE_CHECKING, Any

from termshade import __version__, speedups

if TYPE_CHECKING:  # paths are strings on a start's way (pathlib: 6-8 ms of imports)
    from pathlib import Path

_PACKAGE_DIR = os.path.dirname(os.path.realpath(__file__))


@lru_cache(maxsize=1)
def _compiler_identity() -> bytes:
    """What else decides whether compiled kernels can be reused: the interpreter, the
    machine, and which numba and llvmlite are installed (their files' place, size and
    time, found without importing them; once a process: finding them takes 1-9 ms)."""
    import importlib.util

    parts = [sys.implementation.cache_tag or "", os.uname().machine]  # platform.machine()
    for name in ("numba", "llvmlite"):
        spec = importlib.util.find_spec(name)
        origin = spec.origin if spec is not None else None
        if origin:
            st = os.stat(origin)
            parts.append(f"{origin}:{st.st_size}:{st.st_mtime_ns}")
    return "|".join(parts).encode()


def source_key(package_dir: str | os.PathLike[str] = _PACKAGE_DIR) -> str:
    """Hash of the package version, all its ``.py`` files' contents, and the
    compiler's identity (:func:`_compiler_identity`).

    Reading and hashing the sources takes about 10 ms, so the key is kept
    under the files' *signature* (:func:`_signature`: their names, sizes and
    modification times, the rule by which Python trusts its own ``.pyc`` files),
    in this process and in a file in the user cache; a changed file gives a new
    signature, and the contents are hashed again.

    Returns
    -------
    str
        16 hex digits.
    """
    package_dir = os.fspath(package_dir)
    files = _sources(package_dir)
    identity = _compiler_identity()
    signature = _signature(package_dir, files, identity)
    if signature in _KEYS:
        return _KEYS[signature]
    # the file is named by a checksum of the signature and holds the signature itself,
    # checked whole: two signatures that share a checksum only miss
    memo = os.path.join(cache_home(), "source-keys", f"{zlib.crc32(signature.encode()):08x}")
    try:
        with open(memo, encoding="utf-8") as file:
            held, _, key = file.read().rpartition("\n")
    except (OSError, UnicodeDecodeError):
        held, key = "", ""
    if held != signature or len(key) != 16 or any(c not in "0123456789abcdef" for c in key):
        key = _content_key(package_dir, files, identity)
        _remember(memo, f"{signature}\n{key}")
    _KEYS[signature] = key
    return key


_KEYS: dict[str, str] = {}


def _sources(folder: str, relative: str = "") -> list[tuple[str, os.stat_result]]:
    """The ``.py`` files under ``folder`` (``__pycache__`` aside): their paths relative to
    it, in sorted order, with their ``stat``. (os.scandir: pathlib's rglob took 5 ms.)"""
    found: list[tuple[str, os.stat_result]] = []
    with os.scandir(os.path.join(folder, relative)) as entries:
        for entry in sorted(entries, key=lambda e: e.name):
            name = os.path.join(relative, entry.name)
            if entry.is_dir() and entry.name != "__pycache__":
                found += _sources(folder, name)
            elif entry.name.endswith(".py") and entry.is_file():
                found.append((name, entry.stat()))
    return found


def _signature(package_dir: str, files: list[tuple[str, os.stat_result]], identity: bytes) -> str:
    """The version, the compiler's identity and each file's name, size and modification
    time (ns), as one line of text."""
    parts = [__version__, identity.decode("utf-8", "replace")]
    for name, st in files:
        parts.append(f"{name}:{st.st_size}:{st.st_mtime_ns}")
    return ";".join(parts).replace("\n", " ")


def _content_key(package_dir: str, files: list[tuple[str, os.stat_result]], identity: bytes) -> str:
    import hashlib  # only when the sources changed: a warm start does not import it

    digest = hashlib.sha1(__version__.encode())
    digest.update(identity)
    for name, _ in files:
        digest.update(name.encode())
        with open(os.path.join(package_dir, name), "rb") as file:
            digest.update(file.read())
    return digest.hexdigest()[:16]


def _remember(memo: str, key: str) -> None:
    """Write the text ``key`` to ``memo`` through a rename (nothing when it cannot be
    written)."""
    folder, name = os.path.split(memo)
    part = os.path.join(folder, f".{name}.{os.getpid()}")
    try:
        os.makedirs(folder, exist_ok=True)
        with open(part, "w", encoding="utf-8") as file:
            file.write(key)
        os.replace(part, memo)
    except OSError:
        with contextlib.suppress(OSError):
            os.unlink(part)


def cache_home(env: dict[str, str] | os._Environ[str] = os.environ) -> str:
    """termshade's folder of the per-user cache: ``$XDG_CACHE_HOME/termshade``, or
    ``~/.cache/termshade`` (its ``numba``, ``source-keys``, ``meshes`` and ``tables``)."""
    base = env.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "termshade")


def _writable(path: str) -> bool:
    """Can files be made in ``path`` (made if missing)? Tried with a file of this
    process, removed at once."""
    probe = os.path.join(path, f".probe-{os.getpid()}-{threading.get_ident()}")
    try:
        os.makedirs(path, exist_ok=True)
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
        os.unlink(probe)
        return True
    except OSError:
        return False


def choose_cache_dir(env: dict[str, str] | os._Environ[str] = os.environ) -> Path | None:
    """The directory for numba's cache, or None to keep the user's own setting.

    Falls back to a directory in the system's temporary directory when the
    user cache directory cannot be written.
    """
    from pathlib import Path

    path = _chosen_cache_dir(env)
    return None if path is None else Path(path)


def _chosen_cache_dir(env: dict[str, str] | os._Environ[str]) -> str | None:
    """:func:`choose_cache_dir` as a string."""
    if env.get("NUMBA_CACHE_DIR"):
        return None
    key = source_key()
    path = os.path.join(cache_home(env), "numba", key)
    if _writable(path):
        return path
    import tempfile  # only when the user cache cannot be written

    path = os.path.join(tempfile.gettempdir(), f"termshade-{os.getuid()}", key)
    return path if _writable(path) else None


_CACHE_DIR: list[str | None] = []


def cache_dir() -> Path | None:
    """Where this process's compiled kernels live (and the compile state beside them):
    :func:`choose_cache_dir`, or the user's ``NUMBA_CACHE_DIR``; None when no
    directory can be written (kernels are then compiled in memory only)."""
    from pathlib import Path

    path = cache_dir_name()
    return None if path is None else Path(path)


def cache_dir_name() -> str | None:
    """:func:`cache_dir` as a string (chosen once a process)."""
    if not _CACHE_DIR:
        own = os.environ.get("NUMBA_CACHE_DIR")
        path = own or _chosen_cache_dir(os.environ)
        _CACHE_DIR.append(path if path is not None and _writable(path) else None)
    return _CACHE_DIR[0]


# -- lazy kernels ---------------------------------------------------------------

_DECLARED: list[Kernel] = []
_LOCK = threading.RLock()
_ACTIVE: list[bool] = []


class Kernel:
    """A function declared with :func:`njit`; numba's dispatcher once activated.

    Calling it, or reading an attribute numba's dispatcher has, activates
    numba (:func:`activate`). After that, the module globals that held the
    Kernel hold the dispatcher itself, so compiled callers see a dispatcher.
    """

    def __init__(self, func: Callable[..., Any], options: dict[str, Any]) -> None:
        update_wrapper(self, func)
        self.py_func = func
        self.options = options
        self.dispatcher: Any = None

    def __call__(self, *args: Any) -> Any:
        if self.dispatcher is None:
            activate()
        return self.dispatcher(*args)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name in ("py_func", "options", "dispatcher"):
            raise AttributeError(name)
        if self.dispatcher is None:
            activate()
        return getattr(self.dispatcher, name)


def numba_active() -> bool:
    """True once numba is imported and the kernels are dispatchers."""
    return bool(_ACTIVE)


def activate() -> None:
    """Import numba, point its cache at :func:`cache_dir` and make every declared
    kernel a dispatcher (idempotent, thread-safe)."""
    with _LOCK:
        if _ACTIVE:
            return
        import numba

        path = cache_dir_name()
        if path is not None and not os.environ.get("NUMBA_CACHE_DIR"):
            numba.config.CACHE_DIR = path  # type: ignore[attr-defined]  # set at run time
        for kernel in _DECLARED:
            kernel.dispatcher = _dispatcher(kernel.py_func, kernel.options)
        _swap_globals()
        _ACTIVE.append(True)


def _swap_globals() -> None:
    """Replace each :class:`Kernel` in a termshade module's globals by its dispatcher
    (numba resolves a kernel's callees through its module's globals)."""
    for name, module in list(sys.modules.items()):
        if module is None or not (name == "termshade" or name.startswith("termshade.")):
            continue
        space = vars(module)
        for key, value in list(space.items()):
            if isinstance(value, Kernel) and value.dispatcher is not None:
                space[key] = value.dispatcher


def njit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """``numba.njit(**options)``, made when first needed (a :class:`Kernel`);
    with ``cache=True`` the cache is a :class:`WarmCache` where that fits."""

    def decorate(func: Callable[..., Any]) -> Any:
        with _LOCK:
            if _ACTIVE:  # declared after activation: a dispatcher at once
                return _dispatcher(func, options)
            kernel = Kernel(func, options)
            _DECLARED.append(kernel)
            return kernel

    return decorate


def _dispatcher(func: Callable[..., Any], options: dict[str, Any]) -> Any:
    import numba

    warm = options.get("cache") and warm_cache_fits()
    dispatcher = numba.njit(**{**options, "cache": options.get("cache") and not warm})(func)
    if warm and hasattr(dispatcher, "py_func"):  # not under NUMBA_DISABLE_JIT
        dispatcher._cache = WarmCache(dispatcher.py_func)
    return dispatcher


# -- loading cached kernels without the compiler's set-up -------------------------

#: The numba internals :class:`WarmCache` calls, and the parameters it calls them with.
WARM_CACHE_NEEDS = {
    "FunctionCache._load_overload": ("self", "sig", "target_context"),
    "rtsys.initialize": ("ctx",),
}


def warm_cache_fits() -> bool:
    """True when numba has the internals :class:`WarmCache` relies on, with the
    parameters it passes (:data:`WARM_CACHE_NEEDS`), and the user has not turned
    it off (``TERMSHADE_WARM_CACHE=0``, :mod:`termshade.speedups`). Otherwise
    kernels use numba's own ``cache=True``, and nothing is said."""
    if not speedups.on(speedups.WARM_CACHE):
        return False
    try:
        from numba.core.caching import FunctionCache
        from numba.core.dispatcher import Dispatcher
        from numba.core.runtime import rtsys
    except ImportError:
        return False
    found = {
        "FunctionCache._load_overload": getattr(FunctionCache, "_load_overload", None),
        "rtsys.initialize": getattr(rtsys, "initialize", None),
    }
    init = getattr(Dispatcher, "__init__", None)
    return all(
        _parameters(found[name]) == params for name, params in WARM_CACHE_NEEDS.items()
    ) and "_cache" in getattr(getattr(init, "__code__", None), "co_names", ())


def _parameters(function: Any) -> tuple[str, ...] | None:
    """The parameter names of ``function``; None when it is not a plain function with
    positional parameters only."""
    if not callable(function):
        return None
    try:
        params = inspect.signature(function).parameters.values()
    except (TypeError, ValueError):
        return None
    if any(
        p.kind not in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) or p.default is not p.empty
        for p in params
    ):
        return None
    return tuple(p.name for p in params)


def _stale_entry_errors() -> tuple[type[BaseException], ...]:
    """What loading a cache entry that numba cannot use without its set-up may raise
    (unreadable, truncated or foreign files, a failed rebuild). Not TypeError or
    AttributeError: those mean numba's internals moved, and are raised, not hidden."""
    import pickle

    from numba.core.errors import NumbaError

    return (
        OSError,
        EOFError,
        ImportError,
        KeyError,
        ValueError,
        pickle.UnpicklingError,
        NumbaError,
    )


class WarmCache:
    """The disk cache of one kernel: numba's per-function cache, minus the compiler
    set-up on a hit, made when first used.

    numba's ``Cache.load_overload`` refreshes the target context before every
    look-up. The first refresh imports and registers everything numba can
    compile (linalg, random, typed containers, jitclass, ...), needed to
    compile a function but not to link one that is already compiled. Here a
    hit only initialises the runtime (NRT, whose symbols the cached object
    code links against) and loads. A miss, or a load that fails, takes
    numba's own path, which refreshes; the compiler refreshes the contexts
    itself as well (``CompilerBase.__init__``). numba makes a kernel's cache
    when the kernel is decorated; making it on first use saves that for the
    many kernels a frame does not call.
    """

    def __init__(self, py_func: Callable[..., Any]) -> None:
        self._py_func = py_func
        self._loader: Any = None

    def _real(self) -> Any:
        if self._loader is None:
            from numba.core.caching import FunctionCache

            self._loader = FunctionCache(self._py_func)
        return self._loader

    def load_overload(self, sig: Any, target_context: Any) -> Any:
        from numba.core.runtime import rtsys

        loader = self._real()
        rtsys.initialize(target_context)
        try:
            data = loader._load_overload(sig, target_context)
        except _stale_entry_errors():  # numba's path, after its set-up, decides
            data = None
        if data is not None:
            return data
        return loader.load_overload(sig, target_context)

    def __getattr__(self, name: str) -> Any:  # save_overload, flush, cache_path, ...
        if name.startswith("__") or name in ("_py_func", "_loader"):
            raise AttributeError(name)
        return getattr(self._real(), name)
