"""The home pose: where every joint given no -j value stands.

Home is q = 0 (Pinocchio's neutral), or a program's `(home V)`, brought within
the joint's limits and its mimic followers' limits, said once in a note; a value
the user types outside the limits stays an error. Expected poses come from
Pinocchio run directly on the URDF, at a q built here."""

from __future__ import annotations

import csv
import io
import json
import math

import pinocchio as pin
import pytest
from conftest import assert_exit, pinocchio_placements, run_cli
from glb import Glb

INERTIA = '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>'


def _link(name: str, mass: float) -> str:
    return (
        f'<link name="{name}"><visual><geometry><box size="0.02 0.02 0.02"/></geometry></visual>'
        f'<inertial><mass value="{mass}"/>{INERTIA}</inertial></link>'
    )


# An arm with a gripper as Interbotix arms have: the left finger's limits exclude
# 0, and the right finger mimics it (-1 x), with limits that exclude 0 too.
GRIPPER = f"""<robot name="grip">
  {_link("base", 1.0)}{_link("arm", 0.5)}{_link("left", 0.1)}{_link("right", 0.1)}
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="1"/></joint>
  <joint name="left_finger" type="prismatic"><parent link="arm"/><child link="left"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0.015" upper="0.037" effort="10" velocity="1"/></joint>
  <joint name="right_finger" type="prismatic"><parent link="arm"/><child link="right"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.037" upper="-0.015" effort="10" velocity="1"/>
    <mimic joint="left_finger" multiplier="-1" offset="0"/></joint>
</robot>
"""
NOTE = (
    "note: left_finger's home 0 m is outside its limits [0.015, 0.037] m; "
    "using 0.015 m (give -j to choose)"
)


@pytest.fixture
def gripper(tmp_path):
    path = tmp_path / "grip.urdf"
    path.write_text(GRIPPER)
    return path


# The clamped home, built by hand: the finger at its lower limit, its follower at -1 x that.
CLAMPED = {"shoulder": 0.0, "left_finger": 0.015, "right_finger": -0.015}


def test_fk_without_values_uses_the_home_brought_within_the_limits(gripper):
    result = run_cli("fk", gripper, "--format", "json")
    assert_exit(result, 0)
    assert result.stderr.count(NOTE) == 1, result.stderr
    assert result.stderr.count("note:") == 1
    data = json.loads(result.stdout)
    assert data["joints"] == pytest.approx(CLAMPED, abs=1e-15)
    expected = pinocchio_placements(GRIPPER, CLAMPED)
    for link in ("base", "arm", "left", "right"):
        assert data["links"][link]["xyz"] == pytest.approx(expected[link][:3, 3], abs=1e-12)


def test_dyn_and_export_run_at_the_same_home(gripper, tmp_path):
    result = run_cli("dyn", gripper, "--format", "json")
    assert_exit(result, 0)
    assert result.stderr.count(NOTE) == 1, result.stderr
    data = json.loads(result.stdout)
    assert data["values"] == pytest.approx(CLAMPED, abs=1e-15)
    model = pin.buildModelFromXML(GRIPPER)
    q = pin.neutral(model)
    for name, value in CLAMPED.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    tau = pin.computeGeneralizedGravity(model, model.createData(), q)
    for name, value in zip(data["joints"], tau):
        assert data["gravity_torque"][name] == pytest.approx(value, abs=1e-9)

    out = tmp_path / "grip.glb"
    result = run_cli("export", gripper, "-o", out)
    assert_exit(result, 0)
    assert result.stderr.count(NOTE) == 1, result.stderr
    glb = Glb(out)
    expected = pinocchio_placements(GRIPPER, CLAMPED)
    for link in ("left", "right"):
        assert glb.node_matrix(link) == pytest.approx(expected[link], abs=1e-6)
    # a sweep sets the finger itself: no home to speak of
    swept = run_cli("export", gripper, "--sweep", "left_finger=0.02:0.03:3", "-o", out)
    assert_exit(swept, 0)
    assert "note:" not in swept.stderr, swept.stderr


