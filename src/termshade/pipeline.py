"""The pipeline: render mesh -> visibility buffer -> colours, as a :class:`Frame`."""

from __future__ import annotations

import functools
import weakref
from functools import cached_property

import numpy as np

from termshade import camera as cam
from termshade import facing, geometry, kernels, raster, shading
from termshade.classcache import dataclass
from termshade.errors import SceneError
from termshade.framing import framed
from termshade.geometry import RenderMesh
from termshade.lighting import (
    LIGHT_DIRECTIONAL,
    LIGHT_POINT,
    SPEC_BLINN,
    SPEC_NONE,
    SPEC_PHONG,
    LightArrays,
)
from termshade.lines import SPACING, LinePlan, outline
from termshade.lines import plan as line_plan
from termshade.mesh import Material, Mesh
from termshade.scene import Camera, Light, Scene
from termshade.shading import SHADING_CODES, UNLIT, MaterialTables, ShadedMesh
from termshade.transform import ObjectSpace, light_at, model_matrix, normal_to_world, to_world

LINE_MODES = ("wire", "cull")


@dataclass(frozen=True, eq=False)
class Frame:
    """One rendered image.

    Attributes
    ----------
    color : ndarray, shape (H, W, 3), float32
        Linear, unclamped intensities per channel; the background colour
        where no face covers the pixel.
    mask : ndarray, shape (H, W), bool
        True where a face (or, in wire modes, a line) covers the pixel.
    depth : ndarray, shape (H, W), float32
        Eye depth (distance along the viewing direction) of the visible
        point; +inf where ``mask`` is False.
    face : ndarray, shape (H, W), int32
        Index of the visible triangle; -1 where ``mask`` is False.
    pixel_aspect : float
        Displayed height / width of a pixel the frame was rendered for.
    lines : tuple of int, or None
        Line modes on a mesh too dense for the frame: (lines drawn, edges of the
        mesh the mode would draw), see :mod:`termshade.lines`; None otherwise.
    bary : ndarray, shape (H, W, 3), float32, or None
        With ``face`` the visibility buffer the shading read: the perspective-correct
        barycentric weights of the visible point on triangle ``face`` (the weights
        of its corners ``RenderMesh.triangles[face]``), valid where ``face >= 0``
        (undefined elsewhere). None in the line modes, whose pixels are lines, not
        points of triangles (:attr:`surface` has the triangles' buffer there).
    setup : Setup or None
        What :func:`render` used: transforms, camera, lights, prepared mesh
        (:class:`Setup`); None for a frame not made by :func:`render`.
    """

    color: np.ndarray
    mask: np.ndarray
    depth: np.ndarray
    face: np.ndarray
    pixel_aspect: float = 1.0
    lines: tuple[int, int] | None = None
    bary: np.ndarray | None = None
    setup: Setup | None = None

    @property
    def width(self) -> int:
        return int(self.color.shape[1])

    @property
    def height(self) -> int:
        return int(self.color.shape[0])

    @cached_property
    def surface(self) -> Visibility:
        """The triangles' visibility buffer of this frame, in every render mode.

        The frame's own ``face``, ``bary`` and ``depth`` when it shows triangles;
        in the line modes the triangles rasterised (as with ``mode = "fill"``) on
        first use, with the frame's setup.
        """
        if self.setup is None:
            raise ValueError("frame: made without termshade.render, it has no setup")
        if self.bary is None:
            return triangle_buffer(self.setup)
        su = self.setup
        return Visibility(
            self.face,
            self.bary,
            self.depth,
            su.mesh,
            su.model,
            su.model_view,
            su.projection,
            su.placement,
        )


#: Largest image side and pixel count :func:`render` accepts.
MAX_SIDE = 16384
MAX_PIXELS = 1 << 26  # 8192 x 8192: about 2.2 GB of buffers

_RENDER_MESHES: weakref.WeakKeyDictionary[Mesh, dict[float, RenderMesh]] = (
    weakref.WeakKeyDictionary()
)


def cached_render_mesh(mesh: Mesh, crease_angle: float) -> RenderMesh:
    """The :class:`RenderMesh` of ``mesh``, computed once per mesh and crease angle
    (by :func:`termshade.geometry.build_render_mesh`, or its numpy twin)."""
    per_mesh = _RENDER_MESHES.setdefault(mesh, {})
    if crease_angle not in per_mesh:
        impl = kernels.module(geometry, len(mesh.faces), kernels.PLAIN_MAX_RENDER)
        per_mesh[crease_angle] = impl.build_render_mesh(mesh, crease_angle)
    return per_mesh[crease_angle]


