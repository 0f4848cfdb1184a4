"""Follow the numbers: ``termshade explain [MODEL] [--face N | --pixel X,Y]``.

Prints each step of the lecture's computation for one face, or for the
pixel of a rendered image, with its numbers:

1. the face: P1, P2, P3 (world space), n' = (P3 - P2) x (P1 - P2), |n'|,
   n = n' / |n'|, and the back-face test (docs/spec/shading.md §5) -- whether it is culled;
2. where the equation is evaluated, by the shading model in use:
   flat -- once, at the face's centroid with the face normal;
   Gouraud -- at each of the three vertices with its vertex normal, then the
   colours weighted by the pixel's barycentrics;
   Phong -- at the pixel, with the normal interpolated from the vertex
   normals by the barycentrics and renormalised;
   ``--face`` alone evaluates at the centroid (flat shading's evaluation);
3. at each evaluation point: p, n, v and for each light q, cos(theta) = q.n,
   r, r.v, h, n.h and the specular factor S; then the ambient, diffuse and
   specular terms per channel and their sum;
4. the sum, clamped to [0, 1], as 8 bits, and what it becomes on the
   terminal: its luminance, the character of the 10-step ramp and the colour.

The vectors are shown in world space. The terms are computed with the
renderer's own kernel (:func:`termshade.lighting.illuminate`) in object space
(the model matrix is a similarity, so every angle is the same), at the same
points with the same barycentrics, so the printed value of a pixel equals
the rendered pixel (the tests check it to 1e-6 for all three models).

The built-in ``triangle`` is the lecture's worked example. :func:`lecture_scene`
sets the example up as docs/spec/shading.md §3 states it (no normalisation or
rotation, a parallel light travelling along (0, 0, -1), I_a = 0, I_Q = 1,
k c = 1, rho_s = 0); the CLI uses it for ``explain triangle`` unless a scene
file is given, and options such as ``--light`` still apply on top.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from termshade import kernels, lighting, pipeline
from termshade.camera import unit
from termshade.mesh import Material
from termshade.pipeline import Frame, Setup, material_tables, render
from termshade.scene import Light, Scene
from termshade.transform import normal_to_world, to_world


def lecture_scene(scene: Scene) -> Scene:
    """``scene`` set up as the lecture's worked example (docs/spec/shading.md §3)."""
    return replace(
        scene,
        model=replace(
            scene.model,
            normalize=False,
            rotate=(0.0, 0.0, 0.0),
            translate=(0.0, 0.0, 0.0),
            scale=1.0,
        ),
        lights=(Light(type="directional", direction=(0.0, 0.0, -1.0), orbit=False),),
        ambient=(0.0, 0.0, 0.0),
        material=Material(
            color=(1.0, 1.0, 1.0), k=1.0, specular_coefficient=0.0, exponent=scene.material.exponent
        ),
    )


def num(x: float) -> str:
    """A number with up to 4 decimals, trailing zeros dropped (``-0`` is ``0``)."""
    x = float(x)
    if abs(x) < 1e-9:
        return "0"
    if abs(x) < 0.01:
        return f"{x:.4g}"
    text = f"{x:.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def vec(v) -> str:
    return "(" + ", ".join(num(x) for x in np.asarray(v, np.float64).reshape(-1)) + ")"


class _Ctx:
    """Everything about the render that every step needs, from its :class:`Setup`
    (``setup``; without one, the setup of a render of ``scene`` at its ``[image]``
    size at ``time``)."""

    def __init__(self, scene: Scene, time: float, setup: Setup | None = None):
        su = (
            setup
            if setup is not None
            else pipeline.setup(scene, scene.width, scene.height, 1.0, time)
        )
        self.setup = su
        self.scene = su.scene
        self.time = su.time
        self.rm = su.mesh
        self.m = su.model
        self.lights = su.lights
        self.rho, self.rho_s, self.f, self.c = material_tables(
            self.scene.material, self.rm.materials
        )
        self.world_lights = list(su.world_lights)

    def material_row(self, face: int) -> int:
        return int(self.rm.face_material[face]) + 1

    def terms(self, p_obj: np.ndarray, n_obj: np.ndarray, face: int) -> np.ndarray:
        """(3, 3) ambient/diffuse/specular x RGB, by the renderer's kernel."""
        row = self.material_row(face)
        illuminate = kernels.module(lighting).illuminate
        return illuminate(p_obj, n_obj, self.rho[row], self.rho_s[row], self.f[row], self.lights)


