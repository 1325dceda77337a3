"""Import and check over a corpus of real and public-style URDF files (issue 20).

    python bench/bench_corpus.py [--keep] [-k TEXT]

The corpus: every robot of example-robot-data that `robosim robots` lists as loading,
and the files of bench/corpus/, each written to have what public URDFs have and
robosim once refused or lost (missing meshes, package:// and relative mesh names,
scales and mirrors, shapes of size 0, reversed limits, several colours in a link, a
visual without a material, names of visuals and collisions, a texture, vendor
elements, <dynamics> on a fixed joint, mimic fingers whose limits exclude 0,
continuous wheels, a mesh in millimetres). For each file that Pinocchio loads:

1. without its meshes: the URDF alone, copied into an empty folder, is imported
   (`robosim import`), and the program compiled back (`robosim compile`); the
   compiled URDF must name every mesh as the original did (the references kept);
2. with its meshes: imported where it lies, compiled, and compared with the
   original in Pinocchio run directly (tests/test_import.py's roundtrip_problems:
   joints, limits, damping, friction, inertias to 1e-9 relative, link poses at 20
   seeded configurations, visuals and collisions with origins, sizes, scales and
   colours, mimics), and in the XML for the names of visuals and collisions;
3. `robosim check` on it: its errors and warnings, counted.

Each command runs in-process through click's CliRunner (as a user runs it, exit code
and all). Prints a line per file and the totals; exits 1 when a file Pinocchio
loads does not import without its meshes, or does not round-trip exactly with them.
"""

from __future__ import annotations

import argparse
import re
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections import Counter
from pathlib import Path

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "corpus"
sys.path.insert(0, str(HERE.parent / "tests"))


