"""`robosim view` in-process: the viewer's scene equals fk and export; the server's
link nodes carry fk's transforms; reloads keep values, show errors, recover; the
command's errors. (tests/test_view_browser.py drives a real browser.)"""

from __future__ import annotations

import json
import math
import shutil
import socket
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_exit, run_cli

from robosim_cli.drawing.viewer import ViewerScene
from robosim_cli.kinematics.layer import kinematics_of
from robosim_cli.sources.robot_source import resolve_source

ROBOTS = Path(__file__).resolve().parent.parent / "robots"
# The ceiling of every wait (a server's banner, a reload, a process's end): waits end
# as soon as their condition holds; the ceiling only turns a hang into a failure,
# and is generous so that a busy machine passes. No test asserts on elapsed time.
CEILING = 300.0  # s


def scene_of(spec: str) -> ViewerScene:
    src = resolve_source(spec)
    return ViewerScene(src, kinematics_of(src))


def fk_poses(spec: str, values: dict[str, float]) -> dict[str, np.ndarray]:
    args = ["fk", spec, "--format", "json"]
    if values:
        args += ["-j", ",".join(f"{k}={v!r}" for k, v in values.items())]
    result = run_cli(*args)
    assert_exit(result, 0)
    links = json.loads(result.stdout)["links"]
    return {name: np.array(p["matrix"]) for name, p in links.items()}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize(
    "spec, values",
    [
        (str(ROBOTS / "paper_robot.lsp"), {"arm1": 45.0, "arm4": 60.0}),
        ("ur5_robot", {"shoulder_pan_joint": 30.0, "elbow_joint": -60.0}),
        (str(ROBOTS / "six_axis.lsp"), None),  # a mimic gripper; random values below
    ],
)
def test_scene_poses_equal_fk(spec, values):
    scene = scene_of(spec)
    if values is None:
        values = scene.random_values(np.random.default_rng(3))
    poses = scene.poses(values)
    expected = fk_poses(spec, values)
    assert set(poses) == set(expected)
    for name, m in poses.items():
        np.testing.assert_allclose(m, expected[name], atol=1e-9)


def test_sliders_are_settable_joints_in_fk_units_within_limits():
    scene = scene_of("panda")
    sliders = {s.joint: s for s in scene.sliders()}
    kin = scene.kin
    assert set(sliders) == {j.name for j in kin.settable}
    assert not set(sliders) & set(kin.mimics)  # mimic joints follow their drivers
    j1 = kin.joint("panda_joint1")
    assert sliders["panda_joint1"].unit == "deg"
    assert sliders["panda_joint1"].lower == pytest.approx(np.degrees(j1.lower))
    assert sliders["panda_joint1"].upper == pytest.approx(np.degrees(j1.upper))
    finger = [s for s in sliders.values() if s.unit == "m"]
    assert finger and all(s.lower < s.upper for s in finger)


def test_the_pose_string_reads_back_in_fk():
    scene = scene_of(str(ROBOTS / "paper_robot.lsp"))
    values = scene.random_values(np.random.default_rng(7))
    text = scene.joint_text(values)
    assert text.startswith("-j ")
    result = run_cli("fk", ROBOTS / "paper_robot.lsp", text.split()[0], text.split()[1])
    assert_exit(result, 0)


def test_part_and_from_select_as_export_does():
    scene = scene_of(str(ROBOTS / "paper_robot.lsp"))
    assert set(scene.poses({}, scene.selection("from", "arm3"))) == {"arm3", "arm4"}
    # "this part alone": the link alone, where fk puts it at the pose (as the page shows it)
    alone = scene.poses({"arm1": 30.0}, scene.selection("part", "arm3"))
    assert list(alone) == ["arm3"]
    np.testing.assert_allclose(
        alone["arm3"], fk_poses(str(ROBOTS / "paper_robot.lsp"), {"arm1": 30.0})["arm3"], atol=1e-9
    )


def test_saving_the_part_alone_saves_it_posed_as_drawn_named_after_it(tmp_path):
    import trimesh

    spec = ROBOTS / "paper_robot.lsp"
    scene = scene_of(str(spec))
    out = tmp_path / "part.stl"
    assert_exit(run_cli("export", spec, "--part", "arm3", "-o", out), 0)  # in its own frame
    own = trimesh.load(out).vertices
    pose = fk_poses(str(spec), {"arm1": 30.0, "arm2": -20.0})["arm3"]
    expected = own @ pose[:3, :3].T + pose[:3, 3]
    data = scene.glb({"arm1": 30.0, "arm2": -20.0}, scene.selection("part", "arm3"))
    saved = trimesh.load(trimesh.util.wrap_as_stream(data), file_type="glb").to_geometry()
    np.testing.assert_allclose(
        saved.bounds, [expected.min(axis=0), expected.max(axis=0)], atol=1e-6
    )
    assert scene.download_name("part", "arm3") == "arm3.glb"
    assert scene.download_name("from", "arm3") == "arm3_and_descendants.glb"
    assert scene.download_name("all", "arm3") == "paper_robot_pose.glb"
    assert scene.download_name("part", "a/b c") == "a_b_c.glb"