def _face_lines(ctx: _Ctx, face: int) -> list[str]:
    rm, m, scene = ctx.rm, ctx.m, ctx.scene
    tri = rm.triangles[face]
    p1, p2, p3 = (to_world(m, rm.positions[k]) for k in tri)
    nprime = np.cross(p3 - p2, p1 - p2)
    length = float(np.linalg.norm(nprime))
    out = [
        f"face {face} (polygon {int(rm.polygon[face])} of the file, vertices "
        f"{', '.join(str(int(rm.vertex[k])) for k in tri)}), world space:",
        f"  P1 = {vec(p1)}",
        f"  P2 = {vec(p2)}",
        f"  P3 = {vec(p3)}",
        f"  n' = (P3 - P2) x (P1 - P2) = {vec(p3 - p2)} x {vec(p1 - p2)} = {vec(nprime)}",
        f"  |n'| = {num(length)}" + (f" = sqrt({length * length:.6g})" if length else ""),
    ]
    if not rm.valid[face]:
        out.append("  degenerate (zero area): skipped by rasterisation and shading")
        return out
    n = nprime / length
    out.append(f"  n = n' / |n'| = {vec(n)}")
    newell = normal_to_world(m, rm.face_normal[face])
    if np.abs(newell - n).max() > 5e-5:
        out.append(f"  face normal of its polygon (Newell, used by flat shading) = {vec(newell)}")
    cam = scene.camera
    assert cam.position is not None, "the setup's camera is framed"
    facing = bool(ctx.setup.front_of(np.array([face]))[0])  # the rasteriser's test (facing)
    if cam.projection == "perspective":
        e = np.asarray(cam.position, np.float64)
        tests = [float((e - p) @ nprime) for p in (p1, p2, p3)]
        out.append(
            "  back-face test (docs/spec/shading.md section 5): (e - P) . n' for P1, P2, "
            f"P3 = {', '.join(num(t) for t in tests)}  (e = {vec(e)})"
        )
    else:
        w = np.subtract(cam.target, cam.position, dtype=np.float64)
        w /= np.linalg.norm(w)
        t = float(-w @ nprime)
        out.append(
            f"  back-face test (docs/spec/shading.md section 5): -w . n' = {num(t)}  (w = {vec(w)})"
        )
    if facing:
        out.append("  -> front-facing: drawn")
    elif scene.settings.cull:
        out.append("  -> back-facing: culled (not drawn)")
    else:
        out.append("  -> back-facing, drawn because culling is off")
    return out


