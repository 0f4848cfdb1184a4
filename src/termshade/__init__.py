"""termshade: the classic illumination and shading pipeline, in a text terminal."""

__version__ = "0.1.0"

from termshade import jit as _jit  # noqa: E402,F401  (sets numba's cache before any kernel)
