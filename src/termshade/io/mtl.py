"""Wavefront MTL material libraries (only what docs/spec/shading.md §2 uses).

``newmtl NAME`` starts a material; ``Kd r g b`` is its colour c, ``Ks r g b``
its specular coefficient rho_s (the mean of the three values: the spec has one
rho_s for all channels), ``Ns f`` its exponent f; k is 1. Every other
statement is ignored. Lines end as in OBJ files (LF, CR LF, CR alone; a UTF-16 file
with a byte order mark is decoded). Comments may hold any bytes; names are UTF-8 or else
Latin-1 (:func:`~termshade.io.text.decode_name`, as the OBJ reader reads
``usemtl`` names). A statement read here with a bad value is a
:class:`~termshade.errors.MeshError` naming the MTL file and line.
"""

from __future__ import annotations

import math
import os
from dataclasses import replace
from pathlib import Path

from termshade.errors import MeshError
from termshade.io.text import check_text, decode_name, sniff_file, text_lines, to_utf8
from termshade.mesh import Material


def _numbers(
    words: list[str], line: str, path: Path, lineno: int, counts: tuple[int, ...]
) -> list[float]:
    """The numbers after the keyword; their count must be one of ``counts``."""
    args = words[1:]
    want = " or ".join(str(c) for c in counts)
    if len(args) not in counts:
        raise MeshError(f"{words[0]}: expected {want} numbers, got '{line}'", path, lineno)
    values = []
    for word in args:
        try:
            value = float(word)
        except ValueError:
            raise MeshError(f"{words[0]}: expected a number, got '{word}'", path, lineno) from None
        if not math.isfinite(value):
            raise MeshError(f"{words[0]}: value is not finite", path, lineno)
        values.append(value)
    return values


def _clamp01(values: list[float]) -> tuple[float, ...]:
    return tuple(min(max(v, 0.0), 1.0) for v in values)


def read_mtl(path: str | os.PathLike[str], warnings: list[str]) -> list[Material]:
    """Read the materials of one MTL file.

    Parameters
    ----------
    path : str or os.PathLike
    warnings : list of str
        Non-fatal problems are appended, as ``FILE:LINE: what``.

    Returns
    -------
    list of Material
        In the file's order. Fields the file does not set keep the
        :class:`~termshade.mesh.Material` defaults.

    Raises
    ------
    MeshError
        When the file is not text or a ``Kd``/``Ks``/``Ns`` line is malformed.
        A missing file is the caller's concern.
    """
    path = Path(path)
    sniff_file(path)
    data = to_utf8(path.read_bytes())  # UTF-16 or UTF-32 with a byte order mark
    check_text(data, path)
    materials: list[Material] = []
    for lineno, raw in enumerate(text_lines(data), start=1):
        line = decode_name(raw.split(b"#", 1)[0]).strip()
        words = line.split()
        if not words:
            continue
        key = words[0]
        if key == "newmtl":
            name = line[len(key) :].strip()
            if not name:
                raise MeshError("newmtl: missing material name", path, lineno)
            materials.append(Material(name=name))
            continue
        if key not in ("Kd", "Ks", "Ns"):
            continue
        if not materials:
            warnings.append(f"{path}:{lineno}: {key} before any newmtl, ignored")
            continue
        if key == "Ns":
            (f,) = _numbers(words, line, path, lineno, (1,))
            if f < 0:
                raise MeshError(
                    f"Ns: exponent must not be negative, got '{words[1]}'", path, lineno
                )
            materials[-1] = replace(materials[-1], exponent=f)
            continue
        values = _numbers(words, line, path, lineno, (1, 3))
        if len(values) == 1:
            values = values * 3
        if any(v < 0.0 or v > 1.0 for v in values):
            warnings.append(f"{path}:{lineno}: {key} outside [0, 1], clamped")
        values = list(_clamp01(values))
        if key == "Kd":
            materials[-1] = replace(materials[-1], color=(values[0], values[1], values[2]))
        else:
            materials[-1] = replace(materials[-1], specular_coefficient=sum(values) / 3.0)
    return materials
