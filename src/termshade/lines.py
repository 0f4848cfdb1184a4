"""Which lines the line modes (``wire``, ``cull``) draw on a mesh too dense for the frame.

A mesh whose edges project shorter than a few pixels draws, as lines, a solid
silhouette: every pixel is on some edge. Then the line modes draw instead

* a *lattice*: the mesh after vertex clustering on an object-space grid whose
  spacing projects to about ``spacing`` pixels (every vertex moves to the mean
  of its grid cube's vertices, edges inside one cube vanish, the edges left
  between two cubes are drawn once), a coarser version of the same surface;
* at full resolution, the boundary edges (one face only), the *feature* edges
  (between two materials, or where the surface folds by more than
  :data:`CREASE` degrees: Tux's eyes, beak and belly) and the *outline*:
  the pixels at the edge of the area the triangles cover (the outer silhouette
  and the holes through the model), so the shape stays exact.

Spaces and units: the grid lives in object space (the space of
``RenderMesh.positions``), anchored at the mesh's bounding sphere, so the
lattice is fixed on the model while the camera orbits or the light moves. Its
cube side is ``2 r / round(2**(k/2))`` for an integer level ``k`` chosen from the
*projected* scale (pixels per object unit at the model's centre, measured in
pixel widths), so it follows the camera distance, the field of view and the
frame size, and changes only when that scale crosses a factor of about 1.4.

Everything here is numpy; the lines are drawn by
:func:`termshade.raster.draw_edges` from the arrays of a :class:`LinePlan`.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from termshade.camera import Projection
from termshade.classcache import dataclass
from termshade.geometry import RenderMesh

#: Default lattice spacing of :func:`plan`, in pixel widths (images).
SPACING = 8.0
#: Lattice spacing on a terminal, in cell widths (:func:`terminal_spacing`).
LATTICE_CELLS = 10.0
#: A mesh is thinned when its lines lie closer than ``THIN_BELOW * spacing`` on
#: screen (:meth:`Topology.spacing`). The lattice comes out denser than its cube
#: side (a surface crossing the grid obliquely steps through cubes a fraction of a
#: side apart), so the spacing asked for is about twice the lines' distance seen.
THIN_BELOW = 0.4
#: Meshes with at most this many edges always draw them all (the lecture's models:
#: a wireframe of a few hundred lines is what is to be seen).
MIN_EDGES = 2000
#: Lattice edges on surface seen more obliquely than this cosine are left out: there
#: the lattice's lines crowd together on screen, and the outline is drawn anyway.
GRAZING = 0.3
#: Lattice edges join cubes whose grid indices differ by at most this many steps
#: in all (1: sharing a face; 2: also an edge; 3 would add the corner diagonals).
JOIN = 2
#: ``wire`` sees the lattice of the far side through the near one: its cubes are
#: this much larger, so the two layers together are about as dense as ``cull``'s one.
WIRE_FACTOR = 2.0
MAX_LEVEL = 40  # grid levels are half octaves: 2**20 cubes a side at most
#: Degrees by which the surface must fold at an edge for a thinned line mode to draw it
#: at full resolution (with the edges between materials: :func:`feature_edges`).
CREASE = 60.0


def terminal_spacing(width: int, cols: int) -> float:
    """Lattice spacing, in pixel widths, of a frame ``width`` pixels wide shown in
    ``cols`` terminal columns: :data:`LATTICE_CELLS` cells."""
    return LATTICE_CELLS * width / max(cols, 1)


def grid_cubes(level: int) -> int:
    """Cubes along a side of the bounding cube at grid ``level``: ``2**(level / 2)``
    rounded, so the lattice changes only when the projected scale crosses a factor
    of about 1.4."""
    return max(int(round(2.0 ** (level / 2.0))), 1)


@dataclass(frozen=True, eq=False)
class Topology:
    """The polygon edges of a mesh, on its file vertices (computed once per mesh).

    Attributes
    ----------
    occ_face, occ_corner : (N,) int64
        Face and corner k of each polygon-edge occurrence (edge k -> k+1).
    occ_edge : (N,) int64
        The undirected edge of each occurrence, 0..n_edges-1, keyed on vertex
        positions (so an edge split by a crease or a patch seam is one edge).
    occ_first : (N,) bool
        The first occurrence (in face order) of its edge.
    uses : (n_edges,) int64
        Occurrences per edge: 1 on a boundary, 2 inside a manifold.
    cross : (F, 3) float64
        ``(P1 - P0) x (P2 - P0)`` of each triangle, object space.
    offset : (F,) float64
        ``P0 . cross``: a point E sees the front of triangle f when
        ``E . cross[f] - offset[f] > 0``.
    boundary : (B,) int64
        The occurrences of boundary edges (edges of one face).
    area : float
        Surface area of the valid triangles, object space.
    feature : (2, K) int64
        The two occurrences of each *feature* edge: an edge of two faces of different
        materials, or where the surface folds by more than :data:`CREASE` degrees.
    """

    occ_face: np.ndarray
    occ_corner: np.ndarray
    occ_edge: np.ndarray
    occ_first: np.ndarray
    uses: np.ndarray
    cross: np.ndarray
    offset: np.ndarray
    boundary: np.ndarray
    area: float
    feature: np.ndarray

    @property
    def n_edges(self) -> int:
        return len(self.uses)

    @classmethod
    def of(cls, rm: RenderMesh) -> Topology:
        tri = rm.triangles
        f = len(tri)
        bit = ((rm.edges[:, None] >> np.arange(3)) & 1).astype(bool)
        occ_face, occ_corner = np.nonzero(bit)
        # weld on position: a file may repeat a vertex (patch seams, split normals)
        _, weld = np.unique(rm.positions, axis=0, return_inverse=True)
        weld = weld.reshape(-1).astype(np.int64)
        a = weld[tri[occ_face, occ_corner]]
        b = weld[tri[occ_face, (occ_corner + 1) % 3]]
        n = np.int64(max(int(weld.max(initial=0)) + 1, 1))
        key = np.minimum(a, b) * n + np.maximum(a, b)
        _, first, occ_edge = np.unique(key, return_index=True, return_inverse=True)
        occ_first = np.zeros(len(key), bool)
        occ_first[first] = True
        p = rm.positions
        p0, p1, p2 = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
        cross = np.cross(p1 - p0, p2 - p0) if f else np.zeros((0, 3))
        occ_edge = occ_edge.reshape(-1).astype(np.int64)
        uses = np.bincount(occ_edge, minlength=len(first)).astype(np.int64)
        return cls(
            occ_face.astype(np.int64),
            occ_corner.astype(np.int64),
            occ_edge,
            occ_first,
            uses,
            cross,
            np.einsum("ij,ij->i", p0, cross),
            np.flatnonzero(uses[occ_edge] == 1),
            0.5 * float(np.linalg.norm(cross[rm.valid], axis=1).sum()),
            feature_edges(occ_edge, occ_face.astype(np.int64), uses, cross, rm.face_material),
        )

    def spacing(self, ppu: float, front_only: bool) -> float:
        """Mean projected distance between the mesh's lines, in pixel widths.

        The lines of a square grid of spacing ``g`` have a length ``2 / g`` per unit
        area; here the edges of the mesh are taken to spread evenly over its mean
        projected area, a quarter of its surface area (Cauchy), which ``wire``
        covers with all edges, ``cull`` with the half that faces the viewer.
        """
        lines = self.n_edges * (0.5 if front_only else 1.0)
        return math.sqrt(2.0 * 0.25 * self.area / max(lines, 1.0)) * ppu


def feature_edges(
    occ_edge: np.ndarray,
    occ_face: np.ndarray,
    uses: np.ndarray,
    cross: np.ndarray,
    material: np.ndarray,
) -> np.ndarray:
    """The two occurrences (2, K) of each edge shared by two faces whose materials
    differ or whose normals (from the triangles' ``cross`` (F, 3)) turn by more than
    :data:`CREASE` degrees: the lines that keep a thinned mesh's features (Tux's eyes
    and beak, the teapot's rim). A face of zero area folds nothing."""
    order = np.argsort(occ_edge, kind="stable")
    start = np.cumsum(uses) - uses  # the edge's first place in ``order``
    two = np.flatnonzero(uses == 2)
    a, b = order[start[two]], order[start[two] + 1]
    fa, fb = occ_face[a], occ_face[b]
    na, nb = cross[fa], cross[fb]
    lengths = np.linalg.norm(na, axis=1) * np.linalg.norm(nb, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.einsum("ij,ij->i", na, nb) / lengths
    folds = (lengths > 0) & (cos < math.cos(math.radians(CREASE)))
    keep = folds | (material[fa] != material[fb])
    return np.stack([a[keep], b[keep]]).astype(np.int64)


@dataclass(frozen=True, eq=False)
class Lattice:
    """The mesh clustered on one grid level, as arrays :func:`draw_edges` takes.

    Attributes
    ----------
    positions : (S + C, 3) float64
        The mesh's positions, then the C cluster points (mean of the cube's vertices).
    triangles : (F + E, 3) int64
        The mesh's triangles, then one degenerate triangle ``(a, b, b)`` per
        lattice edge (draw bit 0: the segment a -> b).
    face : (E,) int64
        A face of the mesh each lattice edge comes from (its colour).
    occ_lattice : (N,) int64
        Lattice edge of each edge occurrence of :class:`Topology`; -1 for an
        edge that joins no two cubes sharing a face.
    joined : (J,) int64
        The occurrences with a lattice edge (``occ_lattice >= 0``).
    normal : (E, 3) float64
        Unit area-weighted normal of the faces along each lattice edge.
    middle : (E, 3) float64
        Midpoint of each lattice edge.
    """

    positions: np.ndarray
    triangles: np.ndarray
    face: np.ndarray
    occ_lattice: np.ndarray
    joined: np.ndarray
    normal: np.ndarray
    middle: np.ndarray

    @property
    def n_edges(self) -> int:
        return len(self.face)

    @classmethod
    def of(cls, rm: RenderMesh, topo: Topology, level: int) -> Lattice:
        cells = grid_cubes(level)
        side = 2.0 * rm.radius / cells
        # grid cube of every shading vertex; the copies of a vertex share one
        ijk = np.floor((rm.positions - (rm.center - rm.radius)) / side).astype(np.int64)
        ijk = np.clip(ijk, 0, cells - 1)
        key = (ijk[:, 0] * cells + ijk[:, 1]) * cells + ijk[:, 2]
        _, first_vertex, cluster = np.unique(key, return_index=True, return_inverse=True)
        cluster = cluster.reshape(-1)
        c = len(first_vertex)
        count = np.bincount(cluster, minlength=c).astype(np.float64)
        sums = np.stack([np.bincount(cluster, rm.positions[:, k], c) for k in range(3)], 1)
        means = sums / np.maximum(count, 1.0)[:, None]
        tri = rm.triangles
        va = tri[topo.occ_face, topo.occ_corner]
        vb = tri[topo.occ_face, (topo.occ_corner + 1) % 3]
        # an edge joins two clusters when its ends lie in cubes sharing a face or an
        # edge (JOIN); corner neighbours would add the diagonals of a triangulated
        # lattice, face neighbours alone leave gaps; edges inside one cube vanish
        steps = np.abs(ijk[va] - ijk[vb]).sum(axis=1)
        joins = (steps >= 1) & (steps <= JOIN)
        ca, cb = cluster[va], cluster[vb]
        pair = np.minimum(ca, cb) * np.int64(max(c, 1)) + np.maximum(ca, cb)
        occ_lattice = np.full(len(ca), -1, np.int64)
        keys, first, inv = np.unique(pair[joins], return_index=True, return_inverse=True)
        inv = inv.reshape(-1)
        occ_lattice[joins] = inv
        lo, hi = keys // max(c, 1), keys % max(c, 1)
        s = len(rm.positions)
        segs = np.stack([s + lo, s + hi, s + hi], axis=1).astype(np.int64)
        face = topo.occ_face[np.flatnonzero(joins)[first]]
        # the surface's direction along each lattice edge: its faces' area-weighted normal
        cross = topo.cross[topo.occ_face[joins]]
        normal = (
            np.stack([np.bincount(inv, cross[:, k], len(keys)) for k in range(3)], 1)
            .astype(np.float64)
            .reshape(-1, 3)
        )
        normal /= np.maximum(np.linalg.norm(normal, axis=1), 1e-300)[:, None]
        return cls(
            np.vstack([rm.positions, means]),
            np.vstack([tri, segs]),
            face,
            occ_lattice,
            np.flatnonzero(joins),
            normal,
            0.5 * (means[lo] + means[hi]),
        )


@dataclass(frozen=True, eq=False)
class LinePlan:
    """What a thinned line mode draws in one frame.

    Attributes
    ----------
    positions, triangles : as :class:`Lattice`
    edges : (F + E,) uint8
        Draw bits for :func:`termshade.raster.draw_edges` (with ``front_only``
        False: the back faces are already left out).
    face : (E,) int64
        Face of the mesh a drawn pixel of lattice edge i shows (triangle F + i).
    drawn : int
        Lines drawn: lattice edges plus boundary edges (the outline comes on top).
    total : int
        Edges of the mesh the mode draws without thinning (in ``cull``, those
        of faces towards the viewer).
    level : int
        Grid level: cube side ``2 r / grid_cubes(level)``.
    """

    positions: np.ndarray
    triangles: np.ndarray
    edges: np.ndarray
    face: np.ndarray
    drawn: int
    total: int
    level: int


_TOPOLOGY: weakref.WeakKeyDictionary[RenderMesh, Topology] = weakref.WeakKeyDictionary()
_LATTICES: weakref.WeakKeyDictionary[RenderMesh, dict[int, Lattice]] = weakref.WeakKeyDictionary()


def topology(rm: RenderMesh) -> Topology:
    """:class:`Topology` of ``rm``, cached."""
    if rm not in _TOPOLOGY:
        _TOPOLOGY[rm] = Topology.of(rm)
    return _TOPOLOGY[rm]


def lattice(rm: RenderMesh, level: int) -> Lattice:
    """:class:`Lattice` of ``rm`` at grid ``level`` (cube side
    ``2 r / grid_cubes(level)``), cached (a few levels per mesh)."""
    per_mesh = _LATTICES.setdefault(rm, {})
    if level not in per_mesh:
        if len(per_mesh) >= 4:
            per_mesh.clear()
        per_mesh[level] = Lattice.of(rm, topology(rm), level)
    return per_mesh[level]


def pixels_per_unit(rm: RenderMesh, mv: np.ndarray, proj: Projection, width: int) -> float:
    """Projected length, in pixel widths, of one object-space unit at the model's centre
    (seen across the line of sight); 0 when that centre is not in front of the camera."""
    a = np.asarray(mv, np.float64)[:3, :3]
    scale, _ = _scale_and_hand(a)
    if not proj.perspective:
        return proj.sx * 0.5 * width * scale
    depth = -float(a[2] @ rm.center + mv[2, 3])
    if not depth > proj.near:
        return 0.0
    return proj.sx * 0.5 * width * scale / depth


def _scale_and_hand(a: np.ndarray) -> tuple[float, float]:
    """Geometric-mean column length of the 3x3 matrix ``a`` and the sign of its
    determinant (taken of the columns scaled to unit length); (0, 1) when a column
    length is zero or overflows (the caller then draws every edge)."""
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow: no thinning
        col = np.linalg.norm(a, axis=0)
    if not np.all(col > 0.0) or not np.all(np.isfinite(col)):
        return 0.0, 1.0
    scale = float(np.exp(np.log(col).mean()))
    return scale, 1.0 if np.linalg.det(a / col) >= 0.0 else -1.0


def grid_level(rm: RenderMesh, ppu: float, spacing: float, factor: float = 1.0) -> int | None:
    """Grid level whose cube side projects nearest to ``factor * spacing`` pixels (in
    log scale), or None when the mesh's lines, on the side facing the viewer, are far
    enough apart to draw them all (the same test for ``wire`` and ``cull``)."""
    topo = topology(rm)
    if spacing <= 0.0 or not ppu > 0.0 or not rm.radius > 0.0 or topo.n_edges <= MIN_EDGES:
        return None
    if topo.spacing(ppu, True) >= THIN_BELOW * spacing:
        return None
    level = round(2.0 * math.log2(2.0 * rm.radius * ppu / (factor * spacing)))
    return min(max(level, 0), MAX_LEVEL)


def front_faces(
    rm: RenderMesh, eye: np.ndarray, view: np.ndarray, perspective: bool, handed: float
) -> np.ndarray:
    """Triangles facing the viewer (the culling test of spec section 5), (F,) bool.

    ``eye`` and ``view`` (towards the viewer) are in object space; ``handed`` is the
    sign of the model-view determinant (a mirroring transform turns faces over).
    """
    topo = topology(rm)
    if perspective:  # (E - P0) . cross
        towards = topo.cross @ np.asarray(eye, np.float64) - topo.offset
    else:
        towards = topo.cross @ np.asarray(view, np.float64)
    return handed * towards > 0.0


def plan(
    rm: RenderMesh,
    mv: np.ndarray,
    proj: Projection,
    width: int,
    eye: np.ndarray,
    view: np.ndarray,
    front_only: bool,
    spacing: float = SPACING,
) -> LinePlan | None:
    """The lines of a line mode when the mesh is too dense for the frame, else None.

    Parameters
    ----------
    rm : RenderMesh
    mv : (4, 4) model-view matrix;  proj : the frame's projection
    width : int
        Frame width in pixels.
    eye : (3,) camera position;  view : (3,) unit vector towards the viewer (both in
        object space, as :class:`termshade.pipeline.Placement`)
    front_only : bool
        ``cull`` mode: only what faces towards the viewer.
    spacing : float
        Lattice spacing in pixel widths; <= 0 never thins.

    Returns
    -------
    LinePlan or None
        None: draw every edge (the mesh's edges are long enough on screen).
    """
    level = grid_level(
        rm, pixels_per_unit(rm, mv, proj, width), spacing, 1.0 if front_only else WIRE_FACTOR
    )
    if level is None:
        return None
    topo, lat = topology(rm), lattice(rm, level)
    _, handed = _scale_and_hand(np.asarray(mv, np.float64)[:3, :3])
    facing = handed * _cosines(lat, eye, view, proj.perspective)
    if front_only:
        front = front_faces(rm, eye, view, proj.perspective, handed)
        pick = topo.boundary[front[topo.occ_face[topo.boundary]]]
        a, b = topo.feature  # a feature edge is seen when one of its faces is
        front_a, front_b = front[topo.occ_face[a]], front[topo.occ_face[b]]
        pick = np.concatenate([pick, np.where(front_a, a, b)[front_a | front_b]])
        seen = np.zeros(lat.n_edges, bool)
        seen[lat.occ_lattice[lat.joined[front[topo.occ_face[lat.joined]]]]] = True
        seen &= facing > GRAZING
        hit = np.zeros(topo.n_edges, bool)
        hit[topo.occ_edge[front[topo.occ_face]]] = True
        total = int(np.count_nonzero(hit))
    else:
        pick = np.concatenate([topo.boundary, topo.feature[0]])
        seen = np.abs(facing) > GRAZING
        total = topo.n_edges
    bits = np.zeros(len(rm.triangles), np.uint8)
    np.bitwise_or.at(bits, topo.occ_face[pick], (1 << topo.occ_corner[pick]).astype(np.uint8))
    edges = np.concatenate([bits, seen.astype(np.uint8)])
    return LinePlan(
        lat.positions,
        lat.triangles,
        edges,
        lat.face,
        int(np.count_nonzero(pick)) + int(np.count_nonzero(seen)),
        total,
        level,
    )


def _cosines(lat: Lattice, eye: np.ndarray, view: np.ndarray, perspective: bool) -> np.ndarray:
    """Cosine between each lattice edge's normal and the direction to the viewer."""
    if not perspective:
        return lat.normal @ view
    to_eye = eye - lat.middle
    return np.einsum("ij,ij->i", lat.normal, to_eye) / np.maximum(
        np.linalg.norm(to_eye, axis=1), 1e-300
    )


def outline(mask: np.ndarray) -> np.ndarray:
    """Pixels of ``mask`` with a 4-neighbour outside it, (H, W) bool; beyond the
    image counts as inside, so a model cut by the frame gets no line along it."""
    m = np.pad(np.asarray(mask, bool), 1, constant_values=True)
    inner = m[:-2, 1:-1] & m[2:, 1:-1] & m[1:-1, :-2] & m[1:-1, 2:]
    return mask & ~inner
