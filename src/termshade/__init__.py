"""termshade: the classic illumination and shading pipeline, in a text terminal.

>>> import termshade
>>> scene = termshade.load_scene("scene.toml")        # doctest: +SKIP
>>> frame = termshade.render(scene, width=320, height=192)  # doctest: +SKIP
>>> termshade.save(frame, "out.png")                   # doctest: +SKIP
"""

__version__ = "0.1.0"

from termshade import jit as _jit  # noqa: E402,F401  (sets numba's cache before any kernel)
from termshade.api import Frame, Scene, load_scene, make_scene, render, save  # noqa: E402

__all__ = ["Frame", "Scene", "load_scene", "make_scene", "render", "save"]
