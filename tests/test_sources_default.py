"""SOURCE is optional: the one program of the current folder, or robot.lsp among
several; a bare NAME means a local NAME.lsp or NAME.urdf before a bundled robot.

Poses are checked against the paper robot composed by hand (conftest)."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from conftest import ROBOTS, paper_robot_by_hand
from conftest import assert_exit as exited
from conftest import run_cli as run


@pytest.fixture
def here(tmp_path, monkeypatch):
    """An empty current folder; here(name, robot) copies robots/ROBOT.lsp into it."""
    monkeypatch.chdir(tmp_path)

    def _copy(name: str, robot: str = "paper_robot") -> None:
        shutil.copy(ROBOTS / f"{robot}.lsp", tmp_path / name)

    return _copy


def test_the_one_program_of_the_folder_is_used_and_said(here):
    here("arm.lsp")
    result = run("fk", "-j", "arm1=45", "--format", "json")
    exited(result, 0)
    assert "using arm.lsp (the one program in the current folder)" in result.stderr
    for name, m in paper_robot_by_hand(45).items():
        np.testing.assert_allclose(
            json.loads(result.stdout)["links"][name]["matrix"], m, atol=1e-12
        )


def test_robot_lsp_wins_among_several(here):
    here("robot.lsp", "scara")
    here("other.lsp")
    result = run("joints", "--format", "json")
    exited(result, 0)
    assert "using robot.lsp" in result.stderr and "other.lsp" in result.stderr
    names = [r["name"] for r in json.loads(result.stdout)]
    assert "arm1" in names and "quill" in names  # scara's joints, not the paper robot's


def test_several_programs_without_robot_lsp_is_a_usage_error(here):
    here("a.lsp")
    here("b.lsp")
    result = run("fk")
    exited(result, 2)
    assert "2 programs in the current folder, none of them robot.lsp: a.lsp, b.lsp" in (
        result.output
    )


def test_no_program_is_a_usage_error(here, tmp_path):
    (tmp_path / "notes.txt").write_text("no program here")
    for command in ("fk", "joints", "dyn", "export", "render"):
        result = run(command)
        exited(result, 2)
        assert "no SOURCE given and no .lsp program in the current folder" in result.output


def test_every_source_command_takes_no_source(here, tmp_path):
    here("robot.lsp")
    exited(run("dyn", "-j", "arm2=30"), 0)
    exited(run("export", "-o", "pose.glb"), 0)
    exited(run("render", "-o", "pic.png"), 0)
    assert (tmp_path / "pose.glb").stat().st_size > 0 and (tmp_path / "pic.png").exists()


def test_a_bare_name_means_a_local_file_before_a_bundled_robot(here, tmp_path):
    here("panda.lsp")  # the paper robot, named like a robot of example-robot-data
    result = run("fk", "panda", "-j", "arm1=45", "--format", "json")
    exited(result, 0)
    assert "panda is panda.lsp (before the bundled robot of that name)" in result.stderr
    got = json.loads(result.stdout)
    np.testing.assert_allclose(
        got["links"]["arm4"]["matrix"], paper_robot_by_hand(45)["arm4"], atol=1e-12
    )
    # A URDF file by its bare name too, and the .lsp first when both are there.
    exited(run("compile", "panda.lsp", "-o", tmp_path / "mine.urdf"), 0)
    result = run("joints", "mine", "--format", "json")
    exited(result, 0)
    assert "mine is mine.urdf" in result.stderr
    assert [r["name"] for r in json.loads(result.stdout)] == ["arm1", "arm2", "arm3", "arm4"]
    exited(run("compile", "panda.lsp", "-o", tmp_path / "panda.urdf"), 0)
    assert "panda is panda.lsp" in run("joints", "panda").stderr


def test_a_bundled_name_without_local_file_is_the_bundled_robot(here):
    result = run("joints", "ur5_robot", "--format", "json")
    exited(result, 0)
    assert "is ur5_robot" not in result.stderr
    import pinocchio as pin

    from robosim_cli.sources.robot_source import bundled_robots

    model = pin.buildModelFromUrdf(str(bundled_robots()["ur5_robot"]))
    assert [r["name"] for r in json.loads(result.stdout)] == list(model.names)[1:]


def test_a_missing_file_is_still_bad_input(here, tmp_path):
    result = run("fk", tmp_path / "nope.lsp")
    exited(result, 1)
    assert "no such file" in result.stderr
