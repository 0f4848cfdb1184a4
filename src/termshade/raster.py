"""Rasterisation: triangles into a visibility buffer, and lines.

Spaces: vertices arrive in object space with the model-view matrix; the
kernels transform them to view space (camera at the origin looking down -z),
then to clip space ``(x_c, y_c, w)`` and eye depth ``d = -z_view``, then to
screen pixels (origin top left, y down).

Triangle rules (docs/spec/shading.md §5 and §6):

- back faces are culled with the lighting test, viewer in place of light:
  ``(e - P) . n' <= 0`` (perspective) or ``-w . n' <= 0`` (orthographic),
  evaluated as :mod:`termshade.facing` says (on the snapped screen corners
  when all are inside, else in view space);
- triangles crossing the near plane ``d = near`` (or a guard band far outside
  the image) are clipped in clip space, never dropped;
- vertex positions are snapped to 1/256 pixel and edge functions evaluated in
  exact integer arithmetic at pixel centres; the top-left rule decides pixels
  on an edge, so triangles sharing an edge cover each pixel once;
- barycentric weights are perspective-correct and expressed on the original
  (unclipped) triangle; the nearest fragment wins, the first on a tie.

The output is a visibility buffer (face index, barycentrics, depth per
pixel); :mod:`termshade.shading` turns it into colours.
"""

from __future__ import annotations

import math

import numpy as np

from termshade import facing
from termshade.jit import njit

SUB_BITS = 8
SUB = 1 << SUB_BITS  # sub-pixel steps per pixel
HALF = SUB // 2
GUARD = float(1 << 21)  # pixels: larger screen coordinates are clipped away


@njit(cache=True)
def to_view(positions, mv):
    """Object-space points to view space: ``mv[:3, :3] @ p + mv[:3, 3]``, (S, 3)."""
    n = positions.shape[0]
    out = np.empty((n, 3))
    for i in range(n):
        x, y, z = positions[i, 0], positions[i, 1], positions[i, 2]
        for r in range(3):
            out[i, r] = mv[r, 0] * x + mv[r, 1] * y + mv[r, 2] * z + mv[r, 3]
    return out


@njit(cache=True, inline="always")
def _clip_coords(x, y, z, perspective, sx, sy):
    """View-space point to (x_c, y_c, w, d)."""
    d = -z
    w = d if perspective else 1.0
    return sx * x, sy * y, w, d


@njit(cache=True, inline="always")
def _fixed(v):
    return np.int64(math.floor(v * SUB + 0.5))


# The front-face test of termshade.facing, compiled inline: numbers, not the view
# array (see rasterize's notes).
_is_back = njit(cache=True, inline="always")(facing.view_back)
_screen_back = njit(cache=True, inline="always")(facing.screen_back)


@njit(cache=True, inline="always")
def _snap(xc, yc, w, d, near, gx, half_w, half_h):
    """A clip-space vertex on screen: (inside, x, y, 1/w) with x, y fixed point; outside
    (behind the near plane or beyond the guard band ``|x_c|, |y_c| <= gx w``) gives
    (False, 0, 0, -1): the triangles using it are clipped."""
    if d < near or abs(xc) > gx * w or abs(yc) > gx * w:
        return False, np.int64(0), np.int64(0), -1.0
    inv_w = 1.0 / w
    return True, _fixed((xc * inv_w + 1.0) * half_w), _fixed((1.0 - yc * inv_w) * half_h), inv_w


@njit(cache=True, inline="always")
def _centre_box(x0, y0, x1, y1, x2, y2, width, height):
    """Pixels (i_min, i_max, j_min, j_max) whose centres lie in the bounding box of the
    fixed-point triangle, clamped to the image; empty when i_min > i_max or j_min > j_max."""
    return (
        max(0, _first_centre(min(x0, x1, x2))),
        min(width - 1, _last_centre(max(x0, x1, x2))),
        max(0, _first_centre(min(y0, y1, y2))),
        min(height - 1, _last_centre(max(y0, y1, y2))),
    )


@njit(cache=True, inline="always")
def _first_centre(a):
    """Index of the first pixel whose centre is at or after fixed-point a (ceil)."""
    return -((HALF - a) >> SUB_BITS)  # an arithmetic shift floors, unlike a division


@njit(cache=True, inline="always")
def _last_centre(a):
    """Index of the last pixel whose centre is at or before fixed-point a (floor)."""
    return (a - HALF) >> SUB_BITS


