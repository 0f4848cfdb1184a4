"""The command line end to end, in subprocesses as a user runs it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

BAD = Path(__file__).parent / "data" / "bad"


def run(*args, cwd=None, stdin=None, env=None):
    env = {**os.environ, "COLUMNS": "100", "LINES": "30", **(env or {})}
    env.pop("FORCE_COLOR", None)
    return subprocess.run(
        [sys.executable, "-m", "termshade", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=120,
        stdin=stdin,
    )


def test_render_teapot_png(tmp_path):
    out = tmp_path / "x.png"
    r = run("render", "teapot", "-o", str(out))
    assert r.returncode == 0, r.stderr
    img = np.asarray(Image.open(out))
    assert img.shape == (480, 640, 4)
    covered = img[..., 3] == 255
    assert 0.05 < covered.mean() < 0.6
    lit = img[covered][:, :3].astype(int)
    # orange material: red > green > blue, and a highlight near white
    assert (lit[:, 0] >= lit[:, 2]).all()
    assert lit.max() >= 250


def test_render_size_npy_and_txt(tmp_path):
    r = run("render", "sphere", "--size", "64x40", "-o", str(tmp_path / "s.npy"))
    assert r.returncode == 0, r.stderr
    arr = np.load(tmp_path / "s.npy")
    assert arr.shape == (40, 64, 3) and arr.dtype == np.float32
    r = run("render", "sphere", "--cols", "50", "--rows", "20", "-o", str(tmp_path / "s.txt"))
    assert r.returncode == 0, r.stderr
    lines = (tmp_path / "s.txt").read_text().split("\n")
    assert len(lines) == 21 and lines[-1] == ""  # 20 rows and a final newline
    assert max(len(line) for line in lines) <= 50


@pytest.mark.parametrize("cols, rows", [(80, 24), (37, 11)])
def test_plain_text_on_stdout_has_the_requested_size(cols, rows):
    args = ["render", "sphere"] + (
        [] if (cols, rows) == (80, 24) else ["--cols", str(cols), "--rows", str(rows)]
    )
    r = run(*args)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.split("\n")
    assert lines[-1] == "" and len(lines) == rows + 1
    assert max(len(line) for line in lines) <= cols
    assert "\x1b" not in r.stdout
    # the cell aspect is corrected: the sphere is about twice as wide as tall in cells
    covered = [i for i, line in enumerate(lines) if line.strip()]
    height = len(covered)
    width = max(len(line.strip()) for line in lines)
    assert 1.6 < width / height < 2.4


def test_python_dash_m_and_version():
    r = run("--version")
    assert r.returncode == 0 and r.stdout.startswith("termshade ")


@pytest.mark.parametrize(
    "args, message",
    [
        (["render", "nope.obj"], "termshade: error: nope.obj: no such file"),
        (
            ["render", "teapot", "--mode", "solid"],
            "termshade: error: argument --mode: invalid choice: 'solid' (choose from 'wire', 'cull', 'fill', 'shade')",
        ),
        (
            ["render", "teapot", "--light", "1,2"],
            "termshade: error: argument --light: expected X,Y,Z (three numbers, each -1e300 "
            "to 1e300), got '1,2'",
        ),
        (
            ["render", "teapot", "--size", "0x10"],
            "termshade: error: argument --size: size 0x10: width and height must be 1 to 16384",
        ),
        (
            ["render", "teapot", "-o", "x.gif"],
            "termshade: error: x.gif: unknown output format '.gif' (known: .png, .npy, .txt, .ans, .kitty, .six, .sixel, .iterm)",
        ),
        (
            ["render", "teapot", "-o", "noext"],
            "termshade: error: noext: unknown output format (none) (known: .png, .npy, .txt, .ans, .kitty, .six, .sixel, .iterm)",
        ),
        (
            ["render", "teapot", "--light", "1,2,3", "--light-dir", "0,0,-1"],
            "termshade: error: argument --light-dir: not allowed with argument --light",
        ),
        (["render", "--scene", "missing.toml"], "termshade: error: missing.toml: no such file"),
        (
            ["render", "teapot", "-o", "no/such/dir/x.png"],
            "termshade: error: no/such/dir: directory does not exist",
        ),
        (
            ["render", "teapot", "--time", "inf"],
            "termshade: error: argument --time: inf is out of range (-1e300 to 1e300)",
        ),
        (
            ["render", "teapot", "--time", "nan"],
            "termshade: error: argument --time: nan is out of range (-1e300 to 1e300)",
        ),
    ],
)
def test_user_errors_are_one_line_with_status_2(args, message, tmp_path):
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr == message + "\n"
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize(
    "args",
    [
        ["render", "teapot", "-o", "{d}"],
        ["render", "teapot", "-o", "{d}/"],
        ["render", "teapot", "-o", "{d}.obj"],  # a folder named like a mesh
        ["record", "cube", "--frames", "2", "-o", "{d}"],
        ["compare", "cube", "-o", "{d}"],
        ["render", "teapot", "-o", "/dev/full"],  # a full disk
        ["render", "teapot", "--cols", "20", "--rows", "5", "-o", "/dev/full"],
        ["record", "cube", "--frames", "2", "--size", "32x24", "-o", "/dev/full"],
    ],
)
def test_an_output_that_cannot_be_written_is_one_line(args, tmp_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out.obj").mkdir()
    args = [a.format(d=tmp_path / "out") for a in args]
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    want = "No space left on device" if "/dev/full" in args else "is a directory"
    assert r.stderr.startswith("termshade: error: ") and r.stderr.endswith(
        f"cannot write: {want}\n"
    )
    assert r.stderr.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "out.obj"]  # nothing left
    assert not any((tmp_path / "out").iterdir())


@pytest.mark.slow
def test_negative_light_coordinates_need_no_equals_sign(tmp_path):
    import numpy as np

    for opt, value in (
        ("--light", "-5,3,-0.6"),
        ("--light-dir", "-1,0,-1"),
        ("--light-d", "-1,0,-1"),
    ):
        r = run("render", "teapot", opt, value, "--size", "40x30", "-o", "a.npy", cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        r = run(
            "render", "teapot", f"{opt}={value}", "--size", "40x30", "-o", "b.npy", cwd=tmp_path
        )
        assert r.returncode == 0, r.stderr
        np.testing.assert_array_equal(np.load(tmp_path / "a.npy"), np.load(tmp_path / "b.npy"))


def test_tiny_light_direction_is_a_direction(tmp_path):
    import numpy as np

    r = run(
        "render",
        "teapot",
        "--light-dir",
        "1e-320,0,0",
        "--size",
        "40x30",
        "-o",
        "t.npy",
        cwd=tmp_path,
    )
    assert r.returncode == 0 and r.stderr == ""
    r = run(
        "render", "teapot", "--light-dir", "1,0,0", "--size", "40x30", "-o", "u.npy", cwd=tmp_path
    )
    np.testing.assert_allclose(np.load(tmp_path / "t.npy"), np.load(tmp_path / "u.npy"), rtol=1e-6)


def test_malformed_mesh_reports_file_and_line(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    r = run("render", str(bad))
    assert r.returncode == 2
    assert r.stderr.startswith(f"termshade: error: {bad}:4: ")
    assert r.stderr.count("\n") == 1


def test_scene_error_names_the_key_and_its_line(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text("[[lights]]\ncolor = [1, 2]\n")
    r = run("render", "--scene", str(scene))
    assert r.returncode == 2
    assert r.stderr == f"termshade: error: {scene}:2: lights[0].color: expected 3 numbers\n"


def test_a_scene_naming_a_missing_mesh_gives_its_line_and_where_it_looked(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text('# a scene\n[model]\nsource = "gone.obj"\n')
    r = run("render", "--scene", "s.toml", "-o", "x.png", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr == (
        f"termshade: error: s.toml:3: model.source: gone.obj: no such file (looked for "
        f"{tmp_path / 'gone.obj'})\n"
    )
    # a model given on the command line replaces the scene's: no error
    assert run("render", "cube", "--scene", "s.toml", "-o", "x.png", cwd=tmp_path).returncode == 0


def test_a_scene_of_zero_width_says_so_for_a_png(tmp_path):
    (tmp_path / "s.toml").write_text("[image]\nheight = 30\nwidth = 0\n")
    r = run("render", "cube", "--scene", "s.toml", "-o", "x.png", cwd=tmp_path)
    assert r.returncode == 2 and not (tmp_path / "x.png").exists()
    assert r.stderr == (
        "termshade: error: s.toml:3: image.width = 0: a png image needs at least 1 pixel "
        "a side (or give --size WxH)\n"
    )
    ok = run("render", "cube", "--scene", "s.toml", "-o", "x.png", "--size", "8x6", cwd=tmp_path)
    assert ok.returncode == 0 and (tmp_path / "x.png").exists()


@pytest.mark.slow
def test_every_bad_file_is_a_clean_error():
    files = sorted(p for p in BAD.iterdir() if p.is_file() and p.suffix != ".mtl")
    assert len(files) >= 20
    # one process for all files, through the same entry point as the command
    code = (
        "import sys\nfrom termshade.cli import main\n"
        "for p in sys.argv[1:]:\n"
        "    status = main(['render', p, '--cols', '8', '--rows', '4', '-o', '/dev/null.txt'])\n"
        "    print(status)\n"
    )
    r = subprocess.run(
        [sys.executable, "-c", code, *map(str, files)], capture_output=True, text=True, timeout=300
    )
    assert "Traceback" not in r.stderr, r.stderr
    statuses = r.stdout.split()
    assert statuses == ["2"] * len(files), list(
        zip(files, statuses, strict=False)
    )  # lengths may differ here
    lines = r.stderr.strip().split("\n")
    assert len(lines) == len(files)
    assert all(line.startswith("termshade: error: ") for line in lines)


@pytest.mark.parametrize(
    "model, message",
    [
        (
            "teapott",
            "teapott: no such file or built-in model (built-ins: cube, prism, sphere, torus, "
            "teapot, tux, triangle); did you mean teapot?",
        ),
        ("tux.ob", "tux.ob: no such file"),
        (".", ".: is a directory"),
        (  # no far-fetched guess (a trial's "did you mean torus?")
            "bogus",
            "bogus: no such file or built-in model (built-ins: cube, prism, sphere, torus, "
            "teapot, tux, triangle)",
        ),
    ],
)
def test_missing_models_say_what_is_missing(model, message, tmp_path):
    r = run("render", model, cwd=tmp_path)
    assert r.returncode == 2 and r.stderr == f"termshade: error: {message}\n"
    # the viewer too, before it asks for a terminal (a trial's `termshade x </dev/null`)
    r = run(model, cwd=tmp_path, stdin=subprocess.DEVNULL)
    assert r.returncode == 2 and r.stderr == f"termshade: error: {message}\n"


def test_a_bare_model_or_viewer_option_opens_the_viewer():
    # without a terminal the viewer refuses, which shows the arguments went to it
    for args in (["cube"], ["--glyphs", "ascii"]):
        r = run(*args, stdin=subprocess.DEVNULL)
        assert r.returncode == 2
        assert r.stderr == (
            "termshade: error: the viewer needs a terminal (standard input is not a tty)\n"
        )


@pytest.mark.parametrize("word, meant", [("rendr", "render"), ("explian", "explain")])
def test_a_mistyped_command_is_named_not_taken_for_a_model(word, meant, tmp_path):
    r = run(word, "teapot", cwd=tmp_path, stdin=subprocess.DEVNULL)
    assert r.returncode == 2
    assert r.stderr == (
        f"termshade: error: {word}: no such command, file or built-in model (commands: "
        f"render, view, compare, explain, record); did you mean {meant}?\n"
    )
    (tmp_path / word).write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")  # a file of that name
    r = run(word, cwd=tmp_path, stdin=subprocess.DEVNULL)
    assert (
        r.stderr == "termshade: error: the viewer needs a terminal (standard input is not a tty)\n"
    )


def test_a_rehearsal_runs_on_one_triangle_and_keeps_its_errors():
    # cmd_render and the viewer run their frame's path on a one-triangle copy of
    # the scene on a thread, to load the kernels early; it must not touch the
    # real scene, and its errors stay on its thread
    from termshade.api import make_scene, rehearsal

    seen = []

    def job(small):
        seen.append((len(small.mesh.faces), small.settings.mode))
        raise RuntimeError("dropped")

    scene = make_scene("cube", settings={"mode": "fill"})
    rehearsal(job, scene).join()
    assert seen == [(1, "fill")]
    assert len(scene.mesh.faces) == 12


def test_old_scene_keys_warn_once_each_and_render_the_same(tmp_path):
    old = tmp_path / "old.toml"
    old.write_text('[model]\nsource = "cube"\n\n[render]\nspecular = "blinn"\n')
    new = tmp_path / "new.toml"
    new.write_text('[model]\nsource = "cube"\n\n[settings]\nspecular_model = "blinn"\n')
    r = run("render", "--scene", str(old), "--size", "40x30", "-o", "old.npy", cwd=tmp_path)
    assert r.returncode == 0
    assert r.stderr == (
        f"termshade: warning: {old}:4: 'render' is deprecated; use 'settings'\n"
        f"termshade: warning: {old}:5: 'render.specular' is deprecated; "
        "use 'settings.specular_model'\n"
    )
    r = run("render", "--scene", str(new), "--size", "40x30", "-o", "new.npy", cwd=tmp_path)
    assert r.returncode == 0 and r.stderr == ""
    np.testing.assert_array_equal(np.load(tmp_path / "old.npy"), np.load(tmp_path / "new.npy"))


def test_old_and_new_scene_key_together_is_a_usage_error(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text("[material]\nspecular = 0.1\nspecular_coefficient = 0.2\n")
    r = run("render", "--scene", str(scene), "-o", "x.png", cwd=tmp_path)
    assert r.returncode == 2 and not (tmp_path / "x.png").exists()
    assert r.stderr == (
        f"termshade: error: {scene}:2: 'material.specular' and "
        "'material.specular_coefficient' both given; use only "
        "'material.specular_coefficient'\n"
    )


@pytest.mark.parametrize("option", ["--specular", "--specular-model"])
def test_specular_option_sets_the_specular_model(option):
    from termshade.cli.common import scene_from_args
    from termshade.cli.options import build_parser

    args = build_parser().parse_args(["render", "cube", option, "blinn"])
    assert scene_from_args(args).settings.specular_model == "blinn"


@pytest.mark.parametrize("user", [None, "3"])
def test_the_command_runs_openblas_on_one_thread_unless_told(user):
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if user:
        env["OPENBLAS_NUM_THREADS"] = user
    code = (
        "import sys, os; import termshade.cli; assert 'numpy' not in sys.modules; "
        "print(os.environ['OPENBLAS_NUM_THREADS'])"
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.stdout.split() == [user or "1"], out.stderr


def test_a_mesh_of_zero_area_faces_says_nothing_can_be_drawn(tmp_path):
    path = Path(__file__).parent / "data" / "degenerate.obj"
    for out in (["--cols", "20", "--rows", "5"], ["-o", "x.png", "--size", "16x12"]):
        r = run("render", str(path), *out, cwd=tmp_path)
        assert r.returncode == 0
        assert r.stderr == (
            f"termshade: warning: {path}: every face has zero area (its corners coincide "
            "or lie on a line): nothing to draw\n"
        )
    assert run("render", "cube", "--cols", "20", "--rows", "5").stderr == ""


@pytest.mark.parametrize(
    "env, message",
    [
        ({"TERMSHADE_KERNELS": "foo"}, "TERMSHADE_KERNELS=foo: expected auto, numba or plain"),
        (
            {"TERMSHADE_PARSE_THREADS": "abc"},
            "TERMSHADE_PARSE_THREADS=abc: expected a whole number, 1 or more",
        ),
        (
            {"TERMSHADE_PARSE_THREADS": "0"},
            "TERMSHADE_PARSE_THREADS=0: expected a whole number, 1 or more",
        ),
    ],
)
def test_a_setting_that_means_nothing_is_refused(env, message, tmp_path):
    r = run("render", "cube", "--cols", "10", "--rows", "4", env=env, cwd=tmp_path)
    assert (r.returncode, r.stderr) == (2, f"termshade: error: {message}\n")


def test_settings_that_mean_something_are_taken(tmp_path):
    for env in ({"TERMSHADE_KERNELS": " Plain "}, {"TERMSHADE_PARSE_THREADS": "2"}):
        r = run("render", "cube", "--cols", "10", "--rows", "4", env=env, cwd=tmp_path)
        assert (r.returncode, r.stderr) == (0, ""), env


def termination_handlers(monkeypatch, command: str, argv: list[str]):
    """The SIGTERM and SIGHUP handlers before ``cli.main(argv)``, while its ``command``
    module's run runs (replaced by one that only looks), and after."""
    import signal

    from termshade import cli

    sigs = (signal.SIGTERM, signal.SIGHUP)
    seen = {}

    def run(args):
        seen.update({s: signal.getsignal(s) for s in sigs})
        return 0

    monkeypatch.setattr(f"termshade.cli.{command}.run", run)
    before = {s: signal.getsignal(s) for s in sigs}
    assert cli.main(argv) == 0
    return before, seen, {s: signal.getsignal(s) for s in sigs}


def test_the_command_gives_back_the_termination_signals_when_it_ends(tmp_path, monkeypatch):
    # SIGTERM and SIGHUP raise while a command runs (its finally blocks clean up) and are
    # the default again once it has ended: one that comes during the fast exit of the
    # installed command ends the process as before instead of raising where nothing
    # catches it (a kitty window closed under the viewer printed a traceback)
    import signal

    argv = ["render", "cube", "-o", str(tmp_path / "x.png")]
    before, seen, after = termination_handlers(monkeypatch, "render", argv)
    assert after == before
    for s, handler in seen.items():  # raised while it ran, where they had been the default
        assert (handler is not signal.SIG_DFL) == (before[s] is signal.SIG_DFL)


def test_the_viewer_keeps_the_termination_signals_to_its_terminal(monkeypatch):
    # the viewer's terminal handles SIGTERM and SIGHUP while it runs; around it they stay
    # the default (a window closed under it sent one more during its clean-up, raised in
    # a weakref callback)
    before, seen, after = termination_handlers(monkeypatch, "view", ["view", "cube"])
    assert seen == before == after
