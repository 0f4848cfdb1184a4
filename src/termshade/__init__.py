"""termshade: the classic illumination and shading pipeline, in a text terminal."""

__version__ = "0.1.0"