def _point_lines(
    ctx: _Ctx, face: int, p_obj: np.ndarray, n_obj: np.ndarray, indent: str = "  "
) -> tuple[list[str], np.ndarray]:
    """The lighting at one point, and its unclamped (R, G, B) as the kernel sums it."""
    scene, m = ctx.scene, ctx.m
    p = to_world(m, p_obj)
    n = normal_to_world(m, n_obj)
    rs = scene.settings
    out = [f"{indent}p = {vec(p)}", f"{indent}n = {vec(n)}"]
    if scene.camera.projection == "perspective":
        v = unit(np.asarray(scene.camera.position, np.float64) - p)
        out.append(f"{indent}v = normalize(e - p) = {vec(v)}")
    else:
        assert scene.camera.position is not None, "the scene's camera is framed (_Ctx)"
        v = -unit(np.subtract(scene.camera.target, scene.camera.position, dtype=np.float64))
        out.append(f"{indent}v = -w = {vec(v)}")
    row = ctx.material_row(face)
    f = float(ctx.f[row])
    spec = rs.specular_model if rs.specular_on else "none"
    for i, (light, pos, direction) in enumerate(ctx.world_lights):
        tag = f"light {i}" if len(ctx.world_lights) > 1 else "light"
        if light.type == "point":
            q = unit(pos - p)
            out.append(f"{indent}{tag}: point at {vec(pos)};  q = normalize(L - p) = {vec(q)}")
        else:
            q = -unit(direction)
            out.append(
                f"{indent}{tag}: parallel, travelling along {vec(direction)};  q = -d = {vec(q)}"
            )
        qn = float(q @ n)
        deg = math.degrees(math.acos(max(-1.0, min(1.0, qn))))
        out.append(f"{indent}  cos(theta) = q . n = {num(qn)} = cos {num(deg)} deg")
        r = 2.0 * qn * n - q
        out.append(f"{indent}  r = 2 (q . n) n - q = {vec(r)};  r . v = {num(r @ v)}")
        hsum = q + v
        h = unit(hsum)
        out.append(f"{indent}  h = normalize(q + v) = {vec(h)};  n . h = {num(h @ n)}")
        if qn <= 0:
            out.append(f"{indent}  q . n <= 0: the side is turned away, no diffuse, S = 0")
        elif spec == "phong":
            s = max(float(r @ v), 0.0) ** f
            out.append(
                f"{indent}  S = max(r . v, 0)^f = {num(max(float(r @ v), 0))}^{num(f)}"
                f" = {num(s)}  (Phong)"
            )
        elif spec == "blinn":
            s = max(float(h @ n), 0.0) ** f if np.linalg.norm(hsum) > 0 else 0.0
            out.append(
                f"{indent}  S = max(n . h, 0)^f = {num(max(float(h @ n), 0))}^{num(f)}"
                f" = {num(s)}  (Blinn)"
            )
        else:
            out.append(f"{indent}  S = 0 (specular term off)")
    t = ctx.terms(p_obj, n_obj, face)
    rho = ctx.rho[row]
    out.append(
        f"{indent}material: k c = {vec(rho)}, rho_s = {num(ctx.rho_s[row])}, f = {num(f)};"
        f"  I_a = {vec(scene.ambient)}"
        + ("" if rs.ambient_on else " (ambient off)")
        + ("" if rs.diffuse_on else "; diffuse off")
    )
    out.append(f"{indent}{'':28}{'R':>8}{'G':>8}{'B':>8}")
    for label, k in (
        ("ambient   I_a k c", 0),
        ("diffuse   I_Q k c max(q.n,0)", 1),
        ("specular  I_Q rho_s S", 2),
    ):
        out.append(f"{indent}{label:<28}" + "".join(f" {num(x):>7}" for x in t[k]))
    total = t[0] + t[1] + t[2]
    out.append(f"{indent}{'sum':<28}" + "".join(f" {num(x):>7}" for x in total))
    return out, total


def palette_line(rgb8: np.ndarray) -> str:
    """How 256- and 16-colour terminals draw the colour ``rgb8`` (3,) uint8: the palette
    colours of an 8x8 patch of it as :func:`termshade.output.palette.quantize` dithers
    it (terminal colour numbers, with their share of the 64 pixels)."""
    from termshade.output.palette import FIRST_CODE, XTERM16, XTERM256, quantize

    parts = []
    for palette, depth in ((XTERM256, 256), (XTERM16, 16)):
        index = quantize(np.full((8, 8, 3), rgb8, np.uint8), palette)
        codes, counts = np.unique(index, return_counts=True)
        first = FIRST_CODE[palette.name]
        shares = [f"{int(c) + first} ({int(n)}/64)" for c, n in zip(codes, counts, strict=True)]
        parts.append(f"in {depth} colours as {' and '.join(shares)}")
    return "drawn " + "; ".join(parts) + " (an 8x8 patch, ordered dither)"


