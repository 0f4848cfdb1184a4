"""The command's malloc settings: freed frame-sized memory is kept for the next arrays."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from termshade.cli import heap

ON_GLIBC = heap.glibc()

FAULTS = """
import ctypes, resource, sys
if sys.argv[3] == "4k":  # no transparent huge pages: the counts do not hang on where the
    assert ctypes.CDLL(None).prctl(41, 1, 0, 0, 0) == 0  # heap lies (PR_SET_THP_DISABLE)
import numpy as np
from termshade.cli import heap
from termshade.cli.heap import keep_freed_memory
if sys.argv[1] == "keep":
    assert keep_freed_memory()
    heap.frame_ahead(int(sys.argv[2]))
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(2):  # a frame's temporaries: growing sizes, each freed, twice
    for mib in range(1, 9):
        a = np.ones(mib << 17)
        del a
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


def faults(how: str, huge: bool = False) -> int:
    """Page faults of arrays of 1 to 8 MiB made and freed, twice over."""
    # numpy asks for huge pages for arrays of 4 MiB or more, which makes glibc's own
    # count vary with the kernel's setting: without them the counts are steady
    env = {**os.environ, "TERMSHADE_HEAP": "1", "NUMPY_MADVISE_HUGEPAGE": "0"}
    env["TERMSHADE_HUGE_PAGES"] = "1" if huge else "0"
    pixels = str(640 * 480)  # a large frame: huge pages, when switched on
    # under THP "always" the kernel also backs whole 2 MiB stretches of the heap with huge
    # pages unasked, so a count without them varies with the heap's place: no THP then
    out = subprocess.run(
        [sys.executable, "-c", FAULTS, how, pixels, "huge" if huge else "4k"],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    return int(out.stdout)


def test_glibc_is_told_by_confstr():
    assert heap.glibc(lambda name: "glibc 2.36")
    assert not heap.glibc(lambda name: None)
    assert not heap.glibc(lambda name: "musl 1.2")

    def unknown(name: str) -> str:
        raise ValueError("unrecognized configuration name")

    assert not heap.glibc(unknown)


def test_no_confstr_is_no_glibc(monkeypatch):
    import os as os_module

    monkeypatch.delattr(os_module, "confstr")
    assert not heap.glibc() and not heap.keep_freed_memory({})


def test_the_switch_leaves_malloc_alone():
    assert not heap.keep_freed_memory({"TERMSHADE_HEAP": "0"})


@pytest.mark.skipif(not ON_GLIBC, reason="mallopt is glibc's")
def test_freed_arrays_are_reused_without_page_faults():
    peak = (8 << 20) // 4096  # the largest array's pages
    kept, plain = faults("keep"), faults("plain")
    # kept, the heap grows to the largest array and later ones reuse it (2,048 pages
    # here; 3,584 in some layouts of the process, where a block left above the heap's
    # free top makes it grow once more)...
    assert kept <= 2 * peak, kept
    # ... glibc alone maps each new larger block on its own and faults it in again when
    # its moving threshold sends the next one to the heap (11,272 here)
    assert plain >= 2.5 * kept, (plain, kept)


def test_a_render_without_the_heap_settings_writes_the_same_png(tmp_path):
    def png(**env: str) -> bytes:
        out = tmp_path / f"{len(env)}.png"
        done = subprocess.run(
            [sys.executable, "-m", "termshade", "render", "cube", "--size", "96x64", "-o", out],
            capture_output=True,
            text=True,
            env={**os.environ, **env},
        )
        assert done.returncode == 0, done.stderr
        return out.read_bytes()

    assert png() == png(TERMSHADE_HEAP="0")


def transparent_huge_pages() -> bool:
    """The kernel backs memory with huge pages when asked (THP ``always`` or ``madvise``)."""
    try:
        with open("/sys/kernel/mm/transparent_hugepage/enabled") as f:
            return "[never]" not in f.read()
    except OSError:
        return False


@pytest.mark.skipif(not (ON_GLIBC and transparent_huge_pages()), reason="glibc and THP")
def test_the_heap_ahead_is_marked_for_huge_pages_and_faults_less():
    code = (
        "import sys; from termshade.cli import heap; print(heap.keep_freed_memory()); "
        "print(heap.frame_ahead(int(sys.argv[1])), heap.frame_ahead(int(sys.argv[1]))); "
        "print(sum('hg' in l.split() for l in open('/proc/self/smaps') if l.startswith('VmFlags')))"
    )
    env = {**os.environ, "TERMSHADE_HEAP": "1"}
    for switch, pixels, marked in (
        ("1", 640 * 480, ["True", "False", "1"]),  # once: one range, the heap's new part
        ("1", 160 * 96, ["False", "False", "0"]),  # a small frame stays on 4 KiB pages
        ("0", 640 * 480, ["False", "False", "0"]),
    ):
        env["TERMSHADE_HUGE_PAGES"] = switch
        out = subprocess.run(
            [sys.executable, "-c", code, str(pixels)],
            capture_output=True,
            text=True,
            env=env,
            check=True,
        )
        assert out.stdout.split() == ["True", *marked], (switch, pixels)
    small, huge = faults("keep"), faults("keep", huge=True)
    assert huge < small / 4, (huge, small)  # 2 MiB a fault where 4 KiB were
