"""`robosim view`'s drag gizmo, --play, --world and --workspace: the computation
behind them (IK for the dragged link, the motion read and interpolated, the
colliding pairs at each sample, the workspace map read) and their widgets on a
viser server, without a browser (tests/test_view_new_browser.py uses the page)."""

from __future__ import annotations

import math
import socket
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import assert_exit, run_cli
from test_path import ARM_URDF, WORLD_PROGRAM

from robosim_cli.drawing.viewer import ViewerScene
from robosim_cli.kinematics.layer import kinematics_of
from robosim_cli.sources.robot_source import resolve_source

ROBOTS = Path(__file__).resolve().parent.parent / "robots"
PAPER = str(ROBOTS / "paper_robot.lsp")


def scene_of(spec: str) -> ViewerScene:
    src = resolve_source(str(spec))
    return ViewerScene(src, kinematics_of(src))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def yourdfpy_pose(spec: str, link: str, values_deg: dict[str, float]) -> np.ndarray:
    """The link's world pose by yourdfpy, from the URDF robosim reads (an independent
    forward kinematics); continuous and revolute joints in degrees here."""
    import yourdfpy

    src = resolve_source(spec)
    robot = yourdfpy.URDF.load(str(src.path), load_meshes=False, build_scene_graph=True)
    cfg = {n: math.radians(v) for n, v in values_deg.items()}
    robot.update_cfg(cfg)
    return robot.get_transform(link)


def quat_wxyz(matrix: np.ndarray) -> tuple[float, float, float, float]:
    x, y, z, w = pin.Quaternion(matrix[:3, :3]).coeffs()
    return (w, x, y, z)


# -- drag the tool -----------------------------------------------------------------------


def test_the_default_tool_is_the_end_of_the_longest_chain():
    from robosim_cli.drawing.viewer_drag import default_tool

    assert default_tool(scene_of("ur5_robot")) == "tool0"
    assert default_tool(scene_of(PAPER)) == "arm4"
    assert default_tool(scene_of(ROBOTS / "scara.lsp")) == "tcp"


def test_a_drag_to_a_reachable_pose_puts_the_tool_there_as_yourdfpy_computes_it():
    """ur5: the target is tool0's pose at other joint values (by yourdfpy); the drag
    from home reaches it, and yourdfpy's tool0 at the values found is the target."""
    from robosim_cli.drawing.viewer_drag import ToolDrag

    scene = scene_of("ur5_robot")
    drag = ToolDrag(scene, "tool0")
    assert not drag.position_only
    goal = {"shoulder_pan_joint": 20.0, "shoulder_lift_joint": -70.0, "elbow_joint": 60.0}
    goal |= {"wrist_1_joint": -40.0, "wrist_2_joint": 30.0, "wrist_3_joint": 10.0}
    target = yourdfpy_pose("ur5_robot", "tool0", goal)
    start = {"shoulder_lift_joint": -60.0, "elbow_joint": 50.0}
    result = drag.solve(start, target[:3, 3], quat_wxyz(target))
    assert result.reached and "on target" in result.text
    reached = yourdfpy_pose("ur5_robot", "tool0", result.values)
    np.testing.assert_allclose(reached, target, atol=1e-5)
    for s in scene.sliders():  # within the sliders' (the joints') limits
        assert s.lower <= result.values[s.joint] <= s.upper


def test_a_target_out_of_reach_leaves_the_closest_pose_and_says_so():
    """100 m away: no ur5 pose reaches it (its arm is under 2 m long); the values
    found are within the limits, and the page's text says how far off it is."""
    from robosim_cli.drawing.viewer_drag import ToolDrag

    scene = scene_of("ur5_robot")
    drag = ToolDrag(scene, "tool0")
    result = drag.solve({}, (100.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))
    assert not result.reached
    assert result.position_error > 98
    assert "**out of reach**" in result.text and "m, " in result.text
    reached = yourdfpy_pose("ur5_robot", "tool0", result.values)
    assert np.linalg.norm(reached[:3, 3] - [100, 0, 0]) == pytest.approx(
        result.position_error, rel=1e-6
    )
    for s in scene.sliders():
        assert s.lower <= result.values[s.joint] <= s.upper


