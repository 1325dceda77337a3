"""Regressions for what the hostile review of issue 9 found after its first pass:
one output plan for demo and export series, messages that start with the file's
name, mimic followers within their own limits, and the reader's odd inputs."""

from __future__ import annotations

import json
import math
import os
import re
import struct

import numpy as np
import pytest
from conftest import assert_exit, run_cli

# -- one output plan ----------------------------------------------------------------


def test_demo_writes_nothing_when_one_of_its_files_cannot_be_written(tmp_path):
    out = tmp_path / "demo"
    (out / "paper_robot.png").mkdir(parents=True)  # the figure cannot be written
    result = run_cli("demo", "--out-dir", str(out))
    assert_exit(result, 1)
    assert "paper_robot.png" in result.stderr and "folder" in result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["paper_robot.png"]
    assert not list(out.glob(".*.tmp"))


def test_demo_refuses_a_symlink_out_of_its_folder(tmp_path):
    out, outside = tmp_path / "demo", tmp_path / "outside.glb"
    out.mkdir()
    outside.write_bytes(b"keep")
    os.symlink(outside, out / "paper_robot.glb")
    result = run_cli("demo", "--out-dir", str(out))
    assert_exit(result, 1)
    assert "outside the output folder" in result.stderr
    assert outside.read_bytes() == b"keep"
    assert not (out / "paper_robot.urdf").exists()


def test_an_export_series_stays_in_its_folder(tmp_path):
    out, outside = tmp_path / "poses", tmp_path / "outside.stl"
    out.mkdir()
    outside.write_bytes(b"keep")
    os.symlink(outside, out / "pose_001.stl")
    result = run_cli(
        "export",
        "robots/paper_robot.lsp",
        "--sweep",
        "arm1=0:90:3",
        "-o",
        str(out / "pose_%03d.stl"),
    )
    assert_exit(result, 1)
    assert "outside the output folder" in result.stderr
    assert outside.read_bytes() == b"keep"
    assert sorted(p.name for p in out.iterdir()) == ["pose_001.stl"]


# -- mimic followers keep their own limits --------------------------------------------

MIMIC_URDF = """<robot name="m">
  <link name="base"/><link name="a"/><link name="b"/>
  <joint name="d" type="revolute"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="f" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="1" velocity="1"/>
    <mimic joint="d" multiplier="0.1" offset="0"/></joint>
</robot>
"""


def test_a_mimic_follower_outside_its_own_limits_is_refused(tmp_path):
    urdf = tmp_path / "m.urdf"
    urdf.write_text(MIMIC_URDF)
    ok = run_cli("fk", urdf, "-j", "d=30", "--format", "json")
    assert_exit(ok, 0)
    # f = 0.1 * d (radians): 30 degrees drives f to 0.1 * pi / 6 m, within [0, 0.1]
    data = json.loads(ok.stdout)
    assert not re.search(r"-0\.0(?![0-9])", ok.stdout)  # no negative zero, rpy included
    assert data["joints"]["f"] == pytest.approx(0.1 * math.pi / 6, abs=1e-15)
    assert data["links"]["b"]["xyz"][0] == pytest.approx(0.1 * math.pi / 6 * math.cos(math.pi / 6))
    bad = run_cli("fk", urdf, "-j", "d=-30")
    assert_exit(bad, 1)
    assert (
        "f follows d (f = 0.1 * d), so f = -0.05235987756 m is outside its limits [0, 0.1] m"
        in (bad.stderr)
    )
    assert_exit(run_cli("fk", urdf, "-j", "d=-30", "--no-limits"), 0)


# -- what the reader and the messages make of odd text ---------------------------------