def test_a_value_typed_outside_the_limits_is_still_an_error(gripper):
    result = run_cli("fk", gripper, "-j", "left_finger=0")
    assert_exit(result, 1)
    assert "error: left_finger = 0 m is outside its limits [0.015, 0.037] m" in result.stderr
    assert "note:" not in result.stderr  # the joint was given: no home to speak of
    given = run_cli("fk", gripper, "-j", "left_finger=0.03", "--format", "json")
    assert_exit(given, 0)
    assert "note:" not in given.stderr
    assert json.loads(given.stdout)["joints"]["right_finger"] == pytest.approx(-0.03)


def test_batches_hold_the_joints_they_do_not_give_at_home(gripper, tmp_path):
    batch = tmp_path / "q.csv"
    batch.write_text("shoulder\n0\n30\n")
    out = tmp_path / "poses.csv"
    result = run_cli("fk", gripper, "--batch", batch, "-o", out, "--frame", "left")
    assert_exit(result, 0)
    assert result.stderr.count(NOTE) == 1, result.stderr
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    for row, shoulder in zip(rows, (0.0, math.radians(30))):
        expected = pinocchio_placements(GRIPPER, {**CLAMPED, "shoulder": shoulder})["left"]
        xyz = [float(row[c]) for c in "xyz"]
        assert xyz == pytest.approx(expected[:3, 3], abs=1e-9)
    # a batch that gives the finger itself: nothing stands at home, no note
    full = tmp_path / "full.csv"
    full.write_text("shoulder,left_finger\n0,0.02\n")
    result = run_cli("fk", gripper, "--batch", full, "-o", out, "--frame", "left")
    assert_exit(result, 0)
    assert "note:" not in result.stderr


def test_ik_path_and_render_start_from_the_same_home(gripper, tmp_path):
    ik = run_cli(
        "ik",
        gripper,
        "--frame",
        "arm",
        "--target",
        "0 0 0.2",
        "--position-only",
        "--format",
        "json",
    )
    assert_exit(ik, 0)
    assert ik.stderr.count(NOTE) == 1, ik.stderr
    joints = json.loads(ik.stdout)["joints"]
    assert (joints["left_finger"], joints["right_finger"]) == pytest.approx((0.015, -0.015))
    out = tmp_path / "path.csv"
    path = run_cli("path", gripper, "--frame", "left", "--via-joints", "shoulder=20", "-o", out)
    assert_exit(path, 0)
    assert path.stderr.count(NOTE) == 1, path.stderr
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    finger = next(k for k in rows[0] if k.startswith("left_finger"))
    assert {float(r[finger]) for r in rows} == {0.015}
    render = run_cli("render", gripper, "-o", tmp_path / "grip.png")
    assert_exit(render, 0)
    assert render.stderr.count(NOTE) == 1, render.stderr


def test_a_follower_narrows_its_drivers_home(tmp_path):
    """d's own limits hold 0, but f = 0.1 * d (radians to metres) must stay in
    [0.05, 0.1] m: d's home is the nearest value that keeps it there, 0.5 rad."""
    urdf = """<robot name="m">
  <link name="base"/><link name="a"/><link name="b"/>
  <joint name="d" type="revolute"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="f" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/>
    <limit lower="0.05" upper="0.1" effort="1" velocity="1"/>
    <mimic joint="d" multiplier="0.1" offset="0"/></joint>
</robot>
"""
    path = tmp_path / "m.urdf"
    path.write_text(urdf)
    result = run_cli("fk", path, "--format", "json")
    assert_exit(result, 0)
    assert result.stderr.count("note: d's home 0 deg puts f (f = 0.1 * d) outside its limits") == 1
    data = json.loads(result.stdout)
    assert data["joints"]["d"] == pytest.approx(math.degrees(0.5))
    expected = pinocchio_placements(urdf, {"d": 0.5, "f": 0.05})["b"]
    assert data["links"]["b"]["xyz"] == pytest.approx(expected[:3, 3], abs=1e-12)


# -- a program's (home V) --------------------------------------------------------------

PROGRAM = """(base (draw (command "box" (0 0 0) (0.2 0.2 0.1))) (children (arm)))
(arm
  (parents (base))
  (children (slider))
  (model_point (0 0 0.1))
  (axis (1 0 0))
  (limits (-90 90))
  HOME
  (draw (command "box" (0 0 0) (0.05 0.05 0.5))))
(slider
  (parents (arm))
  (joint prismatic)
  (model_point (0 0 0.5))
  (limits (0 0.2))
  SLIDE
  (draw (command "box" (0 0 0) (0.05 0.05 0.05))))
"""