@njit(cache=True)
def _plane(poly, k, p, near, guard):
    """Signed distance of polygon vertex k to clip plane p (>= 0 inside)."""
    xc, yc, w, d = poly[k, 0], poly[k, 1], poly[k, 2], poly[k, 3]
    if p == 0:
        return d - near
    if p == 1:
        return guard * w - xc
    if p == 2:
        return guard * w + xc
    if p == 3:
        return guard * w - yc
    return guard * w + yc


@njit(cache=True)
def _clip_polygon(poly, n, near, guard, perspective):
    """Sutherland-Hodgman against the near plane and the guard band.

    poly : (16, 7) rows (x_c, y_c, w, d, b0, b1, b2); returns (poly, n).
    Intersections are computed from the inside vertex towards the outside
    one, so an edge shared by two triangles is cut at the same point. A
    point cut at the near plane gets its depth (and perspective w) set to
    ``near`` exactly: interpolating towards a vertex far behind the camera
    can cancel it to 0; a point cut at a guard plane keeps them at ``near`` or
    more for the same reason (vertices 1e100 away cancel there too).
    """
    for p in range(5):
        out = np.empty_like(poly)
        m = 0
        for k in range(n):
            a, b = k, (k + 1) % n
            da, db = _plane(poly, a, p, near, guard), _plane(poly, b, p, near, guard)
            if da >= 0.0:
                out[m] = poly[a]
                m += 1
            if (da >= 0.0) != (db >= 0.0):
                ins, outs, di, do = (a, b, da, db) if da >= 0.0 else (b, a, db, da)
                t = di / (di - do)
                out[m] = poly[ins] + t * (poly[outs] - poly[ins])
                if p == 0:
                    out[m, 3] = near
                    if perspective:
                        out[m, 2] = near
                else:  # a guard-band cut stays in front: the same cancellation
                    out[m, 3] = max(out[m, 3], near)
                    if perspective:
                        out[m, 2] = max(out[m, 2], near)
                m += 1
        poly, n = out, m
        if n < 3:
            return poly, 0
    return poly, n


