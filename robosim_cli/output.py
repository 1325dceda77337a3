"""Atomic output: after any error nothing is written and old files are untouched."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

from .errors import InputError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# mkstemp makes 0600 files; a written output should get the usual permissions.
FILE_MODE = 0o666 & ~_umask()


def _target(path: Path) -> Path:
    """Where writing `path` lands: a symlink's target (renaming over the link would
    replace the link itself)."""
    return path.resolve() if path.is_symlink() else path


def _is_special(path: Path) -> bool:
    """A device or pipe (-o /dev/stdout, a FIFO): written straight, never renamed over."""
    return path.exists() and not path.is_file() and not path.is_dir()


def refuse_inputs(outputs, inputs) -> None:
    """An output that is one of the inputs would destroy it: refuse before any work."""
    sources = {Path(p).resolve() for p in inputs if p is not None and Path(p).exists()}
    for out in outputs:
        if out is not None and Path(out).resolve() in sources:
            raise InputError(f"-o {out} is an input of this command; choose another output")


def write_atomic(files: dict[Path, bytes]) -> None:
    """Write every file to a temporary neighbour first, then move them all in place."""
    staged: list[tuple[str, Path]] = []
    files = {_target(p): d for p, d in files.items()}
    for path in [p for p in files if _is_special(p)]:
        try:
            with open(path, "wb") as fh:
                fh.write(files.pop(path))
        except OSError as exc:
            raise InputError(f"cannot write {path}: {exc.strerror or exc}") from exc
    current: Path | str = "output"
    try:
        for path, data in files.items():
            current = path
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            staged.append((tmp, path))
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            os.chmod(tmp, FILE_MODE)
        for tmp, path in staged:
            os.replace(tmp, path)
    except OSError as exc:
        for tmp, _ in staged:
            if os.path.exists(tmp):
                os.unlink(tmp)
        raise InputError(f"cannot write {current}: {exc.strerror or exc}") from exc


@contextmanager
def atomic_file(path: Path) -> Iterator[BinaryIO]:
    """A binary file that appears at `path` only if the block completes."""
    path = _target(path)
    if _is_special(path):
        try:
            with open(path, "wb") as fh:
                yield fh
        except OSError as exc:
            raise InputError(f"cannot write {path}: {exc.strerror or exc}") from exc
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror or exc}") from exc
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror or exc}") from exc
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