def program(write, home: str = "", slide: str = ""):
    return write(PROGRAM.replace("HOME", home).replace("SLIDE", slide))


def fk_json(*args) -> dict:
    result = run_cli("fk", *args, "--format", "json")
    assert_exit(result, 0)
    return json.loads(result.stdout)


def test_a_program_names_its_home_in_a_slot(write):
    path = program(write, "(home 30)", "(home 0.15)")
    at_home = fk_json(path)
    typed = fk_json(path, "-j", "arm=30,slider=0.15")
    assert at_home == typed
    assert at_home["joints"] == {"arm": 30.0, "slider": 0.15}
    # -j still chooses; the others keep their home
    moved = fk_json(path, "-j", "arm=-45")
    assert moved["joints"] == {"arm": -45.0, "slider": 0.15}
    # (rad X) as in every degree slot; dyn starts there too
    path = program(write, "(home (rad 0.5))")
    assert fk_json(path)["joints"]["arm"] == pytest.approx(math.degrees(0.5))
    result = run_cli("dyn", path, "--rad", "--format", "json")
    assert_exit(result, 0)
    assert json.loads(result.stdout)["values"]["arm"] == 0.5


def test_the_home_slot_leaves_the_urdf_as_it_is(write, tmp_path):
    outs = []
    for home in ("", "(home 30)"):
        out = tmp_path / f"r{len(outs)}.urdf"
        assert_exit(run_cli("compile", program(write, home), "-o", out), 0)
        outs.append(out.read_text())
    assert outs[0] == outs[1]


def test_a_home_outside_the_limits_is_an_error_at_its_value(write):
    path = program(write, "(home 500)")
    result = run_cli("fk", path)
    assert_exit(result, 1)
    line = PROGRAM.splitlines().index("  HOME") + 1
    col = len("  (home ") + 1
    where = (
        f"{path}:{line}:{col}: error: 'home' of 'arm' is 500 degrees, outside its limits "
        "(-90 90) degrees"
    )
    assert where in result.stderr, result.stderr
    assert "(home 500)" in result.stderr and "^" in result.stderr
    check = run_cli("check", program(write, "", "(home 0.3)"))
    assert_exit(check, 1)
    assert "'home' of 'slider' is 0.3 m, outside its limits (0 0.2) m" in check.stderr
    radians = run_cli("check", program(write, "(home (rad 3))"))  # 3 rad: 171.9 degrees
    assert_exit(radians, 1)
    assert "'home' of 'arm' is (rad 3.0), outside its limits (-90 90) degrees" in radians.stderr


def test_a_home_that_drives_a_follower_outside_its_limits_is_an_error_at_its_value(write):
    """(home 0.03) of a finger within its own limits (0 0.04), whose follower
    (mimic 0.5 x, limits (0 0.01)) would stand at 0.015 m: an error at 0.03 as the
    same value typed with -j is, not a note with 0.015 used."""
    follower = """(finger2
  (parents (arm))
  (joint prismatic)
  (model_point (0 0 0.5))
  (limits (0 0.01))
  (mimic (slider 0.5))
  (draw (command "box" (0 0 0) (0.05 0.05 0.05))))
"""
    text = PROGRAM.replace("HOME", "").replace("(children (slider))", "(children (slider finger2))")
    text = text.replace("(limits (0 0.2))", "(limits (0 0.04))").replace("SLIDE", "(home 0.03)")
    typed = run_cli("fk", write(text.replace("(home 0.03)", "") + follower), "-j", "slider=0.03")
    assert_exit(typed, 1)  # the reference: the same value typed
    assert "finger2 = 0.015 m is outside its limits [0, 0.01] m" in typed.stderr
    path = write(text + follower)
    for command in ("fk", "check"):
        result = run_cli(command, path)
        assert_exit(result, 1)
        line = text.splitlines().index("  (home 0.03)") + 1
        where = (
            f"{path}:{line}:{len('  (home ') + 1}: error: 'home' of 'slider' is 0.03 m, which puts "
            "its mimic follower 'finger2' at 0.015 m, outside its limits (0 0.01) m"
        )
        assert where in result.stderr, result.stderr
        assert "note:" not in result.stderr
    within = run_cli("fk", write(text.replace("(home 0.03)", "(home 0.02)") + follower))
    assert_exit(within, 0)  # 0.5 * 0.02 = 0.01 m: at the follower's limit