@njit(cache=True)
def rasterize(
    positions,
    triangles,
    valid,
    mv,
    perspective,
    sx,
    sy,
    near,
    far,
    cull,
    face_buf,
    bary_buf,
    depth_buf,
    counts,
):
    """Draw triangles into the visibility buffer.

    Parameters
    ----------
    positions : ndarray, shape (S, 3), float64
        Object-space vertex positions.
    triangles : ndarray, shape (F, 3), int64
    valid : ndarray, shape (F,), bool
        False for degenerate faces, which are skipped.
    mv : ndarray, shape (4, 4), float64
        Model-view matrix.
    perspective : bool
    sx, sy, near, far : float
        Projection (see :class:`termshade.camera.Projection`).
    cull : bool
        Skip back-facing triangles.
    face_buf : ndarray, shape (H, W), int32
        In: -1; out: index of the visible face.
    bary_buf : ndarray, shape (H, W, 3), float32
        Out: perspective-correct barycentrics on that face.
    depth_buf : ndarray, shape (H, W), float32
        In: +inf; out: eye depth of the visible fragment.
    counts : ndarray, shape (H, W) or (0, 0), int32
        When not empty, counts every fragment, written or not (for tests).

    Notes
    -----
    One function on purpose: numba keeps a reference count on every array
    passed to a helper, even an inlined one, a cost per triangle; the helpers
    called here take scalars only.
    """
    height, width = face_buf.shape
    counting = counts.shape[0] > 0
    view = to_view(positions, mv)
    nv = view.shape[0]
    # per vertex, packed in one row so a triangle's gathers touch few cache lines:
    # fixed-point screen x, y (exact in float64), 1/w, eye depth; 1/w = -1 marks a
    # vertex behind the near plane or outside the guard band (clip the triangle)
    scr = np.empty((nv, 4))
    scr_i = scr.view(np.int64)  # columns 0 and 1 hold int64 fixed point
    gx = GUARD / max(width, height)
    half_w, half_h = 0.5 * width, 0.5 * height
    for i in range(nv):
        xc, yc, w, d = _clip_coords(view[i, 0], view[i, 1], view[i, 2], perspective, sx, sy)
        scr[i, 3] = d
        inside, fx, fy, scr[i, 2] = _snap(xc, yc, w, d, near, gx, half_w, half_h)
        if inside:
            scr_i[i, 0], scr_i[i, 1] = fx, fy
    eye3 = np.eye(3)
    B = np.empty((3, 3))  # barycentrics of a clipped sub-triangle's corners on its face
    poly = np.empty((16, 7))
    clipped = poly
    for f in range(triangles.shape[0]):
        if not valid[f]:
            continue
        # unsigned indices: numba then omits the negative-index wraparound on each access
        i0, i1, i2 = (
            np.uint64(triangles[f, 0]),
            np.uint64(triangles[f, 1]),
            np.uint64(triangles[f, 2]),
        )
        iw0, iw1, iw2 = scr[i0, 2], scr[i1, 2], scr[i2, 2]
        x0 = y0 = x1 = y1 = x2 = y2 = np.int64(0)
        i_min = i_max = j_min = j_max = 0
        d0 = d1 = d2 = 0.0
        was_clipped = not (iw0 > 0.0 and iw1 > 0.0 and iw2 > 0.0)
        n_tri = 1
        if not was_clipped:
            x0, y0 = scr_i[i0, 0], scr_i[i0, 1]
            x1, y1 = scr_i[i1, 0], scr_i[i1, 1]
            x2, y2 = scr_i[i2, 0], scr_i[i2, 1]
            # every corner inside: the signed screen area decides (termshade.facing)
            if cull and _screen_back(x0, y0, x1, y1, x2, y2):
                continue
            i_min, i_max, j_min, j_max = _centre_box(x0, y0, x1, y1, x2, y2, width, height)
            if i_min > i_max or j_min > j_max:
                continue  # most triangles of a dense mesh span no pixel centre
            d0, d1, d2 = scr[i0, 3], scr[i1, 3], scr[i2, 3]
            if d0 > far and d1 > far and d2 > far:
                continue
        else:
            if cull and _is_back(
                view[i0, 0],
                view[i0, 1],
                view[i0, 2],
                view[i1, 0],
                view[i1, 1],
                view[i1, 2],
                view[i2, 0],
                view[i2, 1],
                view[i2, 2],
                perspective,
            ):
                continue
            for k in range(3):
                v = triangles[f, k]
                xc, yc, w, d = _clip_coords(view[v, 0], view[v, 1], view[v, 2], perspective, sx, sy)
                poly[k, 0], poly[k, 1], poly[k, 2], poly[k, 3] = xc, yc, w, d
                poly[k, 4], poly[k, 5], poly[k, 6] = eye3[k, 0], eye3[k, 1], eye3[k, 2]
            clipped, n = _clip_polygon(poly, 3, near, gx, perspective)
            n_tri = n - 2 if n >= 3 else 0
        for t in range(n_tri):
            if was_clipped:  # fan triangle (0, t + 1, t + 2) of the clipped polygon
                for k in range(3):
                    c = 0 if k == 0 else t + k
                    w = clipped[c, 2]
                    # inside the guard band, as the clip made it in exact arithmetic
                    nx = min(max(clipped[c, 0] / w, -gx), gx)
                    ny = min(max(clipped[c, 1] / w, -gx), gx)
                    xf = _fixed((nx + 1.0) * 0.5 * width)
                    yf = _fixed((1.0 - ny) * 0.5 * height)
                    if k == 0:
                        x0, y0, iw0, d0 = xf, yf, 1.0 / w, clipped[c, 3]
                    elif k == 1:
                        x1, y1, iw1, d1 = xf, yf, 1.0 / w, clipped[c, 3]
                    else:
                        x2, y2, iw2, d2 = xf, yf, 1.0 / w, clipped[c, 3]
                    B[k, 0], B[k, 1], B[k, 2] = clipped[c, 4], clipped[c, 5], clipped[c, 6]
                i_min, i_max, j_min, j_max = _centre_box(x0, y0, x1, y1, x2, y2, width, height)
                if i_min > i_max or j_min > j_max:
                    continue
            # --- one screen triangle: (x, y) fixed point, iw = 1/w, d = eye depth ---
            area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0)
            if area == 0:
                continue
            c1, c2 = 1, 2
            ax1, ay1, ax2, ay2, aw1, aw2, ad1, ad2 = x1, y1, x2, y2, iw1, iw2, d1, d2
            if area < 0:  # make the edge functions positive inside
                ax1, ay1, ax2, ay2, aw1, aw2, ad1, ad2 = x2, y2, x1, y1, iw2, iw1, d2, d1
                c1, c2, area = 2, 1, -area
            # edge k is opposite vertex k: e0 = E(v1, v2), e1 = E(v2, v0), e2 = E(v0, v1),
            # E(a, b, p) = (b - a) x (p - a), exact in int64 at pixel centres
            px, py = i_min * SUB + HALF, j_min * SUB + HALF
            r0, bias0, dx0, dy0 = _edge(ax1, ay1, ax2, ay2, px, py)
            r1, bias1, dx1, dy1 = _edge(ax2, ay2, x0, y0, px, py)
            r2, bias2, dx2, dy2 = _edge(x0, y0, ax1, ay1, px, py)
            if (
                i_min == i_max
                and j_min == j_max
                and not ((r0 + bias0) >= 0 and (r1 + bias1) >= 0 and (r2 + bias2) >= 0)
            ):
                continue  # the common case in a dense mesh: one candidate pixel, missed
            inv_area = 1.0 / area
            for j in range(j_min, j_max + 1):
                e0, e1, e2 = r0, r1, r2
                for i in range(i_min, i_max + 1):
                    if (e0 + bias0) >= 0 and (e1 + bias1) >= 0 and (e2 + bias2) >= 0:
                        # perspective-correct weights: screen weights / w, renormalised
                        q0 = e0 * inv_area * iw0
                        q1 = e1 * inv_area * aw1
                        q2 = e2 * inv_area * aw2
                        inv_s = 1.0 / (q0 + q1 + q2)
                        b0, b1, b2 = q0 * inv_s, q1 * inv_s, q2 * inv_s
                        # compared as stored (float32): an equal later fragment never wins
                        depth = np.float32(b0 * d0 + b1 * ad1 + b2 * ad2)
                        if depth <= far:
                            if counting:
                                counts[j, i] += 1
                            if depth < depth_buf[j, i]:
                                depth_buf[j, i] = depth
                                face_buf[j, i] = f
                                if was_clipped:
                                    for k in range(3):
                                        bary_buf[j, i, k] = (
                                            b0 * B[0, k] + b1 * B[c1, k] + b2 * B[c2, k]
                                        )
                                else:
                                    bary_buf[j, i, 0] = b0
                                    bary_buf[j, i, c1] = b1
                                    bary_buf[j, i, c2] = b2
                    e0 -= dy0 * SUB
                    e1 -= dy1 * SUB
                    e2 -= dy2 * SUB
                r0 += dx0 * SUB
                r1 += dx1 * SUB
                r2 += dx2 * SUB


