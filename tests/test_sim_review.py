"""`robosim sim` and MJCF, reviewed as a hostile user (issue 21's leftovers): each test
is a case that was wrong, checked against MuJoCo or Pinocchio run directly."""

from __future__ import annotations

from conftest import assert_exit
from conftest import run_cli as run

HEADER = (  # the UR5's joints, as `robosim path -o` names its columns
    "t [s],shoulder_pan_joint [deg],shoulder_lift_joint [deg],elbow_joint [deg],"
    "wrist_1_joint [deg],wrist_2_joint [deg],wrist_3_joint [deg]"
)


def test_a_path_column_in_the_other_kinds_unit_is_an_error_at_its_header(tmp_path):
    """A revolute joint's column in [m] was read as radians, silently."""
    path = tmp_path / "p.csv"
    header = HEADER.replace("shoulder_pan_joint [deg]", "shoulder_pan_joint [m]")
    path.write_text(f"{header}\n0,0,-90,0,0,0,0\n1,0,-80,0,0,0,0\n")
    result = run("sim", "ur5_robot", "--path", path)
    assert_exit(result, 1)
    column = header.index("shoulder_pan_joint [m]") + 1
    assert f"p.csv:1:{column}: error: joint 'shoulder_pan_joint' turns: its column is in m" in (
        result.output
    )


def test_a_path_that_cannot_be_read_says_why_in_words(tmp_path):
    result = run("sim", "ur5_robot", "--path", tmp_path / "nope.csv")
    assert_exit(result, 1)
    assert "nope.csv: error: cannot read the path: no such file or directory" in result.output
    assert "Errno" not in result.output
    binary = tmp_path / "bin.csv"
    binary.write_bytes(b"t [s]\xff\xfe\n")
    result = run("sim", "ur5_robot", "--path", binary)
    assert_exit(result, 1)
    assert "cannot read the path: not UTF-8 text" in result.output


def test_control_with_passive_is_a_usage_error(tmp_path):
    """--passive --control computed-torque ran a passive run, the option ignored."""
    result = run("sim", "ur5_robot", "--passive", "--control", "computed-torque")
    assert_exit(result, 2)
    assert "a --passive run has no control" in result.output


def test_a_run_too_long_to_record_is_a_usage_error_before_it_starts(tmp_path):
    """--duration 1e9 s was a MemoryError (an internal error, exit 3)."""
    result = run("sim", "ur5_robot", "--duration", "1e9")
    assert_exit(result, 2)
    assert "is 1e+12 steps, whose record" in result.output
    assert "does not fit in memory" in result.output


def test_mjcf_is_not_written_into_a_urdf_file(tmp_path):
    """--format mjcf -o robot.urdf wrote MuJoCo's XML under URDF's name."""
    out = tmp_path / "robot.urdf"
    result = run("compile", "panda", "--format", "mjcf", "-o", out)
    assert_exit(result, 2)
    assert "an MJCF file ends in .xml, not .urdf" in result.output
    assert not out.exists()


def test_ctrl_c_stops_the_run_and_writes_nothing(tmp_path, monkeypatch):
    """Ctrl+C during the run (a KeyboardInterrupt at MuJoCo's 50th step): exit 130, the
    report of what was simulated, a note, and none of the files asked for."""
    import mujoco

    step, calls = mujoco.mj_step, []

    def interrupted(model, data):
        calls.append(1)
        if len(calls) == 50:
            raise KeyboardInterrupt
        step(model, data)

    monkeypatch.setattr(mujoco, "mj_step", interrupted)
    monkeypatch.chdir(tmp_path)
    files = ["run.csv", "run.glb", "run.png"]
    result = run(
        "sim", "ur5_robot", "--duration", "10", "-o", files[0], "--glb", files[1],
        "--render", files[2],
    )  # fmt: skip
    assert_exit(result, 130)
    assert "(49 steps, 0.049 s simulated)" in result.output
    assert "note: stopped (Ctrl+C): no file written" in result.output
    assert list(tmp_path.iterdir()) == []


def test_a_spreadsheets_bom_is_read_and_a_second_column_for_a_joint_refused(tmp_path):
    """A path saved with a byte-order mark (as spreadsheets save CSV) was refused as
    having no time column; a joint's second column silently replaced the first."""
    rows = "0,0,-90,0,0,0,0\n1,0,-80,0,0,0,0\n"
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + f"{HEADER}\n{rows}".encode())
    result = run("sim", "ur5_robot", "--path", bom, "--duration", "0.01", "--format", "json")
    assert_exit(result, 0)
    twice = tmp_path / "twice.csv"
    header = HEADER.replace("elbow_joint [deg]", "elbow_joint [deg],elbow_joint [deg]")
    twice.write_text(f"{header}\n" + rows.replace(",0,0,0,0\n", ",0,0,0,0,0\n"))
    result = run("sim", "ur5_robot", "--path", twice)
    assert_exit(result, 1)
    column = header.index("elbow_joint [deg],elbow") + len("elbow_joint [deg],") + 1
    assert (
        f"twice.csv:1:{column}: error: a second column for elbow_joint (the first is column 4)"
        in (result.output)
    )


def test_a_j_value_the_path_overrides_is_warned_about(tmp_path):
    """-j for a joint the path drives was silently replaced by the path's first sample."""
    path = tmp_path / "p.csv"
    path.write_text(f"{HEADER}\n0,0,-90,0,0,0,0\n1,0,-80,0,0,0,0\n")
    out = tmp_path / "run.csv"
    result = run(
        "sim", "ur5_robot", "--path", path, "-j", "shoulder_pan_joint=30", "--duration",
        "0.01", "-o", out,
    )  # fmt: skip
    assert_exit(result, 0)
    assert "warning: -j shoulder_pan_joint: the path starts these joints at its first" in (
        result.output
    )
    rows = out.read_text().splitlines()
    assert float(rows[1].split(",")[1]) == 0.0  # the path's first sample, not 30 deg


def test_an_npz_path_is_a_usage_error_naming_csv(tmp_path):
    """sim -o run.npz, then --path run.npz, said 'not UTF-8 text'."""
    npz = tmp_path / "run.npz"
    assert_exit(run("sim", "ur5_robot", "--duration", "0.01", "-o", npz), 0)
    result = run("sim", "ur5_robot", "--path", npz)
    assert_exit(result, 2)
    assert "--path reads CSV" in result.output
