"""The public-style URDFs of bench/corpus/ (issue 20), each written with what public
files have: each imports without its meshes, the compiled program naming every mesh
as the URDF did, and with its meshes it comes back exact, compared in Pinocchio run
directly (tests/test_import.py's roundtrip_problems) and in the XML (the names of
visuals and collisions). bench/bench_corpus.py runs the same over example-robot-data."""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from conftest import assert_exit
from conftest import run_cli as run
from test_import import roundtrip_problems

CORPUS = Path(__file__).resolve().parent.parent / "bench" / "corpus"
FILES = sorted(CORPUS.glob("*.urdf"))


def _meshes(urdf: Path) -> list[str]:
    """package:// names as written, relative ones as the place they mean."""
    names = (m.get("filename", "") for m in ET.parse(urdf).getroot().iter("mesh"))
    return sorted(n if "://" in n else str((urdf.parent / n).resolve()) for n in names)


def _names(urdf: Path, tag: str) -> list[str]:
    return sorted(el.get("name") for el in ET.parse(urdf).getroot().iter(tag) if el.get("name"))


def test_the_corpus_has_its_files():
    assert len(FILES) >= 7


@pytest.mark.parametrize("original", FILES, ids=lambda p: p.stem)
def test_imports_without_its_meshes_the_references_kept(tmp_path, original):
    alone = tmp_path / original.name
    shutil.copyfile(original, alone)
    program = tmp_path / "out" / "robot.lsp"
    assert_exit(run("import", alone, "-o", program), 0)
    back = tmp_path / "out" / "back.urdf"
    assert_exit(run("compile", program, "-o", back), 0)
    assert _meshes(back) == _meshes(alone)


@pytest.mark.parametrize("original", FILES, ids=lambda p: p.stem)
def test_round_trips_exactly_with_its_meshes(tmp_path, original):
    program = tmp_path / "robot.lsp"
    result = run("import", original, "-o", program)
    assert_exit(result, 0)
    assert "not found" not in result.output  # every mesh is where the URDF says
    back = tmp_path / "back.urdf"
    assert_exit(run("compile", program, "-o", back), 0)
    assert roundtrip_problems(original, back) == []
    for tag in ("visual", "collision"):
        assert _names(back, tag) == _names(original, tag)