def _result_lines(
    value: np.ndarray, rendered: np.ndarray | None = None, covered: bool = True
) -> list[str]:
    from termshade.output.cells import RAMP_10, luminance, ramp_indices, to_rgb8

    v32 = np.asarray(value, np.float32)
    clamped = np.clip(v32, 0.0, 1.0)
    rgb8 = to_rgb8(v32[None, None])[0, 0]
    y = float(luminance(v32[None])[0])
    ch = RAMP_10[int(ramp_indices(np.array([y]), len(RAMP_10))[0])]
    out = [
        f"I (unclamped) = {vec(v32)}",
        f"clamped to [0, 1] = {vec(clamped)}",
        f"8 bit: round(255 I) = ({', '.join(str(int(c)) for c in rgb8)}) = "
        f"#{''.join(f'{int(c):02x}' for c in rgb8)}",
        palette_line(rgb8),
        f"luminance Y = 0.2126 R + 0.7152 G + 0.0722 B = {num(y)}"
        + (
            f" -> character '{ch}' of the ramp \"{RAMP_10}\""
            if covered
            else " -> a blank: text draws no character where no face is"
        ),
    ]
    if rendered is not None:
        out.append(
            f"rendered pixel = {vec(rendered)}  (difference "
            f"{float(np.abs(np.asarray(rendered, np.float64) - v32).max()):.1e})"
        )
    return out


def _header(scene: Scene, time: float) -> list[str]:
    rs = scene.settings
    return [
        f"model {pipeline.scene_mesh(scene).name}: {rs.mode} mode, {rs.shading} shading, "
        f"specular {rs.specular_model if rs.specular_on else 'off'}, time {num(time)} s"
    ]


def explain_face(scene: Scene, face: int, *, time: float = 0.0) -> tuple[str, np.ndarray]:
    """The steps for ``face``, evaluated at its centroid with its face normal.

    Returns the text and the unclamped colour (what flat shading gives every
    pixel of the face). A framed camera is framed for the scene's ``[image]`` size.
    """
    ctx = _Ctx(scene, time)
    scene = ctx.scene
    nf = len(ctx.rm.triangles)
    if not 0 <= face < nf:
        raise IndexError(f"face {face}: the mesh has faces 0 to {nf - 1}")
    lines = _header(scene, time) + _face_lines(ctx, face)
    value = np.zeros(3)
    if ctx.rm.valid[face]:
        lines.append(_face_evaluation(scene.settings.shading))
        pl, value = _point_lines(ctx, face, ctx.rm.face_centroid[face], ctx.rm.face_normal[face])
        lines += pl + _result_lines(value)
    return "\n".join(lines) + "\n", value


def _face_evaluation(shading: str) -> str:
    """The line before a face's numbers: where they are evaluated, and what the scene's
    shading model draws with them."""
    where = "evaluated once at the face's centroid with the face normal"
    if shading == "flat":
        return f"{where} (flat shading: the whole face in this colour):"
    return (
        f"{where}: the colour flat shading would give the whole face; {shading} shading "
        "evaluates each pixel (--pixel X,Y shows one):"
    )


def explain_pixel(
    scene: Scene,
    x: int,
    y: int,
    width: int,
    height: int,
    *,
    time: float = 0.0,
    pixel_aspect: float = 1.0,
) -> tuple[str, np.ndarray, int]:
    """The steps for pixel (x, y) of a ``width`` x ``height`` render (rendered here;
    :func:`explain_frame_pixel` explains a pixel of a frame already rendered).

    Returns the text, the computed unclamped colour and the face (-1: background).
    """
    if not (0 <= x < width and 0 <= y < height):
        raise IndexError(f"pixel {x},{y}: outside the {width}x{height} image")
    frame = render(scene, width, height, time=time, pixel_aspect=pixel_aspect)
    return explain_frame_pixel(frame, x, y)


