"""Parsed meshes kept on disk (termshade.io.meshcache): a second read of an unchanged
file loads the arrays; any change to the file or its MTL files parses again."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from termshade.io import builtin_mesh, meshcache, read_mesh
from termshade.io.obj import read_obj
from termshade.mesh import Mesh

OBJ = b"mtllib look.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nusemtl red\nf 1 2 3\nf 2 4 3\n"
MTL = b"newmtl red\nKd 0.9 0.1 0.1\n"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A private, empty cache folder, with the kept copies on."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setenv("TERMSHADE_MESH_CACHE", "1")
    return tmp_path / "cache" / "termshade" / "meshes"


def aged(path: Path, seconds: float = 60.0) -> Path:
    """``path`` as if last changed ``seconds`` ago (its ctime stays now)."""
    t = time.time() - seconds
    os.utime(path, (t, t))
    return path


class Counting:
    """A reader that counts its calls."""

    def __init__(self, reader=read_obj) -> None:
        self.calls = 0
        self.reader = reader

    def __call__(self, path: Path) -> Mesh:
        self.calls += 1
        return self.reader(path)


def same(a: Mesh, b: Mesh) -> None:
    for key in ("vertices", "faces", "polygon", "edges", "face_material"):
        x, y = getattr(a, key), getattr(b, key)
        assert x.dtype == y.dtype and np.array_equal(x, y), key
    for key in ("normals", "face_normals"):
        x, y = getattr(a, key), getattr(b, key)
        assert (x is None and y is None) or np.array_equal(x, y), key
    assert (a.materials, a.name, a.warnings, a.companions) == (
        b.materials,
        b.name,
        b.warnings,
        b.companions,
    )


@pytest.fixture
def settled(monkeypatch):
    """Files count as settled at once (their ctime is now; see meshcache.SETTLED)."""
    monkeypatch.setattr(meshcache, "SETTLED", -1.0)


def test_second_read_loads_what_the_first_parsed(cache, settled, tmp_path):
    (tmp_path / "m.obj").write_bytes(OBJ)
    (tmp_path / "look.mtl").write_bytes(MTL)
    reader = Counting()
    first = meshcache.read(tmp_path / "m.obj", reader)
    second = meshcache.read(tmp_path / "m.obj", reader)
    assert reader.calls == 1
    same(first, second)
    assert second.materials[0].color == (0.9, 0.1, 0.1)
    assert second.face_material.tolist() == [0, 0]
    assert len(list(cache.glob("*.mesh"))) == 1


@pytest.mark.parametrize("name", ["teapot", "tux"])
def test_builtin_models_through_the_cache_are_the_parsed_ones(cache, name, monkeypatch):
    kept = builtin_mesh(name)  # the package's data files are old: settled
    again = builtin_mesh(name)
    monkeypatch.setenv("TERMSHADE_MESH_CACHE", "0")
    same(builtin_mesh(name), again)
    same(kept, again)
    assert len(list(cache.glob("*.mesh"))) == 1


def test_a_file_changed_just_now_is_parsed_every_time(cache, tmp_path):
    (tmp_path / "m.obj").write_bytes(OBJ)  # no settled fixture: the real SETTLED
    reader = Counting()
    meshcache.read(tmp_path / "m.obj", reader)
    meshcache.read(tmp_path / "m.obj", reader)
    assert reader.calls == 2
    assert not cache.exists() or not list(cache.glob("*.mesh"))


def test_an_old_mtime_with_a_new_ctime_is_not_settled(cache, tmp_path):
    path = tmp_path / "m.obj"
    path.write_bytes(OBJ.replace(b"mtllib look.mtl\n", b""))
    aged(path)
    # utime changed the ctime to now: an old mtime alone is not settled
    assert not meshcache.store(cache, "x.npz", str(path), read_obj(path), time.time())
    assert meshcache.store(cache, "x.npz", str(path), read_obj(path), time.time() + 5.0)


def test_changes_to_the_file_or_its_material_files_are_seen(cache, settled, tmp_path):
    path = tmp_path / "m.obj"
    path.write_bytes(OBJ)
    reader = Counting()
    warned = meshcache.read(path, reader).warnings
    assert "no such material file 'look.mtl'" in warned[0]
    (tmp_path / "look.mtl").write_bytes(MTL)  # the missing MTL file appears
    coloured = meshcache.read(path, reader)
    assert reader.calls == 2 and coloured.warnings == ()
    (tmp_path / "look.mtl").write_bytes(MTL.replace(b"0.9", b"0.5"))  # same size, new colour
    assert meshcache.read(path, reader).materials[0].color == (0.5, 0.1, 0.1)
    path.write_bytes(OBJ.replace(b"v 1 1 0", b"v 1 1 1"))  # same size, a vertex moved
    assert meshcache.read(path, reader).vertices[3].tolist() == [1.0, 1.0, 1.0]
    assert reader.calls == 4
    meshcache.read(path, reader)
    assert reader.calls == 4


def test_a_damaged_entry_is_a_miss_and_is_replaced(cache, settled, tmp_path):
    path = tmp_path / "m.obj"
    path.write_bytes(OBJ)
    reader = Counting()
    meshcache.read(path, reader)
    (entry,) = cache.glob("*.mesh")
    entry.write_bytes(entry.read_bytes()[:100])
    meshcache.read(path, reader)
    meshcache.read(path, reader)
    assert reader.calls == 2
    assert entry.stat().st_size > 100


def test_an_entry_with_pickled_objects_is_not_loaded(cache, settled, tmp_path):
    path = tmp_path / "m.obj"
    path.write_bytes(OBJ)
    reader = Counting()
    meshcache.read(path, reader)
    (entry,) = cache.glob("*.mesh")
    with open(entry, "wb") as out:
        np.savez(out, meta=np.array([{"path": str(path)}], dtype=object))
    meshcache.read(path, reader)
    assert reader.calls == 2


def test_large_meshes_are_not_kept_and_the_folder_is_trimmed(cache, settled, tmp_path, monkeypatch):
    for k in range(3):
        (tmp_path / f"m{k}.obj").write_bytes(OBJ)
    monkeypatch.setattr(meshcache, "ENTRY_MAX", 10)
    meshcache.read(tmp_path / "m0.obj", read_obj)
    assert not cache.exists() or not list(cache.glob("*.mesh"))
    monkeypatch.setattr(meshcache, "ENTRY_MAX", 1 << 20)
    for k in range(3):
        meshcache.read(tmp_path / f"m{k}.obj", read_obj)
        entry = max(cache.glob("*.mesh"), key=lambda p: p.stat().st_mtime_ns)
        t = 1000.0 + k  # least recently used: m0
        os.utime(entry, (t, t))
    size = entry.stat().st_size
    meshcache.trim(cache, total_max=2 * size)
    kept = sorted(p.stat().st_mtime for p in cache.glob("*.mesh"))
    assert kept == [1001.0, 1002.0]


def test_an_unwritable_cache_still_reads(tmp_path, monkeypatch, settled):
    (tmp_path / "file").write_text("not a folder")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "file"))
    monkeypatch.setenv("TERMSHADE_MESH_CACHE", "1")
    (tmp_path / "m.obj").write_bytes(OBJ)
    assert read_mesh(tmp_path / "m.obj").n_triangles == 2


def test_switched_off_nothing_is_kept(cache, settled, tmp_path, monkeypatch):
    monkeypatch.setenv("TERMSHADE_MESH_CACHE", "0")
    (tmp_path / "m.obj").write_bytes(OBJ)
    reader = Counting()
    meshcache.read(tmp_path / "m.obj", reader)
    meshcache.read(tmp_path / "m.obj", reader)
    assert reader.calls == 2 and not cache.exists()


@pytest.mark.parametrize("ext", [".ply", ".stl", ".off"])
def test_other_formats_round_trip(cache, settled, tmp_path, ext):
    import trimesh

    mesh = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 3]])
    path = tmp_path / f"m{ext}"
    mesh.export(path)
    parsed = read_mesh(path)
    assert len(list(cache.glob("*.mesh"))) == 1
    same(parsed, read_mesh(path))


def test_the_command_gives_the_same_picture_from_the_kept_mesh(cache, tmp_path):
    path = tmp_path / "m.obj"
    path.write_bytes(OBJ.replace(b"mtllib look.mtl\n", b""))
    env = {**os.environ, "XDG_CACHE_HOME": str(cache.parent.parent)}
    env["TERMSHADE_MESH_CACHE"] = "1"
    env["TERMSHADE_KERNELS"] = "plain"  # this cache folder has no compiled kernels
    run = [sys.executable, "-m", "termshade", "render", str(path), "--cols", "40", "--rows", "12"]
    time.sleep(meshcache.SETTLED + 0.1)  # its ctime settles
    first = subprocess.run(run, env=env, capture_output=True, check=True).stdout
    # the mesh, its preparation and its framed camera
    stem = sorted(p.name for p in cache.glob("*.mesh"))[0].split(".")[0]
    names = {p.name for p in cache.glob("*.mesh")}
    assert names == {f"{stem}.{n}mesh" for n in ("", "render_mesh_180_0.", "framing_180_0.")}
    second = subprocess.run(run, env=env, capture_output=True, check=True).stdout
    env["TERMSHADE_MESH_CACHE"] = "0"
    parsed = subprocess.run(run, env=env, capture_output=True, check=True).stdout
    assert first == second == parsed and b"#" in first


def test_a_kept_mesh_loads_without_importing_the_readers(cache):
    code = (
        "import sys; from termshade.io import load_mesh; m = load_mesh('teapot'); "
        "print(m.n_triangles, 'termshade.io.obj' in sys.modules)"
    )
    env = {**os.environ, "XDG_CACHE_HOME": str(cache.parent.parent), "TERMSHADE_MESH_CACHE": "1"}
    env["TERMSHADE_KERNELS"] = "plain"  # this cache folder has no compiled kernels
    run = [sys.executable, "-c", code]
    first = subprocess.run(run, env=env, capture_output=True, text=True, check=True).stdout
    second = subprocess.run(run, env=env, capture_output=True, text=True, check=True).stdout
    assert (first.split(), second.split()) == (["6320", "True"], ["6320", "False"])


def test_an_entry_of_other_code_is_not_loaded(cache, tmp_path):
    path = tmp_path / "m.obj"
    path.write_bytes(OBJ)
    mesh = read_obj(path)
    assert meshcache.store(cache, "x.npz", str(path), mesh, time.time() + 5.0, "aaaa")
    assert meshcache.load(cache / "x.npz", str(path), "aaaa") is not None
    assert meshcache.load(cache / "x.npz", str(path), "bbbb") is None


def test_arrays_prepared_from_a_kept_mesh_come_back_with_it(cache, settled, tmp_path):
    path = tmp_path / "m.obj"
    path.write_bytes(OBJ)
    first = meshcache.read(path, read_obj)
    arrays = {"a": np.arange(6.0).reshape(2, 3), "b": np.array([1, 2], np.int64)}
    assert meshcache.keep_prepared(first, "made_of_it", arrays)
    again = meshcache.read(path, read_obj)  # another Mesh object, loaded from the entry
    got = meshcache.prepared(again, "made_of_it")
    assert got is not None and set(got) == {"a", "b"}
    assert all(np.array_equal(got[k], arrays[k]) for k in arrays)
    assert meshcache.prepared(again, "another_name") is None
    path.write_bytes(OBJ.replace(b"v 1 1 0", b"v 1 1 1"))  # a new version of the file
    changed = meshcache.read(path, read_obj)
    assert meshcache.prepared(changed, "made_of_it") is None
    assert meshcache.prepared(read_obj(path), "made_of_it") is None  # not read through it


def test_the_renderers_preparation_is_kept_and_used(cache, settled, tmp_path):
    import termshade
    from termshade import api, pipeline

    path = tmp_path / "m.obj"
    path.write_bytes(OBJ)
    scene = termshade.make_scene(str(path))
    want = termshade.render(scene, 40, 30)
    api.keep_prepared(scene)
    assert len(list(cache.glob("*.render_mesh_180_0.mesh"))) == 1
    again = termshade.make_scene(str(path))
    assert again.mesh is not scene.mesh
    seeded = pipeline.known_render_mesh(again.mesh, 180.0)  # before any frame
    computed = pipeline.known_render_mesh(scene.mesh, 180.0)
    assert seeded is not None and computed is not None
    for key in ("positions", "normals", "triangles", "vertex", "face_normal", "valid"):
        assert np.array_equal(getattr(seeded, key), getattr(computed, key)), key
    got = termshade.render(again, 40, 30)
    assert np.array_equal(got.color, want.color) and np.array_equal(got.mask, want.mask)


def test_the_framed_cameras_are_kept_and_read_instead_of_computed(
    cache, settled, tmp_path, monkeypatch
):
    import termshade
    from termshade import api, framing

    path = tmp_path / "m.obj"
    path.write_bytes(OBJ)
    scene = termshade.make_scene(str(path))
    want = termshade.render(scene, 40, 30)
    rows = framing.fitted_height(scene, 40, 90, 2.0, step=2)
    api.keep_prepared(scene)
    assert len(list(cache.glob("*.framing_180_0.mesh"))) == 1
    again = termshade.make_scene(str(path))

    def not_again(*args, **kwargs):
        raise AssertionError("framed again")

    monkeypatch.setattr(framing, "_framed_camera", not_again)
    monkeypatch.setattr(framing, "_fitted_height", not_again)
    got = termshade.render(again, 40, 30)
    assert np.array_equal(got.color, want.color) and np.array_equal(got.mask, want.mask)
    assert framing.framed(again, 40, 30).camera == framing.framed(scene, 40, 30).camera
    assert framing.fitted_height(again, 40, 90, 2.0, step=2) == rows
    with pytest.raises(AssertionError, match="framed again"):  # a size not seen before
        framing.framed(again, 41, 30)


def test_notes_kept_for_another_version_of_the_file_are_not_read(cache, settled, tmp_path):
    path = tmp_path / "m.obj"
    path.write_bytes(OBJ)
    first = meshcache.read(path, read_obj)
    assert meshcache.keep_notes(first, "noted", {"a": [1.5]})
    assert meshcache.notes(meshcache.read(path, read_obj), "noted") == {"a": [1.5]}
    assert meshcache.notes(meshcache.read(path, read_obj), "other") is None
    path.write_bytes(OBJ.replace(b"v 1 1 0", b"v 1 1 1"))
    assert meshcache.notes(meshcache.read(path, read_obj), "noted") is None
    assert not meshcache.keep_notes(read_obj(path), "noted", {})  # not read through it


def test_a_preparation_that_does_not_fit_the_mesh_is_not_used(tmp_path):
    from termshade.geometry import render_mesh_arrays, render_mesh_from_arrays
    from termshade.pipeline import cached_render_mesh

    path = tmp_path / "m.obj"
    path.write_bytes(OBJ.replace(b"mtllib look.mtl\n", b""))
    mesh = read_obj(path)
    arrays = render_mesh_arrays(cached_render_mesh(mesh, 180.0))
    assert render_mesh_from_arrays(mesh, arrays) is not None
    bad = dict(arrays, triangles=arrays["triangles"] + 100)  # past the shading vertices
    assert render_mesh_from_arrays(mesh, bad) is None
    assert (
        render_mesh_from_arrays(mesh, dict(arrays, valid=arrays["valid"].astype(np.int8))) is None
    )
    assert render_mesh_from_arrays(mesh, {k: v for k, v in arrays.items() if k != "unit"}) is None


def test_arrays_are_written_and_mapped_back(tmp_path):
    arrays = {
        "f": np.arange(12.0).reshape(4, 3),
        "i": np.array([[1, 2, 3]], np.int64),
        "empty": np.zeros((0, 3), np.int64),
        "flag": np.array([True, False]),
        "scalar": np.array(2.5),
        "small": np.arange(3, dtype=np.int32),
    }
    path = tmp_path / "x.mesh"
    meshcache.write_arrays(path, {"note": "hi"}, arrays)
    meta, got = meshcache.read_arrays(path)
    assert meta == {"note": "hi"} and set(got) == set(arrays)
    for k, a in arrays.items():
        assert got[k].dtype == a.dtype and got[k].shape == a.shape and np.array_equal(got[k], a)
    got["f"][0, 0] = 99.0  # copy-on-write: this process's copy only
    assert meshcache.read_arrays(path)[1]["f"][0, 0] == 0.0
    with pytest.raises(ValueError):
        meshcache.write_arrays(path, {}, {"o": np.array(["text"])})
    whole = path.read_bytes()
    path.write_bytes(whole[:-8])  # cut short: the last array is not all there
    assert meshcache.read_arrays(path) is None
    path.write_bytes(b"PK\x03\x04" + whole[4:])  # not this format
    assert meshcache.read_arrays(path) is None


def test_a_kept_mesh_whose_indices_do_not_fit_is_not_loaded(cache, settled, tmp_path):
    path = tmp_path / "m.obj"
    path.write_bytes(OBJ)
    mesh = meshcache.read(path, read_obj)
    (entry,) = cache.glob("*.mesh")
    meta, arrays = meshcache.read_arrays(entry)
    assert meshcache.load(entry, str(path), meta["key"]) is not None
    bad = {k: np.array(a) for k, a in arrays.items()}
    bad["faces"][0, 0] = len(mesh.vertices)  # one past the last vertex
    meshcache.write_arrays(entry, meta, bad)
    assert meshcache.load(entry, str(path), meta["key"]) is None
    bad = {k: np.array(a) for k, a in arrays.items()}
    bad["face_material"][0] = 5  # the mesh has one material
    meshcache.write_arrays(entry, meta, bad)
    assert meshcache.load(entry, str(path), meta["key"]) is None
