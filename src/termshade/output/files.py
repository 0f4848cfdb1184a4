"""Writing frames to files: PNG, NumPy arrays, plain text.

Files are written to a temporary name in the target directory and renamed
into place, so no half-written file is ever left under the final name.
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
from pathlib import Path

import numpy as np

from termshade.errors import UsageError

IMAGE_SUFFIXES = (".png", ".npy", ".txt")


def to_rgba8(color: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """8-bit RGBA: ``round(255 * clamp(I))`` per channel, alpha 255 where covered.

    Parameters
    ----------
    color : ndarray, shape (H, W, 3), float
    mask : ndarray, shape (H, W), bool

    Returns
    -------
    ndarray, shape (H, W, 4), uint8
    """
    rgb = np.rint(np.clip(np.nan_to_num(color, nan=0.0), 0.0, 1.0) * 255.0).astype(np.uint8)
    alpha = np.where(mask, 255, 0).astype(np.uint8)[..., None]
    return np.concatenate([rgb, alpha], axis=2)


def atomic_write(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=directory)
    except FileNotFoundError:
        raise UsageError("directory does not exist", directory) from None
    except OSError as exc:
        raise UsageError(f"cannot write: {exc.strerror}", target) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; a new file is 0666 - umask
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def png_bytes(rgba: np.ndarray) -> bytes:
    """Encode (H, W, 4) uint8 as PNG bytes."""
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(rgba, "RGBA").save(buf, format="PNG")
    return buf.getvalue()


def npy_bytes(array: np.ndarray) -> bytes:
    """Serialise an array in NumPy's ``.npy`` format."""
    buf = io.BytesIO()
    np.save(buf, array)
    return buf.getvalue()


def write_frame(frame, path: str | os.PathLike[str], *, ramp: str | None = None) -> None:
    """Write a frame to ``.png``, ``.npy`` or ``.txt`` by the file's suffix.

    A ``.txt`` file holds the frame as plain text, one character per pixel
    (luminance ramp of docs/spec/shading.md §9).
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".png":
        if frame.width == 0 or frame.height == 0:
            raise UsageError(f"cannot write a {frame.width}x{frame.height} PNG", path)
        data = png_bytes(to_rgba8(frame.color, frame.mask))
    elif suffix == ".npy":
        data = npy_bytes(np.ascontiguousarray(frame.color, dtype=np.float32))
    elif suffix == ".txt":
        from termshade.output.text import frame_text

        data = (frame_text(frame.color, frame.mask, ramp=ramp) + "\n").encode()
    else:
        shown = f"'{suffix}'" if suffix else "(none)"
        raise UsageError(f"unknown output format {shown} (known: {', '.join(IMAGE_SUFFIXES)})",
                         path)
    atomic_write(path, data)
