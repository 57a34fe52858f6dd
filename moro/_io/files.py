"""Writing files safely: a temporary file beside the target, renamed over it.

A failing write (a full disk, a file-size limit, an interrupted process) leaves the old file
byte-for-byte intact and no temporary file behind; a symbolic link at the target is replaced by
a regular file, never written through (``os.replace`` renames over the link itself). A device
or a pipe at the target (``/dev/null``, a FIFO) is written into: renaming over it would replace
the device node itself.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from moro._model import checks
from moro.errors import InvalidValueError

__all__ = ["write_atomically"]


def write_atomically(path: str | os.PathLike, content: str | bytes, *, name: str = "path") -> Path:
    """Write ``content`` (text as UTF-8, or bytes) to ``path`` all at once, or not at all.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write; its folder must exist.
    content : str or bytes
        What to write.
    name : str
        The argument's name in error messages.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    InvalidTypeError, InvalidValueError
        For a path that is not a file path in an existing folder.
    OSError
        When the write itself fails; the old file is then unchanged.
    """
    target = checks.output_path(path, name)
    data = content.encode("utf-8") if isinstance(content, str) else content
    if _is_device_or_pipe(target):
        with open(target, "wb") as file:
            file.write(data)
        return target
    descriptor, temporary = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
    try:
        with os.fdopen(descriptor, "wb") as file:
            file.write(data)
            file.flush()
            os.fsync(file.fileno())
        with contextlib.suppress(OSError):  # keep the old file's permissions, when there is one
            os.chmod(temporary, target.stat().st_mode & 0o7777)
        if not target.exists():
            os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise
    return target


def _is_device_or_pipe(target: Path) -> bool:
    """True when ``target`` itself (not a link's target) is a device or a FIFO."""
    try:
        mode = os.lstat(target).st_mode
    except OSError:
        return False
    return stat.S_ISCHR(mode) or stat.S_ISBLK(mode) or stat.S_ISFIFO(mode)


def _umask() -> int:
    """The process's file-mode creation mask (read by setting it and restoring it)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def export_document(
    robot: Any,
    path: str | os.PathLike | None,
    parameters: Mapping | None,
    name: str | None,
    render: Callable[[Any, Mapping, str, Path | None], str | bytes],
) -> str | bytes:
    """The document ``render(chain, reasons, name, folder)`` makes of ``robot``'s chain, written
    atomically to ``path`` when it is given (``folder`` is its folder, for relative mesh paths).

    The one entry of the file exporters (URDF, MJCF): ``name`` defaults to ``"moro_robot"``
    and is checked, ``path`` is checked before the chain is built, so nothing is written
    when an argument or a parameter is bad.
    """
    from moro._model.robot_chain import robot_chain

    name = "moro_robot" if name is None else name
    checks.text(
        name,
        "name",
        wrong_type=InvalidValueError,
        message=f"name must be a non-empty string, got {name!r}",
    )
    target = checks.output_path(path) if path is not None else None
    chain, reasons = robot_chain(robot, parameters)
    document = render(chain, reasons, name, target.parent if target is not None else None)
    if target is not None:  # a temporary file renamed over the target: all or nothing
        write_atomically(target, document)
    return document
