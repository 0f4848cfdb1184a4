"""Writing files: atomically, and PNG and NumPy bytes.

Files are written to a temporary name in the target directory and renamed
into place, so no half-written file is ever left under the final name.
"""

from __future__ import annotations

import io
import os
import stat
import tempfile
from pathlib import Path

import numpy as np

from termshade.errors import UsageError

def is_regular(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a regular file or does not exist yet (not a device, pipe,
    socket or directory)."""
    try:
        return stat.S_ISREG(os.stat(path).st_mode)
    except FileNotFoundError:
        return True
    except OSError:
        return False


def atomic_write(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename; a path that is
    not a regular file (``/dev/null``, a named pipe) is written directly."""
    if not is_regular(path) and not os.path.isdir(path):
        try:
            with open(path, "wb") as fh:
                fh.write(data)
        except OSError as exc:
            raise UsageError(f"cannot write: {exc.strerror}", path) from None
        return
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
        try:
            os.unlink(tmp)
        except OSError:
            pass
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
