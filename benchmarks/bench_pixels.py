"""Frames in real pixels: encode time, bytes per frame and frame rate per protocol.

Without a terminal: the viewer's frame path (:class:`termshade.viewer.Viewer`
with a display in pixels) on a model at ``--size`` pixels (default 640 x 384:
80 x 24 cells of 8 x 16), the light orbiting at the viewer's 60 fps step, for
kitty (zlib + base64 in the stream, and shared memory), sixel (256 and 16
registers) and iTerm2. Per protocol: the median time of a whole frame (render
+ encode) and of the encode alone, the bytes written per frame, and the frame
rate the time allows.

``--terminal kitty`` also runs the viewer in kitty on a virtual screen (Xvfb,
kitty's remote control) for ``--seconds`` and reads the rate from the status
line, as a person would see it.

Run: ``.venv/bin/python benchmarks/bench_pixels.py [--model ../shared/models/stanford-bunny.obj]``
(the numba kernels warm: ``TERMSHADE_KERNELS=numba``, compiled once before).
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
from dataclasses import replace
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT_MODEL = HERE.parent.parent / "shared" / "models" / "stanford-bunny.obj"


def viewer_frames(model: str, width: int, height: int, frames: int) -> None:
    import termshade
    from termshade.graphics import Pixels
    from termshade.viewer import Display, Viewer, initial_state
    from termshade.viewer.frames import PIXELS, compose_screen

    scene = termshade.make_scene(model)
    cell = (8, 16)
    cols, rows = width // cell[0], height // cell[1] + 1  # + the status line
    cases = [
        ("kitty (zlib, base64)", Pixels(protocol="kitty", cell=cell)),
        ("kitty (shared memory)", Pixels(protocol="kitty", cell=cell, shm=True)),
        # the shared-memory objects are written as for kitty and removed below
        ("sixel, 256 registers", Pixels(protocol="sixel", cell=cell)),
        ("sixel, 16 registers", Pixels(protocol="sixel", cell=cell, registers=16)),
        ("iTerm2 (PNG)", Pixels(protocol="iterm", cell=cell)),
    ]
    print(
        f"{model}: {width} x {height} pixels ({cols} x {rows - 1} cells of 8 x 16), {frames} frames"
    )
    print(f"{'protocol':24} {'frame ms':>9} {'encode ms':>10} {'kB/frame':>9} {'fps':>6}")
    for name, pixels in cases:
        state = initial_state(scene, PIXELS, (PIXELS,))
        viewer = Viewer(scene, state, Display(pixels=pixels))
        whole, encode, sizes = [], [], []
        for i in range(frames + 2):
            viewer.state = replace(viewer.state, light_time=i / 60.0)
            t0 = time.perf_counter()
            shown = compose_screen(scene, viewer.state, cols, rows, viewer.display)
            t1 = time.perf_counter()
            data = viewer.stream.frame(shown.image, 0, 0, shown.cols, shown.rows)
            t2 = time.perf_counter()
            if i >= 2:  # the first frames load and compile
                whole.append(t2 - t0)
                encode.append(t2 - t1)
                sizes.append(len(data))
        for entry in os.listdir("/dev/shm") if pixels.shm else ():  # nobody reads them here
            if entry.startswith(f"termshade-{os.getpid()}-"):
                os.unlink("/dev/shm/" + entry)
        med = statistics.median(whole)
        print(
            f"{name:24} {med * 1e3:9.1f} {statistics.median(encode) * 1e3:10.1f} "
            f"{statistics.median(sizes) / 1024:9.0f} {1 / med:6.1f}"
        )


def in_kitty(model: str, seconds: float) -> None:
    if not (shutil.which("kitty") and shutil.which("Xvfb")):
        print("kitty or Xvfb missing: no terminal measurement")
        return
    tmp = Path(tempfile.mkdtemp())
    xvfb = subprocess.Popen(
        ["Xvfb", ":57", "-screen", "0", "700x460x24"], stderr=subprocess.DEVNULL
    )
    time.sleep(1)
    env = {**os.environ, "DISPLAY": ":57", "TERMSHADE_KERNELS": "numba"}
    sock = f"unix:{tmp}/kitty"
    command = [sys.executable, "-m", "termshade", "view", model]
    term = subprocess.Popen(
        [
            "kitty",
            "--config",
            "NONE",
            "-o",
            "allow_remote_control=yes",
            "--listen-on",
            sock,
            "-o",
            "font_size=9",
            "-o",
            "remember_window_size=no",
            "-o",
            "initial_window_width=660",
            "-o",
            "initial_window_height=420",
            *command,
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    rates = []
    try:
        end = time.monotonic() + seconds + 15
        while time.monotonic() < end:
            time.sleep(0.5)
            text = subprocess.run(
                ["kitty", "@", "--to", sock, "get-text"], env=env, capture_output=True, text=True
            ).stdout
            m = re.search(r"([\d.]+) fps", text)
            if m:
                rates.append(float(m.group(1)))
                if len(rates) >= 2 * seconds:
                    break
        line = [x for x in text.splitlines() if "fps" in x]
        print(f"in kitty on Xvfb (status line): {line[-1].strip() if line else '?'}")
        if rates:
            print(
                f"median of {len(rates)} readings: {statistics.median(rates[len(rates) // 4 :]):.1f} fps"
            )
    finally:
        term.kill()
        xvfb.kill()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default=str(DEFAULT_MODEL))
    parser.add_argument("--size", default="640x384")
    parser.add_argument("--frames", type=int, default=15)
    parser.add_argument("--terminal", choices=("kitty",))
    parser.add_argument("--seconds", type=float, default=8.0)
    args = parser.parse_args()
    width, height = map(int, args.size.lower().split("x"))
    viewer_frames(args.model, width, height, args.frames)
    if args.terminal == "kitty":
        in_kitty(args.model, args.seconds)


if __name__ == "__main__":
    main()
