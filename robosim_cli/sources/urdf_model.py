"""URDF text -> Pinocchio's model, with urdfdom's reasons (what it writes to
stderr) read one sentence at a time and located at the element they name."""

from __future__ import annotations

import os
from collections.abc import Sequence
from contextlib import contextmanager
from typing import IO, TYPE_CHECKING

from ..errors import Diagnostic, UrdfLoadError
from .source import RobotSource

if TYPE_CHECKING:
    import pinocchio as pin

    from .urdf_diagnostics import UrdfText


def _scratch_file() -> IO[bytes]:
    """An unnamed file: in memory where the system has memfd_create (Linux), else a
    temporary file (tempfile's import is a few milliseconds of every fk's start-up)."""
    try:
        return os.fdopen(os.memfd_create("robosim-stderr"), "w+b")
    except (AttributeError, OSError):
        import tempfile

        return tempfile.TemporaryFile(mode="w+b")


@contextmanager
def captured_stderr():
    """Capture what C code writes to file descriptor 2 (urdfdom's reasons)."""
    captured: list[str] = []
    with _scratch_file() as tmp:
        saved = os.dup(2)
        os.dup2(tmp.fileno(), 2)
        try:
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            captured.append(tmp.read().decode("utf-8", "replace"))


class UrdfRefusedError(UrdfLoadError):
    """Pinocchio refuses a URDF: urdfdom's reasons, one sentence each, located at
    the joint or link they name where the URDF is a file."""

    def __init__(self, source: str, reason: str, diagnostics: Sequence[Diagnostic]) -> None:
        super().__init__(source, reason)
        self._diagnostics = list(diagnostics)

    def diagnostics(self) -> list[Diagnostic]:
        return self._diagnostics or super().diagnostics()


def build_model(source: RobotSource, warnings: list[Diagnostic] | None = None) -> pin.Model:
    """Pinocchio model of the source's URDF; a bad URDF raises UrdfRefusedError
    with urdfdom's reasons, located. What urdfdom reports on a URDF that still
    loads is added to `warnings` (when given)."""
    import pinocchio as pin

    own = source.kind != "program"  # a program's joints were checked by the compiler
    # Located messages need urdf_diagnostics: a program that loads without a word never
    # imports it.
    located = _located(source) if own else None
    mimics: list[Diagnostic] = []
    if located is not None:
        from .urdf_diagnostics import axis_errors, mimic_diagnostics

        mimics = mimic_diagnostics(located, shipped=source.kind == "bundled")
        diags = axis_errors(located) + [d for d in mimics if d.severity == "error"]
        if diags:
            reason = "; ".join(d.message.removeprefix(f"{located.label}: ") for d in diags)
            raise UrdfRefusedError(source.name, reason, diags)
    failure: Exception | None
    with captured_stderr() as err:
        try:
            model = pin.buildModelFromXML(source.urdf_text)
        except (ValueError, RuntimeError) as exc:
            failure = exc
        else:
            failure = None
    sentences = [(lv, t) for lv, t in urdfdom_sentences(err[0]) if lv != "info"]
    if failure is not None:
        from .urdf_diagnostics import refusal_diagnostics

        located = located or _located(source)
        diags = refusal_diagnostics(located, sentences, str(failure))
        if all(d.pos is None for d in diags):  # urdfdom named no element: robosim's own
            diags = no_link_errors(located) or diags
        reason = "; ".join(s for _, s in sentences) or str(failure)
        raise UrdfRefusedError(source.name, reason, diags) from failure
    if warnings is not None and (sentences or located is not None):
        from .urdf_diagnostics import load_warnings, located_groups

        if sentences:
            warnings.extend(located_groups(located or _located(source), sentences, "warning"))
        if located is not None:
            warnings.extend(mimics)
            warnings.extend(load_warnings(located))
    return model


def _located(source: RobotSource) -> UrdfText:
    from .urdf_diagnostics import UrdfText

    return UrdfText(source.urdf_text, source.urdf_file, source.name)


NO_LINK = "the URDF has no <link>: a robot needs at least one"


def no_link_errors(located: UrdfText) -> list[Diagnostic]:
    """An error at the <robot> element of a URDF without a <link>, for a refusal
    whose reasons name no element (urdfdom's "No link elements found" names none;
    import says the same there)."""
    from .urdf_physics import located_tree

    found = located_tree(located)
    if found is None or found[0].tag != "robot" or found[0].find("link") is not None:
        return []  # not XML, or not a robot: said by the reading of the file
    root, at = found
    return [at("error", NO_LINK, root)]


def urdfdom_sentences(stderr: str) -> list[tuple[str, str]]:
    """urdfdom's messages one by one, as (level, sentence): console_bridge writes
    "Error:   TEXT" then "at line N in FILE.cpp", which glued together read as
    one run-on line."""
    out: list[tuple[str, str]] = []
    for raw in stderr.splitlines():
        line = raw.strip()
        if not line or (line.startswith("at line ") and ".cpp" in line):
            continue
        level, sep, text = line.partition(":")
        if sep and level in ("Error", "Warning", "Info", "Debug"):
            # Info and Debug do not print by default; were they shown, they are not problems.
            if level in ("Error", "Warning"):
                out.append((level.lower(), " ".join(text.split())))
            else:
                out.append(("info", ""))
        elif out:  # a message that runs over several lines
            out[-1] = (out[-1][0], f"{out[-1][1]} {' '.join(line.split())}")
        else:
            out.append(("error", " ".join(line.split())))
    return out