def test_the_pages_save_sends_what_it_shows_under_the_parts_name(server, monkeypatch):
    import trimesh

    from robosim_cli.drawing.viewer_app import ViewerApp

    spec = str(ROBOTS / "paper_robot.lsp")
    app = ViewerApp(server, lambda: scene_of(spec), {"arm1": 30.0}, lambda text: None)
    sent = []
    monkeypatch.setattr(server, "send_file_download", lambda name, data: sent.append((name, data)))
    app.select("arm3")
    app._mode("part")
    app._save(None)
    ((name, data),) = sent
    assert name == "arm3.glb"
    saved = trimesh.load(trimesh.util.wrap_as_stream(data), file_type="glb").to_geometry()
    drawn = app.link_poses()  # what the page shows: arm3 alone, where fk puts it
    assert list(drawn) == ["arm3"]
    np.testing.assert_allclose(drawn["arm3"], fk_poses(spec, {"arm1": 30.0})["arm3"], atol=1e-9)
    (geom,) = (g for g in app.scene.visual if g.name == "arm3")
    points = np.concatenate([v.vertices for v in geom.visuals])
    expected = points @ drawn["arm3"][:3, :3].T + drawn["arm3"][:3, 3]
    np.testing.assert_allclose(
        saved.bounds, [expected.min(axis=0), expected.max(axis=0)], atol=1e-6
    )


def test_the_link_panel_shows_its_slots_and_pose():
    spec = ROBOTS / "paper_robot.lsp"
    panel = scene_of(str(spec)).link_panel("arm4", {"arm1": 45.0})
    shown = run_cli("show", spec, "arm4")
    assert_exit(shown, 0)
    for line in shown.stdout.splitlines()[1:]:
        assert line.split()[0] in panel  # every slot of `robosim show`
    x, y, z = fk_poses(str(spec), {"arm1": 45.0})["arm4"][:3, 3]
    assert f"{x:.6f} {y:.6f} {z:.6f}" in panel


def test_a_urdf_links_panel_gives_its_joint_facts():
    import xml.etree.ElementTree as ET

    scene = scene_of("ur5_robot")
    _, panel = rendered(scene.link_panel("upper_arm_link", {}))
    root = ET.parse(scene.src.urdf_file).getroot()
    (link,) = (el for el in root.iter("link") if el.get("name") == "upper_arm_link")
    mass = link.find("inertial/mass").get("value")  # as the installed URDF writes it
    assert "joint shoulder_lift_joint: revolute" in panel and f"mass: {mass} kg" in panel


def test_save_pose_is_the_glb_export_writes(tmp_path):
    spec = ROBOTS / "paper_robot.lsp"
    scene = scene_of(str(spec))
    out = tmp_path / "pose.glb"
    assert_exit(run_cli("export", spec, "-j", "arm1=45", "-o", out), 0)
    assert scene.glb({"arm1": 45.0}) == out.read_bytes()


def test_collision_geometry_is_the_collision_elements():
    scene = scene_of("ur5_robot")
    visual = {g.name: len(g.visuals) for g in scene.geometry()}
    collision = {g.name: len(g.visuals) for g in scene.geometry(collision=True)}
    assert visual.keys() == collision.keys() and sum(collision.values()) > 0


# -- the server ------------------------------------------------------------------------


@pytest.fixture
def server():
    import viser

    s = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    yield s
    s.stop()


def frame_pose(frame) -> np.ndarray:
    """A frame node's transform, through Pinocchio's quaternion (independent of
    robosim's own conversion)."""
    import pinocchio as pin

    w, x, y, z = (float(c) for c in frame.wxyz)
    assert np.linalg.norm([w, x, y, z]) == pytest.approx(1.0)
    m = np.eye(4)
    m[:3, :3] = pin.Quaternion(w, x, y, z).toRotationMatrix()
    m[:3, 3] = frame.position
    return m


def test_the_servers_link_nodes_carry_fks_transforms(server):
    from robosim_cli.drawing.viewer_app import ViewerApp

    spec = str(ROBOTS / "paper_robot.lsp")
    app = ViewerApp(server, lambda: scene_of(spec), {"arm2": 30.0}, lambda text: None)
    app.set_values({"arm1": 45.0, "arm4": -20.0})
    expected = fk_poses(spec, {"arm1": 45.0, "arm2": 30.0, "arm4": -20.0})
    for name, frame in app.frames.items():
        np.testing.assert_allclose(frame_pose(frame), expected[name], atol=1e-6)
    assert app.joint_text.value == "-j arm1=45,arm2=30,arm4=-20"  # in joint order


def test_the_camera_frames_the_robot_and_axes_scale_with_it(server, tmp_path):
    import trimesh

    from robosim_cli.drawing.viewer_app import AXES_FRACTION, ViewerApp

    for spec, values in (("ur5_robot", {"elbow_joint": -60.0}), (str(ROBOTS / "scara.lsp"), {})):
        out = tmp_path / "pose.stl"
        args = ["export", spec, "-o", out] + (["-j", "elbow_joint=-60"] if values else [])
        assert_exit(run_cli(*args), 0)
        lo, hi = trimesh.load(out).bounds  # what export draws at that pose
        app = ViewerApp(server, lambda spec=spec: scene_of(spec), values, lambda text: None)
        size = float(np.linalg.norm(hi - lo))
        assert app.size == pytest.approx(size, rel=1e-5)
        look_at = np.asarray(server.initial_camera.look_at)
        np.testing.assert_allclose(look_at, (lo + hi) / 2, atol=1e-5 * size)
        distance = np.linalg.norm(np.asarray(server.initial_camera.position) - look_at)
        # just far enough for the bounding sphere to fill a 75 deg high view (5 % margin)
        assert distance == pytest.approx(1.05 * (size / 2) / math.sin(math.radians(75) / 2))
        assert server.initial_camera.fov == pytest.approx(math.radians(75))
        assert app.axes[0].axes_length == pytest.approx(AXES_FRACTION * size)


