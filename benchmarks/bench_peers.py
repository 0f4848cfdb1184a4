"""Warm first-picture times of termshade beside other terminal 3D viewers, in one run.

Usage::

    python benchmarks/bench_peers.py \\
        --mesh teapot=TEAPOT.obj --mesh bunny=BUNNY.obj --mesh scan=SCAN.obj \\
        --peer 'NAME=COMMAND {mesh}' [--peer ...] \\
        [--peer-mesh NAME:LABEL=PATH ...] [--peer-glyphs 'NAME=CHARS' ...] \\
        [--peer-min 200] [--repeat 5] [--termshade COMMAND] [--python PY] \\
        [--cache DIR] [--source-tree CHECKOUT] [--timeout 120] [--json OUT.json]

Each figure is the time from typing a command into a fresh 160x48 tmux pane
(``bench_cold_start.Pane``) until the picture is on the screen; every run is a
new process, and the runs are interleaved (one of each per mesh, then again,
``--repeat`` times) after one untimed warm-up round, so that a load change on
a noisy machine falls on all of them alike. Ratios from one run are what to
compare. Measured, for every ``--mesh LABEL=PATH``:

- each ``--peer NAME=TEMPLATE``: the template is a shell command line in which
  ``{mesh}`` stands for the peer's file of that mesh (shell-quoted). A peer
  that reads another format (or a fixed path, run from a directory) gets its
  own file with ``--peer-mesh NAME:LABEL=PATH``; ``NAME:LABEL=`` (empty)
  skips that mesh for the peer; without it the ``--mesh`` path is used. Its
  picture is on the screen when more than ``--peer-min`` cells show one of its
  shading glyphs (``--peer-glyphs NAME=CHARS``; default ``.,':;!+*=#$@``, the
  ramp of 3d-ascii-viewer and voxcii). Pick a threshold above what the
  program prints before its picture (a menu, a help text).
- ``termshade MESH`` (the viewer): its status line shows " fps" and more
  than 50 half/full block glyphs are on the screen;
- the viewer on the file's first open (``TERMSHADE_MESH_CACHE=0``: the mesh
  is parsed, not taken from termshade's mesh cache);
- ``termshade render MESH`` to the terminal: the picture's blocks and the
  ``echo DONE`` after it are on the screen;

and once a round, the yardstick ``python -c "import numpy, PIL.Image"``, typed
into a pane as the viewer is (until what it prints is on the screen), and as a
plain subprocess. ``--termshade`` is the command that starts termshade (default:
the ``termshade`` beside this Python); ``--cache`` its ``XDG_CACHE_HOME``
(warm it first: a cold numba cache measures a compile). Prints the median, min
and max of each figure, with ``uptime`` before and after the run (and, with
``--source-tree``, the checkout's ``HEAD`` and a hash of its uncommitted diff:
an edit there mid-run changes the numba cache key and starts a compile); a
cold numba cache at the start (checked with ``--python``'s termshade) and a
``termshade.warmup`` process running during a run are reported.

Example with the peers of issue 10 (3d-ascii-viewer and voxcii read OBJ; the
TermGL demo reads the binary STL ``demo/utah_teapot.stl`` below the directory
it runs in, at a fixed camera, so its files are made for it, e.g.
``python benchmarks/peer_meshes.py T.obj /opt/peers/termgl-teapot/demo/utah_teapot.stl
--radius 11 --z-up``)::

    python benchmarks/bench_peers.py --mesh teapot=T.obj --mesh bunny=B.obj \\
        --peer '3d-ascii-viewer=/opt/peers/3d-ascii-viewer/viewer {mesh}' \\
        --peer 'voxcii=/opt/peers/voxcii/voxcii {mesh}' \\
        --peer 'termgl=cd {mesh} && echo 1 | /opt/peers/termgl/termgl_demo' \\
        --peer-mesh termgl:teapot=/opt/peers/termgl-teapot \\
        --peer-mesh termgl:bunny=/opt/peers/termgl-bunny --peer-glyphs 'termgl=.:-=+*#%@'
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shlex
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn

sys.path.insert(0, str(Path(__file__).parent))
from bench_cold_start import Pane, blocks, termshade_command, timed, user_env

DEFAULT_GLYPHS = ".,':;!+*=#$@"
YARD_CODE = "import numpy, PIL.Image"


def fail(message: str) -> NoReturn:
    print(f"bench_peers: error: {message}", file=sys.stderr)
    sys.exit(2)


def pair(text: str, what: str) -> tuple[str, str]:
    """``"A=B"`` -> ``("A", "B")``; the first ``=`` splits."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        fail(f"{what} takes KEY=VALUE, got {text!r}")
    return key, value


