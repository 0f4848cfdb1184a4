"""Presentation: from a rendered frame to terminal cells, escape codes and files.

Following rich's design, data and encoding are apart:

- :mod:`.glyphs`: glyph sets as data (pixels per cell, how a glyph is chosen);
- :mod:`.cells`: frames to :class:`~.cells.Cells` (code points and colours);
- :mod:`.color`: colour depths, palettes and the choice of depth;
- :mod:`.ansi`: the one module that writes escape sequences;
- :mod:`.screen`: a terminal screen drawn as diffs;
- :mod:`.files`: atomic file writes, PNG and NumPy bytes;
- :mod:`.present`: the one path from a frame to any output (:class:`~.present.Target`).
"""