def test_reload_keeps_values_shows_errors_and_recovers(server, tmp_path):
    from robosim_cli.drawing.viewer_app import ViewerApp

    program = tmp_path / "paper_robot.lsp"
    shutil.copy(ROBOTS / "paper_robot.lsp", program)
    shown: list[str] = []
    app = ViewerApp(server, lambda: scene_of(str(program)), {}, shown.append)
    app.set_values({"arm1": 45.0})
    good = app.scene
    program.write_text(program.read_text().replace("(width 1)", "(width 3)"))
    assert app.reload() and app.values == {"arm1": 45.0}
    assert app.scene is not good
    box = [p for p in app.scene.src.compiled.robot.link("arm3").primitives][0]
    assert abs(box.corner2[0] - box.corner1[0]) == 3
    text = program.read_text()
    program.write_text(text.replace("(arm1", "(arm1 (", 1))
    before = app.scene
    assert not app.reload()
    assert app.scene is before  # the last good robot stays
    assert f"{program}:" in app.error.content and "error" in shown[-1]
    program.write_text(text)
    assert app.reload() and app.error.content == ""


# -- sliders and limits: the viewer shows only poses fk accepts ----------------------------

BOX = "(a-kind-of (box0)) (width 0.1) (length 0.1) (height 0.1)"
# f = -2 d + 10 deg within [-30, 30] holds for d in [(30 - 10) / -2, (-30 - 10) / -2] = [-10, 20],
# narrower than d's own [-90, 90]; z's limits exclude 0.
MIMIC_PROGRAM = (
    f"(r {BOX} (children (d f z)))\n"
    f"(d (parents (r)) {BOX} (limits (-90 90)))\n"
    f"(f (parents (r)) {BOX} (mimic (d -2 10)) (limits (-30 30)))\n"
    f"(z (parents (r)) {BOX} (limits (10 20)))\n"
)


def fk_accepts(spec, values: dict[str, float]) -> bool:
    args = ["fk", spec, "-j", ",".join(f"{k}={v!r}" for k, v in values.items())]
    result = run_cli(*args)
    assert result.exit_code in (0, 1), result.output
    return result.exit_code == 0


def test_a_drivers_slider_keeps_its_mimic_followers_within_their_limits(tmp_path):
    program = tmp_path / "m.lsp"
    program.write_text(MIMIC_PROGRAM, encoding="utf-8")
    scene = scene_of(str(program))
    d = {s.joint: s for s in scene.sliders()}["d"]
    assert (d.lower, d.upper, d.fixed) == (-10.0, 20.0, False)
    assert "f" in d.why and "[-30, 30]" in d.why
    assert fk_accepts(program, {"d": -10.0}) and fk_accepts(program, {"d": 20.0})
    assert not fk_accepts(program, {"d": -10.5}) and not fk_accepts(program, {"d": 20.5})
    for seed in range(40):  # random poses are poses fk accepts
        values = scene.random_values(np.random.default_rng(seed))
        assert -10.0 <= values["d"] <= 20.0
        scene.kin.configuration(values, degrees=True)  # fk's own checks: no error
    assert fk_accepts(program, scene.random_values(np.random.default_rng(1)))
    # view -j refuses what fk refuses, before serving
    result = run_cli("view", program, "-j", "d=30", "--port", free_port())
    assert_exit(result, 1)
    assert "f follows d" in result.stderr and "outside its limits" in result.stderr


def fixed_urdf(path: Path) -> Path:
    joints = "".join(
        f"""  <link name="{name}_link"/>
  <joint name="{name}" type="revolute"><parent link="base"/><child link="{name}_link"/>
    <axis xyz="0 0 1"/><limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/></joint>
"""
        for name, lo, hi in (("reversed", 0.5, 0.2), ("zero_width", 0.3, 0.3), ("free", -1, 1))
    )
    path.write_text(f'<robot name="r">\n  <link name="base"/>\n{joints}</robot>\n')
    return path


