"""Frame rate of the viewer in a real terminal (tmux), measured two ways.

Starts ``termshade view MODEL --shading phong`` (the light orbits) in a
detached tmux session of ``--cols`` x ``--rows`` cells, waits for the first
frame, then for ``--seconds``:

* reads the fps figure of the status line every 0.25 s (the viewer's own
  measurement, from the times it wrote frames), and
* counts the frames the terminal received: tmux ``pipe-pane`` copies the
  pane's output to a file, and every frame starts with the synchronized
  update mark ``ESC[?2026h``. This also gives the bytes per frame.

``--sizes`` instead measures, without a terminal, the bytes per frame and the
encoding time of :class:`termshade.viewer.Screen` (colour tolerance + diff)
on the analytic sphere of ``bench_encode.py`` at 320 x 96 cells, for the
light steps of that benchmark (0.1 rad per frame) and of the viewer at
60 fps (one orbit in 8 s: 2 pi / 480 rad per frame).

Run: ``.venv/bin/python benchmarks/bench_viewer.py [--model MODEL] [--cols 160 --rows 48]``
(MODEL: a mesh file or a built-in name; default the built-in ``tux``; the
README's figure is for the Stanford bunny's OBJ)
or ``.venv/bin/python benchmarks/bench_viewer.py --sizes``.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import uuid

SYNC_BEGIN = b"\x1b[?2026h"


def tmux(socket: str, *args: str) -> str:
    """Run a tmux command on the private server; its stdout."""
    return subprocess.run(
        ["tmux", "-L", socket, *args], check=True, capture_output=True, text=True, timeout=10
    ).stdout


def status_line(socket: str) -> str:
    """The last non-empty line of the pane."""
    lines = [x for x in tmux(socket, "capture-pane", "-p", "-t", "b").split("\n") if x.strip()]
    return lines[-1] if lines else ""


def wait_for(cond, timeout: float, what: str):
    """Poll ``cond`` until it is true or ``timeout`` seconds pass."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        got = cond()
        if got:
            return got
        time.sleep(0.05)
    raise SystemExit(f"timed out waiting for {what}")


def measure(model: str, cols: int, rows: int, seconds: float, extra: list[str]) -> dict:
    """Run the viewer and return the measurements."""
    socket = f"termshade-bench-{os.getpid()}-{uuid.uuid4().hex[:6]}"
    log = tempfile.NamedTemporaryFile(prefix="termshade-bench-", suffix=".out", delete=False)
    log.close()
    cmd = " ".join([sys.executable, "-m", "termshade", "view", model, "--shading", "phong", *extra])
    try:
        tmux(
            socket,
            "new-session",
            "-d",
            "-s",
            "b",
            "-x",
            str(cols),
            "-y",
            str(rows),
            "-e",
            "LANG=C.UTF-8",
            "-e",
            "COLORTERM=truecolor",
            cmd,
        )
        tmux(socket, "set-option", "-t", "b", "status", "off")
        wait_for(lambda: "fps" in status_line(socket), 120, "the first frames")
        time.sleep(1.0)  # let the 1 s fps window fill
        tmux(socket, "pipe-pane", "-o", "-t", "b", f"cat >> {log.name}")
        t0 = time.monotonic()
        readings = []
        while time.monotonic() - t0 < seconds:
            m = re.search(r"(\d+\.\d) fps", status_line(socket))
            if m:
                readings.append(float(m[1]))
            time.sleep(0.25)
        tmux(socket, "pipe-pane", "-t", "b")  # stop copying
        elapsed = time.monotonic() - t0
        last_status = status_line(socket)
    finally:
        subprocess.run(["tmux", "-L", socket, "kill-server"], capture_output=True)
    data = open(log.name, "rb").read()
    os.unlink(log.name)
    frames = data.count(SYNC_BEGIN)
    sizes = [len(chunk) + len(SYNC_BEGIN) for chunk in data.split(SYNC_BEGIN)[1:]]
    return {
        "status_fps": readings,
        "frames": frames,
        "elapsed": elapsed,
        "bytes": sizes,
        "status": last_status,
    }


def frame_sizes(cols: int = 320, rows: int = 96, frames: int = 24) -> None:
    """Print bytes per frame and encoding time of Screen at tolerances 0, 1, 2."""
    import math
    from pathlib import Path

    import numpy as np

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_encode import sphere_frame

    from termshade.output.cells import cells_half
    from termshade.output.color import TRUECOLOR
    from termshade.output.glyphs import pixel_grid
    from termshade.viewer import Screen

    w, h, aspect = pixel_grid("half", cols, rows)
    for step in (0.1, 2 * math.pi / 480):
        cells = [cells_half(*sphere_frame(w, h, aspect, step * i)) for i in range(frames)]
        for tol in (0, 1, 2):
            screen = Screen(TRUECOLOR, tol)
            screen.frame(cells[0])
            sizes, times = [], []
            for c in cells[1:]:
                t0 = time.perf_counter()
                sizes.append(len(screen.frame(c)))
                times.append(time.perf_counter() - t0)
            print(
                f"sphere {cols}x{rows} light step {step:.4f} rad, tolerance {tol}: "
                f"median {np.median(sizes) / 1e3:6.1f} kB, max {max(sizes) / 1e3:6.1f} kB, "
                f"settle+encode {1e3 * statistics.median(times):.2f} ms"
            )


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", default="tux", help="mesh file or built-in name (default: tux)")
    p.add_argument("--cols", type=int, default=160)
    p.add_argument("--rows", type=int, default=48)
    p.add_argument("--seconds", type=float, default=5.0)
    p.add_argument(
        "--sizes",
        action="store_true",
        help="measure bytes per frame of the encoder instead (no terminal)",
    )
    p.add_argument("extra", nargs="*", help="more viewer options (after --)")
    a = p.parse_args(argv)
    if a.sizes:
        frame_sizes()
        return 0
    if shutil.which("tmux") is None:
        print("tmux is not installed", file=sys.stderr)
        return 1
    r = measure(a.model, a.cols, a.rows, a.seconds, a.extra)
    fps = r["status_fps"]
    print(f"viewer {os.path.basename(a.model)} phong, light orbiting, {a.cols}x{a.rows} cells")
    print(f"  status line   : {r['status']}")
    if fps:
        print(
            f"  status fps    : median {statistics.median(fps):.1f}, min {min(fps):.1f}, "
            f"max {max(fps):.1f} ({len(fps)} readings)"
        )
    print(
        f"  frames counted: {r['frames']} in {r['elapsed']:.2f} s = "
        f"{r['frames'] / r['elapsed']:.1f} fps (tmux pipe-pane)"
    )
    if r["bytes"]:
        b = r["bytes"]
        print(
            f"  bytes/frame   : median {statistics.median(b) / 1e3:.1f} kB, "
            f"max {max(b) / 1e3:.1f} kB"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