def explain_frame_pixel(frame: Frame, x: int, y: int) -> tuple[str, np.ndarray, int]:
    """The steps for pixel (x, y) of ``frame``, a frame of :func:`termshade.render`.

    The face and the barycentric weights are the frame's visibility buffer
    (``Frame.face``, ``Frame.bary``), the camera, lights and time its
    ``Frame.setup``: nothing is rasterised again.

    Returns the text, the computed unclamped colour and the face (-1: background).
    """
    width, height = frame.width, frame.height
    if not (0 <= x < width and 0 <= y < height):
        raise IndexError(f"pixel {x},{y}: outside the {width}x{height} image")
    if frame.setup is None:
        raise ValueError("explain: the frame has no setup (not made by termshade.render)")
    su = frame.setup
    scene, time = su.scene, su.time
    rendered = frame.color[y, x]
    lines = _header(scene, time) + [
        f"pixel ({x}, {y}) of a {width}x{height} image (centre at ({x + 0.5}, {y + 0.5}))"
    ]
    if scene.settings.mode != "shade":
        lines.append(f"{scene.settings.mode} mode draws without lighting")
        return (
            "\n".join(lines + _result_lines(rendered, rendered, bool(frame.mask[y, x]))) + "\n",
            rendered,
            int(frame.face[y, x]),
        )
    face = int(frame.face[y, x])
    if face < 0:
        bg = np.asarray(scene.settings.background, np.float64)
        lines.append("no face covers this pixel: background")
        return "\n".join(lines + _result_lines(bg, rendered, covered=False)) + "\n", bg, -1
    ctx = _Ctx(scene, time, su)
    rm = ctx.rm
    lines += _face_lines(ctx, face)
    assert frame.bary is not None, "a frame rendered here has its visibility buffer"
    b = frame.bary[y, x].astype(np.float64)  # the renderer's float32 weights, exactly
    tri = rm.triangles[face]
    shading = scene.settings.shading
    lines.append(f"barycentric weights (perspective-correct) b1, b2, b3 = {vec(b)}")
    if shading == "flat":
        lines.append("flat shading: evaluated once at the face's centroid with the face normal")
        pl, value = _point_lines(ctx, face, rm.face_centroid[face], rm.face_normal[face])
        lines += pl
    elif shading == "gouraud":
        lines.append(
            "Gouraud shading: evaluated at each vertex with its vertex normal, "
            "the colours then weighted by b1, b2, b3"
        )
        colours = []
        for k, sv in enumerate(tri):
            normal = normal_to_world(ctx.m, rm.normals[sv])
            lines.append(f"  vertex P{k + 1} (vertex normal {vec(normal)}):")
            pl, c = _point_lines(ctx, face, rm.positions[sv], rm.normals[sv], indent="    ")
            lines += pl
            colours.append(c)
        value = b[0] * colours[0] + b[1] * colours[1] + b[2] * colours[2]
        lines.append(
            "  I = b1 I(P1) + b2 I(P2) + b3 I(P3) = "
            + " + ".join(f"{num(b[k])} {vec(colours[k])}" for k in range(3))
        )
    else:
        p = b @ rm.positions[tri]
        n_interp = b @ rm.normals[tri]
        length = float(np.linalg.norm(n_interp))
        n = n_interp / length if length > 0 else n_interp
        nw = [normal_to_world(ctx.m, rm.normals[sv]) for sv in tri]
        lines.append("Phong shading: position and normal interpolated, the normal renormalised")
        lines.append(f"  vertex normals n1, n2, n3 = {vec(nw[0])}, {vec(nw[1])}, {vec(nw[2])}")
        sw = b[0] * nw[0] + b[1] * nw[1] + b[2] * nw[2]
        lines.append(
            f"  b1 n1 + b2 n2 + b3 n3 = {vec(sw)}, length {num(float(np.linalg.norm(sw)))}"
            f" -> n = {vec(unit(sw))}"
        )
        pl, value = _point_lines(ctx, face, p, n)
        lines += pl
    lines += _result_lines(value, rendered)
    return "\n".join(lines) + "\n", value, face