def test_reversed_and_zero_width_limits_give_a_fixed_slider_that_says_why(server, tmp_path):
    from robosim_cli.drawing.viewer_app import ViewerApp

    urdf = fixed_urdf(tmp_path / "r.urdf")
    scene = scene_of(str(urdf))
    sliders = {s.joint: s for s in scene.sliders()}
    rev, zero, free = sliders["reversed"], sliders["zero_width"], sliders["free"]
    assert rev.fixed and (rev.lower, rev.upper, rev.home) == (0.0, 0.0, 0.0)
    assert "reversed" in rev.why
    only = np.degrees(0.3)
    assert zero.fixed and zero.home == pytest.approx(only, abs=1e-12) and "zero width" in zero.why
    assert fk_accepts(urdf, {"zero_width": zero.home})  # the one value fk takes
    assert not fk_accepts(urdf, {"reversed": rev.home})  # none: it stays at 0 as fk leaves it
    assert not free.fixed and free.why == ""
    app = ViewerApp(server, lambda: scene, {}, lambda text: None)
    assert app.sliders["reversed"].disabled and app.sliders["zero_width"].disabled
    assert not app.sliders["free"].disabled
    assert app.sliders["reversed"].hint == rev.why
    _, notes = rendered(app.limit_notes.content)  # said in the page, as text
    assert app.limit_notes.visible and rev.why in notes and zero.why in notes
    # a value typed into a fixed slider's number field (or sent by a client) is refused
    before = app.link_poses()
    app.sliders["zero_width"].value = 50.0  # as a client's update: through on_update
    assert app.sliders["zero_width"].value == zero.home
    for name, pose in app.link_poses().items():
        np.testing.assert_array_equal(pose, before[name])
    assert fk_accepts(urdf, {"zero_width": zero.home, "free": 10.0})
    app.set_values({"free": 10.0})
    shown = {"zero_width": repr(zero.home), "free": "10"}  # "reversed" left out: fk refuses it
    order = [s.joint for s in scene.sliders() if s.joint in shown]
    assert app.joint_text.value == "-j " + ",".join(f"{n}={shown[n]}" for n in order)


def test_limits_that_exclude_zero_start_at_the_pose_the_slider_shows(server, tmp_path):
    from robosim_cli.drawing.viewer_app import ViewerApp

    program = tmp_path / "m.lsp"
    program.write_text(MIMIC_PROGRAM, encoding="utf-8")
    scene = scene_of(str(program))
    z = {s.joint: s for s in scene.sliders()}["z"]
    assert z.home == 10.0
    app = ViewerApp(server, lambda: scene, {}, lambda text: None)
    assert app.sliders["z"].value == 10.0
    assert app.joint_text.value == "-j z=10"  # the pose drawn, as fk takes it
    expected = fk_poses(str(program), {"z": 10.0})
    for name, frame in app.frames.items():
        np.testing.assert_allclose(frame_pose(frame), expected[name], atol=1e-6)


# -- user text in the page's markdown -----------------------------------------------------

IFRAME = """<iframe srcdoc="<script>parent.document.title='PWNED'</script>"></iframe>"""
SCRIPT = "<script>document.title='PWNED'</script>"
SAFE_TAGS = {"p", "strong", "em", "pre", "code", "ul", "li"}


def rendered(markdown: str) -> tuple[set[str], str]:
    """(the HTML tags, the text a reader sees) of markdown rendered as viser's page
    renders it: CommonMark with raw HTML let through (markdown-it, independent of
    robosim's escaping)."""
    from html.parser import HTMLParser

    from markdown_it import MarkdownIt

    class Collect(HTMLParser):
        def __init__(self) -> None:
            super().__init__(convert_charrefs=True)
            self.tags: set[str] = set()
            self.text: list[str] = []

        def handle_starttag(self, tag, attrs):
            self.tags.add(tag)

        def handle_data(self, data):
            self.text.append(data)

    parser = Collect()
    parser.feed(MarkdownIt("commonmark", {"html": True}).render(markdown))
    return parser.tags, "".join(parser.text)


def hostile_urdf(path: Path) -> Path:
    from xml.sax.saxutils import quoteattr

    path.write_text(
        f"""<robot name="r">
  <link name="base"/>
  <link name={quoteattr(IFRAME)}>
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
  </link>
  <joint name={quoteattr(SCRIPT)} type="revolute">
    <parent link="base"/><child link={quoteattr(IFRAME)}/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
""",
        encoding="utf-8",
    )
    return path


def test_link_names_and_urdf_facts_are_text_in_the_panel(tmp_path):
    scene = scene_of(str(hostile_urdf(tmp_path / "r.urdf")))
    assert IFRAME in scene.link_names()
    panel = scene.link_panel(IFRAME, {})
    for tag in ("<iframe", "<script", "<img"):
        assert tag not in panel
    tags, text = rendered(panel)
    assert tags <= SAFE_TAGS, tags
    assert IFRAME in text and f"joint {SCRIPT}: revolute" in text  # read as written


def test_a_diagnostics_source_lines_are_text_in_the_error_panel(server, tmp_path):
    from robosim_cli.drawing.viewer_app import ViewerApp

    urdf = hostile_urdf(tmp_path / "r.urdf")
    program = tmp_path / "p.lsp"
    # A line of backticks closed the old code fence; the HTML line after it ran.
    image = "<img src=x onerror=\"document.title='PWNED'\">"
    program.write_text(f"(base (a-kind-of (marker)))\n```\n{image}\n", encoding="utf-8")
    sources = [str(urdf), str(program)]
    app = ViewerApp(server, lambda: scene_of(sources.pop(0)), {}, lambda text: None)
    app.select(IFRAME)
    assert not app.reload()  # the program: errors at the backticks and the HTML
    check = run_cli("check", program)
    assert_exit(check, 1)
    for content in (app.error.content, app.panel.content):
        for tag in ("<iframe", "<script", "<img"):
            assert tag not in content
        assert rendered(content)[0] <= SAFE_TAGS
    tags, text = rendered(app.error.content)
    assert tags == {"p", "strong", "pre", "code"}
    # the block shows the diagnostics line for line as check prints them (its
    # last line, "6 errors", is the terminal's summary)
    assert check.stderr.splitlines()[-1] == "6 errors"
    assert text.splitlines() == [
        "error (the last good robot is shown)",
        *check.stderr.splitlines()[:-1],
    ]
    assert IFRAME in app.pick.options  # the dropdown's options are plain text