def test_a_home_on_a_fixed_joint_or_a_mimic_is_ignored_with_a_warning(write):
    text = PROGRAM.replace("HOME", "").replace("SLIDE", "(mimic (arm 0.001)) (home 0.1)")
    path = write(text.replace("(limits (0 0.2))", "(limits (-0.2 0.2))"))
    result = run_cli("fk", path, "--format", "json")
    assert_exit(result, 0)
    assert "warning: 'slider' is a mimic joint, which follows its driver: its home" in (
        result.stderr
    )
    assert json.loads(result.stdout)["joints"]["slider"] == 0.0
    fixed = write(PROGRAM.replace("HOME", "(joint fixed) (home 10)").replace("SLIDE", ""))
    result = run_cli("fk", fixed)
    assert_exit(result, 0)
    assert "warning: 'arm' is a fixed joint: its home is ignored" in result.stderr


def test_the_viewer_starts_at_the_home_fk_uses(write, gripper):
    from robosim_cli.drawing.viewer import ViewerScene
    from robosim_cli.kinematics.layer import kinematics_of
    from robosim_cli.sources.robot_source import resolve_source

    for source, homes in (
        (program(write, "(home 30)", "(home 0.15)"), {"arm": 30, "slider": 0.15}),
        (gripper, {"shoulder": 0, "left_finger": 0.015}),
    ):
        src = resolve_source(str(source), None, [])
        scene = ViewerScene(src, kinematics_of(src))
        assert {s.joint: s.home for s in scene.sliders()} == pytest.approx(homes)


def test_a_program_whose_limits_exclude_zero_gets_the_note_not_a_warning(write):
    """As an imported panda's joint 4 (-176 .. -4 deg): every command used to warn at
    the limits that q = 0 lies outside them; now the home is -4 deg, said once."""
    path = write(PROGRAM.replace("HOME", "").replace("SLIDE", "").replace("(-90 90)", "(-176 -4)"))
    for command in ("fk", "dyn", "check"):
        result = run_cli(command, path)
        assert_exit(result, 0)
        assert "warning:" not in result.stderr, result.stderr
    result = run_cli("fk", path, "--format", "json")
    assert result.stderr.count("note: arm's home 0 deg is outside its limits [-176, -4] deg") == 1
    assert json.loads(result.stdout)["joints"]["arm"] == -4.0


def test_joints_shows_each_home_that_is_not_zero(gripper, write):
    result = run_cli("joints", gripper)
    assert_exit(result, 0)
    assert "home: left_finger = 0.015 m (0 m is outside its limits)" in result.stdout
    assert "home: shoulder" not in result.stdout  # 0, within its limits
    rows = {r["name"]: r for r in json.loads(run_cli("joints", gripper, "--format", "json").stdout)}
    assert (rows["shoulder"]["home"], rows["left_finger"]["home"]) == (0.0, 0.015)
    path = program(write, "(home 30)")
    result = run_cli("joints", path)
    assert_exit(result, 0)
    assert "home: arm = 30 deg (its home slot)" in result.stdout
    rows = json.loads(run_cli("joints", path, "--rad", "--format", "json").stdout)
    assert rows[0]["home"] == pytest.approx(math.radians(30))


def test_workspace_notes_the_home_of_held_joints_only(gripper):
    args = ["--frame", "left", "--samples", 20, "--workers", 1]
    sampled = run_cli("workspace", gripper, *args, "--joints", "shoulder,left_finger")
    assert_exit(sampled, 0)
    assert "note: left_finger's home" not in sampled.stderr  # sampled: it has no home here
    held = run_cli("workspace", gripper, *args, "--joints", "shoulder")
    assert_exit(held, 0)
    assert held.stderr.count(NOTE) == 1, held.stderr
