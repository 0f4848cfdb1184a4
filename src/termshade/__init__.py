"""termshade: the classic illumination and shading pipeline, in a text terminal.

>>> import termshade
>>> scene = termshade.load_scene("scene.toml")        # doctest: +SKIP
>>> frame = termshade.render(scene, width=320, height=192)  # doctest: +SKIP
>>> termshade.save(frame, "out.png")                   # doctest: +SKIP
"""

__version__ = "0.1.0"

from typing import Any

__all__ = ["Frame", "Scene", "load_scene", "make_scene", "render", "save"]


def __getattr__(name: str) -> Any:
    """The API, imported when first used (``termshade --version`` needs no numpy)."""
    if name in __all__:
        from termshade import api

        return getattr(api, name)
    raise AttributeError(f"module 'termshade' has no attribute {name!r}")