def test_a_byte_order_mark_is_not_a_character(tmp_path):
    path = tmp_path / "bom.lsp"
    path.write_bytes(b'\xef\xbb\xbf(r (draw (command "box" (0 0 0) (1 1 1))))\n(s x)\n')
    result = run_cli("check", path)
    assert_exit(result, 1)  # (s x) is a slot without a list: columns count from the (, not the BOM
    assert result.stderr.startswith(f"{path}:2:4: error: "), result.stderr
    path.write_bytes(b'\xef\xbb\xbf(r (draw (command "box" (0 0 0) (1 1 1))))\n')
    assert_exit(run_cli("check", path), 0)


def test_control_characters_are_shown_escaped_and_the_caret_stays_under_its_column(write):
    path = write('(r (a "\x1b[31m\x07")) )\n')
    result = run_cli("check", path)
    assert_exit(result, 1)
    first, quoted, caret = result.stderr.splitlines()[:3]
    assert "\x1b" not in result.stderr and "\x07" not in result.stderr
    assert first.startswith(f"{path}:1:") and quoted == '  (r (a "\\x1b[31m\\x07")) )'
    assert caret.index("^") == quoted.rindex(")")


@pytest.mark.parametrize(
    "color, rgba",
    [
        ("(1 1 1)", (1.0, 1.0, 1.0, 1.0)),  # 0..1 wins when both readings fit
        ("(255 128 0)", (1.0, 128 / 255, 0.0, 1.0)),
        ("(0.2 0.4 0.6 0.5)", (0.2, 0.4, 0.6, 0.5)),
    ],
)
def test_colours_are_0_to_1_or_whole_0_to_255(compile_text, color, rgba):
    robot = compile_text(f'(r (color {color}) (draw (command "box" (0 0 0) (1 1 1))))\n').robot
    assert robot.links[0].rgba == rgba


@pytest.mark.parametrize("color", ["(1 1 1.5)", "(0.5 128 0)", "(256 0 0)", "(1 1 1 2)"])
def test_an_ambiguous_colour_is_a_located_error(write, color):
    path = write(f'(r\n  (color {color}) (draw (command "box" (0 0 0) (1 1 1))))\n')
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert result.stderr.startswith(f"{path}:2:10: error: 'color' of 'r' is "), result.stderr


def _binary_stl(triangles) -> bytes:
    data = b"\0" * 80 + struct.pack("<I", len(triangles))
    for tri in triangles:
        data += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *v) for v in tri)
        data += b"\0\0"
    return data


def test_a_mesh_with_a_nan_vertex_is_refused_not_trimmed(write, tmp_path):
    tetra = [((0, 0, 0), (1, 0, 0), (0, 1, 0)), ((0, 0, 0), (1, 0, 0), (0, 0, 1))]
    tetra += [((0, 0, 0), (0, 1, 0), (0, 0, 1)), ((1, 0, 0), (0, 1, 0), (0, 0, 1))]
    (tmp_path / "ok.stl").write_bytes(_binary_stl(tetra))
    nan = [*tetra[:3], ((1, 0, 0), (0, 1, 0), (math.nan, 0, 1))]
    (tmp_path / "nan.stl").write_bytes(_binary_stl(nan))
    path = write('(r (draw (mesh "nan.stl")))\n')
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert result.stderr.startswith(f"{path}:1:10: error: cannot read mesh ")
    assert "1 of its 12 vertices are not finite" in result.stderr
    good = write('(r (draw (mesh "ok.stl")))\n', "good.lsp")
    assert_exit(run_cli("check", good), 0)


def test_render_pose_warnings_name_pose(tmp_path):
    result = run_cli(
        "render", "robots/paper_robot.lsp", "--pose", "arm1=0.5", "-o", tmp_path / "p.png"
    )
    assert_exit(result, 0)
    assert "warning: --pose arm1=0.5: robosim reads angles in degrees" in result.stderr
    assert "--joint" not in result.stderr


def test_a_chosen_root_leaves_the_rest_out_without_warnings():
    result = run_cli("check", "robots/paper_robot.lsp", "--root", "arm2")
    assert_exit(result, 0)
    assert "warning" not in result.stderr
    assert result.stderr.strip().endswith("ok, 4 links, 3 joints (1 fixed, 2 revolute)")


