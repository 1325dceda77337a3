"""Every compiled robot in robots/ loads, without error or warning, in urdfdom's
check_urdf, yourdfpy, Pinocchio (model and geometry), MuJoCo and PyBullet."""

from __future__ import annotations

import logging
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from contextlib import contextmanager
from pathlib import Path

import pytest
from conftest import ROBOTS

from robosim_cli.model.compile import compile_file

PROGRAMS = [p for p in sorted(ROBOTS.glob("*.lsp")) if not p.name.startswith("paper_table")]
WARNING_WORDS = ("warn", "error", "no inertial", "invalid", "failed", "cannot")


@pytest.fixture(scope="module", params=PROGRAMS, ids=lambda p: p.stem)
def compiled(request, tmp_path_factory) -> Path:
    """The program compiled to a URDF file (and its generated meshes) on disk."""
    out_dir = tmp_path_factory.mktemp(request.param.stem)
    result = compile_file(request.param, out_dir=out_dir)
    for path, data in result.urdf.files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    out = out_dir / f"{request.param.stem}.urdf"
    out.write_text(result.urdf.text)
    return out


@contextmanager
def c_output():
    """What C code prints on file descriptors 1 and 2 inside the block."""
    captured: list[str] = []
    sys.stdout.flush()
    sys.stderr.flush()
    with tempfile.TemporaryFile() as tmp:
        saved = os.dup(1), os.dup(2)
        os.dup2(tmp.fileno(), 1)
        os.dup2(tmp.fileno(), 2)
        try:
            yield captured
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
            tmp.seek(0)
            captured.append(tmp.read().decode("utf-8", "replace"))


def assert_quiet(text: str, tool: str) -> None:
    bad = [ln for ln in text.splitlines() if any(w in ln.lower() for w in WARNING_WORDS)]
    assert not bad, f"{tool} complained: {bad}"


def counts(urdf: Path, tag: str) -> int:
    return len(ET.parse(urdf).getroot().findall(f"link/{tag}"))


def test_check_urdf(compiled):
    check_urdf = Path(sys.executable).with_name("check_urdf")
    assert check_urdf.exists(), "the pin wheel ships check_urdf beside python"
    proc = subprocess.run([str(check_urdf), str(compiled)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert "Successfully Parsed XML" in proc.stdout


def test_yourdfpy(compiled, caplog):
    import yourdfpy

    with caplog.at_level(logging.WARNING):
        urdf = yourdfpy.URDF.load(str(compiled))
        assert urdf.validate()
    assert not caplog.records, [r.getMessage() for r in caplog.records]


def test_pinocchio_model_and_geometry(compiled):
    import pinocchio as pin

    with c_output() as out:
        model = pin.buildModelFromUrdf(str(compiled))
        visual = pin.buildGeomFromUrdf(
            model, str(compiled), pin.GeometryType.VISUAL, package_dirs=[str(compiled.parent)]
        )
        collision = pin.buildGeomFromUrdf(
            model, str(compiled), pin.GeometryType.COLLISION, package_dirs=[str(compiled.parent)]
        )
    assert_quiet(out[0], "Pinocchio")
    assert visual.ngeoms == counts(compiled, "visual")
    assert collision.ngeoms == counts(compiled, "collision")
    # Every moving body has a positive mass (Pinocchio accepts zero silently).
    assert all(model.inertias[i].mass > 0 for i in range(1, model.njoints))


def test_mujoco(compiled):
    import mujoco

    with c_output() as out:
        model = mujoco.MjModel.from_xml_path(str(compiled))
    assert_quiet(out[0], "MuJoCo")
    assert model.nbody >= 2 and model.ngeom == counts(compiled, "collision")


def test_pybullet(compiled):
    import pybullet

    with c_output() as out:
        client = pybullet.connect(pybullet.DIRECT)
        try:
            body = pybullet.loadURDF(str(compiled), physicsClientId=client)
            joints = pybullet.getNumJoints(body, physicsClientId=client)
        finally:
            pybullet.disconnect(client)
    text = "\n".join(ln for ln in out[0].splitlines() if not ln.startswith("pybullet build time"))
    assert_quiet(text, "PyBullet")
    root = ET.parse(compiled).getroot()
    assert joints == len(root.findall("joint"))