def _run(*args: object):
    from click.testing import CliRunner

    from robosim_cli.cli import cli

    result = CliRunner().invoke(cli, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise RuntimeError(f"robosim {' '.join(map(str, args))} crashed") from result.exception
    return result


def _first_error(output: str) -> str:
    lines = [line for line in output.splitlines() if ": error: " in line]
    return (lines[0].split(": error: ", 1)[1] if lines else output.strip())[:70]


def _mesh_names(urdf: Path) -> list[str]:
    """The meshes a URDF names: package:// and file:// names as written, a relative
    name as the place it means (the compiled URDF may lie in another folder)."""
    names = (m.get("filename", "") for m in ET.parse(urdf).getroot().iter("mesh"))
    return sorted(n if "://" in n else str((urdf.parent / n).resolve()) for n in names)


def _shape_names(urdf: Path) -> list[list[str]]:
    """The names of the visuals and of the collisions (a shape of size 0, left out by
    the import, may have had none)."""
    root = ET.parse(urdf).getroot()
    return [
        sorted(el.get("name") or "" for el in root.iter(tag) if el.get("name"))
        for tag in ("visual", "collision")
    ]


def _loads(urdf: Path) -> bool:
    import pinocchio as pin

    try:
        pin.buildModelFromUrdf(str(urdf))
    except (RuntimeError, ValueError):
        return False
    return True


def _bare(name: str, urdf: Path, tmp: Path) -> tuple[str, int]:
    """Step 1: the URDF alone. (verdict, warnings of the import)."""
    folder = tmp / "bare" / name.replace("/", "_")
    folder.mkdir(parents=True)
    alone = folder / "robot.urdf"
    shutil.copyfile(urdf, alone)
    program = folder / "out" / "robot.lsp"
    result = _run("import", alone, "-o", program)
    warnings = result.output.count(": warning: ")
    if result.exit_code != 0:
        return f"no ({_first_error(result.output)})", warnings
    back = folder / "out" / "back.urdf"
    result = _run("compile", program, "-o", back)
    if result.exit_code != 0:
        return f"compile fails ({_first_error(result.output)})", warnings
    if _mesh_names(back) != _mesh_names(alone):
        return "references changed", warnings
    return "yes", warnings


def _round_trip(name: str, source: str, original: Path, tmp: Path) -> str:
    """Step 2: with the meshes, imported where it lies; 'yes' or the first difference."""
    from test_import import roundtrip_problems

    folder = tmp / "full" / name.replace("/", "_")
    program = folder / "robot.lsp"
    result = _run("import", source, "-o", program)
    if result.exit_code != 0:
        return f"no: import fails ({_first_error(result.output)})"
    back = folder / "back.urdf"
    result = _run("compile", program, "-o", back)
    if result.exit_code != 0:
        return f"no: compile fails ({_first_error(result.output)})"
    try:
        problems = roundtrip_problems(original, back)
    except ValueError as exc:  # Pinocchio cannot load the original's meshes
        return f"not compared: {str(exc).splitlines()[-2][:60]}"
    if _shape_names(back) != _shape_names(original):
        problems.append("names of visuals or collisions differ")
    return "yes" if not problems else f"no: {problems[0][:70]}"


FINDING_WORDS = re.compile(r"'[^']*'|\"[^\"]*\"|[-+]?\d[\d.e+-]*")


def _check(source: str, findings: Counter[str]) -> tuple[int, int]:
    """`robosim check SOURCE`: its numbers of errors and warnings; each finding is
    counted in `findings` by its kind (its message with names and numbers masked)."""
    output = _run("check", source).output
    for line in output.splitlines():
        for severity in ("error", "warning"):
            head, sep, message = line.partition(f": {severity}: ")
            if sep and head:
                findings[f"{severity}: {FINDING_WORDS.sub('#', message)[:90]}"] += 1
    return output.count(": error: "), output.count(": warning: ")


def _corpus(only: str | None) -> list[tuple[str, str, Path]]:
    """(name, what to give robosim, the URDF file) of every file of the corpus."""
    from robosim_cli.sources.catalog import catalog
    from robosim_cli.sources.robot_source import bundled_robots

    paths = bundled_robots()
    files = [(e.name, e.name, paths[e.name]) for e in catalog() if e.problem is None]
    files += [(f"corpus/{p.name}", str(p), p) for p in sorted(CORPUS.glob("*.urdf"))]
    return [f for f in files if only is None or only in f[0]]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--keep", action="store_true", help="keep the work folder")
    parser.add_argument("-k", dest="only", help="only the files whose name holds TEXT")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="robosim-corpus-"))
    totals = {"loads": 0, "bare": 0, "exact": 0, "clean": 0, "errors": 0}
    findings: Counter[str] = Counter()  # example-robot-data's, by kind
    print(f"{'file':<44} {'without meshes':<16} {'warn':>4} {'round trip':<12} check")
    try:
        for name, source, urdf in _corpus(args.only):
            if not _loads(urdf):
                print(f"{name:<44} (Pinocchio does not load it: left out)")
                continue
            totals["loads"] += 1
            bare, warned = _bare(name, urdf, tmp)
            exact = _round_trip(name, source, urdf, tmp)
            errors, warnings = _check(source, Counter() if name.startswith("corpus/") else findings)
            totals["bare"] += bare == "yes"
            totals["exact"] += exact == "yes"
            totals["clean"] += errors == warnings == 0
            totals["errors"] += errors > 0
            print(
                f"{name:<44} {bare:<16} {warned:>4} {exact:<12} "
                f"{errors} error(s), {warnings} warning(s)"
            )
    finally:
        if args.keep:
            print(f"kept: {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    n = totals["loads"]
    print(f"\n{n} files that Pinocchio loads")
    print(f"  import without their meshes (references kept): {totals['bare']}/{n}")
    print(f"  round trip exact with their meshes:            {totals['exact']}/{n}")
    print(f"  check: {totals['clean']} clean, {totals['errors']} with errors")
    print("\ncheck's findings on example-robot-data's robots, by kind (names and numbers #):")
    for kind, count in findings.most_common():
        print(f"  {count:>4}  {kind}")
    return 0 if totals["bare"] == totals["exact"] == n else 1


if __name__ == "__main__":
    sys.exit(main())