# -- the command --------------------------------------------------------------------


def test_a_port_in_use_names_the_option():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        result = run_cli("view", ROBOTS / "paper_robot.lsp", "--port", port)
    assert_exit(result, 1)
    assert "--port" in result.stderr and str(port) in result.stderr


def test_a_port_taken_after_the_check_is_refused_not_moved():
    """viser moves on to the next free port when its own is taken; the banner
    would then name the wrong one: the port the server bound is checked."""
    from robosim_cli.cli.view import _server
    from robosim_cli.errors import InputError

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(InputError) as caught:
            _server("127.0.0.1", port)  # as if the port was taken since _check_port
    assert "--port" in caught.value.message and str(port) in caught.value.message


@pytest.mark.parametrize(
    "host, code",
    [("", 2), (" ", 2), ("nosuchhost.invalid", 1), ("999.1.1.1", 1), ("127.0.0.1:80", 1)],
)
def test_a_bad_host_names_the_option_not_the_port(host, code):
    result = run_cli("view", ROBOTS / "paper_robot.lsp", "--host", host, "--port", free_port())
    assert_exit(result, code)
    assert "--host" in result.stderr and "in use" not in result.stderr
    if ":80" in host:
        assert "the port goes in --port" in result.stderr


def ipv6_port() -> int:
    with socket.socket(socket.AF_INET6) as s:
        s.bind(("::1", 0))
        return s.getsockname()[1]


def test_an_ipv6_host_is_served_and_its_port_checked(monkeypatch):
    import urllib.request

    import robosim_cli.cli.view as view_module

    port = ipv6_port()
    answers = []

    def fetch_then_ctrl_c() -> None:  # in place of waiting for Ctrl+C
        with urllib.request.urlopen(f"http://[::1]:{port}/", timeout=CEILING) as page:
            answers.append(page.status)
        raise KeyboardInterrupt

    monkeypatch.setattr(view_module, "_wait_for_ctrl_c", fetch_then_ctrl_c)
    result = run_cli("view", ROBOTS / "paper_robot.lsp", "--host", "::1", "--port", port)
    assert_exit(result, 0)
    assert f"paper_robot at http://[::1]:{port} (Ctrl+C to stop)" in result.stderr
    assert answers == [200]
    with socket.socket(socket.AF_INET6) as s:
        s.bind(("::1", port))
        s.listen()
        taken = run_cli("view", ROBOTS / "paper_robot.lsp", "--host", "::1", "--port", port)
    assert_exit(taken, 1)
    assert "in use" in taken.stderr and "--port" in taken.stderr


@pytest.mark.parametrize("opens", [True, False])
def test_open_says_when_no_browser_could_be_opened(monkeypatch, opens):
    import webbrowser

    import robosim_cli.cli.view as view_module

    asked = []

    def browser(url: str) -> bool:
        asked.append(url)
        return opens  # False: webbrowser found no browser (a server, an SSH session)

    def ctrl_c() -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(webbrowser, "open", browser)
    monkeypatch.setattr(view_module, "_wait_for_ctrl_c", ctrl_c)
    port = free_port()
    result = run_cli("view", ROBOTS / "paper_robot.lsp", "--port", port, "--open")
    assert_exit(result, 0)
    url = f"http://127.0.0.1:{port}"
    assert asked == [url]
    told = f"no browser could be opened here; open {url} by hand"
    assert (told in result.stderr) is not opens


def test_every_interface_gives_a_local_url_and_a_note():
    from robosim_cli.cli.view import _addresses, _url

    # (addresses resolved only: nothing listens here)
    assert _url("0.0.0.0", _addresses("0.0.0.0", 8080), 8080) == ("http://127.0.0.1:8080", True)
    assert _url("::", _addresses("::", 8080), 8080) == ("http://[::1]:8080", True)
    assert _url("127.0.0.1", _addresses("127.0.0.1", 8080), 8080) == (
        "http://127.0.0.1:8080",
        False,
    )
    assert _url("localhost", _addresses("localhost", 8080), 8080) == (
        "http://localhost:8080",
        False,
    )


def test_an_unknown_source_is_bad_input():
    result = run_cli("view", "no_such_robot_xyz", "--port", free_port())
    assert_exit(result, 1)
    assert "unknown robot" in result.stderr


