"""The names of the outputs, without their code: what a target may be, to check it and
to read a file's suffix without importing the encoders (a PNG's start needs none of them).

Each name here is re-exported where its encoder lives (:mod:`.pixels`, :mod:`.sixel`,
:mod:`.glyphs`, :mod:`termshade.cli.options`), and tests keep the two the same.
"""

from __future__ import annotations

PROTOCOLS = ("kitty", "sixel", "iterm")
"""The pixel protocols, best first (what ``auto`` prefers when a terminal has several)."""

SUFFIXES = {".kitty": "kitty", ".six": "sixel", ".sixel": "sixel", ".iterm": "iterm"}
"""Files ``render -o`` writes a protocol's escape stream to."""

REGISTERS = 256
"""Colour registers used when the terminal does not say (xterm, foot, WezTerm,
mlterm: 256 or more; the VT340 had 16, xterm ``-ti vt340`` reports 16 unless
configured)."""

CHOICES = ("ramp", "ascii", "half", "quadrant", "sextant", "mosaic", "wedge", "octant", "braille")
"""The glyph sets a user chooses with ``--glyphs`` (and ``g`` in the viewer)."""

GLYPH_NAMES = (
    "ramp",
    "ascii",
    "half",
    "quadrant",
    "sextant",
    "octant",
    "mosaic",
    "wedge",
    "braille",
    "braille-dots",
)
"""Every glyph set's name (:data:`.glyphs.GLYPH_SETS`)."""