def test_show_takes_the_program_of_the_current_folder(tmp_path, monkeypatch):
    (tmp_path / "robot.lsp").write_text(open("robots/paper_robot.lsp").read())
    whole = run_cli("show", "robots/paper_robot.lsp", "arm4", "draw")
    monkeypatch.chdir(tmp_path)
    result = run_cli("show", "arm4", "draw")
    assert_exit(result, 0)
    assert "note: using robot.lsp (the one program in the current folder)" in result.stderr
    # the same report, but for the file's name
    assert result.stdout == whole.stdout.replace("robots/paper_robot.lsp", "robot.lsp")
    missing = run_cli("show", "robot.lsp")
    assert_exit(missing, 2)
    assert "Missing argument 'OBJECT'" in missing.stderr


def test_a_batch_header_names_its_bad_joint_at_its_column(tmp_path):
    csv = tmp_path / "q.csv"
    csv.write_text("arm1, nosuch\n1,2\n")
    result = run_cli("fk", "robots/paper_robot.lsp", "--batch", csv, "-o", tmp_path / "o.csv")
    assert_exit(result, 1)
    assert result.stderr.startswith(f"{csv}:1:7: error: unknown joint 'nosuch'")
    csv.write_text("")
    result = run_cli("fk", "robots/paper_robot.lsp", "--batch", csv, "-o", tmp_path / "o.csv")
    assert_exit(result, 1)
    assert result.stderr.startswith(f"{csv}: error: empty batch file")
    assert not (tmp_path / "o.csv").exists()


# -- errors the fuzzer placed in the prelude -------------------------------------------


def test_an_inheritance_cycle_through_the_prelude_is_told_at_the_users_object(write):
    path = write("(basedraw (a-kind-of sphere0))\n")
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert result.stderr.startswith(
        f"{path}:1:22: error: inheritance cycle: sphere0 -> basedraw -> sphere0"
    ), result.stderr


def test_a_flat_box_from_a_template_is_blamed_on_the_users_slot(write):
    path = write("(arm (width 1) (a-kind-of box0) (length 2) (height 0))\n")
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert result.stderr.startswith(
        f"{path}:1:52: error: 'height' of 'arm' is 0, but \"box\" corners (0 0 0) and (1 2 0)"
    ), result.stderr
    assert "note: in 'draw' of 'arm', inherited from 'box0'" in result.stderr


MIMIC_PROGRAM = """(r (children (d1)) (draw (command "box" (0 0 0) (1 1 1))))
(d1 (parents (r)) (joint revolute) (limits (-90 90)) (children (f1))
    (draw (command "box" (0 0 0) (1 1 1))))
(f1 (parents (d1)) (joint revolute) (limits (-30 30)) (mimic (d1 2 0))
    (draw (command "box" (0 0 0) (1 1 1))))
"""


def test_batches_keep_mimic_followers_within_their_limits(write, tmp_path):
    import numpy as np

    path = write(MIMIC_PROGRAM)
    csv = tmp_path / "b.csv"
    csv.write_text("d1\n10\n20\n")  # f1 = 2 * d1: 40 deg is beyond its 30
    result = run_cli("fk", path, "--batch", csv, "-o", tmp_path / "o.csv")
    assert_exit(result, 1)
    assert result.stderr.startswith(
        f"{csv}:3:1: error: row 2: f1 follows d1 (f1 = 2 * d1), so f1 = 40 deg is outside"
    )
    npy = tmp_path / "b.npy"
    np.save(npy, np.array([[0.1], [0.5]]))  # radians: 2 * 0.5 rad > 30 deg
    result = run_cli("fk", path, "--batch", npy, "-o", tmp_path / "o.npy")
    assert_exit(result, 1)
    assert result.stderr.startswith(f"{npy}: error: row 2: f1 follows d1")
    assert not (tmp_path / "o.csv").exists() and not (tmp_path / "o.npy").exists()
    allowed = run_cli("fk", path, "--batch", npy, "--no-limits", "-o", tmp_path / "o.npy")
    assert_exit(allowed, 0)