def test_the_server_stops_cleanly_on_ctrl_c(tmp_path):
    import signal
    import subprocess
    import sys
    import threading
    import urllib.request

    port = free_port()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "robosim_cli.cli",
            "view",
            str(ROBOTS / "paper_robot.lsp"),
            "--port",
            str(port),
        ],
        stderr=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    lines: list[str] = []  # stderr, read as it comes (the banner follows the page's build)
    reader = threading.Thread(target=lambda: lines.extend(proc.stderr), daemon=True)
    reader.start()
    try:
        banner = f"robosim view: paper_robot at http://127.0.0.1:{port} (Ctrl+C to stop)\n"
        until(lambda: banner in lines or proc.poll() is not None, "the banner")
        assert lines == [banner], lines
        urllib.request.urlopen(f"http://127.0.0.1:{port}", timeout=CEILING).read()  # the page
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=CEILING) == 0
        reader.join(timeout=CEILING)
        out = proc.stdout.read()
        assert lines == [banner, "robosim view: stopped\n"]
        assert out == ""  # no viser banner, no "(viser) Server stopped"
    finally:
        if proc.poll() is None:
            proc.kill()


@pytest.fixture
def watching(server):
    """watching(source) -> the page of source, reloaded by the command's own loader
    and watcher (Reloader, _watch) in a thread stopped at teardown."""
    import threading

    from robosim_cli.cli.view import Reloader, _watch
    from robosim_cli.drawing.viewer_app import ViewerApp

    stop = threading.Event()
    threads = []

    def _start(source: Path):
        loader = Reloader(scene_of(str(source)), str(source), None, ())
        app = ViewerApp(server, loader, {}, lambda text: None)
        thread = threading.Thread(target=_watch, args=(app, lambda: loader.watched, stop))
        thread.start()
        threads.append(thread)
        watching_now(app, source)
        return app, loader

    yield _start
    stop.set()
    for thread in threads:
        thread.join(timeout=CEILING)


def watching_now(app, source: Path) -> None:
    """Save `source` again, unchanged, every 0.5 s until the watcher reloads it:
    from then on it sees every save (a fixed sleep can end before a busy machine
    has started the watch, and the test's first save would be lost)."""
    first, data = app.scene, source.read_bytes()
    deadline, touched = time.monotonic() + CEILING, -math.inf
    while app.scene is first:
        if time.monotonic() > deadline:
            pytest.fail(f"not within {CEILING} s: the watcher's first reload")
        if time.monotonic() - touched >= 0.5:
            source.write_bytes(data)
            touched = time.monotonic()
        time.sleep(0.05)


def until(condition, what: str) -> None:
    """Wait until `condition()` holds; fails after CEILING s."""
    deadline = time.monotonic() + CEILING
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail(f"not within {CEILING} s: {what}")
        time.sleep(0.05)


def test_the_watcher_reloads_on_an_include_and_ends_in_the_last_state(watching, tmp_path):
    lib = tmp_path / "lib.lsp"
    lib.write_text("(arm (parents (base)) (a-kind-of (box0)) (width 1) (length 1) (height 1))\n")
    main = tmp_path / "main.lsp"
    main.write_text('(include "lib.lsp")\n(base (children (arm)) (a-kind-of (marker)))\n')
    app, loader = watching(main)
    assert lib.resolve() in loader.watched.files
    for width in (2, 3, 4, 5, 6):  # quick edits: the page ends in the last one
        lib.write_text(lib.read_text().replace(f"(width {width - 1})", f"(width {width})"))
        time.sleep(0.01)

    def width_now() -> float:
        (box,) = app.scene.src.compiled.robot.link("arm").primitives
        return abs(box.corner2[0] - box.corner1[0])

    until(lambda: width_now() == 6, "the last width")


def test_an_include_that_does_not_exist_yet_loads_once_it_is_written(watching, tmp_path):
    main = tmp_path / "main.lsp"
    main.write_text("(base (a-kind-of (marker)))\n")
    app, loader = watching(main)
    main.write_text('(include "lib3.lsp")\n(base (children (arm)) (a-kind-of (marker)))\n')
    until(lambda: "lib3.lsp" in app.error.content, "the error naming lib3.lsp")
    assert "arm" not in app.scene.link_names()  # the last good robot stays
    lib3 = tmp_path / "lib3.lsp"
    lib3.write_text("(arm (parents (base)) (a-kind-of (box0)) (width 1) (length 1) (height 1))\n")
    until(lambda: "arm" in app.scene.link_names(), "the robot with lib3.lsp's arm")
    assert app.error.content == ""
    assert lib3.resolve() in loader.watched.files and not loader.watched.folders


def test_a_urdf_mesh_deleted_then_restored_is_drawn_again(watching, tmp_path):
    import trimesh

    mesh = tmp_path / "meshes" / "part.stl"
    mesh.parent.mkdir()
    trimesh.creation.box((0.1, 0.2, 0.3)).export(mesh)
    data = mesh.read_bytes()
    urdf = tmp_path / "r.urdf"
    urdf.write_text(
        '<robot name="r"><link name="base"><visual><geometry>'
        '<mesh filename="meshes/part.stl"/></geometry></visual></link></robot>\n'
    )
    app, loader = watching(urdf)

    def drawn() -> int:
        return sum(len(v.vertices) for g in app.scene.geometry() for v in g.visuals)

    assert drawn() == 8 and mesh.resolve() in loader.watched.files
    first = app.scene
    mesh.unlink()
    until(lambda: app.scene is not first and drawn() == 0, "the robot without its mesh")
    assert mesh.resolve() in loader.watched.files  # where it would be found
    mesh.write_bytes(data)
    until(lambda: drawn() == 8, "the restored mesh drawn")


# -- a start on a program that does not load -------------------------------------------


