"""The scene: everything a render depends on, as frozen dataclasses.

The data types mirror the tables of ``docs/spec/scene.md``; :mod:`termshade.scenefile`
reads them from TOML. A :class:`Scene` holds its loaded mesh, so rendering it
again with another camera or light (``dataclasses.replace``) re-reads nothing.
"""

from __future__ import annotations

from dataclasses import field
from typing import TYPE_CHECKING, Literal

from termshade.classcache import dataclass
from termshade.material import Material
from termshade.renamed import old_keyword, warn_renamed

if TYPE_CHECKING:
    from termshade.mesh import Mesh

Vec3 = tuple[float, float, float]
Mode = Literal["wire", "cull", "fill", "shade"]
ShadingModel = Literal["flat", "gouraud", "phong"]
SpecularModel = Literal["phong", "blinn", "none"]

MODES: tuple[Mode, ...] = ("wire", "cull", "fill", "shade")
SHADINGS: tuple[ShadingModel, ...] = ("flat", "gouraud", "phong")
SPECULAR_MODELS: tuple[SpecularModel, ...] = ("phong", "blinn", "none")


def vec3(values) -> Vec3:
    """Three floats of a sequence of three numbers (a numpy row, a list)."""
    x, y, z = (float(v) for v in values)
    return (x, y, z)


@dataclass(frozen=True)
class ModelSpec:
    """Where the mesh comes from and how it is placed in the world.

    The model matrix is ``M = T * Rz * Ry * Rx * S * N``: N centres the
    bounding box and scales the farthest vertex to distance 1 (when
    ``normalize``), then the uniform scale S, the rotations in degrees about
    x, y, z, and the translation T. ``rotate`` None is the model's own view
    (:func:`model_rotate`).
    """

    source: str = "teapot"
    normalize: bool = True
    scale: float = 1.0
    rotate: Vec3 | None = None
    translate: Vec3 = (0.0, 0.0, 0.0)
    crease_angle: float = 180.0
    sides: int = 12  # built-in prism only


DEFAULT_ROTATE: Vec3 = (0.0, 30.0, 0.0)
"""``model.rotate`` of a model without a view of its own: turned 30 degrees about y."""

VIEWS: dict[str, Vec3] = {"teapot": (20.0, -15.0, 0.0)}
"""Built-in models' own views (``model.rotate`` when unset): the teapot tilted 20 degrees
towards the camera and turned -15 about y shows its spout, handle and lid (at 30 about
y its spout turned away behind the body)."""


def model_rotate(spec: ModelSpec) -> Vec3:
    """The rotation of ``spec``'s model in degrees about x, y, z: ``spec.rotate``, else the
    built-in's own view (:data:`VIEWS`, by ``spec.source``: a scene given another mesh
    by hand keeps its source's view unless it sets ``rotate``), else
    :data:`DEFAULT_ROTATE`."""
    if spec.rotate is not None:
        return spec.rotate
    return VIEWS.get(spec.source, DEFAULT_ROTATE)


@dataclass(frozen=True)
class Camera:
    """A look-at camera (docs/spec/shading.md §9), or, by default, a framed one.

    With a ``position``, the camera is exactly the look-at camera (position,
    target, up). Without one (None, the default) the camera is *framed* for
    each image (:mod:`termshade.framing`): it looks along ``direction`` and
    stands where the model's projected bounds fill :data:`termshade.framing.FILL`
    of the image's width or height, whichever binds, centred; ``target`` and
    (orthographic) ``height`` are then chosen by the framing.

    Attributes
    ----------
    direction : Vec3
        Framed camera only: the viewing direction (default: from +z).
    zoom : float
        Framed camera only: factor on the framed distance (perspective) or
        view height (orthographic); < 1 comes closer.
    fit : Vec3 or None
        Framed camera only: the viewing direction whose framing sets the size
        (the viewer's start view, so that orbiting keeps the model's size);
        None: ``direction``.
    """

    projection: Literal["perspective", "orthographic"] = "perspective"
    position: Vec3 | None = None
    target: Vec3 = (0.0, 0.0, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    fov: float = 45.0
    height: float = 2.5
    near: float = 0.1
    far: float = 100.0
    direction: Vec3 = (0.0, 0.0, -1.0)
    zoom: float = 1.0
    fit: Vec3 | None = None


@dataclass(frozen=True)
class Light:
    """A point light at ``position`` or a directional light travelling along ``direction``.

    ``orbit`` lights turn about the world's vertical (y) axis through the
    origin, once every ``orbit_period`` seconds of animation time.
    """

    type: Literal["point", "directional"] = "point"
    position: Vec3 = (3.0, 3.0, 4.0)
    direction: Vec3 = (0.0, 0.0, -1.0)
    color: Vec3 = (1.0, 1.0, 1.0)
    orbit: bool = True
    orbit_period: float = 8.0


@old_keyword("specular", "specular_model")
@dataclass(frozen=True)
class RenderSettings:
    """What is drawn and with which formula (docs/spec/shading.md §7 and §8).

    ``specular_model`` is the specular formula: Phong's r.v, Blinn's n.h, or
    none (its coefficient rho_s is :attr:`Material.specular_coefficient`).
    The old name ``specular`` is still read, with a DeprecationWarning.
    """

    mode: Literal["wire", "cull", "fill", "shade"] = "shade"
    shading: Literal["flat", "gouraud", "phong"] = "phong"
    specular_model: Literal["phong", "blinn", "none"] = "phong"
    cull: bool = True
    background: Vec3 = (0.0, 0.0, 0.0)
    ambient_on: bool = True
    diffuse_on: bool = True
    specular_on: bool = True

    @property
    def specular(self) -> str:
        """Deprecated: :attr:`specular_model`."""
        warn_renamed("RenderSettings.specular", "RenderSettings.specular_model")
        return self.specular_model


@old_keyword("render", "settings")
@dataclass(frozen=True)
class Scene:
    """A complete, reproducible description of a render.

    ``mesh`` is the loaded mesh of ``model.source``; :func:`termshade.load_scene`
    and :func:`termshade.make_scene` fill it in. ``warnings`` are the scene
    file's (deprecated keys), ``FILE:LINE: what``; front ends print them.
    The old name ``render`` of ``settings`` is still read, with a
    DeprecationWarning.
    """

    model: ModelSpec = ModelSpec()
    camera: Camera = Camera()
    lights: tuple[Light, ...] = (Light(),)
    material: Material = Material()
    settings: RenderSettings = RenderSettings()
    ambient: Vec3 = (0.15, 0.15, 0.15)
    width: int = 640
    height: int = 480
    mesh: Mesh | None = field(default=None, compare=False, repr=False)
    warnings: tuple[str, ...] = field(default=(), compare=False, repr=False)

    @property
    def render(self) -> RenderSettings:
        """Deprecated: :attr:`settings`."""
        warn_renamed("Scene.render", "Scene.settings")
        return self.settings
