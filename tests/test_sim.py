"""`robosim sim`: the robot under physics (issue 21), checked against formulas written out
here and against Pinocchio run directly: a compound pendulum's period, a frictionless
double pendulum's energy, a pose held by motors too weak for it, and the UR5 following
a `robosim path` straight line with computed-torque control."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import assert_exit
from conftest import run_cli as run

from robosim_cli.sources.robot_source import resolve_source

PENDULUM = """; a compound pendulum: a bar 0.05 x 0.05 x 0.6 m hanging from a hinge about y
(base
  (draw (command "box" (-0.05 -0.05 0) (0.05 0.05 0.02)))
  (children (bar)))

(bar
  (joint continuous)
  (axis (0 1 0))
  (draw (command "box" (-0.025 -0.025 -0.6) (0.025 0.025 0))))
"""

DOUBLE = """(base
  (draw (command "box" (-0.05 -0.05 0) (0.05 0.05 0.02)))
  (children (upper)))

(upper
  (joint continuous)
  (axis (0 1 0))
  (draw (command "box" (-0.02 -0.02 -0.4) (0.02 0.02 0)))
  (children (lower)))

(lower
  (joint continuous)
  (axis (0 1 0))
  (model_point (0 0 -0.4))
  (draw (command "box" (-0.02 -0.02 -0.3) (0.02 0.02 0))))
"""


def _columns(path: Path) -> dict[str, np.ndarray]:
    rows = list(csv.reader(path.open()))
    values = np.array([[float(x) for x in r] for r in rows[1:]])
    return {name: values[:, k] for k, name in enumerate(rows[0])}


def test_a_compound_pendulums_small_swing_period_is_the_formulas(tmp_path):
    program = tmp_path / "pendulum.lsp"
    program.write_text(PENDULUM)
    out = tmp_path / "run.csv"
    result = run(
        "sim",
        program,
        "--passive",
        "-j",
        "bar=3",
        "--duration",
        "6",
        "--integrator",
        "rk4",
        "-o",
        out,
    )
    assert_exit(result, 0)
    cols = _columns(out)
    t, q = cols["t [s]"], cols["bar [rad]"]
    assert q[0] == pytest.approx(math.radians(3))
    # the bar, density 1000 kg/m^3: m, its inertia about the hinge, its centre below it
    a, length = 0.05, 0.6
    m = 1000 * a * a * length
    inertia = m * (a * a + length * length) / 12 + m * (length / 2) ** 2
    period = 2 * math.pi * math.sqrt(inertia / (m * 9.81 * length / 2))
    # downward zero crossings, found between samples by linear interpolation
    k = np.nonzero((q[:-1] > 0) & (q[1:] <= 0))[0]
    crossings = t[k] + (t[k + 1] - t[k]) * q[k] / (q[k] - q[k + 1])
    measured = float(np.mean(np.diff(crossings)))
    assert len(crossings) >= 4
    assert measured == pytest.approx(period, rel=0.005)


def test_a_frictionless_double_pendulum_keeps_its_energy_with_rk4(tmp_path):
    program = tmp_path / "double.lsp"
    program.write_text(DOUBLE)
    result = run(
        "sim", program, "--passive", "-j", "upper=90,lower=30", "--duration", "10",
        "--integrator", "rk4", "--format", "json",
    )  # fmt: skip
    assert_exit(result, 0)
    doc = json.loads(result.stdout)
    assert doc["duration"] == pytest.approx(10)
    assert doc["contacts"] == []  # a link never touches its parent at its joint
    assert doc["energy_drift"]["relative"] < 1e-4


ARM = """(base
  (draw (command "box" (-0.1 -0.1 0) (0.1 0.1 0.05)))
  (children (arm)))

(arm
  (axis (0 1 0))
  (model_point (0 0 0.05))
  (effort EFFORT)
  (velocity 2)
  (draw (command "box" (0 -0.03 -0.03) (0.5 0.03 0.03))))