def pane_run(env: dict[str, str], line: str, shown: Callable[[str], bool], timeout: float) -> float:
    """Seconds from typing ``line`` into a fresh pane until ``shown(screen)``."""
    pane = Pane(env)
    try:
        start = pane.type(line)
        t = pane.wait(shown, start, timeout)
        subprocess.run(pane.tmux + ["send-keys", "q"], check=False)
        time.sleep(0.2)
        return t
    finally:
        pane.close()
        time.sleep(0.3)


def glyph_count(screen: str, glyphs: str) -> int:
    return sum(screen.count(ch) for ch in glyphs)


def termshade_shown(screen: str) -> bool:
    return " fps" in screen and blocks(screen) > 50


def uptime() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def tree_state(tree: Path) -> str:
    """``HEAD`` and a hash of the uncommitted diff of a git checkout: did it change?"""
    head = subprocess.run(
        ["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    ).stdout.strip()
    diff = subprocess.run(["git", "-C", str(tree), "diff", "HEAD"], capture_output=True).stdout
    return f"{head}+{hashlib.sha1(diff).hexdigest()[:10]}"


def kernels_warm(python: str, env: dict[str, str]) -> bool | None:
    """Whether the numba cache holds the kernels of the termshade that ``python``
    imports (its source key's ``compiled`` mark); None if that cannot be told."""
    out = subprocess.run(
        [python, "-c", "from termshade import jit; print(jit.source_key())"],
        env=env,
        capture_output=True,
        text=True,
    )
    if out.returncode != 0 or not out.stdout.strip():
        return None
    key = out.stdout.split()[-1]
    return (Path(env["XDG_CACHE_HOME"]) / "termshade" / "numba" / key / "compiled").exists()


def background_compiles() -> int:
    """termshade.warmup processes running now (a background compile disturbs a run)."""
    out = subprocess.run(["pgrep", "-f", "termshade.warmup"], capture_output=True, text=True)
    return len(out.stdout.split())


def parse_args() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--mesh",
        action="append",
        default=[],
        metavar="LABEL=PATH",
        help="a mesh for termshade (and the peers' default); repeatable",
    )
    parser.add_argument(
        "--peer",
        action="append",
        default=[],
        metavar="NAME=TEMPLATE",
        help="a peer's shell command with {mesh}; repeatable",
    )
    parser.add_argument(
        "--peer-mesh",
        action="append",
        default=[],
        metavar="NAME:LABEL=PATH",
        help="the peer's own file for a mesh (empty PATH: skip); repeatable",
    )
    parser.add_argument(
        "--peer-glyphs",
        action="append",
        default=[],
        metavar="NAME=CHARS",
        help=f"the glyphs of a peer's picture (default {DEFAULT_GLYPHS!r})",
    )
    parser.add_argument(
        "--peer-min", type=int, default=200, help="cells with a glyph that make a picture"
    )
    parser.add_argument("--repeat", type=int, default=5, help="timed rounds")
    parser.add_argument(
        "--termshade",
        default=None,
        help="command that starts termshade (default: the one beside this Python)",
    )
    parser.add_argument(
        "--python", default=sys.executable, help="Python of the yardstick (with numpy, PIL)"
    )
    parser.add_argument(
        "--cache",
        type=Path,
        default=None,
        help="XDG_CACHE_HOME for termshade (default: the current one)",
    )
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds per run")
    parser.add_argument("--json", type=Path, default=None, help="write all times here")
    parser.add_argument(
        "--source-tree",
        type=Path,
        default=None,
        help="git checkout of the termshade measured: its state is printed before and after",
    )
    return parser.parse_args()


def main() -> None:
    args = parse_args()
    meshes = dict(pair(m, "--mesh") for m in args.mesh)
    if not meshes:
        fail("give at least one --mesh LABEL=PATH")
    for label, path in meshes.items():
        if not Path(path).exists():
            fail(f"no file {path} for mesh {label}")
    peers = dict(pair(p, "--peer") for p in args.peer)
    glyphs = dict.fromkeys(peers, DEFAULT_GLYPHS)
    glyphs.update(pair(g, "--peer-glyphs") for g in args.peer_glyphs)
    files = {(name, label): path for name in peers for label, path in meshes.items()}
    for item in args.peer_mesh:
        key, path = pair(item, "--peer-mesh")
        name, sep, label = key.partition(":")
        if not sep or name not in peers or label not in meshes:
            fail(f"--peer-mesh {item!r} names no --peer and --mesh")
        files[(name, label)] = path
    for (name, label), path in files.items():
        if path and not Path(path).exists():
            fail(f"no file {path} for peer {name}, mesh {label}")
    unknown = set(glyphs) - set(peers)
    if unknown:
        fail(f"--peer-glyphs for no --peer: {sorted(unknown)}")

    cache = args.cache or Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    # as a user's shell: byte code is written and read, no test overrides
    env = {k: v for k, v in user_env(cache).items() if k != "PYTHONDONTWRITEBYTECODE"}
    first_open = {**env, "TERMSHADE_MESH_CACHE": "0"}
    ts = args.termshade or shlex.join(termshade_command())

    # (figure, mesh label or "", run) in the order of one round
    jobs: list[tuple[str, str, Callable[[], float]]] = []

    def peer_job(name: str, path: str) -> Callable[[], float]:
        line = peers[name].replace("{mesh}", shlex.quote(path))
        chars = glyphs[name]

        def shown(s: str) -> bool:
            return glyph_count(s, chars) > args.peer_min

        return lambda: pane_run(env, line, shown, args.timeout)

    def viewer_job(path: str, e: dict[str, str]) -> Callable[[], float]:
        return lambda: pane_run(e, f"{ts} {shlex.quote(path)}", termshade_shown, args.timeout)

    def render_job(path: str) -> Callable[[], float]:
        line = f"clear; {ts} render {shlex.quote(path)}; echo DONE"
        return lambda: pane_run(env, line, lambda s: "DONE" in s and blocks(s) > 50, args.timeout)

    for label, path in meshes.items():
        for name in peers:
            if files[(name, label)]:
                jobs.append((name, label, peer_job(name, files[(name, label)])))
        jobs.append(("termshade viewer", label, viewer_job(path, env)))
        jobs.append(("termshade viewer, first open", label, viewer_job(path, first_open)))
        jobs.append(("termshade render", label, render_job(path)))
    code = f"{YARD_CODE}; print(chr(0x2588) * 60, 'fps')"
    yard_line = f"{shlex.quote(args.python)} -c {shlex.quote(code)}"
    jobs.append(
        (
            "yardstick import numpy, PIL (pane)",
            "",
            lambda: pane_run(env, yard_line, termshade_shown, args.timeout),
        )
    )
    jobs.append(
        (
            "yardstick import numpy, PIL (subprocess)",
            "",
            lambda: timed([args.python, "-c", YARD_CODE], env),
        )
    )

    print("termshade:", ts, "  XDG_CACHE_HOME:", cache, flush=True)
    if args.source_tree:
        print("tree before:", tree_state(args.source_tree), flush=True)
    print("load before:", uptime(), flush=True)
    if kernels_warm(args.python, env) is False:
        print("  !! the numba cache is cold for this termshade: its first start compiles")
    for figure, label, run in jobs:  # byte code, mesh cache, files in the page cache
        if figure != "termshade viewer, first open":
            print(f"warm-up  {figure:42s} {label:8s} {run():7.3f} s", flush=True)

    times: dict[tuple[str, str], list[float]] = {(f, m): [] for f, m, _ in jobs}
    for r in range(args.repeat):
        for figure, label, run in jobs:
            times[(figure, label)].append(run())
            if background_compiles():
                print(f"  !! a termshade.warmup process runs (after {figure} {label})")
        print(
            f"round {r}: " + ", ".join(f"{f} {m} {v[-1]:.3f}" for (f, m), v in times.items()),
            flush=True,
        )
    if args.source_tree:
        print("tree after:", tree_state(args.source_tree), flush=True)
    print("load after:", uptime(), flush=True)

    if args.json:
        args.json.write_text(json.dumps({f"{f} | {m}": v for (f, m), v in times.items()}, indent=1))
    print(f"\nmedian (min-max) of {args.repeat} runs, seconds from typing to the picture")
    for label in [*meshes, ""]:
        print(f"\n{label or 'yardstick'}")
        for (figure, m), v in times.items():
            if m == label:
                print(
                    f"  {figure:42s} median {statistics.median(v):7.3f}  "
                    f"min {min(v):7.3f}  max {max(v):7.3f}"
                )


if __name__ == "__main__":
    main()
