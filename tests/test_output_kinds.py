"""The outputs' names, kept apart from their encoders, are the encoders' own."""

from __future__ import annotations

import subprocess
import sys

import pytest

from termshade.output import glyphs, kinds, pixels, sixel
from termshade.output.present import Target


def test_the_names_are_the_encoders():
    assert kinds.GLYPH_NAMES == tuple(glyphs.GLYPH_SETS)
    assert pixels.PROTOCOLS == kinds.PROTOCOLS and sixel.REGISTERS == kinds.REGISTERS
    assert set(kinds.SUFFIXES.values()) == set(kinds.PROTOCOLS)


@pytest.mark.parametrize("kind", ["png", "lines", "kitty"])
def test_a_target_refuses_an_unknown_glyph_set_as_glyph_set_does(kind):
    with pytest.raises(ValueError) as target_says:
        Target(kind=kind, glyphs="sixel")
    with pytest.raises(ValueError) as glyph_set_says:
        glyphs.glyph_set("sixel")
    assert str(target_says.value) == str(glyph_set_says.value)


def test_a_png_imports_no_glyph_set_palette_or_terminal_code(tmp_path):
    code = (
        "import sys\n"
        "from termshade.cli import main\n"
        f"assert main(['render', 'cube', '--size', '32x24', '-o', {str(tmp_path / 'c.png')!r}]) == 0\n"
        "print(' '.join(sorted(m for m in sys.modules if m.startswith('termshade'))))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split()
    for module in ("glyphs", "palette", "ansi", "pixels", "sixel", "kitty", "shapes", "fit"):
        assert f"termshade.output.{module}" not in out
    assert "termshade.graphics" not in out and "termshade.io.tables" not in out
