"""Where outputs go and in which format: `-o -` is standard output, the format
follows the extension, export and render have default outputs; angles that look
like radians given in degrees are warned about."""

from __future__ import annotations

import csv
import io
import json
import shutil

import numpy as np
import pytest
from conftest import ROBOTS, paper_robot_by_hand
from conftest import assert_exit as exited
from conftest import run_cli as run

PAPER = ROBOTS / "paper_robot.lsp"


@pytest.fixture
def here(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


# -- fk -o --------------------------------------------------------------------------


def test_dash_is_standard_output(here):
    result = run("fk", PAPER, "-j", "arm1=45", "-o", "-")
    exited(result, 0)
    assert result.stdout.splitlines()[0].split()[:4] == ["link", "x", "y", "z"]
    assert not (here / "-").exists() and list(here.iterdir()) == []
    result = run("fk", PAPER, "-j", "arm1=45", "-o", "-", "--format", "json")
    got = json.loads(result.stdout)
    np.testing.assert_allclose(
        got["links"]["arm4"]["matrix"], paper_robot_by_hand(45)["arm4"], atol=1e-12
    )


def test_batch_to_dash_writes_csv_on_standard_output(here):
    batch = here / "q.csv"
    batch.write_text("arm1\n45\n")
    result = run("fk", PAPER, "--batch", batch, "-o", "-")
    exited(result, 0)
    (row,) = csv.DictReader(io.StringIO(result.stdout))
    np.testing.assert_allclose(
        [float(row[k]) for k in "xyz"], paper_robot_by_hand(45)["arm4"][:3, 3], atol=1e-12
    )
    assert "wrote standard output" in result.stderr and not (here / "-").exists()


@pytest.mark.parametrize(
    "name, fmt", [("pose.json", "json"), ("pose.csv", "csv"), ("pose.txt", "table")]
)
def test_the_format_follows_the_extension(here, name, fmt):
    result = run("fk", PAPER, "-j", "arm1=45", "-o", name)
    exited(result, 0)
    text = (here / name).read_text()
    if fmt == "json":
        got = json.loads(text)["links"]["arm1"]["xyz"]
    elif fmt == "csv":
        got = [float(next(r for r in csv.DictReader(io.StringIO(text)) if r["link"] == "arm1")[k])
               for k in "xyz"]  # fmt: skip
    else:
        got = [float(v) for v in text.splitlines()[2].split()[1:4]]
    np.testing.assert_allclose(got, paper_robot_by_hand(45)["arm1"][:3, 3], atol=1e-6)
    assert f"wrote {name}" in result.stderr and f"as {fmt}" in result.stderr


def test_format_and_extension_that_disagree_are_a_usage_error(here):
    result = run("fk", PAPER, "--format", "json", "-o", "pose.csv")
    exited(result, 2)
    assert "disagree" in result.output and not (here / "pose.csv").exists()


def test_format_names_the_format_of_another_extension(here):
    exited(run("fk", PAPER, "--format", "json", "-o", "pose.out"), 0)
    json.loads((here / "pose.out").read_text())
    exited(run("fk", PAPER, "--format", "csv", "-o", "pose.csv"), 0)  # agreeing is fine


# -- default outputs -----------------------------------------------------------------


def test_export_and_render_write_beside_the_program(tmp_path, here):
    folder = tmp_path / "progs"
    folder.mkdir()
    shutil.copy(PAPER, folder / "arm.lsp")
    result = run("export", folder / "arm.lsp")
    exited(result, 0)
    assert (folder / "arm.glb").stat().st_size > 0
    assert f"wrote {folder / 'arm.glb'}: 5 links" in result.stderr
    result = run("render", folder / "arm.lsp")
    exited(result, 0)
    assert (folder / "arm.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"wrote {folder / 'arm.png'}:" in result.stderr


def test_a_urdf_or_bundled_robot_is_exported_into_the_current_folder(tmp_path, here):
    urdf = tmp_path / "elsewhere" / "paper.urdf"
    urdf.parent.mkdir()
    exited(run("compile", PAPER, "-o", urdf), 0)
    result = run("export", urdf)
    exited(result, 0)
    assert (here / "paper.glb").exists() and "wrote paper.glb:" in result.stderr
    assert not (urdf.parent / "paper.glb").exists()
    result = run("export", "double_pendulum_simple")
    exited(result, 0)
    assert (here / "double_pendulum_simple.glb").exists()
    assert "wrote double_pendulum_simple.glb:" in result.stderr


# -- angles that look like radians ----------------------------------------------------


@pytest.mark.parametrize(
    "args, warned",
    [
        (["-j", "arm1=0.785"], True),
        (["-j", "arm1=0.785,arm2=-1.57"], True),
        (["-j", "arm1=0,arm2=1.5708"], True),  # zero reads the same in both units
        (["-j", "arm1=45"], False),
        (["-j", "arm1=0.785,arm2=90"], False),  # not every angle looks like radians
        (["-j", "arm1=12.5"], False),  # beyond 2π: degrees
        (["-j", "arm1=0.785", "--rad"], False),
        (["-j", "arm1=0"], False),
    ],
)
def test_radian_looking_angles_are_warned(args, warned):
    result = run("fk", PAPER, *args)
    exited(result, 0)
    assert ("robosim reads angles in degrees" in result.stderr) == warned, result.stderr
    if warned:
        assert "add --rad" in result.stderr


def test_radian_looking_angles_in_other_commands(tmp_path):
    result = run("dyn", PAPER, "-j", "arm2=1.2")
    assert "--joint arm2=1.2: robosim reads angles in degrees" in result.stderr
    result = run("render", PAPER, "--pose", "arm1=0.5", "-o", tmp_path / "p.png")
    exited(result, 0)
    assert "arm1=0.5: robosim reads angles in degrees" in result.stderr
    result = run("export", PAPER, "--sweep", "arm1=0:1.57:3", "-o", tmp_path / "s.glb")
    exited(result, 0)
    assert "--sweep arm1=1.57: robosim reads angles in degrees" in result.stderr
    result = run("export", PAPER, "--sweep", "arm1=0:90:3", "-o", tmp_path / "t.glb")
    assert "reads angles in degrees" not in result.stderr


def test_prismatic_values_are_not_angles():
    result = run("fk", ROBOTS / "scara.lsp", "-j", "quill=0.1")
    exited(result, 0)
    assert "degrees" not in result.stderr