@pytest.mark.parametrize(
    "args",
    [
        ["fk", "-j", "x=1"],
        ["dyn", "-j", "x=1"],
        ["export", "-j", "robot=1", "-o", "o.glb"],
        ["export", "--sweep", "robot=0:1:3", "-o", "o.glb"],
        ["render", "--pose", "robot=1", "-o", "o.png"],
    ],
)
def test_a_robot_without_movable_joints_names_none(write, tmp_path, monkeypatch, args):
    path = write("(robot (a-kind-of (box0)) (width 1) (length 1) (height 1))\n")
    monkeypatch.chdir(tmp_path)
    result = run_cli(args[0], path, *args[1:])
    assert_exit(result, 1)
    assert "the robot has no joints that take a value" in result.stderr


def test_lines_are_quoted_as_the_reader_counts_them(write):
    # a form feed and U+2028 end no line for the reader, so the quote is line 2 itself
    path = write(
        '; comment \x0c with form feed \u2028 and LS\n(r (draw (command "box" (0 0 0) (1 1 "h"))))\n'
    )
    result = run_cli("check", path)
    assert_exit(result, 1)
    first, quoted, caret = result.stderr.splitlines()[:3]
    assert first.startswith(f"{path}:2:10: error: ")
    assert quoted == '  (r (draw (command "box" (0 0 0) (1 1 "h"))))'
    assert caret == "           ^"


def test_format_characters_are_escaped_and_the_caret_counts_them(write):
    path = write('(r (a "\u202e\u200b\x85\x0b")) )\n')
    result = run_cli("check", path)
    assert_exit(result, 1)
    first, quoted, caret = result.stderr.splitlines()[:3]
    assert quoted == '  (r (a "\\u202e\\u200b\\x85\\x0b")) )'
    assert caret.index("^") == quoted.rindex(")")
    assert "\u202e" not in result.stderr


def test_fk_says_the_units_of_a_csv_and_refuses_an_unknown_extension(tmp_path):
    result = run_cli("fk", "robots/paper_robot.lsp", "-j", "arm1=30", "--format", "csv")
    assert_exit(result, 0)
    assert result.stdout.startswith("link,x,y,z,roll,pitch,yaw,qx,qy,qz,qw\n")
    assert "x y z in m; roll pitch yaw in degrees" in result.stderr
    wrote = run_cli("fk", "robots/paper_robot.lsp", "-o", tmp_path / "p.csv")
    assert "5 frames as csv (x y z in m; roll pitch yaw in degrees" in wrote.stderr
    bad = run_cli("fk", "robots/paper_robot.lsp", "-o", tmp_path / "p.yaml")
    assert_exit(bad, 2)
    assert "fk writes .txt (table), .json or .csv" in bad.stderr
    assert not (tmp_path / "p.yaml").exists()
    assert_exit(
        run_cli("fk", "robots/paper_robot.lsp", "--format", "json", "-o", tmp_path / "p.yaml"), 0
    )


def test_paths_are_paths_and_huge_numbers_say_their_length(write, tmp_path):
    result = run_cli("fk", "/dev/zero")
    assert_exit(result, 1)
    assert result.stderr.startswith("/dev/zero: error: this is not a regular file")
    result = run_cli("joints", "./nosuch")
    assert_exit(result, 1)
    assert result.stderr.startswith("./nosuch: error: no such file")
    path = write("(r (v " + "9" * 400 + "))\n")
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert "number 999999999999...999999 (400 characters) is too large" in result.stderr