def test_a_frame_that_cannot_turn_freely_is_dragged_by_its_position_only():
    """The SCARA's tcp turns about z only: position only; its target, a point the
    tcp reaches at other joint values (arm1, arm2 turn, the quill slides)."""
    from robosim_cli.drawing.viewer_drag import ToolDrag

    scene = scene_of(ROBOTS / "scara.lsp")
    drag = ToolDrag(scene, "tcp")
    assert drag.position_only and drag.freedom.dof == 4
    goal = {s.joint: (s.lower + s.upper) / 2 + (s.upper - s.lower) / 5 for s in scene.sliders()}
    target = drag.pose(goal)[:3, 3]
    result = drag.solve({}, target, (0.0, 1.0, 0.0, 0.0))  # an orientation it ignores
    assert result.reached
    np.testing.assert_allclose(drag.pose(result.values)[:3, 3], target, atol=1e-5)


def test_a_drag_keeps_the_loops_of_a_closed_chain_closed():
    """delta.lsp: the tool dragged 2 % of the robot's size sideways; the pose drawn
    at the sliders found (loops closed by the scene) has the tool there, and every
    loop closes (no loop note)."""
    from robosim_cli.drawing.viewer_drag import ToolDrag, default_tool

    scene = scene_of(ROBOTS / "delta.lsp")
    link = default_tool(scene)
    drag = ToolDrag(scene, link)
    here = drag.pose({})[:3, 3]
    size = scene.framing({})[2]
    target = here + np.array([0.02 * size, 0.01 * size, 0.0])
    result = drag.solve({}, target, (1.0, 0.0, 0.0, 0.0))
    assert result.reached
    assert set(result.values) == {s.joint for s in scene.sliders()}  # the driven ones
    q = scene.configuration(result.values)
    assert scene.loop_note is None
    (pose,) = scene.kin.poses(q, [scene.kin.frame_id(link)])
    np.testing.assert_allclose(pose[:3, 3], target, atol=1e-5)


# -- the page's widgets ------------------------------------------------------------------


@pytest.fixture
def server():
    import viser

    s = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    yield s
    s.stop()


class _Drag:
    """A gizmo event as viser sends it at the end of a drag."""

    def __init__(self, target) -> None:
        self.target, self.phase = target, "end"


def test_dragging_the_gizmo_moves_the_sliders_and_the_gizmo_follows_them(server):
    from robosim_cli.drawing.viewer_app import ViewerApp
    from robosim_cli.drawing.viewer_drag import DragExtension

    app = ViewerApp(server, lambda: scene_of("ur5_robot"), {}, lambda text: None)
    drag = DragExtension()
    app.extend(drag)
    goal = {"shoulder_lift_joint": -80.0, "elbow_joint": 70.0, "wrist_2_joint": 40.0}
    target = yourdfpy_pose("ur5_robot", "tool0", goal)
    drag.gizmo.position, drag.gizmo.wxyz = tuple(target[:3, 3]), quat_wxyz(target)
    drag._dragged(app, _Drag(drag.gizmo))
    shown = {name: slider.value for name, slider in app.sliders.items()}
    np.testing.assert_allclose(yourdfpy_pose("ur5_robot", "tool0", shown), target, atol=1e-4)
    assert "on target" in drag.status.content
    app.set_values({"shoulder_pan_joint": 45.0})  # a slider moved: the gizmo follows
    moved = yourdfpy_pose("ur5_robot", "tool0", {**shown, "shoulder_pan_joint": 45.0})
    np.testing.assert_allclose(drag.gizmo.position, moved[:3, 3], atol=1e-6)


# -- play ------------------------------------------------------------------------------


def path_csv(tmp_path: Path) -> Path:
    out = tmp_path / "path.csv"
    result = run_cli("path", PAPER, "--frame", "arm4", "--via-joints", "arm1=90,arm2=30", "-o", out)
    assert_exit(result, 0)
    return out


