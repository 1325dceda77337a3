"""Output: one plan per command. Every file a command writes is staged in a
temporary neighbour, checked (never an input of the command, never a folder,
never outside the output folder), and moved in place only when all are ready;
if anything fails, everything is rolled back and old files are untouched.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

from .errors import InputError, Pos


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# mkstemp makes 0600 files; a written output should get the usual permissions.
FILE_MODE = 0o666 & ~_umask()


def _target(path: Path) -> Path:
    """Where writing `path` lands: a symlink's target (renaming over the link would
    replace the link itself)."""
    if is_special(path):  # /dev/stdout -> /proc/self/fd/1 -> pipe:[...]: written straight
        return path
    return path.resolve() if path.is_symlink() else path


def landing(path: Path) -> Path:
    """Where a file written at `path` lands: a symlink's target, else `path`."""
    try:
        return _target(Path(path))
    except (OSError, ValueError):
        return Path(path)


def is_special(path: Path) -> bool:
    """A device or pipe (-o /dev/stdout, a FIFO): written straight, never renamed over."""
    return path.exists() and not path.is_file() and not path.is_dir()


def _resolved(path: Path | str) -> Path | None:
    try:
        return Path(path).resolve()
    except (OSError, ValueError):
        return None


class OutputPlan:
    """The files one command writes, written together or not at all.

    `root`: the output folder; a file that resolves outside it is refused (a
    generated name can never climb out). `inputs`: files the command reads; an
    output that is one of them is refused before anything is written."""

    def __init__(self, root: Path | None = None, inputs: Iterable[Path | str | None] = ()) -> None:
        self.root = _resolved(root) if root is not None else None
        self.inputs: set[Path] = set()
        self.add_inputs(inputs)
        self.files: dict[Path, bytes] = {}

    def add_inputs(self, inputs: Iterable[Path | str | None]) -> None:
        for p in inputs:
            if p is not None and (real := _resolved(p)) is not None and real.exists():
                self.inputs.add(real)

    def check(self, path: Path, anywhere: bool = False) -> Path:
        """The path a file will be written to, or an InputError saying why not."""
        try:
            target = _target(Path(path))
            real = target.resolve()
            is_dir = target.is_dir()
        except (OSError, ValueError) as exc:
            raise _cannot_write(path, "not a usable file name") from exc
        if real in self.inputs:
            raise InputError(f"-o {path} is an input of this command; choose another output")
        if is_dir:
            raise _cannot_write(path, "it is a folder")
        if self.root is not None and not anywhere and not real.is_relative_to(self.root):
            raise InputError(
                f"refusing to write this file: it is outside the output folder {self.root}"
                + (f" (it is a symlink to {real})" if Path(path).is_symlink() else ""),
                Pos.of_file(str(path)),
            )
        return target

    def add(self, path: Path, data: bytes, anywhere: bool = False) -> None:
        """Plan `data` for `path`; `anywhere`: a file the user named (-o), not one
        robosim names, so the output folder does not bound it."""
        self.files[self.check(path, anywhere)] = data

    def commit(self) -> None:
        """Stage every file, then move them all in place; roll back on any failure."""
        special = {p: d for p, d in self.files.items() if is_special(p)}
        regular = {p: d for p, d in self.files.items() if p not in special}
        staged: list[tuple[str, Path]] = []
        made_dirs: list[Path] = []
        done: list[tuple[Path, str | None]] = []  # (target, backup of the old file)
        current: Path | str = "output"
        import shutil  # here, not above: start-up pays only for what a command writes
        import tempfile

        try:
            for path, data in regular.items():
                current = path
                made_dirs += _make_parents(path.parent)
                fd, tmp = tempfile.mkstemp(
                    prefix=f".{path.name[:80]}.", suffix=".tmp", dir=path.parent
                )
                staged.append((tmp, path))
                with os.fdopen(fd, "wb") as fh:
                    fh.write(data)
                os.chmod(tmp, FILE_MODE)
            for tmp, path in staged:
                current = path
                backup = None
                if path.exists():
                    backup = str(path.with_name(f".{path.name[:80]}.{os.urandom(4).hex()}.bak"))
                    try:
                        os.link(path, backup)
                    except OSError:  # no hard links here: a copy does
                        shutil.copy2(path, backup)
                done.append((path, backup))
                os.replace(tmp, path)
        except OSError as exc:
            _roll_back(staged, done, made_dirs)
            raise _cannot_write(current, exc) from exc
        for _, backup in done:
            if backup is not None:
                _unlink(backup)
        for path, data in special.items():
            try:
                with open(path, "wb") as fh:
                    fh.write(data)
            except OSError as exc:
                raise _cannot_write(path, exc) from exc


def _cannot_write(path: Path | str, why: OSError | str) -> InputError:
    """`FILE: error: cannot write it: why`, the file first as every diagnostic."""
    if isinstance(why, OSError):
        why = why.strerror or str(why)
    return InputError(f"cannot write this file: {why}", Pos.of_file(str(path)))


def _make_parents(folder: Path) -> list[Path]:
    """Create `folder` and missing parents; the ones created, deepest last."""
    missing = []
    p = folder
    while not p.exists():
        missing.append(p)
        p = p.parent
    folder.mkdir(parents=True, exist_ok=True)
    return list(reversed(missing))


def _unlink(path: str | Path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def _roll_back(staged, done, made_dirs) -> None:
    for path, backup in reversed(done):
        try:
            if backup is not None:
                os.replace(backup, path)
            else:
                os.unlink(path)
        except OSError:
            pass
        if backup is not None:
            _unlink(backup)  # the old file could not be put back: it is still in place
    for tmp, _ in staged:
        _unlink(tmp)
    for folder in reversed(made_dirs):
        try:
            folder.rmdir()
        except OSError:
            pass


def refuse_inputs(outputs, inputs) -> None:
    """An output that is one of the inputs would destroy it: refuse before any work."""
    plan = OutputPlan(inputs=inputs)
    for out in outputs:
        if out is not None and _resolved(out) in plan.inputs:
            raise InputError(f"-o {out} is an input of this command; choose another output")


def check_writable(path: Path) -> None:
    """An InputError now, before any work, for an output that cannot be written: an
    input, a folder, a name that is no file name, or a place whose nearest existing
    folder this process may not write in (missing folders are made at the end)."""
    target = OutputPlan().check(path)
    if is_special(target):
        return
    folder = target.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        raise _cannot_write(path, f"{folder} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise _cannot_write(path, f"permission denied in {folder}")
    if target.exists() and not os.access(target, os.W_OK) and not os.access(folder, os.W_OK):
        raise _cannot_write(path, "permission denied")


def write_atomic(
    files: dict[Path, bytes],
    inputs: Iterable[Path | str | None] = (),
    root: Path | None = None,
) -> None:
    """Write every file through one OutputPlan; with `root`, every file (a symlink's
    target too) must lie inside that folder."""
    plan = OutputPlan(root=root, inputs=inputs)
    for path, data in files.items():
        plan.add(path, data)
    plan.commit()


@contextmanager
def atomic_file(path: Path) -> Iterator[BinaryIO]:
    """A binary file that appears at `path` only if the block completes."""
    path = OutputPlan().check(path)
    if is_special(path):
        try:
            with open(path, "wb") as fh:
                yield fh
        except OSError as exc:
            raise _cannot_write(path, exc) from exc
        return
    import tempfile

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name[:80]}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise _cannot_write(path, exc) from exc
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except OSError as exc:
        raise _cannot_write(path, exc) from exc
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