def test_demo_out_dir_must_be_a_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "robosim-demo").write_text("mine")
    result = run_cli("demo")
    assert_exit(result, 1)
    assert result.stderr.startswith("robosim-demo: error: this is a file")
    assert (tmp_path / "robosim-demo").read_text() == "mine"
    os.symlink(tmp_path / "nothing", tmp_path / "dangling")
    result = run_cli("demo", "--out-dir", "dangling")
    assert_exit(result, 1)
    assert result.stderr.startswith("dangling: error: this is a symlink to nothing")


def test_show_takes_a_folder_name_as_the_object(tmp_path, monkeypatch):
    (tmp_path / "robot.lsp").write_text(open("robots/paper_robot.lsp").read())
    (tmp_path / "arm2").mkdir()
    monkeypatch.chdir(tmp_path)
    result = run_cli("show", "arm2")
    assert_exit(result, 0)
    assert result.stdout.startswith("arm2  (robot.lsp:")


def test_pose_values_are_named_pose(tmp_path):
    result = run_cli(
        "render", "robots/paper_robot.lsp", "--pose", "arm1=", "-o", tmp_path / "p.png"
    )
    assert_exit(result, 1)
    assert "--pose arm1=: '' is not a finite number" in result.stderr


def test_file_level_errors_start_with_the_file(tmp_path):
    import numpy as np

    npy = tmp_path / "q.npy"
    np.save(npy, np.zeros((2, 7)))
    result = run_cli("fk", "robots/paper_robot.lsp", "--batch", npy, "-o", tmp_path / "o.npy")
    assert_exit(result, 1)
    assert result.stderr.startswith(f"{npy}: error: expected an N x 4 array")
    out, outside = tmp_path / "d", tmp_path / "outside.stl"
    out.mkdir()
    os.symlink(outside, out / "pose_0.stl")
    result = run_cli(
        "export", "robots/paper_robot.lsp", "--sweep", "arm1=0:90:2", "-o", out / "pose_%d.stl"
    )
    assert_exit(result, 1)
    assert result.stderr.startswith(
        f"{out / 'pose_0.stl'}: error: refusing to write this file: it is outside the output folder"
    )
    assert "(it is a symlink to " in result.stderr


def test_a_series_pads_to_a_bounded_width(tmp_path):
    result = run_cli(
        "export",
        "robots/paper_robot.lsp",
        "--sweep",
        "arm1=0:10:2",
        "-o",
        tmp_path / "p_%0999999d.stl",
    )
    assert_exit(result, 2)
    assert len(result.stderr) < 1000 and "pads numbers to more than 12 digits" in result.stderr


def test_ik_and_path_on_a_robot_without_joints_are_errors_not_crashes(write):
    import pinocchio as pin

    from robosim_cli.kinematics.layer import kinematics_of
    from robosim_cli.motion.ik import IkSolver
    from robosim_cli.sources.robot_source import resolve_source

    path = write("(robot (a-kind-of (box0)) (width 1) (length 1) (height 1))\n")
    result = run_cli("path", path, "--frame", "robot", "--via", "0 0 1")
    assert_exit(result, 1)  # was a segmentation fault in Pinocchio's Jacobians (nv = 0)
    assert "no IK solution for frame 'robot'" in result.stderr
    kin = kinematics_of(resolve_source(str(path)))
    solver = IkSolver(kin, kin.frame_id("robot"))
    here = solver.solve(pin.SE3.Identity(), pin.neutral(kin.model))
    assert here.success and here.position_error == 0.0 and here.iterations == 0
    away = solver.solve(pin.SE3(np.eye(3), np.array([0.0, 0.0, 1.0])), pin.neutral(kin.model))
    assert not away.success and away.position_error == pytest.approx(1.0)


# -- the fuzzer's last findings (10^5 inputs, seed 1) ------------------------------------


def test_a_collision_mesh_no_reader_loads_is_a_located_error(write, tmp_path):
    (tmp_path / "garbage.glb").write_bytes(bytes(range(64)))  # no glTF header
    path = write('(m (collision (mesh "garbage.glb")))\n')
    result = run_cli("compile", path, "-o", tmp_path / "out" / "m.urdf")
    assert_exit(result, 1)  # Pinocchio's geometry loader refused the URDF it wrote
    assert f"{path}:1:15: error: cannot read mesh " in result.stderr
    assert not (tmp_path / "out").exists()


