"""termshade: the classic illumination and shading pipeline, in a text terminal.

>>> import termshade
>>> scene = termshade.load_scene("scene.toml")        # doctest: +SKIP
>>> frame = termshade.render(scene, width=320, height=192)  # doctest: +SKIP
>>> termshade.save(frame, "out.png")                   # doctest: +SKIP
"""

__version__ = "0.1.0"

import os
from typing import Any

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")
"""The package's ``data/`` folder (the built-in meshes, the ASCII glyph shapes): a
folder of files, as pip installs it (importlib.resources would add 10 ms of imports)."""

__all__ = ["Frame", "Scene", "load_scene", "make_scene", "render", "save"]


def __getattr__(name: str) -> Any:
    """The API, imported when first used (``termshade --version`` needs no numpy)."""
    if name in __all__:
        from termshade import api

        return getattr(api, name)
    raise AttributeError(f"module 'termshade' has no attribute {name!r}")
