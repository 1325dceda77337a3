"""Shared helpers: compile programs written inline, and transforms composed by hand."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

from robosim_cli.errors import CompileError
from robosim_cli.model.compile import compile_file

# CI replays the same examples every run, so a landing never hangs on a new
# random find; local runs keep exploring.
settings.register_profile("ci", derandomize=True, deadline=None)
if os.environ.get("CI"):
    settings.load_profile("ci")

ROOT = Path(__file__).resolve().parent.parent
ROBOTS = ROOT / "robots"


@pytest.fixture
def write(tmp_path):
    """write(text, name='robot.lsp') -> path of a program file in tmp_path."""

    def _write(text: str, name: str = "robot.lsp") -> Path:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        return path

    return _write


@pytest.fixture
def compile_text(write):
    def _compile(text: str, root: str | None = None, name: str = "robot.lsp"):
        path = write(text, name)
        return compile_file(path, root=root)

    return _compile


@pytest.fixture
def errors_of(write):
    """errors_of(text) -> list of (line, col, message) of the compile errors."""

    def _errors(text: str, name: str = "robot.lsp", root: str | None = None):
        path = write(text, name)
        with pytest.raises(CompileError) as info:
            compile_file(path, root=root)
        return [
            (d.pos.line if d.pos else None, d.pos.col if d.pos else None, d.message)
            for d in info.value.diagnostics()
            if d.severity == "error"
        ]

    return _errors


# -- transforms composed by hand (independent of robosim's code) ---------------------


def trans(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def rotx(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    m = np.eye(4)
    m[1:3, 1:3] = [[c, -s], [s, c]]
    return m


def roty(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    m = np.eye(4)
    m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, s, -s, c
    return m


def rotz(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    return m


def rot_axis(axis, deg: float) -> np.ndarray:
    """Rodrigues' formula about a unit axis."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    t = math.radians(deg)
    m = np.eye(4)
    m[:3, :3] = np.eye(3) + math.sin(t) * k + (1 - math.cos(t)) * k @ k
    return m


def paper_robot_by_hand(q1=0.0, q2=0.0, q3=0.0, q4=0.0) -> dict[str, np.ndarray]:
    """Table 4 with (width 1), slot values typed from the paper, angles in degrees."""
    j_robot = np.eye(4)  # root: model_point (0 0 0), rotatez 0
    d_robot = j_robot
    j_arm1 = d_robot @ trans(0, 0, 1) @ rotz(q1)
    d_arm1 = j_arm1 @ trans(0, 0, 0)
    j_arm2 = d_arm1 @ trans(0, 0, 4) @ rotx(90) @ rotz(q2)
    d_arm2 = j_arm2 @ trans(0, 0, -1)  # local_point (0 0 1)
    j_arm3 = d_arm2 @ trans(0, 0, -0.5) @ rotz(45) @ rotz(q3)
    d_arm3 = j_arm3
    j_arm4 = d_arm3 @ trans(0, 4, -0.5) @ rotz(90) @ rotz(q4)
    return {"robot": j_robot, "arm1": j_arm1, "arm2": j_arm2, "arm3": j_arm3, "arm4": j_arm4}


def pinocchio_placements(urdf_text: str, q_by_joint: dict[str, float]) -> dict[str, np.ndarray]:
    """World pose of every BODY frame, from Pinocchio run directly on the URDF text."""
    import pinocchio as pin

    model = pin.buildModelFromXML(urdf_text)
    data = model.createData()
    q = pin.neutral(model)
    for name, value in q_by_joint.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(model, data, q)
    return {
        f.name: data.oMf[i].homogeneous.copy()
        for i, f in enumerate(model.frames)
        if f.type == pin.FrameType.BODY
    }
