"""Dataclass methods compiled once and kept: the classes are the same, the file is sound."""

from __future__ import annotations

import dataclasses
import marshal
import os
import subprocess
import sys
import types
import zlib
from pathlib import Path

import pytest

from termshade import classcache

CLASS = '''
from termshade.classcache import dataclass as cached
from dataclasses import dataclass as plain, field

@{deco}(frozen=True)
class Point:
    """A point."""
    x: float = 0.0
    y: float = 1.5
    tags: tuple = ()
    notes: list = field(default_factory=list, compare=False)
'''


@pytest.fixture(autouse=True)
def own_cache(tmp_path, monkeypatch):
    """Each test's classes go to a cache of its own (not the user's, even at exit)."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(classcache, "_kept", {})
    monkeypatch.setattr(classcache, "_used", set())
    monkeypatch.setattr(classcache, "_compiled", 0)


def make(deco: str, name: str, text: str = CLASS) -> type:
    """``Point`` made by ``deco`` in a fresh module called ``name``."""
    module = types.ModuleType(name)
    sys.modules[name] = module
    try:
        exec(text.format(deco=deco), module.__dict__)
    finally:
        del sys.modules[name]
    return module.Point


NO_DOC = """
from termshade.classcache import dataclass as cached
from dataclasses import dataclass as plain

@{deco}(frozen=True, order=True)
class Point:
    x: float = 0.0
    label: "str" = "p"
"""


def test_a_cached_class_behaves_as_a_plain_one():
    cached = make("cached", "termshade._probe_cached")
    plain = make("plain", "termshade._probe_plain")
    assert [f.name for f in dataclasses.fields(cached)] == ["x", "y", "tags", "notes"]
    a, b = cached(1.0, tags=("a",)), plain(1.0, tags=("a",))
    assert repr(a).split("(", 1)[1] == repr(b).split("(", 1)[1]
    assert a == cached(1.0, tags=("a",), notes=[3]) and a != cached(2.0)
    assert hash(a) == hash(cached(1.0, tags=("a",)))
    assert dataclasses.replace(a, y=2.0).y == 2.0 and a.notes == [] and a.notes is not b.notes
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.x = 3.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        cached(1.0, 2.0, (), [], 5)
    assert not hasattr(dataclasses, "exec")  # dataclasses itself is left as it was


@pytest.mark.parametrize("text", [CLASS, NO_DOC])
def test_a_cached_class_has_the_plain_signature_annotations_and_doc(text):
    import inspect
    import typing

    cached = make("cached", "termshade._probe_sig", text)
    plain = make("plain", "termshade._probe_sig", text)
    assert str(inspect.signature(cached)) == str(inspect.signature(plain))
    assert cached.__init__.__annotations__ == plain.__init__.__annotations__
    assert typing.get_type_hints(cached.__init__) == typing.get_type_hints(plain.__init__)
    assert cached.__doc__ == plain.__doc__
    assert classcache._compiled > 0  # it went through the cache


def test_a_class_another_thread_makes_meanwhile_is_left_alone():
    import inspect
    import threading

    made = {}

    def other() -> None:
        made["cls"] = make("plain", "elsewhere._probe_thread", NO_DOC)
        made["ours"] = make("plain", "termshade._probe_thread", NO_DOC)  # not the owner

    with classcache._shadowed_exec():  # as while one of termshade's classes is made
        thread = threading.Thread(target=other)
        thread.start()
        thread.join()
    plain = make("plain", "elsewhere._probe_alone", NO_DOC)
    assert str(inspect.signature(made["cls"])) == str(inspect.signature(plain))
    assert str(inspect.signature(made["ours"])) == str(inspect.signature(plain))
    assert classcache._used == set() and classcache._kept == {}


def test_the_same_text_is_compiled_once():
    make("cached", "termshade._probe_once")
    before = classcache._compiled
    make("cached", "termshade._probe_once")
    assert classcache._compiled == before


@pytest.mark.parametrize("name", ["elsewhere._probe", "termshade_plugin", "termshadex.a"])
def test_classes_outside_termshade_are_not_kept(name):
    make("cached", name)
    assert classcache._used == set() and classcache._kept == {}
    make("cached", "termshade._probe_kept")
    assert classcache._used and set(classcache._kept) == classcache._used


PROBE = """
import termshade.scene, termshade.pipeline
from termshade import classcache
print(classcache._compiled, len(classcache._used))
"""


def run_probe(cache, **env: str) -> tuple[int, int]:
    done = subprocess.run(
        [sys.executable, "-c", PROBE],
        capture_output=True,
        text=True,
        env={**os.environ, "XDG_CACHE_HOME": str(cache), **env},
        check=True,
    )
    compiled, used = done.stdout.split()
    return int(compiled), int(used)


def test_a_second_process_compiles_nothing(tmp_path):
    path = classcache.cache_path({"XDG_CACHE_HOME": str(tmp_path)})
    compiled, used = run_probe(tmp_path)
    assert compiled == used > 20  # scene and pipeline: 9 classes, several methods each
    kept = marshal.loads(Path(path).read_bytes()[len(classcache.MAGIC) + 4 :])
    assert len(kept) == used and all(isinstance(c, types.CodeType) for c in kept.values())
    stamp = os.stat(path).st_mtime_ns
    assert run_probe(tmp_path) == (0, used)
    assert os.stat(path).st_mtime_ns == stamp  # nothing new: not written again


def sealed(body: bytes) -> bytes:
    """``body`` with the file's head and a right checksum."""
    return classcache.MAGIC + zlib.crc32(body).to_bytes(4, "big") + body


@pytest.mark.parametrize(
    "content",
    [
        b"",
        b"not marshal",
        marshal.dumps({"text": 1}),  # no head
        sealed(marshal.dumps([1, 2])),  # not a dict
        sealed(b"\xe3" * 40),  # marshal fails
        sealed(marshal.dumps({"pass": compile("pass", "<string>", "exec")}))[:-1],  # cut
        classcache.MAGIC + b"\0\0\0\0" + marshal.dumps({}),  # wrong checksum
    ],
)
def test_a_broken_file_is_an_empty_cache_and_is_replaced(tmp_path, content):
    path = classcache.cache_path({"XDG_CACHE_HOME": str(tmp_path)})
    os.makedirs(os.path.dirname(path))
    with open(path, "wb") as f:
        f.write(content)
    compiled, used = run_probe(tmp_path)
    assert compiled == used > 0
    assert run_probe(tmp_path) == (0, used)


def test_an_unwritable_cache_still_makes_the_classes(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache folder would be")
    compiled, used = run_probe(blocker)
    assert compiled == used > 0
    assert not (blocker / "termshade").exists()


def test_the_switch_compiles_as_dataclasses_does(tmp_path):
    assert run_probe(tmp_path, TERMSHADE_CLASS_CACHE="0") == (0, 0)
    assert not os.path.exists(classcache.cache_path({"XDG_CACHE_HOME": str(tmp_path)}))


def test_a_full_file_is_rewritten_with_the_texts_of_this_run(tmp_path, monkeypatch):
    stale = {f"# old text {i}": compile("pass", "<string>", "exec") for i in range(5)}
    monkeypatch.setattr(classcache, "MAX_ENTRIES", 4)
    monkeypatch.setattr(classcache, "_kept", dict(stale))
    make("cached", "termshade._probe_full")
    assert classcache.save()
    kept = marshal.loads(Path(classcache.cache_path()).read_bytes()[len(classcache.MAGIC) + 4 :])
    assert kept and not set(kept) & set(stale) and set(kept) == classcache._used
