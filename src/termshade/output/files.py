"""Writing files: atomically, and PNG and NumPy bytes.

Files are written to a temporary name in the target directory and renamed
into place, so no half-written file is ever left under the final name.
"""

from __future__ import annotations

import contextlib
import io
import os
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from typing import BinaryIO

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


def trimmed(path: str) -> str:
    """``path`` without trailing slashes and ``/.`` (``out.png/.`` is ``out.png``, as
    pathlib reads it); ``/`` stays."""
    while len(path) > 1 and path.endswith(("/", "/.")):
        path = path[:-1] if path.endswith("/") else path[:-2]
    return path


@contextmanager
def atomic_file(path: str | os.PathLike[str]) -> Iterator[BinaryIO]:
    """A binary file to write ``path`` with, in pieces: a temporary file in the same
    folder, renamed to ``path`` when the block ends normally and removed when it
    raises, so no half-written file is left under the final name. A path that is not a
    regular file (``/dev/null``, a named pipe) is written directly."""
    if os.path.isdir(path):
        raise UsageError("cannot write: is a directory", path)
    if not is_regular(path):
        try:
            fh = open(path, "wb")  # noqa: SIM115 (closed by the with below; only open's error is the user's)
        except OSError as exc:
            raise UsageError(f"cannot write: {exc.strerror}", path) from None
        with _told(path), fh:
            yield fh
        return
    target = trimmed(os.fspath(path))  # as pathlib names it: "out.png/" is out.png
    directory, name = os.path.split(target)
    directory = directory or "."
    try:
        fd, tmp = _new_file(directory, name)
    except FileNotFoundError:
        raise UsageError("directory does not exist", directory) from None
    except OSError as exc:
        raise UsageError(f"cannot write: {exc.strerror}", target) from None
    try:
        with _told(target), os.fdopen(fd, "wb") as fh:
            yield fh
        with _told(target):
            os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextmanager
def _told(path: str | os.PathLike[str]) -> Iterator[None]:
    """A failed write or rename of ``path`` (a full disk, ``/dev/full``, a folder in the
    way) as the user's error, in one line; a reader that went away stays a broken pipe."""
    try:
        yield
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise UsageError(f"cannot write: {exc.strerror or exc}", path) from None


def atomic_write(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` at once through :func:`atomic_file`."""
    with atomic_file(path) as fh:
        fh.write(data)


class GifStream:
    """An animated GIF written frame by frame, so memory does not grow with the frames.

    Each frame is reduced to its own adaptive 256-colour palette (as Pillow does for
    a GIF of RGB frames) and written with Pillow's documented frame encoders
    (``GifImagePlugin.getheader``/``getdata``); the file loops forever.

    Parameters
    ----------
    fh : binary file
    seconds_per_frame : float
    """

    def __init__(self, fh: BinaryIO, seconds_per_frame: float) -> None:
        self.fh = fh
        self.duration = max(int(round(1000 * seconds_per_frame)), 20)
        self.frames = 0

    def add(self, rgb: np.ndarray) -> None:
        """Append a frame, (H, W, 3) uint8."""
        from PIL import GifImagePlugin, Image

        im = Image.fromarray(np.ascontiguousarray(rgb, np.uint8), "RGB").convert(
            "P", palette=Image.Palette.ADAPTIVE
        )
        if self.frames == 0:
            header, _ = GifImagePlugin.getheader(im, None, {"loop": 0})
            self.fh.write(b"".join(header))
        for chunk in GifImagePlugin.getdata(
            im, (0, 0), duration=self.duration, include_color_table=True, disposal=1
        ):
            self.fh.write(chunk)
        self.frames += 1

    def close(self) -> None:
        """Write the trailer."""
        self.fh.write(b";")


def _new_file(directory: str, name: str) -> tuple[int, str]:
    """A file of a new name ``.NAME.XXXXXXXX.tmp`` in ``directory``, created (``O_EXCL``:
    never one that exists) with the mode a new file gets, 0666 less the umask; as
    ``tempfile.mkstemp`` does, without importing tempfile (and with it shutil, bz2,
    lzma and random: 10 ms of a new process)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    for _ in range(100):
        tmp = os.path.join(directory, f".{name}.{os.urandom(4).hex()}.tmp")
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {name}")


#: zlib level of PNG files: a rendered 640x480 frame takes 9 ms and 93 kB at 3, 24 ms
#: and 70 kB at 6 (the teapot, one run, :mod:`termshade.output.png`).
PNG_LEVEL = 3


def png_bytes(image: np.ndarray, compress_level: int = PNG_LEVEL) -> bytes:
    """Encode (H, W, 4) RGBA or (H, W, 3) RGB uint8 as PNG bytes (zlib
    ``compress_level`` 0-9: 1 for frames that are shown once, about twice as fast)."""
    from .png import png_bytes as encode

    return encode(image, compress_level)


def npy_bytes(array: np.ndarray) -> bytes:
    """Serialise an array in NumPy's ``.npy`` format."""
    buf = io.BytesIO()
    np.save(buf, array)
    return buf.getvalue()