def test_a_path_plays_its_samples_and_between_them_linearly(tmp_path):
    from robosim_cli.cli.view_inputs import recording_reader

    out = path_csv(tmp_path)
    rows = np.loadtxt(out, delimiter=",", skiprows=1)
    scene = scene_of(PAPER)
    rec = recording_reader(out, None, check_collisions=False)(scene)
    assert rec.joints == ("arm1", "arm2", "arm3", "arm4")
    np.testing.assert_allclose(rec.times, rows[:, 0])
    k = len(rows) // 2
    at = rec.values_at(scene, rows[k, 0])
    np.testing.assert_allclose([at[n] for n in rec.joints], rows[k, 1:5], atol=1e-9)
    half = rec.values_at(scene, (rows[k, 0] + rows[k + 1, 0]) / 2)
    np.testing.assert_allclose(
        [half[n] for n in rec.joints], (rows[k, 1:5] + rows[k + 1, 1:5]) / 2, atol=1e-9
    )
    np.testing.assert_allclose(rec.trace, rows[:, 5:8])  # the frame's columns


def test_a_sim_run_plays_its_position_columns(tmp_path):
    """robosim sim -o's header: NAME [rad], NAME velocity [rad/s], NAME torque [N m]."""
    from robosim_cli.cli.view_inputs import recording_reader

    run = tmp_path / "run.csv"
    head = ["t [s]"]
    for n in ("arm1", "arm2", "arm3", "arm4"):
        head += [f"{n} [rad]", f"{n} velocity [rad/s]", f"{n} torque [N m]"]
    body = [[0.0] + [0.0] * 12, [1.0] + [0.5, 9.0, 9.0] * 4]
    run.write_text(",".join(head) + "\n" + "\n".join(",".join(map(str, r)) for r in body) + "\n")
    scene = scene_of(PAPER)
    rec = recording_reader(run, None, check_collisions=False)(scene)
    assert rec.trace is None
    at = rec.values_at(scene, 0.5)
    assert at == pytest.approx({n: math.degrees(0.25) for n in rec.joints})


def test_a_bad_cell_in_the_play_file_is_located_and_nothing_is_served(tmp_path):
    out = path_csv(tmp_path)
    lines = out.read_text().splitlines()
    cells = lines[3].split(",")
    cells[2] = "abc"
    lines[3] = ",".join(cells)
    out.write_text("\n".join(lines) + "\n")
    column = len(cells[0]) + len(cells[1]) + 3
    result = run_cli("view", PAPER, "--play", out, "--port", free_port())
    assert_exit(result, 1)
    assert f"{out}:4:{column}: error: 'abc' is not a finite number" in result.output


# The arm and the obstacle of tests/test_path.py: a box from x = -0.1 to 0.1 and
# y = 1.8 to 2.0; link2's ball (radius 0.1, its centre 1.9 from the origin)
# touches it from j1 = acos(0.2 / 1.9) until it has passed through, at
# j1 = acos(-0.2 / 1.9).
WORLD = WORLD_PROGRAM


def test_the_samples_where_the_arm_hits_an_obstacle_name_the_pair(tmp_path):
    from robosim_cli.cli.view_inputs import load_world, recording_reader

    arm, world = tmp_path / "arm.urdf", tmp_path / "world.lsp"
    arm.write_text(ARM_URDF)
    world.write_text(WORLD)
    out = tmp_path / "swing.csv"
    result = run_cli("path", arm, "--frame", "link2", "--via-joints", "j1=120", "-o", out)
    assert_exit(result, 0)
    rows = np.loadtxt(out, delimiter=",", skiprows=1)
    scene = scene_of(arm)
    rec = recording_reader(out, load_world(str(world), ()))(scene)
    enter, leave = (math.degrees(math.acos(x / 1.9)) for x in (0.2, -0.2))
    hit = [bool(pairs) for pairs in rec.contacts]
    expected = [enter < j1 < leave for j1 in rows[:, 1]]
    # at the touch itself the gap (a fraction of the robot's size) decides
    near = (np.abs(rows[:, 1] - enter) < 0.5) | (np.abs(rows[:, 1] - leave) < 0.5)
    assert [h for h, n in zip(hit, near) if not n] == [e for e, n in zip(expected, near) if not n]
    assert any(hit)
    assert all(p == [("world", "link2", "box")] for p in rec.contacts if p)


