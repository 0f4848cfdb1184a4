"""Twin of the kernel of :mod:`termshade.output.palette`: ``_quantize_kernel`` ->
:func:`quantize_kernel` (the same pairs and indices, with whole-array numpy).
"""

from __future__ import annotations

import numpy as np

_CHUNK = 4096  # nodes per block of the (nodes, palette) distance arrays


def oklab_of(r: np.ndarray, g: np.ndarray, b: np.ndarray) -> np.ndarray:
    """OKLab of fractional bytes (U,) each, (U, 3) (the compiled ``_oklab_of``, operation
    for operation)."""
    from termshade.output.palette import M1, M2

    def linear(v: np.ndarray) -> np.ndarray:
        v = v / 255.0
        return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)

    with np.errstate(invalid="ignore"):
        r, g, b = linear(r), linear(g), linear(b)
        lms = [np.cbrt(M1[i, 0] * r + M1[i, 1] * g + M1[i, 2] * b) for i in range(3)]
        return np.stack(
            [M2[i, 0] * lms[0] + M2[i, 1] * lms[1] + M2[i, 2] * lms[2] for i in range(3)], axis=1
        )


def node_pairs(
    c: np.ndarray,
    q: np.ndarray,
    jac: np.ndarray,
    pal_rgb: np.ndarray,
    lab: np.ndarray,
    n_a: int,
    n_b: int,
    lam: float | np.ndarray,
    floor: float = 0.0,
    lift: float = 0.0,
    hue_turn: float = -1.0,
) -> np.ndarray:
    """The codes ``(near << 16 | A << 8 | B) + 1`` of grid nodes (the compiled ``_node_pair``;
    ``near`` the nearest entry, or the second nearest when the nearest is A or B; a node
    lighter than ``lift`` takes no entry darker than ``floor``).

    Parameters
    ----------
    c : ndarray, shape (U, 3), float64
        The nodes' bytes.
    q : ndarray, shape (U, 3), float64
        Their OKLab.
    jac : ndarray, shape (U, 3, 3), float64
        d lab / d bytes at the nodes.
    pal_rgb : ndarray, shape (N, 3), float64
    lab : ndarray, shape (N, 3), float64
    n_a, n_b : int
        Nearest entries tried as A and as B (n_b <= N).
    lam : float or ndarray, shape (U,)
        The dither's weight (at each node).
    floor, lift : float
        ``Palette.floor`` (at least one entry is at least that light) and ``.lift``.
    hue_turn : float
        ``Palette.hue_turn``.

    Returns
    -------
    ndarray, shape (U,), int32
    """
    d0 = lab[None, :, 0] - q[:, 0:1]
    d1 = lab[None, :, 1] - q[:, 1:2]
    d2 = lab[None, :, 2] - q[:, 2:3]
    d = d0 * d0 + d1 * d1 + d2 * d2  # (U, N)
    if floor > 0.0:  # the compiled loop skips these entries: here they sort last, unused
        d = np.where((q[:, 0:1] > lift) & (lab[None, :, 0] < floor), np.inf, d)
    near = np.argsort(d, axis=1, kind="stable")[:, :n_b]  # (U, n_b)
    rows = np.arange(q.shape[0])
    found = np.isfinite(d[rows[:, None], near])  # (U, n_b): among the compiled loop's m
    # (U, n_b): an entry that may be in a pair: found, and on the colour's hue
    hues = off_hue(lab[near].reshape(-1, 3), np.repeat(q, near.shape[1], axis=0), hue_turn)
    paired = found & ~hues.reshape(near.shape)
    j = [[jac[:, i, k] for k in range(3)] for i in range(3)]

    def seen(x0: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
        r0 = j[0][0] * x0 + j[0][1] * x1 + j[0][2] * x2
        r1 = j[1][0] * x0 + j[1][1] * x1 + j[1][2] * x2
        r2 = j[2][0] * x0 + j[2][1] * x1 + j[2][2] * x2
        return r0 * r0 + r1 * r1 + r2 * r2

    best = np.full(q.shape[0], np.inf)
    best_a = near[:, 0].copy()
    best_b = near[:, 0].copy()
    for ia in range(min(n_a, n_b)):
        a = near[:, ia]
        pa = pal_rgb[a]
        w0 = pa[:, 0] - c[:, 0]
        w1 = pa[:, 1] - c[:, 1]
        w2 = pa[:, 2] - c[:, 2]
        cost = d[rows, a]  # A alone: its own OKLab distance (inf: not an entry of the node)
        better = cost < best
        best = np.where(better, cost, best)
        best_a = np.where(better, a, best_a)
        best_b = np.where(better, a, best_b)
        for ib in range(n_b):
            b = near[:, ib]
            pb = pal_rgb[b]
            e0 = pb[:, 0] - pa[:, 0]
            e1 = pb[:, 1] - pa[:, 1]
            e2 = pb[:, 2] - pa[:, 2]
            den = e0 * e0 + e1 * e1 + e2 * e2
            num = -(w0 * e0 + w1 * e1 + w2 * e2)
            ok = (b != a) & (den > 0.0) & (num > 0.0) & paired[:, ib] & paired[:, ia]
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.minimum(num / den, 1.0)
            f = lab[b] - lab[a]
            spread = (
                lam * (t * (1.0 - t)) * (f[:, 0] * f[:, 0] + f[:, 1] * f[:, 1] + f[:, 2] * f[:, 2])
            )
            cost = seen(w0 + t * e0, w1 + t * e1, w2 + t * e2) + spread
            maybe = ok & (cost < best)
            if not maybe.any():
                continue
            # measured again with the mix's own OKLab
            mix = oklab_of(pa[:, 0] + t * e0, pa[:, 1] + t * e1, pa[:, 2] + t * e2)
            dm = mix - q
            cost = (dm[:, 0] * dm[:, 0] + dm[:, 1] * dm[:, 1] + dm[:, 2] * dm[:, 2]) + spread
            better = maybe & (cost < best)
            best = np.where(better, cost, best)
            best_a = np.where(better, a, best_a)
            best_b = np.where(better, b, best_b)
    first = near[:, 0]
    if n_b > 1:
        taken = (best_a == first) | (best_b == first)
        first = np.where(taken & found[:, 1], near[:, 1], first)
    return ((first << 16 | best_a << 8 | best_b) + 1).astype(np.int32)


def off_hue(e: np.ndarray, q: np.ndarray, turn: float) -> np.ndarray:
    """The compiled ``_off_hue`` of OKLab rows of entries and colours (U, 3) each: (U,) bool."""
    from termshade.output.palette import HUE_FROM

    if turn <= -1.0:  # no rule
        return np.zeros(len(e), bool)
    ee = e[:, 1] * e[:, 1] + e[:, 2] * e[:, 2]
    qq = q[:, 1] * q[:, 1] + q[:, 2] * q[:, 2]
    chromatic = (ee >= HUE_FROM * HUE_FROM) & (qq >= HUE_FROM * HUE_FROM)
    return chromatic & (e[:, 1] * q[:, 1] + e[:, 2] * q[:, 2] < turn * np.sqrt(ee * qq))


def nearest_of(
    code: np.ndarray,
    c: np.ndarray,
    lab: np.ndarray,
    node_c: np.ndarray,
    node_q: np.ndarray,
    jac: np.ndarray,
) -> np.ndarray:
    """Of each colour's near entry, A and B (``code`` - 1, (...) int64), the one
    nearest in OKLab to its bytes ``c`` (..., 3) int64, whose OKLab is taken as
    ``node_q + jac (c - node_c)`` from its node's bytes, OKLab (..., 3) and
    Jacobian (..., 3, 3) (the compiled ``_nearest_of``).

    Returns
    -------
    ndarray, shape (...), int64
    """
    w = c - node_c
    w0, w1, w2 = w[..., 0], w[..., 1], w[..., 2]
    p0 = node_q[..., 0] + (jac[..., 0, 0] * w0 + jac[..., 0, 1] * w1 + jac[..., 0, 2] * w2)
    p1 = node_q[..., 1] + (jac[..., 1, 0] * w0 + jac[..., 1, 1] * w1 + jac[..., 1, 2] * w2)
    p2 = node_q[..., 2] + (jac[..., 2, 0] * w0 + jac[..., 2, 1] * w1 + jac[..., 2, 2] * w2)
    best = np.full(code.shape, -1, np.int64)
    best_d = np.zeros(code.shape)
    for shift in (16, 8, 0):
        j = (code >> shift) & 255
        lj = lab[j]
        d0 = lj[..., 0] - p0
        d1 = lj[..., 1] - p1
        d2 = lj[..., 2] - p2
        d = d0 * d0 + d1 * d1 + d2 * d2
        better = (best < 0) | (d < best_d)
        best = np.where(better, j, best)
        best_d = np.where(better, d, best_d)
    return best


def quantize_kernel(
    rgb: np.ndarray,
    pal_rgb: np.ndarray,
    lab: np.ndarray,
    node_rgb: np.ndarray,
    node_lab: np.ndarray,
    node_jac: np.ndarray,
    node_of_byte: np.ndarray,
    levels: int,
    pairs: np.ndarray,
    ranks: np.ndarray,
    scale: int,
    oy: int,
    ox: int,
    dither: bool,
    n_a: int,
    n_b: int,
    lam: float,
    out: np.ndarray,
    lam_light: float,
    l_from: float,
    l_to: float,
    floor: float = 0.0,
    lift: float = 0.0,
    hue_turn: float = -1.0,
) -> None:
    """Fill ``out`` with the palette index of each pixel (the compiled ``_quantize_kernel``).

    Parameters
    ----------
    rgb : ndarray, shape (H, W, 3), uint8
    pal_rgb : ndarray, shape (N, 3), float64
        Bytes.
    lab : ndarray, shape (N, 3), float64
    node_rgb, node_lab : ndarray, shape (levels**3, 3), float64
    node_jac : ndarray, shape (levels**3, 3, 3), float64
        The grid nodes (``termshade.output.palette.node_tables``).
    node_of_byte : ndarray, shape (256,), int32
    levels : int
        Node levels per channel.
    pairs : ndarray, shape (levels**3,), int32
        The palette's pair cache (0: not computed), filled here.
    ranks : ndarray, shape (RH, RW), int32
        Threshold ranks of the screen pixels modulo its shape.
    scale : int
        Their count: B where the ratio exceeds ``(k + 1/2) / scale``.
    oy, ox : int
        Screen position of pixel (0, 0).
    dither : bool
    n_a, n_b : int
    lam : float
        The dither's weight up to lightness ``l_from``.
    out : ndarray, shape (H, W), uint8 (out)
    lam_light : float
        Its weight from lightness ``l_to`` on (linear between, as
        ``termshade.output.palette.weight_at``).
    l_from, l_to : float
    floor, lift, hue_turn : float
        ``Palette.floor``, ``.lift`` and ``.hue_turn``.
    """
    h, w = out.shape
    if h == 0 or w == 0:
        return
    # Everything but the threshold depends on the colour alone: worked out once per
    # distinct colour (U of them), then gathered for the pixels.
    packed = (rgb[..., 0].astype(np.int32) << 16) | (rgb[..., 1].astype(np.int32) << 8)
    packed |= rgb[..., 2]
    colours, inverse = np.unique(packed.ravel(), return_inverse=True)
    c = np.stack([colours >> 16, (colours >> 8) & 255, colours & 255], axis=1).astype(np.int64)
    lv = node_of_byte.astype(np.int64)
    node = (lv[c[:, 0]] * levels + lv[c[:, 1]]) * levels + lv[c[:, 2]]  # (U,), sorted
    used = np.flatnonzero(np.bincount(node, minlength=pairs.size))  # sorted, unique
    todo = used[pairs[used] == 0]
    for start in range(0, todo.size, _CHUNK):
        part = todo[start : start + _CHUNK]
        q = node_lab[part]
        s = np.clip((q[:, 0] - l_from) / (l_to - l_from), 0.0, 1.0)
        pairs[part] = node_pairs(
            node_rgb[part],
            q,
            node_jac[part],
            pal_rgb,
            lab,
            n_a,
            n_b,
            lam + (lam_light - lam) * s,
            floor,
            lift,
            hue_turn,
        )
    fixed, a, b, num, den = colour_choices(
        c, node, pairs, pal_rgb, lab, node_rgb, node_lab, node_jac, dither
    )
    fixed, a, b = fixed[inverse], a[inverse], b[inverse]
    if not dither:
        out[:] = fixed.reshape(h, w)
        return
    ys = (np.arange(h) + oy) % ranks.shape[0]
    xs = (np.arange(w) + ox) % ranks.shape[1]
    k = ranks.astype(np.int64)[ys[:, None], xs[None, :]].ravel()
    dithered = np.where(2 * scale * num[inverse] > (2 * k + 1) * den[inverse], b, a)
    out[:] = np.where(fixed >= 0, fixed, dithered).reshape(h, w)


def colour_choices(
    c: np.ndarray,
    node: np.ndarray,
    pairs: np.ndarray,
    pal_rgb: np.ndarray,
    lab: np.ndarray,
    node_rgb: np.ndarray,
    node_lab: np.ndarray,
    node_jac: np.ndarray,
    dither: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What :func:`quantize_kernel` decides of each distinct colour ``c`` (U, 3) int64 of
    grid node ``node`` (U,): the entry it takes whatever its position (``fixed``: the
    colour itself, or its nearest when its pair is one entry or ``dither`` is off; else
    -1), its pair's entries A and B, and the ratio ``num / den`` of its place from A
    to B; each (U,) int64.
    """
    code = pairs[node].astype(np.int64) - 1
    p = pal_rgb.astype(np.int64)
    fixed = np.full(code.shape, -1, np.int64)  # a palette colour is itself
    for shift in (0, 8, 16):  # the first slot in the compiled order wins
        j = (code >> shift) & 255
        fixed = np.where((c == p[j]).all(axis=-1), j, fixed)
    a = (code >> 8) & 255
    b = code & 255
    alone = (a == b) | (not dither)
    if alone.any():
        near = nearest_of(code, c, lab, node_rgb[node], node_lab[node], node_jac[node])
        fixed = np.where((fixed < 0) & alone, near, fixed)
    pa, pb = p[a], p[b]  # (U, 3)
    e = pb - pa
    diff = c - pa
    num = diff[:, 0] * e[:, 0] + diff[:, 1] * e[:, 1] + diff[:, 2] * e[:, 2]
    den = e[:, 0] * e[:, 0] + e[:, 1] * e[:, 1] + e[:, 2] * e[:, 2]
    return fixed, a, b, num, den