def known_render_mesh(mesh: Mesh, crease_angle: float) -> RenderMesh | None:
    """The :class:`RenderMesh` of ``mesh`` at ``crease_angle`` if this process has it."""
    return _RENDER_MESHES.get(mesh, {}).get(crease_angle)


def remember_render_mesh(mesh: Mesh, crease_angle: float, rm: RenderMesh) -> None:
    """Use ``rm`` as the :class:`RenderMesh` of ``mesh`` at ``crease_angle`` (one kept
    from an earlier run: :func:`termshade.api.with_mesh`)."""
    _RENDER_MESHES.setdefault(mesh, {})[crease_angle] = rm


def scene_mesh(scene: Scene) -> Mesh:
    """The loaded mesh of ``scene`` (a :class:`SceneError` when it has none)."""
    if scene.mesh is None:
        raise SceneError("scene has no mesh (use termshade.load_scene or make_scene)")
    return scene.mesh


def _raster(rm: RenderMesh):
    """The rasteriser for ``rm``: :mod:`termshade.raster` or its numpy twin."""
    return kernels.module(raster, len(rm.triangles), kernels.PLAIN_MAX_RENDER)


def _rasterize(
    rm: RenderMesh,
    mv: np.ndarray,
    proj: cam.Projection,
    cull: bool,
    face: np.ndarray,
    bary: np.ndarray,
    depth: np.ndarray,
    counts: np.ndarray | None = None,
) -> None:
    """Rasterise the triangles of ``rm`` (model-view ``mv``, projection ``proj``) into
    the buffers ``face`` (H, W) int32, ``bary`` (H, W, 3) float32 and ``depth`` (H, W)
    float32; ``counts``, when given, collects the rasteriser's per-triangle counts."""
    _raster(rm).rasterize(
        rm.positions,
        rm.triangles,
        rm.valid,
        mv,
        proj.perspective,
        proj.sx,
        proj.sy,
        proj.near,
        proj.far,
        cull,
        face,
        bary,
        depth,
        np.zeros((0, 0), np.int32) if counts is None else counts,
    )


_EDGES: weakref.WeakKeyDictionary[RenderMesh, np.ndarray] = weakref.WeakKeyDictionary()


def wire_edges(rm: RenderMesh, front_only: bool) -> np.ndarray:
    """Edge bits for the line modes: each edge once in ``wire``; in ``cull`` every
    front face draws its own edges (a shared edge may be a silhouette)."""
    if front_only:
        return rm.edges
    if rm not in _EDGES:
        _EDGES[rm] = geometry.edge_owners(rm.triangles, rm.edges)  # numpy: no kernel
    return _EDGES[rm]