def test_the_play_folder_moves_the_robot_to_the_time_and_highlights_contacts(server, tmp_path):
    from robosim_cli.cli.view_inputs import load_world, recording_reader
    from robosim_cli.drawing.viewer_app import ViewerApp
    from robosim_cli.drawing.viewer_play import COLLIDING, PlayExtension

    arm, world = tmp_path / "arm.urdf", tmp_path / "world.lsp"
    arm.write_text(
        ARM_URDF.replace(
            "<collision>",
            '<visual><geometry><sphere radius="0.1"/></geometry></visual><collision>',
            2,
        )
    )
    world.write_text(WORLD)
    out = tmp_path / "swing.csv"
    assert_exit(run_cli("path", arm, "--frame", "link2", "--via-joints", "j1=120", "-o", out), 0)
    world_scene = load_world(str(world), ())
    app = ViewerApp(server, lambda: scene_of(arm), {}, lambda text: None)
    play = PlayExtension(recording_reader(out, world_scene), scene_of(world))
    app.extend(play)
    rows = np.loadtxt(out, delimiter=",", skiprows=1)
    middle = rows[np.argmin(np.abs(rows[:, 1] - 90.0))]  # j1 = 90: link2's ball in the box
    play.time.value = float(middle[0])  # the user drags the time slider there
    assert app.values["j1"] == pytest.approx(middle[1])
    assert "**collision**: link2 with obstacle box" in play.collisions.content
    assert any(tuple(n.color) == COLLIDING for n in app.mesh_nodes["link2"] if hasattr(n, "color"))
    play.time.value = 0.0
    assert "no collision" in play.collisions.content
    assert all(tuple(n.color) != COLLIDING for n in app.mesh_nodes["link2"] if hasattr(n, "color"))


# -- the workspace map -------------------------------------------------------------------


def test_the_workspace_map_is_the_ply_as_trimesh_reads_it(tmp_path, server):
    import trimesh

    from robosim_cli.cli.view_inputs import read_cloud
    from robosim_cli.drawing.viewer_app import ViewerApp
    from robosim_cli.drawing.viewer_cloud import CloudExtension

    ply = tmp_path / "ws.ply"
    args = ["--frame", "arm4", "--samples", "20000", "--voxel", "0.25"]
    result = run_cli("workspace", PAPER, *args, "-o", ply)
    assert_exit(result, 0)
    cloud = read_cloud(ply)
    theirs = trimesh.load(ply)
    np.testing.assert_allclose(cloud.points, theirs.vertices)
    np.testing.assert_array_equal(cloud.colours, np.asarray(theirs.colors)[:, :3])
    assert cloud.voxel == pytest.approx(0.25)  # --voxel: the point size follows it
    app = ViewerApp(server, lambda: scene_of(PAPER), {}, lambda text: None)
    app.extend(CloudExtension(cloud))
    assert "manipulability" in cloud.legend() and "m^r/rad^r" in cloud.legend()


def test_a_bad_number_in_the_map_is_located(tmp_path):
    ply = tmp_path / "ws.ply"
    assert_exit(run_cli("workspace", PAPER, "--frame", "arm4", "--samples", "2000", "-o", ply), 0)
    lines = ply.read_text().splitlines()
    end = lines.index("end_header")
    cells = lines[end + 2].split(" ")
    cells[1] = "nan?"
    lines[end + 2] = " ".join(cells)
    ply.write_text("\n".join(lines) + "\n")
    result = run_cli("view", PAPER, "--workspace", ply, "--port", free_port())
    assert_exit(result, 1)
    assert (
        f"{ply}:{end + 3}:{len(cells[0]) + 2}: error: 'nan?' is not a finite number"
        in result.output
    )
