"""Output paths checked before any work starts, and write failures as one line naming the path.

A command calls ``output_file`` (or ``output_dir`` for a run folder) on every path it will write
before it computes anything, so a typo costs no training and leaves every existing file as it
was; it wraps the writes in ``writing(path)``, which turns an ``OSError`` (read-only or full file
system, ``/proc``) or an encoder's error into a ``LtlsynthError`` naming the path.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from ltlsynth.errors import LtlsynthError

__all__ = [
    "FIGURE_FORMATS",
    "IMAGE_FORMATS",
    "VIDEO_FORMATS",
    "output_dir",
    "output_file",
    "writing",
]

IMAGE_FORMATS = ("png", "jpg", "jpeg", "bmp", "tif", "tiff", "webp")
"""Extensions of the images ``map show`` writes (opencv encoders)."""
FIGURE_FORMATS = ("png", "svg", "pdf", "jpg", "jpeg", "tif", "tiff", "webp")
"""Extensions of the figures ``plot`` and ``render`` write (matplotlib: raster or vector)."""
VIDEO_FORMATS = ("mp4",)
"""Extensions ``render --video`` writes (opencv's mp4v codec)."""


def _looks_like_dir(text: str, path: Path) -> bool:
    return text.endswith(("/", os.sep)) or path.is_dir()


def _writable_folder(folder: Path, what: str) -> None:
    """LtlsynthError unless ``folder`` is an existing directory this process may write into."""
    if not folder.exists():
        raise LtlsynthError(f"{what}: directory {folder} does not exist")
    if not folder.is_dir():
        raise LtlsynthError(f"{what}: {folder} is not a directory")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise LtlsynthError(f"{what}: directory {folder} is not writable")


def output_file(text: str | os.PathLike[str], formats: Sequence[str], option: str) -> Path:
    """The path of an output file, checked up front: not a directory, an extension among
    ``formats``, an existing writable parent directory; LtlsynthError naming it otherwise."""
    raw = os.fspath(text)
    path = Path(raw)
    what = f"{option} {raw}"
    if not raw:
        raise LtlsynthError(f"{option}: the output file name is empty")
    if _looks_like_dir(raw, path):
        raise LtlsynthError(f"{what}: is a directory; give a file name such as out.{formats[0]}")
    ext = path.suffix.lower().lstrip(".")
    if ext not in formats:
        shown = f"extension {path.suffix!r}" if path.suffix else "no extension"
        supported = ", ".join("." + f for f in formats)
        raise LtlsynthError(f"{what}: unsupported output format ({shown}); use one of {supported}")
    if path.exists() and not path.is_file():
        raise LtlsynthError(f"{what}: exists and is not a regular file")
    _writable_folder(path.parent, what)
    return path


def output_dir(text: str | os.PathLike[str], option: str) -> Path:
    """The path of an output folder (created later, with its parents): not a file, and its
    nearest existing ancestor a writable directory; LtlsynthError naming it otherwise."""
    raw = os.fspath(text)
    path = Path(raw)
    what = f"{option} {raw}"
    if not raw:
        raise LtlsynthError(f"{option}: the folder name is empty")
    if path.exists():
        if not path.is_dir():
            raise LtlsynthError(f"{what}: exists and is not a directory")
        if not os.access(path, os.W_OK | os.X_OK):
            raise LtlsynthError(f"{what}: directory is not writable")
        return path
    ancestor = path.absolute().parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    _writable_folder(ancestor, what)
    return path


@contextmanager
def writing(path: str | os.PathLike[str]) -> Iterator[None]:
    """Turn an OSError (or an encoder's error) inside the block into one line naming ``path``."""
    try:
        yield
    except OSError as exc:
        reason = exc.strerror or str(exc) or type(exc).__name__
        raise LtlsynthError(f"cannot write {os.fspath(path)}: {reason}") from None
    except Exception as exc:
        cv2 = sys.modules.get("cv2")
        if cv2 is None or not isinstance(exc, cv2.error):
            raise
        first = str(exc).strip().splitlines()[-1] if str(exc).strip() else type(exc).__name__
        raise LtlsynthError(f"cannot write {os.fspath(path)}: {first}") from None