def material_tables(
    scene_material: Material, materials: tuple[Material, ...]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Row 0: the scene's material; row i + 1: the mesh's material i (read-only, cached).

    Returns
    -------
    rho : (M + 1, 3) k * c;  rho_s : (M + 1,);  f : (M + 1,);  c : (M + 1, 3)
    """
    try:
        return _material_tables(scene_material, tuple(materials))
    except TypeError:  # unhashable (a material built by hand with a list colour)
        return _material_tables.__wrapped__(scene_material, tuple(materials))


@functools.lru_cache(maxsize=32)
def _material_tables(scene_material: Material, materials: tuple[Material, ...]):
    mats = (scene_material,) + materials
    color = np.array([m.color for m in mats], np.float64).reshape(-1, 3)
    k = np.array([m.k for m in mats], np.float64)
    out = (
        color * k[:, None],
        np.array([m.specular_coefficient for m in mats], np.float64),
        np.array([m.exponent for m in mats], np.float64),
        color,
    )
    for a in out:
        a.flags.writeable = False
    return out


@dataclass(frozen=True, eq=False)
class Placement:
    """Where the model and the camera are: the per-frame numbers that do not depend
    on the animation time, computed once per (model, camera, mesh).

    Attributes
    ----------
    m : (4, 4) model matrix;  mv : (4, 4) model-view matrix;  v : (4, 4) view
    matrix, world -> view space (all three read-only);  obj : world -> object space;
    eye : (3,) camera position and view : (3,) unit vector towards the viewer
    (orthographic), both in object space
    """

    m: np.ndarray
    mv: np.ndarray
    obj: ObjectSpace
    eye: np.ndarray
    view: np.ndarray
    v: np.ndarray

    @classmethod
    def of(cls, scene: Scene, rm: RenderMesh) -> Placement:
        m = model_matrix(scene.model, rm)
        v = cam.look_at(scene.camera.position, scene.camera.target, scene.camera.up)
        mv = v @ m
        obj = ObjectSpace.of(m)
        out = cls(
            m,
            mv,
            obj,
            obj.point(scene.camera.position),
            -obj.direction(cam.view_direction(scene.camera)),
            v,
        )
        for a in (out.m, out.mv, out.eye, out.view, out.v):
            a.flags.writeable = False  # shared by every frame with this placement
        return out


_PLACEMENTS: weakref.WeakKeyDictionary[RenderMesh, dict] = weakref.WeakKeyDictionary()


def placement(scene: Scene, rm: RenderMesh) -> Placement:
    """:class:`Placement` of ``scene`` on ``rm``, cached (a viewer whose camera stands
    still while the light orbits computes it once)."""
    key = (scene.model, scene.camera)
    try:
        hash(key)
    except TypeError:  # a spec built by hand with lists in it
        return Placement.of(scene, rm)
    per_mesh = _PLACEMENTS.setdefault(rm, {})
    found = per_mesh.get(key)
    if found is None:
        if len(per_mesh) >= 64:  # a camera that keeps moving: keep the cache small
            per_mesh.clear()
        found = per_mesh[key] = Placement.of(scene, rm)
    return found


def object_lights(scene: Scene, place: Placement, time: float) -> LightArrays:
    """Lights and viewer of ``scene`` at ``time``, moved into object space."""
    obj = place.obj
    kinds, vecs, colors = [], [], []
    for i, light in enumerate(scene.lights):
        if light.type == "directional" and not np.any(np.asarray(light.direction, np.float64)):
            raise SceneError(f"lights[{i}].direction: must not be zero")
        pos, direction = light_at(light, time)
        if light.type == "point":
            kinds.append(LIGHT_POINT)
            vecs.append(obj.point(pos))
        else:
            kinds.append(LIGHT_DIRECTIONAL)
            vecs.append(-obj.direction(direction))
        colors.append(light.color)
    rs = scene.settings
    model = {"phong": SPEC_PHONG, "blinn": SPEC_BLINN, "none": SPEC_NONE}[rs.specular_model]
    return LightArrays(
        kind=np.array(kinds, np.int64),
        vec=np.array(vecs, np.float64).reshape(-1, 3),
        color=np.array(colors, np.float64).reshape(-1, 3),
        ambient=np.asarray(scene.ambient, np.float64) * (1.0 if rs.ambient_on else 0.0),
        perspective=scene.camera.projection == "perspective",
        eye=place.eye,
        view=place.view,
        diffuse=rs.diffuse_on,
        specular_model=model if rs.specular_on else SPEC_NONE,
    )


@dataclass(frozen=True, eq=False)
class Visibility:
    """The visibility buffer of one frame and the transforms that made it.

    Attributes
    ----------
    face : (H, W) int32, -1 background;  bary : (H, W, 3) float32, valid where
    face >= 0;  depth : (H, W) float32;  rm : RenderMesh;  m : (4, 4) model
    matrix;  mv : (4, 4) model-view matrix (both read-only);  proj :
    camera.Projection;  place : the :class:`Placement` they come from;  lines : the
    :class:`termshade.lines.LinePlan` of a thinned line mode, else None
    """

    face: np.ndarray
    bary: np.ndarray
    depth: np.ndarray
    rm: RenderMesh
    m: np.ndarray
    mv: np.ndarray
    proj: cam.Projection
    place: Placement
    lines: LinePlan | None = None


@dataclass(frozen=True, eq=False)
class Setup:
    """What :func:`render` used to make a frame (``Frame.setup``): the scene as drawn,
    its transforms, camera, lights and prepared mesh.

    Spaces: object space (the mesh's ``positions``) --model--> world space --view-->
    view space (camera at the origin looking down -z) --projection--> clip space
    ``(sx x, sy y, w)``, ``w = -z`` (perspective) or 1, and eye depth ``d = -z`` -->
    screen pixels ``X = (x_c / w + 1) W / 2``, ``Y = (1 - y_c / w) H / 2`` (origin top
    left, y down; pixel (i, j) has its centre at (i + 1/2, j + 1/2)).

    Attributes
    ----------
    scene : Scene
        The scene as rendered: a framed camera framed for this image
        (:func:`termshade.framing.framed`).
    width, height : int
        Image size in pixels.
    pixel_aspect : float
        Displayed height / width of a pixel.
    time : float
        Animation time in seconds.
    mesh : RenderMesh
        The prepared mesh (object space); world space in :attr:`world_positions`,
        :attr:`world_normals`, :attr:`world_face_normals`.
    placement : Placement
        Model and camera in object space (what the kernels use).
    projection : camera.Projection
        View -> clip space: ``perspective``, ``sx``, ``sy``, ``near``, ``far``.

    The matrices (4, 4) float64, read-only, are :attr:`model`, :attr:`view` and
    :attr:`model_view`; :attr:`eye` is the camera position (3,) float64 in world space;
    :attr:`lights` what the shading used at ``time``, :attr:`world_lights` the same
    lights in world space; :attr:`front` the triangles the rasteriser treats as
    front-facing.
    """

    scene: Scene
    width: int
    height: int
    pixel_aspect: float
    time: float
    mesh: RenderMesh
    placement: Placement
    projection: cam.Projection

    @property
    def model(self) -> np.ndarray:
        """(4, 4) float64 model matrix M: object -> world space."""
        return self.placement.m

    @property
    def view(self) -> np.ndarray:
        """(4, 4) float64 view matrix V: world -> view space."""
        return self.placement.v

    @property
    def model_view(self) -> np.ndarray:
        """(4, 4) float64 ``V M``: object -> view space (what the rasteriser uses)."""
        return self.placement.mv

    @property
    def camera(self) -> Camera:
        """The camera as used (framed for this image)."""
        return self.scene.camera

    @property
    def eye(self) -> np.ndarray:
        """(3,) float64 camera position, world space."""
        return np.asarray(self.scene.camera.position, np.float64)

    @cached_property
    def lights(self) -> LightArrays:
        """Lights at ``time`` and the viewer in object space, as the shading used them."""
        return object_lights(self.scene, self.placement, self.time)

    @cached_property
    def world_lights(self) -> tuple[tuple[Light, np.ndarray, np.ndarray], ...]:
        """Each light with its world position and direction ((3,) float64) at ``time``."""
        return tuple((light, *light_at(light, self.time)) for light in self.scene.lights)

    @cached_property
    def world_positions(self) -> np.ndarray:
        """(S, 3) float64 shading vertices in world space."""
        return to_world(self.model, self.mesh.positions)

    @cached_property
    def world_normals(self) -> np.ndarray:
        """(S, 3) float64 unit vertex normals in world space (zero where none)."""
        return normal_to_world(self.model, self.mesh.normals)

    @cached_property
    def world_face_normals(self) -> np.ndarray:
        """(F, 3) float64 unit face (Newell) normals in world space."""
        return normal_to_world(self.model, self.mesh.face_normal)

    @cached_property
    def front(self) -> np.ndarray:
        """(F,) bool: valid triangles front-facing by :mod:`termshade.facing`, the test the
        rasteriser culls with (read-only)."""
        out = self.front_of(np.arange(len(self.mesh.triangles)))
        out.flags.writeable = False
        return out

    def front_of(self, faces: np.ndarray) -> np.ndarray:
        """:attr:`front` of the triangles ``faces`` (N,) int only, (N,) bool."""
        from termshade.plain import raster as plain_raster  # loaded when first asked (30 ms)

        rm, proj = self.mesh, self.projection
        faces = np.asarray(faces, np.int64).reshape(-1)
        used, corners = np.unique(rm.triangles[faces], return_inverse=True)
        view = plain_raster.view_space(rm.positions[used], self.model_view)
        verts = plain_raster.screen_vertices(
            view,
            proj.perspective,
            proj.sx,
            proj.sy,
            proj.near,
            max(self.width, 1),
            max(self.height, 1),
        )
        back = facing.back_faces(
            view, verts.x, verts.y, verts.inside, corners.reshape(-1, 3), proj.perspective
        )
        return ~back & rm.valid[faces]

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World points (N, 3) to screen pixels as the rasteriser maps them.

        Returns
        -------
        xy : (N, 2) float64, pixel coordinates (not snapped; NaN for a point at or
            behind the eye in perspective)
        depth : (N,) float64, eye depth (<= near: behind the camera or too close)
        """
        proj, view, w, h = self.projection, self.view, self.width, self.height
        pts = np.asarray(points, np.float64).reshape(-1, 3)
        v = pts @ view[:3, :3].T + view[:3, 3]
        d = -v[:, 2]
        wc = np.where(d > 0, d, np.nan) if proj.perspective else np.ones(len(d))
        x = (proj.sx * v[:, 0] / wc + 1.0) * 0.5 * w
        y = (1.0 - proj.sy * v[:, 1] / wc) * 0.5 * h
        return np.stack([x, y], axis=1), d


def renderable(width: int, height: int) -> bool:
    """Whether a ``width`` x ``height`` frame is within :data:`MAX_SIDE` a side and
    :data:`MAX_PIXELS` in all."""
    return width <= MAX_SIDE and height <= MAX_SIDE and width * height <= MAX_PIXELS


def setup(
    scene: Scene, width: int, height: int, pixel_aspect: float = 1.0, time: float = 0.0
) -> Setup:
    """The :class:`Setup` of a ``width`` x ``height`` render of ``scene`` at ``time``
    (nothing is rasterised)."""
    mesh = scene_mesh(scene)
    if width < 0 or height < 0:
        raise SceneError(f"image size {width}x{height}: must not be negative")
    if not renderable(width, height):
        # refused before the buffers (about 33 bytes a pixel) are allocated
        raise SceneError(
            f"image size {width}x{height}: too large (at most {MAX_SIDE} "
            f"pixels a side and {MAX_PIXELS} pixels)"
        )
    scene = framed(scene, width, height, pixel_aspect)  # the default camera, for this size
    rm = cached_render_mesh(mesh, scene.model.crease_angle)
    proj = cam.projection(scene.camera, max(width, 1), max(height, 1), pixel_aspect)
    return Setup(scene, width, height, pixel_aspect, time, rm, placement(scene, rm), proj)


def visibility(
    scene: Scene,
    width: int,
    height: int,
    pixel_aspect: float = 1.0,
    *,
    triangles: bool = False,
    counts: np.ndarray | None = None,
    line_spacing: float = SPACING,
) -> Visibility:
    """Rasterise ``scene``: which face each pixel shows, where on it, how deep.

    Parameters
    ----------
    triangles : bool
        Rasterise the triangles even in the line modes ``wire`` and ``cull``.
    counts : ndarray, shape (H, W), int32, optional
        When given, every triangle fragment is counted into it (tests).
    line_spacing : float
        Line modes: a mesh whose edges project much shorter than this (pixel
        widths) draws a lattice about this far apart and its outline instead of
        every edge (:mod:`termshade.lines`); 0 draws every edge.
    """
    return _visibility(
        setup(scene, width, height, pixel_aspect),
        triangles=triangles,
        counts=counts,
        line_spacing=line_spacing,
    )


def triangle_buffer(su: Setup) -> Visibility:
    """The triangles' visibility buffer of ``su`` (in the line modes too)."""
    return _visibility(su, triangles=True)


def _visibility(
    su: Setup,
    *,
    triangles: bool = False,
    counts: np.ndarray | None = None,
    line_spacing: float = SPACING,
) -> Visibility:
    """:func:`visibility` of a :class:`Setup`."""
    width, height, rm, place, proj = su.width, su.height, su.mesh, su.placement, su.projection
    mv = place.mv
    face = np.full((height, width), -1, np.int32)
    bary = np.empty((height, width, 3), np.float32)  # read only where face >= 0
    depth = np.full((height, width), np.inf, np.float32)
    rs = su.scene.settings
    lines = None
    if width and height:
        if rs.mode in LINE_MODES and not triangles:
            lines = _line_frame(rm, rs.mode, mv, proj, place, line_spacing, face, bary, depth)
        else:
            _rasterize(rm, mv, proj, rs.cull, face, bary, depth, counts)
    return Visibility(face, bary, depth, rm, place.m, mv, proj, place, lines)


_LINE_FRAMES: weakref.WeakKeyDictionary[RenderMesh, tuple] = weakref.WeakKeyDictionary()


def _line_frame(
    rm: RenderMesh,
    mode: str,
    mv: np.ndarray,
    proj: cam.Projection,
    place: Placement,
    spacing: float,
    face: np.ndarray,
    bary: np.ndarray,
    depth: np.ndarray,
) -> LinePlan | None:
    """Draw the line mode ``mode`` into ``face`` and ``depth``; the thinned plan or None.

    Lines are unlit, so a frame whose camera and size did not change (the light
    orbits) copies the last one drawn.
    """
    key = (mode, face.shape, float(spacing), proj, mv.tobytes())
    last = _LINE_FRAMES.get(rm)
    if last is not None and last[0] == key:
        face[:], depth[:] = last[1], last[2]
        return last[3]
    front_only = mode == "cull"
    lines = line_plan(rm, mv, proj, face.shape[1], place.eye, place.view, front_only, spacing)
    if lines is None:
        _raster(rm).draw_edges(
            rm.positions,
            rm.triangles,
            wire_edges(rm, front_only),
            mv,
            proj.perspective,
            proj.sx,
            proj.sy,
            proj.near,
            proj.far,
            front_only,
            face,
            depth,
        )
    else:
        _draw_plan(lines, rm, mv, proj, face, bary, depth)
    _LINE_FRAMES[rm] = (key, face.copy(), depth.copy(), lines)
    return lines


def _draw_plan(
    lines: LinePlan,
    rm: RenderMesh,
    mv: np.ndarray,
    proj: cam.Projection,
    face: np.ndarray,
    bary: np.ndarray,
    depth: np.ndarray,
) -> None:
    """Draw a thinned line mode: the outline of the triangles' coverage, then the
    lattice and boundary edges; lattice pixels show the face their edge came from."""
    cover_face = np.full_like(face, -1)
    cover_depth = np.full_like(depth, np.inf)
    impl = _raster(rm)
    _rasterize(rm, mv, proj, False, cover_face, bary, cover_depth)
    line = outline(cover_face >= 0)
    face[line], depth[line] = cover_face[line], cover_depth[line]
    impl.draw_edges(
        lines.positions,
        lines.triangles,
        lines.edges,
        mv,
        proj.perspective,
        proj.sx,
        proj.sy,
        proj.near,
        proj.far,
        False,
        face,
        depth,
    )
    f = len(rm.triangles)
    on_lattice = face >= f
    face[on_lattice] = lines.face[face[on_lattice] - f]


def render(
    scene: Scene,
    width: int | None = None,
    height: int | None = None,
    *,
    time: float = 0.0,
    pixel_aspect: float = 1.0,
    counts: np.ndarray | None = None,
    line_spacing: float = SPACING,
) -> Frame:
    """Render ``scene`` into a :class:`Frame`.

    Parameters
    ----------
    width, height : int, optional
        Image size in pixels; default the scene's ``[image]`` size.
    time : float
        Animation time in seconds (orbiting lights move with it).
    pixel_aspect : float
        Displayed height / width of one pixel (terminal cells: 2.0).
    counts : ndarray, shape (H, W), int32, optional
        When given, every triangle fragment is counted into it (tests).
    line_spacing : float
        See :func:`visibility`.
    """
    width = scene.width if width is None else int(width)
    height = scene.height if height is None else int(height)
    su = setup(scene, width, height, pixel_aspect, time)
    vis = _visibility(su, counts=counts, line_spacing=line_spacing)
    rm, face, rs = vis.rm, vis.face, scene.settings
    model = SHADING_CODES[rs.shading] if rs.mode == "shade" else UNLIT
    lights = su.lights
    materials = MaterialTables(*material_tables(scene.material, rm.materials))
    color = np.empty((height, width, 3), np.float32)
    shade = kernels.module(shading, len(rm.triangles), kernels.PLAIN_MAX_RENDER).shade
    shade(
        face,
        vis.bary,
        model,
        ShadedMesh.of(rm),
        materials,
        lights.table,
        lights.viewer,
        lights.switches,
        np.asarray(rs.background, np.float64),
        color,
    )
    lines = None if vis.lines is None else (vis.lines.drawn, vis.lines.total)
    return Frame(
        color=color,
        mask=face >= 0,
        depth=vis.depth,
        face=face,
        pixel_aspect=pixel_aspect,
        lines=lines,
        bary=None if rs.mode in LINE_MODES else vis.bary,
        setup=su,
    )
