"""numba's cache: outside the package directory, keyed by every source file."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import termshade
from termshade import jit

PACKAGE = Path(termshade.__file__).parent


def test_user_setting_is_respected():
    assert jit.choose_cache_dir({"NUMBA_CACHE_DIR": "/somewhere"}) is None


def test_cache_goes_to_the_user_cache_directory(tmp_path):
    path = jit.choose_cache_dir({"XDG_CACHE_HOME": str(tmp_path)})
    assert path is not None and path.is_relative_to(tmp_path / "termshade" / "numba")
    assert path.name == jit.source_key()


def test_unwritable_user_cache_falls_back_to_the_temporary_directory(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    path = jit.choose_cache_dir({"XDG_CACHE_HOME": str(blocker)})
    assert path is not None and not path.is_relative_to(blocker)
    assert os.access(path, os.W_OK)


def test_any_source_change_gives_a_new_key(tmp_path):
    copy = tmp_path / "termshade"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = jit.source_key(copy)
    assert before == jit.source_key(PACKAGE)
    helper = copy / "lighting.py"  # a module whose kernels others inline
    helper.write_text(helper.read_text() + "\n# changed\n")
    assert jit.source_key(copy) != before


def test_the_key_is_kept_under_the_files_signature(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(jit, "_KEYS", {})  # (a copy keeps the files' times: same signature)
    copy = tmp_path / "termshade"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    files = jit._sources(str(copy))
    want = jit._content_key(copy, files, jit._compiler_identity())
    assert jit.source_key(copy) == want
    (memo,) = (tmp_path / "cache" / "termshade" / "source-keys").iterdir()
    signature, _, kept = memo.read_text().rpartition("\n")
    assert kept == want and "lighting.py:" in signature
    jit._KEYS.clear()
    memo.write_text(f"{signature}\n0123456789abcdef")  # trusted while the signature holds
    assert jit.source_key(copy) == "0123456789abcdef"
    jit._KEYS.clear()
    memo.write_text(f"{signature}\ngarbage")  # not a key: the contents are hashed again
    assert jit.source_key(copy) == want and memo.read_text().endswith(want)
    jit._KEYS.clear()
    memo.write_text("another signature\n0123456789abcdef")  # a checksum's twin: a miss
    assert jit.source_key(copy) == want
    helper = copy / "lighting.py"  # same size, new time: a new signature, a new key
    text = helper.read_text()
    helper.write_text(text.replace("a", "b", 1) if "a" in text else text + " ")
    os.utime(helper, ns=(helper.stat().st_atime_ns, helper.stat().st_mtime_ns + 10**9))
    assert jit.source_key(copy) != want


def test_compiled_kernels_are_cached_outside_a_copied_package(tmp_path):
    # a private copy of the package, as if installed; its directory gets no cache files
    site = tmp_path / "site"
    shutil.copytree(PACKAGE, site / "termshade", ignore=shutil.ignore_patterns("__pycache__"))
    cache = tmp_path / "cache"
    env = {**os.environ, "PYTHONPATH": str(site), "XDG_CACHE_HOME": str(cache)}
    env.pop("NUMBA_CACHE_DIR", None)
    code = (
        "import termshade, numpy as np\n"
        "from termshade.lighting import illuminate, LightArrays\n"
        "a = LightArrays(np.array([1]), np.array([[0., 0., 1.]]), np.ones((1, 3)), "
        "np.zeros(3), False, np.zeros(3), np.array([0., 0., 1.]), True, 0)\n"
        "print(illuminate([0, 0, 0], [0, 0, 1], [1, 1, 1], 0.0, 1.0, a).sum())\n"
    )
    for _ in range(2):
        r = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300
        )
        assert r.returncode == 0, r.stderr
        assert r.stdout.strip() == "3.0"  # diffuse 1 in each channel
    cached = list(cache.rglob("*.nbi"))
    assert cached, "no numba index written to the user cache"
    assert not list(site.rglob("*.nbi")) and not list(site.rglob("*.nbc"))


@pytest.mark.slow
def test_a_cached_kernel_loads_without_numbas_compiler_set_up_and_compiling_still_works(tmp_path):
    # first run compiles (and refreshes numba's registries); the second loads from
    # the cache only, and must not import what only compiling needs (WarmCache)
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    env.pop("NUMBA_CACHE_DIR", None)
    code = (
        "import sys, numpy as np, numba\n"
        "from termshade.lighting import illuminate, LightArrays\n"
        "a = LightArrays(np.array([1]), np.array([[0., 0., 1.]]), np.ones((1, 3)), "
        "np.zeros(3), False, np.zeros(3), np.array([0., 0., 1.]), True, 0)\n"
        "print(illuminate([0, 0, 0], [0, 0, 1], [1, 1, 1], 0.0, 1.0, a).sum())\n"
        "print('numba.np.arraymath' in sys.modules)\n"
        "@numba.njit\n"
        "def f(x):\n"
        "    d = {1: 2.0}\n"
        "    return np.median(x) + d[1]\n"
        "print(f(np.arange(5.0)))\n"
    )
    runs = []
    for _ in range(2):
        r = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300
        )
        assert r.returncode == 0, r.stderr
        runs.append(r.stdout.split())
    assert runs[0] == ["3.0", "True", "4.0"]  # compiled: numba set itself up
    assert runs[1] == ["3.0", "False", "4.0"]  # loaded: no set-up until f compiles


def test_every_cached_kernel_uses_the_warm_cache():
    import importlib
    import pkgutil

    from numba.core.registry import CPUDispatcher

    jit.activate()
    kernels = []
    for info in pkgutil.walk_packages(termshade.__path__, "termshade."):
        if info.name.endswith("__main__"):  # runs the command line
            continue
        module = importlib.import_module(info.name)
        jit.activate()  # a module imported now has its dispatchers at once
        kernels += [
            v
            for v in vars(module).values()
            if isinstance(v, CPUDispatcher) and v.__module__ == info.name
        ]
    assert len(kernels) > 50
    missing = [k.__name__ for k in kernels if not isinstance(k._cache, jit.WarmCache)]
    assert not missing


def test_the_kernels_run_as_plain_python_with_numba_disabled():
    # NUMBA_DISABLE_JIT=1 (for debugging a kernel) turns njit into a no-op
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "termshade",
            "render",
            "cube",
            "--cols",
            "12",
            "--rows",
            "4",
            "--color",
            "never",
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    lines = r.stdout.split("\n")
    assert len(lines) == 5 and "+" in r.stdout


def test_importing_termshade_does_not_import_numba():
    code = (
        "import sys, termshade, termshade.pipeline, termshade.cli, termshade.viewer\n"
        "print('numba' in sys.modules)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["False"]


def test_a_kernel_is_a_dispatcher_once_called_and_its_callers_see_dispatchers():
    # shade's compiled code calls lighting's kernels through its module globals:
    # after activation they hold numba dispatchers, not jit.Kernel wrappers
    from numba.core.registry import CPUDispatcher

    from termshade import lighting, shading

    jit.activate()
    assert jit.numba_active()
    assert isinstance(shading.shade, CPUDispatcher)
    assert isinstance(vars(shading)["add_light"], CPUDispatcher)
    assert isinstance(lighting.power, CPUDispatcher)


def test_without_the_warm_cache_kernels_use_numbas_own_cache(tmp_path):
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache"), "TERMSHADE_WARM_CACHE": "0"}
    env.pop("NUMBA_CACHE_DIR", None)
    code = (
        "from termshade import jit, lighting\n"
        "jit.activate()\n"
        "print(type(lighting.light_terms._cache).__name__)\n"
    )
    r = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["FunctionCache"]


def test_the_warm_cache_fits_the_installed_numba():
    # if this fails, numba moved an internal WarmCache needs: termshade still works
    # (numba's own cache), only a cached load is slower; check jit.warm_cache_fits
    assert jit.warm_cache_fits()


# --- the fence around numba's internals -----------------------------------------------------


def _moved_load_overload(monkeypatch):
    from numba.core.caching import Cache, FunctionCache

    def _load_overload(self, sig, target_context, flags=None):  # a parameter more
        return Cache._load_overload(self, sig, target_context)

    monkeypatch.setattr(FunctionCache, "_load_overload", _load_overload, raising=False)


def _no_load_overload(monkeypatch):
    from numba.core.caching import FunctionCache

    monkeypatch.setattr(FunctionCache, "_load_overload", None, raising=False)


def _no_rtsys_initialize(monkeypatch):
    from numba.core.runtime import rtsys

    monkeypatch.setattr(rtsys, "initialize", None, raising=False)


def _dispatcher_without_cache_attribute(monkeypatch):
    from numba.core.dispatcher import Dispatcher

    original = Dispatcher.__init__

    def __init__(self, *args, **kwargs):  # names no _cache itself
        original(self, *args, **kwargs)

    monkeypatch.setattr(Dispatcher, "__init__", __init__)


MOVES = [
    _moved_load_overload,
    _no_load_overload,
    _no_rtsys_initialize,
    _dispatcher_without_cache_attribute,
]


def test_the_warm_cache_is_turned_off_by_its_switch(monkeypatch):
    monkeypatch.setenv("TERMSHADE_WARM_CACHE", "0")
    assert not jit.warm_cache_fits()


@pytest.mark.parametrize("move", MOVES, ids=lambda m: m.__name__.strip("_"))
def test_moved_numba_internals_do_not_fit(move, monkeypatch):
    assert jit.warm_cache_fits()
    move(monkeypatch)
    assert not jit.warm_cache_fits()


def test_with_moved_internals_kernels_use_numbas_cache_and_say_nothing(tmp_path):
    # _load_overload with another signature (numba's own path still works with it):
    # termshade falls back to cache=True, compiles, caches, loads, and prints nothing
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    env.pop("NUMBA_CACHE_DIR", None)
    code = (
        "from numba.core.caching import Cache, FunctionCache\n"
        "def moved(self, sig, target_context, flags=None):\n"
        "    return Cache._load_overload(self, sig, target_context)\n"
        "FunctionCache._load_overload = moved\n"
        "import numpy as np\n"
        "from termshade import jit, lighting\n"
        "a = lighting.LightArrays(np.array([1]), np.array([[0., 0., 1.]]), np.ones((1, 3)),"
        " np.zeros(3), False, np.zeros(3), np.array([0., 0., 1.]), True, 0)\n"
        "print(lighting.illuminate([0, 0, 0], [0, 0, 1], [1, 1, 1], 0.0, 1.0, a).sum())\n"
        "print(type(lighting.light_terms._cache).__name__)\n"
        "print(sum(lighting.light_terms.stats.cache_hits.values()))\n"
    )
    runs = []
    for _ in range(2):
        r = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300
        )
        assert r.returncode == 0 and r.stderr == "", r.stderr
        runs.append(r.stdout.split())
    assert runs[0] == ["3.0", "FunctionCache", "0"]  # compiled
    assert runs[1] == ["3.0", "FunctionCache", "1"]  # loaded by numba's own cache


def _cached_light_terms():
    import numpy as np

    from termshade import lighting

    a = lighting.LightArrays(
        np.array([1]),
        np.array([[0.0, 0.0, 1.0]]),
        np.ones((1, 3)),
        np.zeros(3),
        False,
        np.zeros(3),
        np.array([0.0, 0.0, 1.0]),
        True,
        0,
    )
    lighting.illuminate([0, 0, 0], [0, 0, 1], [1, 1, 1], 0.0, 1.0, a)  # compiled or loaded
    kernel = lighting.light_terms
    assert isinstance(kernel._cache, jit.WarmCache)
    return kernel, kernel.signatures[0], kernel.targetctx


def _failing_once(monkeypatch, error):
    from numba.core.caching import Cache, FunctionCache

    calls = []

    def _load_overload(self, sig, target_context):
        calls.append(sig)
        if len(calls) == 1:
            raise error
        return Cache._load_overload(self, sig, target_context)

    monkeypatch.setattr(FunctionCache, "_load_overload", _load_overload, raising=False)
    return calls


def test_an_entry_that_fails_to_load_takes_numbas_path(monkeypatch):
    kernel, sig, ctx = _cached_light_terms()
    calls = _failing_once(monkeypatch, EOFError("truncated"))
    data = kernel._cache.load_overload(sig, ctx)
    assert len(calls) == 2 and data is not None  # numba's own load found the entry


def test_a_type_error_from_numbas_internals_is_not_hidden(monkeypatch):
    kernel, sig, ctx = _cached_light_terms()
    _failing_once(monkeypatch, TypeError("_load_overload() takes 4 arguments"))
    with pytest.raises(TypeError):
        kernel._cache.load_overload(sig, ctx)
