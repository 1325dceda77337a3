"""Shared helpers: the CLI in-process, programs written inline, transforms composed
by hand, and example-robot-data's URDF files read independently of robosim."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

from robosim_cli.errors import CompileError
from robosim_cli.model.compile import compile_file

# Every run, in CI and locally, replays the same examples (derived from each test,
# no example database): the suite has no unseeded randomness, and a landing never
# hangs on a new random find. Exploring is bench/'s fuzzer's job.
settings.register_profile("deterministic", derandomize=True, deadline=None, database=None)
settings.load_profile("deterministic")

ROOT = Path(__file__).resolve().parent.parent
ROBOTS = ROOT / "robots"


# -- the command line in-process -------------------------------------------------------


def run_cli(*args, **kwargs):
    """`robosim ARGS` through click's CliRunner.

    CliRunner catches every exception and reports exit code 1 for a crash just as
    for a bad input, and the traceback never reaches the output. So a crash (any
    exception other than SystemExit) fails the calling test here, with its
    traceback chained."""
    from click.testing import CliRunner

    from robosim_cli.cli import cli

    result = CliRunner().invoke(cli, [str(a) for a in args], **kwargs)
    exc = result.exception
    if exc is not None and not isinstance(exc, SystemExit):
        command = " ".join(str(a) for a in args)
        raise AssertionError(f"robosim {command} crashed: {exc!r}\n{result.output}") from exc
    return result


def assert_exit(result, code: int) -> None:
    """The command ended the way robosim ends one: 0 with no exception at all, or
    SystemExit with `code` (1 bad input, 2 usage, 3 internal error)."""
    if code == 0:
        assert result.exception is None, f"{result.exception!r}\n{result.output}"
        assert result.exit_code == 0, result.output
    else:
        assert isinstance(result.exception, SystemExit), f"{result.exception!r}\n{result.output}"
        assert result.exit_code == code, result.output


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


def rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF's fixed-axis roll, pitch, yaw in radians: Rz(yaw) Ry(pitch) Rx(roll)."""
    return rotz(math.degrees(yaw)) @ roty(math.degrees(pitch)) @ rotx(math.degrees(roll))


def urdf_origin(el: ET.Element | None) -> np.ndarray:
    """An <origin xyz rpy> element (or its absence) as a 4 x 4 transform."""
    if el is None:
        return np.eye(4)
    xyz = [float(v) for v in (el.get("xyz") or "0 0 0").split()]
    return trans(*xyz) @ rpy(*[float(v) for v in (el.get("rpy") or "0 0 0").split()])


# -- URDF files read here, independently of robosim ---------------------------------

ONE_DOF = {"revolute": 1, "continuous": 1, "prismatic": 1, "fixed": 0, "planar": 3, "floating": 6}


def urdf_joints(path: Path) -> list[ET.Element]:
    return ET.parse(path).getroot().findall("joint")


def urdf_link_poses(path: Path, q: dict[str, float]) -> dict[str, np.ndarray]:
    """World pose of every link of a URDF tree, composed joint by joint by hand:
    parent @ origin @ motion about/along the joint's axis. `q` is in radians and
    metres; joints not in `q` are at 0, mimic joints follow their driver."""
    joints = urdf_joints(path)
    value = dict(q)
    for j in joints:
        m = j.find("mimic")
        if m is not None and j.get("name") not in value:
            driver = value.get(m.get("joint"), 0.0)
            value[j.get("name")] = float(m.get("multiplier", 1)) * driver + float(
                m.get("offset", 0)
            )
    children = {j.find("child").get("link") for j in joints}
    links = [link.get("name") for link in ET.parse(path).getroot().findall("link")]
    (root,) = [name for name in links if name not in children]
    poses = {root: np.eye(4)}
    pending = list(joints)
    while pending:
        ready = [j for j in pending if j.find("parent").get("link") in poses]
        assert ready, "the joints do not form a tree"
        for j in ready:
            pending.remove(j)
            axis_el = j.find("axis")
            axis = [
                float(v) for v in (axis_el.get("xyz") if axis_el is not None else "1 0 0").split()
            ]
            v = value.get(j.get("name"), 0.0)
            kind = j.get("type")
            if kind in ("revolute", "continuous"):
                motion = rot_axis(axis, math.degrees(v))
            elif kind == "prismatic":
                motion = trans(*(np.asarray(axis) / np.linalg.norm(axis) * v))
            else:
                assert kind == "fixed", f"{kind} joints are not composed here"
                motion = np.eye(4)
            parent = poses[j.find("parent").get("link")]
            poses[j.find("child").get("link")] = parent @ urdf_origin(j.find("origin")) @ motion
    return poses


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


def urdf_mimics(text: str) -> dict[str, tuple[str, float, float]]:
    """The <mimic> of each joint of a URDF's text, read here independently of robosim:
    joint -> (driver, multiplier, offset)."""
    out = {}
    for j in ET.fromstring(text).iter("joint"):
        m = j.find("mimic")
        if m is not None:
            out[j.get("name")] = (
                m.get("joint"),
                float(m.get("multiplier", 1)),
                float(m.get("offset", 0)),
            )
    return out


def wait_until(condition, what: str, ceiling: float) -> None:
    """Wait until `condition()` holds, polling; fail after `ceiling` seconds (a
    generous bound for a busy machine, never a measure of speed)."""
    import time

    deadline = time.monotonic() + ceiling
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail(f"not within {ceiling} s: {what}")
        time.sleep(0.05)