def test_a_broken_program_is_served_with_its_error_and_drawn_once_fixed(monkeypatch, tmp_path):
    """`robosim view broken.lsp` serves the page with the error `check` prints, says
    it once on the terminal, and draws the robot when a save fixes the file; -j is
    read against the robot then."""
    import robosim_cli.cli.view as view_module
    import robosim_cli.drawing.viewer_app as app_module

    program = tmp_path / "paper_robot.lsp"
    good = (ROBOTS / "paper_robot.lsp").read_text()
    broken = good.replace("(arm1\n", "(arm1 (\n", 1)
    assert broken != good
    program.write_text(broken)
    check = run_cli("check", program)
    assert_exit(check, 1)
    diagnostic = check.stderr.strip()
    assert diagnostic.startswith(f"{program}:") and "error" in diagnostic

    apps = []

    class Captured(app_module.ViewerApp):
        def __init__(self, *args, **kwargs) -> None:
            super().__init__(*args, **kwargs)
            apps.append(self)

    seen = {}

    def fix_then_ctrl_c() -> None:  # in place of waiting for Ctrl+C
        (app,) = apps
        seen["scene"], seen["status"], seen["page"] = app.scene, app.status, app.error.content
        program.write_text(good)
        watching_now(app, program)  # saved again until the watcher loads it
        with app.lock:  # the page built (reload holds the lock until then)
            seen["links"], seen["values"] = app.scene.link_names(), dict(app.values)
            seen["fixed page"] = app.error.content
        raise KeyboardInterrupt

    monkeypatch.setattr(app_module, "ViewerApp", Captured)
    monkeypatch.setattr(view_module, "_wait_for_ctrl_c", fix_then_ctrl_c)
    result = run_cli("view", program, "--port", free_port(), "-j", "arm1=45")
    assert_exit(result, 0)
    assert seen["scene"] is None  # served, with nothing to draw yet
    assert seen["status"].strip() == diagnostic  # the error as check prints it
    assert "nothing is drawn yet" in seen["page"]
    assert f"{program}:" in seen["page"] and "never closed" in seen["page"]
    first_line = diagnostic.splitlines()[0]
    assert result.stderr.count(first_line) == 1, result.stderr  # said once on the terminal
    assert f"{program} does not load" in result.stderr
    assert "robosim view: stopped" in result.stderr
    assert "arm1" in seen["links"] and seen["fixed page"] == ""
    assert seen["values"] == {"arm1": 45.0}


def test_a_source_that_is_no_file_still_ends_the_command(tmp_path):
    result = run_cli("view", tmp_path / "missing.lsp", "--port", free_port())
    assert_exit(result, 1)
    assert "missing.lsp" in result.stderr and "robosim view:" not in result.stderr


# -- what the page shows and the editing loop (issue 23) --------------------------------

ODD_LIMITS = f"(r {BOX} (children (a)))\n(a (parents (r)) {BOX} (limits (-166.003062 30.00007)))\n"


def test_sliders_show_rounded_ends_and_values_the_pose_text_stays_exact(server, tmp_path):
    from robosim_cli.drawing.viewer_app import ViewerApp

    program = tmp_path / "odd.lsp"
    program.write_text(ODD_LIMITS)
    app = ViewerApp(server, lambda: scene_of(str(program)), {}, lambda text: None)
    slider = app.sliders["a"]
    # rounded inwards to the 0.1 deg step: every value shown is one fk accepts
    assert (slider.min, slider.max, slider.step) == (-166.0, 30.0, 0.1)
    app.set_values({"a": -166.003062})
    assert slider.value == -166.0
    assert app.joint_text.value == "-j a=-166.003062"  # what -j is given back: exact
    assert fk_accepts(program, {"a": -166.003062})
    for seed in range(20):  # Random pose: on the step, within the limits, accepted by fk
        values = app.scene.random_values(np.random.default_rng(seed))
        assert values["a"] * 10 == pytest.approx(round(values["a"] * 10), abs=1e-9)
        assert -166.003062 <= values["a"] <= 30.00007 and fk_accepts(program, values)
    app.set_values(values)
    assert app.joint_text.value == f"-j a={values['a']!r}" and slider.value == values["a"]


def test_view_options_names_and_sizes_are_kept_across_a_reload(server, tmp_path):
    from robosim_cli.drawing.viewer_app import AXES_FRACTION, ViewerApp

    program = tmp_path / "six_axis.lsp"  # its fingers' origins meet, and the flange's and palm's
    shutil.copy(ROBOTS / "six_axis.lsp", program)
    app = ViewerApp(server, lambda: scene_of(str(program)), {}, lambda text: None)
    assert app.labels == []  # no names, no link picked
    frames, names, collision = app.toggles
    frames.value, names.value = True, True  # as a user ticks them
    poses = fk_poses(str(program), {})
    near = 0.02 * app.size
    distinct: list[np.ndarray] = []  # the places where link origins are, computed here
    for m in poses.values():
        if not any(np.linalg.norm(m[:3, 3] - d) <= near for d in distinct):
            distinct.append(m[:3, 3])
    assert len(app.labels) == len(distinct) < len(poses)  # the fingers share a label
    assert sorted(", ".join(sorted(t.split(", "))) for t in app._label_texts) == sorted(
        ", ".join(sorted(n for n, m in poses.items() if np.linalg.norm(m[:3, 3] - d) <= near))
        for d in distinct
    )
    app.select("finger1")
    program.write_text(program.read_text().replace("(width 0.09)", "(width 0.1)"))
    assert app.reload()
    assert [t.value for t in app.toggles] == [True, True, False]
    assert all(a.visible for a in app.axes) and len(app.labels) == len(distinct)
    assert app.selected == "finger1" and app.pick.value == "finger1"
    app.toggles[1].value = False  # the rebuilt page's checkbox
    assert app._label_texts == ["finger1"]  # the picked link's name alone
    size = app.size
    app._rescale(2.0)
    assert app.axes[0].axes_length == pytest.approx(2 * AXES_FRACTION * size)
    assert app.labels[0].font_screen_scale == 2.0


