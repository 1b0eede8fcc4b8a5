"""The package's one atomic file writer: temp file in the target's folder, fsync, rename.

A crash, a full disk or a signal mid-write never leaves a half file at the target: the old file
(if any) stays until ``os.replace`` swaps in the complete new one. Temporary files are named
``.NAME.XXXXXXXX.tmp`` beside the target, so a later run can find the ones a SIGKILL left behind.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from ltlsynth.errors import WriteError

__all__ = ["TEMP_GLOB", "replacing", "temp_file", "write_atomic"]

TEMP_GLOB = ".*.tmp"
"""The pattern of the temporary files ``write_atomic`` creates (for stale-file clean-up)."""


def temp_file(path: Path, suffix: str = ".tmp") -> Path:
    """A new empty temporary file beside ``path`` (mode by the umask); WriteError on failure."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
        os.close(fd)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would make the result private
    except OSError as exc:
        raise WriteError(f"cannot write {path}: {exc.strerror or exc}") from None
    return Path(tmp)


@contextlib.contextmanager
def replacing(path: str | os.PathLike[str], suffix: str = ".tmp") -> Iterator[Path]:
    """A temporary file beside ``path`` to write into; when the block ends normally it is
    synced and renamed onto ``path``, otherwise removed. WriteError naming ``path`` on failure."""
    path = Path(path)
    tmp: Path | None = temp_file(path, suffix)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise WriteError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        if tmp is not None:  # also on KeyboardInterrupt: no temp file stays behind
            with contextlib.suppress(OSError):
                tmp.unlink()


def write_atomic(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` all or nothing; WriteError naming the path on failure."""
    with replacing(path) as tmp, open(tmp, "wb") as fh:
        fh.write(data)