def test_a_mass_that_underflows_is_a_located_error(write):
    path = write("(l (depth 1) (density 1e-320) (a-kind-of cone0) (radius .1))\n")
    result = run_cli("check", path)
    assert_exit(result, 1)  # was exit 0 with izz="0" (not positive definite)
    assert result.stderr.startswith(f"{path}:1:23: error: the mass properties of 'l' underflow")


@pytest.mark.parametrize(
    "program, col, slot",
    [
        ("(. (center (0 1 1e20)) (a-kind-of rect))", 12, "'center' of '.' is (0 1 1e+20)"),
        ("(m (a-kind-of rect) (center (())))", 29, "'center' of 'm' is (nil)"),
        ("(m (center (1 1)) (a-kind-of rect))", 12, "'center' of 'm' is (1 1)"),
        ("(a (height 1.7e308) (center (0 1e308)) (a-kind-of rect))", 12, "'height' of 'a'"),
    ],
)
def test_errors_behind_a_templates_intermediate_slots_are_at_the_users_slot(
    write, program, col, slot
):
    path = write(program + "\n")
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert result.stderr.startswith(f"{path}:1:{col}: error: {slot}"), result.stderr
    assert "note: in " in result.stderr and "inherited from 'rect'" in result.stderr


def test_a_flat_box_of_two_dimensional_corners_is_located(write):
    path = write('(m (draw (command "box" (0 0) (5 1))))\n')  # found by the fuzzer: IndexError
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert result.stderr.startswith(f'{path}:1:10: error: "box" corners (0 0) and (5 1)')


def test_a_bundled_robot_whose_name_has_a_folder_in_it_is_found(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run_cli("robots", "--format", "json")
    names = [e["name"] for e in json.loads(result.stdout) if "/" in e["name"] and e["loads"]]
    assert names, "example-robot-data lists robots by folder/name"
    result = run_cli("joints", names[0])
    assert_exit(result, 0)


def test_a_collision_dae_trimesh_reads_no_triangles_of_is_not_refused(write, tmp_path):
    import importlib.metadata

    root = importlib.metadata.distribution("example-robot-data").locate_file(
        "cmeel.prefix/share/example-robot-data/robots"
    )
    foot = next(iter(__import__("pathlib").Path(root).rglob("anymal_foot.dae")))
    path = write(f'(m (draw (command "box" (0 0 0) (1 1 1))) (collision (mesh "{foot}")))\n')
    result = run_cli("compile", path, "-o", tmp_path / "m.urdf")
    assert_exit(result, 0)  # Pinocchio's assimp reads it; robosim must not refuse it


ONE_JOINT = """<robot name="one"><link name="base"/><link name="l1"/><link name="tip"/>
<joint name="a" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="t" type="fixed"><parent link="l1"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
</robot>
"""


def test_the_jacobian_of_a_one_joint_robot(tmp_path):
    urdf = tmp_path / "one.urdf"
    urdf.write_text(ONE_JOINT)
    result = run_cli("fk", urdf, "--jacobian", "tip", "-j", "a=30", "--format", "json")
    assert_exit(result, 0)  # was an internal error: Pinocchio's Jacobian is 1-D when nv == 1
    jac = json.loads(result.stdout)["jacobian"]
    rows = jac["matrix"] if isinstance(jac, dict) else jac
    flat = np.asarray(rows, float).ravel()
    # d(tip)/da = z x (0.5 cos 30, 0.5 sin 30, 0) = (-0.25, 0.433.., 0), w = (0, 0, 1)
    expected = [-0.5 * math.sin(math.pi / 6), 0.5 * math.cos(math.pi / 6), 0, 0, 0, 1]
    np.testing.assert_allclose(flat, expected, atol=1e-12)