@njit(cache=True, inline="always")
def _edge(ax, ay, bx, by, px, py):
    """Edge function E(a, b, p), its top-left bias and (dx, dy) = b - a.

    Top-left rule (y down, positive area): a top edge has dy == 0 and dx > 0,
    a left edge dy < 0; a pixel centre exactly on any other edge is outside
    (bias -1). Written without branches.
    """
    dx, dy = bx - ax, by - ay
    bias = np.int64((dy < 0) | ((dy == 0) & (dx > 0))) - 1
    return dx * (py - ay) - dy * (px - ax), bias, dx, dy


@njit(cache=True, inline="always")
def _segment_span(x0, y0, x1, y1, width, height):
    """Liang-Barsky: the part (t0, t1) of the segment a -> b inside the image
    rectangle [0, width) x [0, height) in pixels; t0 > t1 when none is."""
    t0, t1 = 0.0, 1.0
    if 0.0 <= x0 < width and 0.0 <= x1 < width and 0.0 <= y0 < height and 0.0 <= y1 < height:
        return t0, t1
    ddx, ddy = x1 - x0, y1 - y0
    for p, q in ((-ddx, x0), (ddx, width - x0), (-ddy, y0), (ddy, height - y0)):
        if p == 0.0:
            if q < 0.0:
                return 1.0, 0.0
        else:
            t = q / p
            if p < 0.0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
    return t0, t1


@njit(cache=True, inline="always")
def _screen(x, y, z, perspective, sx, sy, width, height):
    """View-space point (in front of the near plane) to screen pixels (x, y, depth)."""
    xc, yc, w, d = _clip_coords(x, y, z, perspective, sx, sy)
    return (xc / w + 1.0) * 0.5 * width, (1.0 - yc / w) * 0.5 * height, d