"""


def test_holding_a_pose_with_motors_weaker_than_gravity_fails_at_that_joint(tmp_path):
    program = tmp_path / "arm.lsp"
    program.write_text(ARM.replace("EFFORT", "100"))
    dyn = run("dyn", program, "--format", "json")
    assert_exit(dyn, 0)
    gravity = abs(json.loads(dyn.stdout)["gravity_torque"]["arm"])
    assert gravity > 1  # the bar held horizontal
    held = run("sim", program, "--hold", "--duration", "1")
    assert_exit(held, 0)
    program.write_text(ARM.replace("EFFORT", repr(gravity / 2)))
    weak = run("sim", program, "--hold", "--duration", "1")
    assert_exit(weak, 1)
    effort = f"{gravity / 2:.4g} N m"
    assert f"error: joint 'arm' reaches its effort limit, {effort}, at t = " in weak.output
    assert "its motor cannot do it" in weak.output


PATH_POSE = "shoulder_lift_joint=-60,elbow_joint=60,wrist_2_joint=45"


def _ur5_path(tmp_path: Path) -> Path:
    path = tmp_path / "path.csv"
    planned = run(
        "path", "ur5_robot", "--frame", "tool0", "-j", PATH_POSE, "--via", "0.5 0.3 0.3",
        "--speed", "0.1", "-o", path,
    )  # fmt: skip
    assert_exit(planned, 0)
    return path


def test_the_ur5_follows_a_straight_path_within_a_millimetre_with_computed_torque(tmp_path):
    path = _ur5_path(tmp_path)
    out = tmp_path / "run.csv"
    result = run("sim", "ur5_robot", "--path", path, "--control", "computed-torque", "-o", out)
    assert_exit(result, 0)
    cols = _columns(out)
    model = pin.buildModelFromXML(resolve_source("ur5_robot").urdf_text)
    data = model.createData()
    tool = model.getFrameId("tool0")
    names = [model.names[j] for j in range(1, model.njoints)]
    points = []
    for k in range(len(cols["t [s]"])):
        q = np.array([cols[f"{n} [rad]"][k] for n in names])
        pin.framesForwardKinematics(model, data, q)
        points.append(data.oMf[tool].translation.copy())
    ref = _columns(path)
    a = np.array([ref[f"frame {c} [m]"][0] for c in "xyz"])
    b = np.array([0.5, 0.3, 0.3])  # the straight line from the start to the --via point
    u = (b - a) / np.linalg.norm(b - a)
    for p in points:
        s = min(max(float(np.dot(p - a, u)), 0.0), float(np.linalg.norm(b - a)))
        assert np.linalg.norm(p - (a + s * u)) < 1e-3
    assert np.linalg.norm(points[-1] - b) < 1e-3  # and it got there


def test_the_trajectory_glb_and_figure_are_written_with_their_units(tmp_path):
    from glb import Glb
    from test_export import validate

    program = tmp_path / "pendulum.lsp"
    program.write_text(PENDULUM)
    csv_out, npz_out = tmp_path / "run.csv", tmp_path / "run.npz"
    glb_out, png_out = tmp_path / "run.glb", tmp_path / "run.png"
    result = run(
        "sim", program, "--passive", "-j", "bar=20", "--duration", "1",
        "-o", csv_out, "--glb", glb_out, "--render", png_out,
    )  # fmt: skip
    assert_exit(result, 0)
    header = csv_out.read_text().splitlines()[0].split(",")
    assert header == ["t [s]", "bar [rad]", "bar velocity [rad/s]", "bar torque [N m]"]
    cols = _columns(csv_out)
    assert len(cols["t [s]"]) == 1001 and cols["t [s]"][-1] == pytest.approx(1.0)
    assert_exit(
        run("sim", program, "--passive", "-j", "bar=20", "--duration", "1", "-o", npz_out), 0
    )
    npz = np.load(npz_out)
    assert list(npz["header"]) == header
    np.testing.assert_array_equal(npz["values"][:, 1], cols["bar [rad]"])  # the same run
    for report in validate(glb_out):
        assert report["errors"] == 0, report
    (anim,) = Glb(glb_out).json["animations"]
    assert anim["channels"]
    assert png_out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_input_is_refused(tmp_path):
    program = tmp_path / "pendulum.lsp"
    program.write_text(PENDULUM)
    both = run("sim", program, "--hold", "--passive")
    assert_exit(both, 2)
    assert "give one of --path, --hold and --passive" in both.output
    suffix = run("sim", program, "--passive", "-o", tmp_path / "run.txt")
    assert_exit(suffix, 2)
    bad = tmp_path / "path.csv"
    bad.write_text("t [s],arm1 [deg],arm2 [deg],arm3 [deg],arm4 [deg]\n0,0,0,0,0\n0.1,abc,0,0,0\n")
    result = run("sim", str(Path(__file__).parent.parent / "robots" / "paper_robot.lsp"),
                 "--path", bad)  # fmt: skip
    assert_exit(result, 1)
    assert f"{bad}:3:5: error: 'abc' is not a finite number" in result.output
    missing = tmp_path / "short.csv"
    missing.write_text("t [s],arm1 [deg]\n0,0\n0.1,10\n")
    result = run("sim", str(Path(__file__).parent.parent / "robots" / "paper_robot.lsp"),
                 "--path", missing)  # fmt: skip
    assert_exit(result, 1)
    assert f"{missing}:1:1: error: the path has no column for arm2, arm3, arm4" in result.output
    assert not (tmp_path / "run.txt").exists()


# --- review of issue 21 ------------------------------------------------------------


def test_a_simulation_that_blows_up_is_an_error_and_writes_nothing(tmp_path, monkeypatch):
    from robosim_cli.simulation import sim as simulation

    setup = simulation._setup

    def huge_gravity(model, settings):  # accelerations beyond MuJoCo's 1e10 at once
        setup(model, settings)
        model.opt.gravity[:] = (0, 0, -1e12)

    monkeypatch.setattr(simulation, "_setup", huge_gravity)
    monkeypatch.chdir(tmp_path)  # where MuJoCo would write its MUJOCO_LOG.TXT
    program = tmp_path / "pendulum.lsp"
    program.write_text(PENDULUM)
    out = tmp_path / "run.csv"
    result = run("sim", program, "--passive", "-j", "bar=20", "--duration", "1", "-o", out)
    assert_exit(result, 1)
    assert (
        "error: the simulation is unstable at t = 0 s (MuJoCo's accelerations are not finite)"
        in (result.output)
    )
    assert "a reference far from the start" in result.output
    assert "a timestep too large for the model" in result.output
    assert "joint" not in result.stdout  # no report
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pendulum.lsp"]  # no MuJoCo log


def test_a_path_value_outside_its_joints_limits_is_an_error_at_its_cell(tmp_path):
    path = _ur5_path(tmp_path)
    rows = list(csv.reader(path.open()))
    c = rows[0].index("shoulder_lift_joint [deg]")
    rows[5][c] = "720"
    path.write_text("\n".join(",".join(r) for r in rows) + "\n")
    result = run("sim", "ur5_robot", "--path", path)
    assert_exit(result, 1)
    model = pin.buildModelFromXML(resolve_source("ur5_robot").urdf_text)
    j = model.getJointId("shoulder_lift_joint")
    lo, hi = (math.degrees(x[model.idx_qs[j]]) for x in (model.lowerPositionLimit,
                                                           model.upperPositionLimit))  # fmt: skip
    col = sum(len(x) + 1 for x in rows[5][:c]) + 1
    assert (
        f"{path}:6:{col}: error: shoulder_lift_joint is 720 deg here, outside its limits "
        f"{lo:.6g} .. {hi:.6g} deg"
    ) in result.output


@pytest.mark.parametrize(
    "args, message",
    [
        (("--duration", "nan"), "nan is not a finite number of seconds"),
        (("--duration", "inf"), "inf is not a finite number of seconds"),
        (("--timestep", "nan"), "nan is not a finite number of seconds"),
        (("--duration", "1e-9"), "--duration 1e-09 s is shorter than one --timestep 0.001 s"),
    ],
)
def test_a_non_finite_or_too_short_time_is_a_usage_error(tmp_path, args, message):
    program = tmp_path / "pendulum.lsp"
    program.write_text(PENDULUM)
    result = run("sim", program, "--passive", *args)
    assert_exit(result, 2)
    assert message in result.output


def test_the_output_cannot_be_the_path_it_reads(tmp_path):
    path = _ur5_path(tmp_path)
    before = path.read_bytes()
    result = run("sim", "ur5_robot", "--path", path, "-o", path)
    assert_exit(result, 1)
    assert "is an input of this command" in result.output
    assert path.read_bytes() == before


DAMPED_URDF = """<robot name="damped">
  <link name="base"/>
  <link name="bar">
    <inertial><origin xyz="0 0 -0.3"/><mass value="2"/>
      <inertia ixx="0.06" iyy="0.06" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="JOINT" type="continuous">
    <parent link="base"/><child link="bar"/><axis xyz="0 1 0"/>
    <dynamics damping="DAMPING"/>
  </joint>