def test_the_ground_grid_is_under_the_robot_and_sized_to_it(server, tmp_path):
    import trimesh

    from robosim_cli.drawing.viewer_app import ViewerApp

    for spec in ("ur5_robot", str(ROBOTS / "paper_robot.lsp")):
        out = tmp_path / "pose.stl"
        assert_exit(run_cli("export", spec, "-o", out), 0)
        lo, hi = trimesh.load(out).bounds
        app = ViewerApp(server, lambda spec=spec: scene_of(spec), {}, lambda text: None)
        grid = app.ground
        assert grid.position[2] == pytest.approx(lo[2], abs=1e-6)  # the robot stands on it
        footprint = max(hi[:2] - lo[:2])
        assert 2 * footprint <= grid.width <= 10 * max(footprint, np.linalg.norm(hi - lo))
        for k in range(2):  # the robot's footprint within the grid
            assert (
                grid.position[k] - grid.width / 2 <= lo[k]
                and hi[k] <= grid.position[k] + grid.width / 2
            )
        assert grid.section_size in (0.1, 1.0, 10.0) and grid.cell_size == pytest.approx(
            grid.section_size / 10
        )


def test_a_reloads_warning_shows_in_the_page_and_goes_when_fixed(server, tmp_path):
    from robosim_cli.drawing.viewer_app import ViewerApp

    program = tmp_path / "paper_robot.lsp"
    good = (ROBOTS / "paper_robot.lsp").read_text()
    program.write_text(good)
    app = ViewerApp(server, lambda: scene_of(str(program)), {}, lambda text: None)
    assert app.error.content == ""
    program.write_text(good.replace("(arm2\n", "(arm2 (rotatx 5)\n", 1))
    check = run_cli("check", program)
    assert_exit(check, 0)
    warning = [line for line in check.stderr.splitlines() if ": warning:" in line]
    assert warning and "rotatx" in warning[0]
    assert app.reload()
    assert "**warning**" in app.error.content
    _, text = rendered(app.error.content)
    assert warning[0] in text  # located as check prints it
    program.write_text(good)
    assert app.reload() and app.error.content == ""


def test_a_warning_is_printed_once_per_save(monkeypatch, tmp_path):
    import robosim_cli.cli.view as view_module
    import robosim_cli.drawing.viewer_app as app_module

    program = tmp_path / "paper_robot.lsp"
    good = (ROBOTS / "paper_robot.lsp").read_text().replace("(arm2\n", "(arm2 (rotatx 5)\n", 1)
    program.write_text(good)
    apps, loads = [], []

    class Captured(app_module.ViewerApp):
        def __init__(self, server, load, *args, **kwargs) -> None:
            def counted():
                loads.append(1)  # the first is the start's load, each later one a save's
                return load()

            super().__init__(server, counted, *args, **kwargs)
            apps.append(self)

    def save_then_ctrl_c() -> None:
        (app,) = apps
        watching_now(app, program)  # saved, and reloaded
        raise KeyboardInterrupt

    monkeypatch.setattr(app_module, "ViewerApp", Captured)
    monkeypatch.setattr(view_module, "_wait_for_ctrl_c", save_then_ctrl_c)
    result = run_cli("view", program, "--port", free_port())
    assert_exit(result, 0)
    assert len(loads) >= 2
    assert result.stderr.count("warning: slot 'rotatx'") == len(loads), result.stderr


def test_a_file_saved_in_two_writes_is_reloaded_once_settled_without_an_error(watching, tmp_path):
    main = tmp_path / "main.lsp"
    box = "(a-kind-of (box0)) (width 1) (length 1) (height 1)"
    main.write_text(f"(base (children (arm)) (a-kind-of (marker)))\n(arm (parents (base)) {box})\n")
    app, _ = watching(main)
    shown: list[str] = []
    app.echo = shown.append  # every error the page would report
    before = app.scene
    wider = box.replace("(width 1)", "(width 4)")
    with main.open("w") as f:  # an editor's save in two writes, 100 ms apart
        f.write(f"(base (children (arm)) (a-kind-of (marker)))\n(arm (parents (base)) {wider[:20]}")
        f.flush()
        time.sleep(0.1)
        f.write(f"{wider[20:]})\n")
    until(lambda: app.scene is not before, "the reload of the settled file")
    (prim,) = app.scene.src.compiled.robot.link("arm").primitives
    assert abs(prim.corner2[0] - prim.corner1[0]) == 4
    assert shown == [] and app.error.content == ""  # the half-written file was never reported
