"""termshade in real terminals on a virtual screen: kitty (kitty graphics) and xterm as a
VT340 (sixel), under Xvfb. A screenshot of the screen is compared with the PNG of
the same scene. Skipped, with the reason, where Xvfb, kitty or xterm are missing
(.ci/run installs them from Debian's packages)."""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageGrab

pytestmark = [pytest.mark.terminal, pytest.mark.slow]

SCENE = ("teapot", "--light", "3,3,4", "--time", "0")  # a fixed light: a still picture


def need(*programs: str) -> None:
    for program in programs:
        if shutil.which(program) is None:
            pytest.skip(f"{program} is not installed (Debian: apt-get install kitty xterm xvfb)")


@pytest.fixture(scope="module")
def display():
    need("Xvfb")
    read, write = os.pipe()
    server = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write), "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
        pass_fds=(write,),
        stderr=subprocess.DEVNULL,
    )
    os.close(write)
    with os.fdopen(read) as f:
        number = f.readline().strip()
    if not number:
        server.kill()
        pytest.skip("Xvfb did not start")
    yield f":{number}"
    server.terminate()
    server.wait(timeout=10)


def run_in(
    terminal: list[str], script: str, display: str, tmp_path: Path, kernels: str = "plain"
) -> subprocess.Popen:
    """Start ``terminal`` running ``script`` (bash) on ``display``."""
    env = {
        **os.environ,
        "DISPLAY": display,
        "TERMSHADE_KERNELS": kernels,
        "LIBGL_ALWAYS_SOFTWARE": "1",
    }
    env.pop("TERMSHADE_PIXELS", None)
    env.pop("COLORTERM", None)
    env.pop("TMUX", None)
    (tmp_path / "run.sh").write_text(script)
    (tmp_path / "cell.py").write_text(CELL)
    return subprocess.Popen(
        [*terminal, "bash", str(tmp_path / "run.sh")],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        cwd=tmp_path,
    )


def termshade(*args: str) -> str:
    return shlex.join([sys.executable, "-m", "termshade", *args])


def wait_for(path: Path, seconds: float = 60.0) -> None:
    end = time.monotonic() + seconds
    while not path.exists():
        if time.monotonic() > end:
            pytest.fail(f"{path.name} did not appear within {seconds:.0f} s")
        time.sleep(0.2)


def model_box(rgb: np.ndarray, background: np.ndarray) -> tuple[int, int, int, int]:
    """(y0, x0, y1, x1) of the pixels far from the background colour."""
    far = np.abs(rgb.astype(int) - background).sum(axis=2) > 60
    ys, xs = np.nonzero(far)
    if len(ys) == 0:
        raise AssertionError("no model on the screen")
    return int(ys.min()), int(xs.min()), int(ys.max()) + 1, int(xs.max()) + 1


def compare_with_png(shot: np.ndarray, ref: np.ndarray, name: str, tmp_path: Path) -> float:
    """RMSE between the screenshot's model and the PNG's, aligned by their boxes; only
    the picture's part of the screen (the PNG's size and a margin) is searched."""
    Image.fromarray(shot).save(tmp_path / f"{name}.png")  # for a person to look at
    # past xterm's window border, up to the status line's row
    shot = shot[3 : ref.shape[0] + 2, 3 : ref.shape[1] + 2]
    covered = ref[..., 3] > 0
    ys, xs = np.nonzero(covered)
    ry0, rx0 = ys.min(), xs.min()
    h, w = ys.max() + 1 - ry0, xs.max() + 1 - rx0
    # the terminal's background: a corner of the picture, which starts at the window's
    sy0, sx0, sy1, sx1 = model_box(shot, shot[2, 2].astype(int))
    assert abs((sy1 - sy0) - h) <= 3 and abs((sx1 - sx0) - w) <= 3, "the model's size differs"
    want = ref[ry0 : ry0 + h, rx0 : rx0 + w, :3].astype(float)
    inside = covered[ry0 : ry0 + h, rx0 : rx0 + w]
    best = np.inf
    for dy in range(-3, 4):  # the box of the model's dark rim may miss a pixel or two
        for dx in range(-3, 4):
            y, x = sy0 + dy, sx0 + dx
            if y < 0 or x < 0:
                continue
            got = shot[y : y + h, x : x + w].astype(float)
            if got.shape[:2] == (h, w):
                best = min(best, float(np.sqrt(((got - want) ** 2)[inside].mean())))
    return best