@njit(cache=True)
def draw_edges(
    positions, triangles, edges, mv, perspective, sx, sy, near, far, front_only, face_buf, depth_buf
):
    """Draw polygon edges as 1-pixel lines (render modes ``wire`` and ``cull``).

    Parameters
    ----------
    edges : ndarray, shape (F,), uint8
        Bit k: draw the edge from corner k to corner k+1 of triangle F (a
        polygon edge, not a diagonal; see :func:`termshade.geometry.edge_owners`
        for drawing each shared edge once).
    front_only : bool
        Only edges of front-facing triangles (``cull`` mode).
    face_buf, depth_buf
        As in :func:`rasterize`; there is no hidden-line removal, the depth
        only decides which face's colour a pixel shows.
    """
    height, width = face_buf.shape
    view = to_view(positions, mv)
    nv = view.shape[0]
    scr = np.empty((nv, 3))
    # cull: the fixed-point corners and whether they are inside, as rasterize has them
    fix = np.zeros((nv if front_only else 0, 2), np.int64)
    inside = np.zeros(nv if front_only else 0, np.bool_)
    gx = GUARD / max(width, height)
    for i in range(nv):
        if front_only:
            xc, yc, w, d = _clip_coords(view[i, 0], view[i, 1], view[i, 2], perspective, sx, sy)
            inside[i], fix[i, 0], fix[i, 1], _ = _snap(
                xc, yc, w, d, near, gx, 0.5 * width, 0.5 * height
            )
        if -view[i, 2] >= near:
            scr[i, 0], scr[i, 1], scr[i, 2] = _screen(
                view[i, 0], view[i, 1], view[i, 2], perspective, sx, sy, width, height
            )
        else:
            scr[i, 2] = -1.0  # behind the near plane: clip the segment in view space
    # One function on purpose, like rasterize: array arguments of a helper cost a
    # reference count per call, per edge here.
    for f in range(triangles.shape[0]):
        bits = edges[f]
        if bits == 0:
            continue
        if front_only:  # the test of rasterize (termshade.facing)
            i0, i1, i2 = triangles[f, 0], triangles[f, 1], triangles[f, 2]
            if inside[i0] and inside[i1] and inside[i2]:
                back = _screen_back(
                    fix[i0, 0], fix[i0, 1], fix[i1, 0], fix[i1, 1], fix[i2, 0], fix[i2, 1]
                )
            else:
                back = _is_back(
                    view[i0, 0],
                    view[i0, 1],
                    view[i0, 2],
                    view[i1, 0],
                    view[i1, 1],
                    view[i1, 2],
                    view[i2, 0],
                    view[i2, 1],
                    view[i2, 2],
                    perspective,
                )
            if back:
                continue
        for k in range(3):
            if not (bits >> k) & 1:
                continue
            u, w = triangles[f, k], triangles[f, (k + 1) % 3]
            if scr[u, 2] > 0.0 and scr[w, 2] > 0.0:
                x0, y0, da, x1, y1, db = (
                    scr[u, 0],
                    scr[u, 1],
                    scr[u, 2],
                    scr[w, 0],
                    scr[w, 1],
                    scr[w, 2],
                )
            else:
                ax, ay, az = view[u, 0], view[u, 1], view[u, 2]
                bx, by, bz = view[w, 0], view[w, 1], view[w, 2]
                ea, eb = -az - near, -bz - near
                if ea < 0.0 and eb < 0.0:
                    continue
                if ea < 0.0:
                    t = eb / (eb - ea)
                    ax, ay, az = bx + t * (ax - bx), by + t * (ay - by), -near
                elif eb < 0.0:  # exactly on the plane (the interpolation can cancel)
                    t = ea / (ea - eb)
                    bx, by, bz = ax + t * (bx - ax), ay + t * (by - ay), -near
                x0, y0, da = _screen(ax, ay, az, perspective, sx, sy, width, height)
                x1, y1, db = _screen(bx, by, bz, perspective, sx, sy, width, height)
            # DDA between the two screen points (pixels), eye depths da, db > 0
            t0, t1 = _segment_span(x0, y0, x1, y1, width, height)
            if t0 > t1:
                continue
            ddx, ddy = x1 - x0, y1 - y0
            steps = int(max(abs(ddx), abs(ddy)) * (t1 - t0)) + 1
            ida, idb = 1.0 / da, 1.0 / db
            dt = (t1 - t0) / steps
            for st in range(steps + 1):
                t = t0 + dt * st
                i = int(math.floor(x0 + t * ddx))
                j = int(math.floor(y0 + t * ddy))
                if i < 0 or j < 0 or i >= width or j >= height:
                    continue
                # 1/depth is linear in screen space under perspective
                depth = np.float32(
                    1.0 / ((1.0 - t) * ida + t * idb) if perspective else (1.0 - t) * da + t * db
                )
                if depth <= far and depth < depth_buf[j, i]:
                    depth_buf[j, i] = depth
                    face_buf[j, i] = f