</robot>
"""


def _pin_energy(urdf: str, q: float, v: float) -> float:
    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    qq, vv = np.array([math.cos(q), math.sin(q)]), np.array([v])
    return pin.computeKineticEnergy(model, data, qq, vv) + pin.computePotentialEnergy(
        model, data, qq
    )


def test_a_damped_passive_run_says_the_energy_it_lost_not_a_drift(tmp_path):
    urdf = DAMPED_URDF.replace("JOINT", "hinge").replace("DAMPING", "0.2")
    (tmp_path / "damped.urdf").write_text(urdf)
    out = tmp_path / "run.csv"
    args = ("sim", tmp_path / "damped.urdf", "--passive", "-j", "hinge=60", "--duration", "2")
    result = run(*args, "--format", "json", "-o", out)
    assert_exit(result, 0)
    doc = json.loads(result.stdout)
    assert doc["energy_drift"] is None
    cols = _columns(out)
    q, v = cols["hinge [rad]"], cols["hinge velocity [rad/s]"]
    lost = _pin_energy(urdf, q[0], v[0]) - _pin_energy(urdf, q[-1], v[-1])
    assert lost > 0.5  # damping took a good part of the swing's energy
    assert doc["energy_lost"]["because"] == "the model has damping/friction"
    assert doc["energy_lost"]["joules"] == pytest.approx(lost, rel=1e-3)
    table = run(*args)
    assert_exit(table, 0)
    assert f"energy: not conserved (the model has damping/friction): lost {lost:.3g}" in (
        table.output
    )
    assert "energy drift" not in table.output
    # without damping the same swing keeps its energy, and says its drift
    free = tmp_path / "free.urdf"
    free.write_text(DAMPED_URDF.replace("JOINT", "hinge").replace("DAMPING", "0"))
    kept = run("sim", free, "--passive", "-j", "hinge=60", "--format", "json")
    assert_exit(kept, 0)
    doc = json.loads(kept.stdout)
    assert doc["energy_lost"] is None and doc["energy_drift"]["relative"] < 1e-2


def test_a_joint_name_with_a_comma_is_quoted_and_the_numbers_read_back(tmp_path):
    urdf = tmp_path / "comma.urdf"
    text = DAMPED_URDF.replace("JOINT", "j,1").replace("DAMPING", "0")
    urdf.write_text(text.replace('xyz="0 0 -0.3"', 'xyz="0.3 0 0"'))  # it starts level: it swings
    out, npz = tmp_path / "run.csv", tmp_path / "run.npz"
    for target in (out, npz):
        result = run("sim", urdf, "--passive", "--duration", "0.2", "-o", target)
        assert_exit(result, 0)
    rows = list(csv.reader(out.open()))
    assert rows[0] == ["t [s]", "j,1 [rad]", "j,1 velocity [rad/s]", "j,1 torque [N m]"]
    values = np.array([[float(x) for x in r] for r in rows[1:]])
    assert np.ptp(values[:, 1]) > 0.01  # it moved
    np.testing.assert_array_equal(values, np.load(npz)["values"])  # every double exact


def test_computed_torque_reports_the_applied_torque_and_the_demand_apart(tmp_path):
    program = tmp_path / "arm.lsp"
    program.write_text(ARM.replace("EFFORT", "2"))
    out = tmp_path / "run.csv"
    result = run(
        "sim", program, "--hold", "--control", "computed-torque", "--duration", "0.5",
        "--format", "json", "-o", out,
    )  # fmt: skip
    assert_exit(result, 1)
    (row,) = json.loads(result.stdout)["joints"]
    applied = float(np.max(np.abs(_columns(out)["arm torque [N m]"])))
    assert row["peak_torque"] == pytest.approx(applied) and applied <= 2 + 1e-9
    dyn = run("dyn", program, "--format", "json")
    gravity = abs(json.loads(dyn.stdout)["gravity_torque"]["arm"])
    assert row["peak_demand"] >= gravity * 0.99  # it asks at least for gravity's torque
    assert row["exceeded_at"] is not None
    assert f"the computed torque asks for up to {row['peak_demand']:.4g} N m" in result.output


def test_a_passive_runs_json_has_null_errors(tmp_path):
    program = tmp_path / "pendulum.lsp"
    program.write_text(PENDULUM)
    result = run("sim", program, "--passive", "--duration", "0.1", "--format", "json")
    assert_exit(result, 0)
    (row,) = json.loads(result.stdout)["joints"]
    assert row["max_error"] is None and row["rms_error"] is None and row["peak_demand"] is None


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_servos_hold_the_ur5_with_an_explicit_integrator(integrator):
    result = run(
        "sim", "ur5_robot", "--hold", "-j", "shoulder_lift_joint=-60,elbow_joint=60",
        "--integrator", integrator, "--duration", "1", "--format", "json",
    )  # fmt: skip
    assert_exit(result, 0)
    for row in json.loads(result.stdout)["joints"]:
        assert row["exceeded_at"] is None
        assert row["max_error"] < 0.5  # deg


def test_a_passive_run_uses_the_integrator_asked_for(tmp_path):
    import mujoco

    from robosim_cli.simulation.mjcf import MjcfOptions, build_mjcf
    from robosim_cli.simulation.sim import Settings, simulate

    program = tmp_path / "pendulum.lsp"
    program.write_text(PENDULUM)
    mjcf = build_mjcf(resolve_source(str(program)), tmp_path, MjcfOptions(actuators="none"))
    simulate(mjcf.model, Settings(0.01, 0.001, None), {})
    assert mjcf.model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


def test_the_help_examples_work_in_order(tmp_path, monkeypatch):
    import shlex
    import shutil

    from robosim_cli.cli.sim import sim

    shutil.copytree(Path(__file__).parent.parent / "robots", tmp_path / "robots")
    monkeypatch.chdir(tmp_path)
    examples = [line.strip() for line in sim.epilog.splitlines() if "robosim " in line]
    assert len(examples) == 5
    for line in examples:
        assert_exit(run(*shlex.split(line)[1:]), 0)