def shoot(display: str, done: Path, settle: float = 1.5) -> np.ndarray:
    wait_for(done)
    time.sleep(settle)  # the terminal draws what it has read
    return np.asarray(ImageGrab.grab(xdisplay=display).convert("RGB"))


CELL = (
    "import os\n"
    "from termshade.graphics import cell_pixels\n"
    "size = os.get_terminal_size(0)\n"
    "print(size.columns, size.lines, *cell_pixels(0))\n"
)
CELL_SCRIPT = f"{shlex.quote(sys.executable)} cell.py > cell.txt 2> cell.err\n"
"""Writes the terminal's size in cells and its cell size in pixels into cell.txt."""


def reference(tmp_path: Path, width: int, height: int) -> np.ndarray:
    from termshade import cli

    assert (
        cli.main(["render", *SCENE, "--size", f"{width}x{height}", "-o", str(tmp_path / "r.png")])
        == 0
    )
    return np.asarray(Image.open(tmp_path / "r.png"))


KITTY = ["kitty", "--config", "NONE", "-o", "font_size=10", "-o", "remember_window_size=no"]
XTERM = [
    "xterm",
    "-ti",
    "vt340",
    "-xrm",
    "XTerm*decTerminalID: vt340",
    "-xrm",
    "XTerm*numColorRegisters: 256",
    "-geometry",
    "100x30+0+0",
    "-e",
]


@pytest.mark.parametrize(
    ("terminal", "program", "limit"),
    [(KITTY, "kitty", 1.0), (XTERM, "xterm", 6.0)],
    ids=["kitty", "xterm-sixel"],
)
def test_render_shows_the_frame_in_pixels(display, tmp_path, terminal, program, limit):
    need(program)
    script = CELL_SCRIPT + (
        f"printf '\\033[?25l\\033[2J\\033[H'; {termshade('render', *SCENE, '--cols', '60', '--rows', '12')}"
        " 2> err.txt; touch done; sleep 60\n"
    )
    proc = run_in(terminal, script, display, tmp_path)
    try:
        shot = shoot(display, tmp_path / "done")
    finally:
        proc.kill()
        proc.wait(timeout=10)
    assert (tmp_path / "err.txt").read_text() == ""
    _, _, cw, ch = map(int, (tmp_path / "cell.txt").read_text().split())
    rmse = compare_with_png(shot, reference(tmp_path, 60 * cw, 12 * ch), program, tmp_path)
    # kitty shows the pixels as sent; sixel within its palette (256 registers)
    assert rmse <= limit, rmse


@pytest.mark.parametrize(
    ("terminal", "program", "limit"),
    [(KITTY, "kitty", 1.0), (XTERM, "xterm", 6.0)],
    ids=["kitty", "xterm-sixel"],
)
def test_viewer_shows_the_shaded_model_in_pixels(display, tmp_path, terminal, program, limit):
    need(program)
    script = CELL_SCRIPT + (
        "(sleep 8; touch done) &\n"
        f"{termshade('view', *SCENE)} 2> err.txt; echo $? > status.txt; sleep 60\n"
    )
    # the compiled kernels (warm from the suite's warm-up): on the numpy path kitty's
    # frames are half resolution, scaled up by the terminal
    proc = run_in(terminal, script, display, tmp_path, kernels="numba")
    try:
        shot = shoot(display, tmp_path / "done", settle=0.5)
    finally:
        proc.kill()
        proc.wait(timeout=10)
    assert (tmp_path / "err.txt").read_text() == ""
    cols, rows, cw, ch = map(int, (tmp_path / "cell.txt").read_text().split())
    rmse = compare_with_png(
        shot, reference(tmp_path, cols * cw, (rows - 1) * ch), program, tmp_path
    )
    assert rmse <= limit, rmse
