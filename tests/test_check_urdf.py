"""`robosim check FILE.urdf`: a URDF read as one (by suffix and by content), its
load diagnostics and its physical-sense checks, each at its element; `compile`
of a URDF says what to do instead.

Lines and columns are found in the test's own text (where the element's text
starts), principal moments by numpy on the same numbers, distances by hand.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from conftest import assert_exit, run_cli

from robosim_cli.sources.robot_source import bundled_robots

INERTIA = '<inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/>'
GOOD_INERTIA = INERTIA.format(0.01, 0, 0, 0.01, 0, 0.01)
LIMIT = '<limit lower="-1" upper="1" effort="10" velocity="2"/>'


def link(name: str, inertial: str = "", geometry: str = "") -> str:
    return f'  <link name="{name}">\n    {inertial}\n    {geometry}\n  </link>\n'


def inertial(mass: float = 1.0, inertia: str = GOOD_INERTIA, origin: str = "") -> str:
    return f'<inertial>{origin}<mass value="{mass}"/>{inertia}</inertial>'


def joint(name: str, kind: str, parent: str, child: str, extra: str = LIMIT) -> str:
    return (
        f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>'
        f'<child link="{child}"/><axis xyz="0 0 1"/>{extra}\n  </joint>\n'
    )


def robot(*parts: str) -> str:
    return '<?xml version="1.0"?>\n<robot name="r">\n' + "".join(parts) + "</robot>\n"


def arm(arm_inertial: str = "", geometry: str = "", kind: str = "revolute", extra=LIMIT) -> str:
    """base -> arm by joint j1: the arm's inertial, geometry and joint as given."""
    return robot(
        link("base", inertial()),
        link("arm", arm_inertial or inertial(), geometry),
        joint("j1", kind, "base", "arm", extra),
    )


def at(text: str, needle: str, start: str = "") -> tuple[int, int]:
    """(line, column), 1-based, where `needle` first starts (after `start`)."""
    i = text.index(needle, text.index(start) if start else 0)
    return text.count("\n", 0, i) + 1, i - (text.rfind("\n", 0, i) + 1) + 1


def check(tmp_path, text: str, name: str = "robot.urdf", *args):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path, run_cli("check", path, *args)


def located(path, text: str, needle: str, severity: str, message: str, start: str = "") -> str:
    line, col = at(text, needle, start)
    return f"{path}:{line}:{col}: {severity}: {message}"


def moments(values) -> list[float]:
    ixx, ixy, ixz, iyy, iyz, izz = values
    m = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], float)
    return sorted(float(v) for v in np.linalg.eigvalsh(m))


# -- a URDF is recognised ---------------------------------------------------------------


def test_a_clean_urdf_is_ok(tmp_path):
    text = arm(geometry='<visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>')
    path, result = check(tmp_path, text)
    assert_exit(result, 0)
    assert result.stderr == f"{path}: ok, 2 links, 1 joint (1 revolute)\n"


def test_a_urdf_by_content_whatever_its_name(tmp_path):
    text = arm().replace("<robot", "<!-- a robot -->\n<robot", 1)
    path, result = check(tmp_path, text, "robot.xml")
    assert_exit(result, 0)
    assert result.stderr == f"{path}: ok, 2 links, 1 joint (1 revolute)\n"
    result = run_cli("compile", path)
    assert_exit(result, 1)
    assert "error: this is already a URDF" in result.stderr
    assert not (tmp_path / "robot.urdf").exists()


def test_compile_of_a_urdf_says_what_to_do(tmp_path):
    path = tmp_path / "robot.urdf"
    path.write_text(arm(), encoding="utf-8")
    before = path.read_text()
    result = run_cli("compile", path)
    assert_exit(result, 1)  # a located error, as robosim's are (click's usage errors are 2)
    assert result.stderr == (
        f"{path}: error: this is already a URDF: `robosim import {path}` makes a program "
        f"of it, `robosim check {path}` checks it\n"
    )
    assert path.read_text() == before


def test_root_is_for_programs(tmp_path):
    _, result = check(tmp_path, arm(), "robot.urdf", "--root", "base")
    assert_exit(result, 2)
    assert "--root is for .lsp programs" in result.output


def test_urdf_that_is_not_xml_is_one_located_error(tmp_path):
    text = arm().replace("</robot>", "</robt>")
    path, result = check(tmp_path, text)
    assert_exit(result, 1)
    line, _ = at(text, "</robt>")
    assert result.stderr.startswith(f"{path}:{line}:"), result.stderr
    assert result.stderr.count("error:") == 1


# -- inertias -------------------------------------------------------------------------


def test_triangle_inequality_of_the_diagonal(tmp_path):
    values = (1, 0, 0, 1, 0, 3)
    text = arm(inertial(inertia=INERTIA.format(*values)))
    path, result = check(tmp_path, text)
    assert_exit(result, 1)
    a, b, c = moments(values)
    assert a + b < c  # numpy agrees it is no body's
    message = (
        "link 'arm': its inertia breaks the triangle inequality: ixx + iyy = 2 < izz = 3 "
        "kg m^2; no body has one moment larger than the sum of the other two"
    )
    assert located(path, text, "<inertia ", "error", message, 'name="arm"') in result.stderr
    assert result.stderr.count("error:") == 1


def test_triangle_inequality_of_principal_moments(tmp_path):
    # diag(1, 1, 2.5) turned 45 degrees about x: the diagonal 1, 1.75, 1.75 looks fine
    values = (1, 0, 0, 1.75, 0.75, 1.75)
    text = arm(inertial(inertia=INERTIA.format(*values)))
    path, result = check(tmp_path, text)
    assert_exit(result, 1)
    a, b, c = moments(values)
    assert a + b < c and 1 + 1.75 >= 1.75
    listed = ", ".join(f"{v:.6g}" for v in (a, b, c))
    message = (
        f"link 'arm': its inertia breaks the triangle inequality: principal moments "
        f"{listed} kg m^2, the largest more than the sum of the other two; no body has "
        "such moments"
    )
    assert located(path, text, "<inertia ", "error", message, 'name="arm"') in result.stderr


def test_inertia_not_positive_definite(tmp_path):
    values = (1, 2, 0, 1, 0, 1)
    text = arm(inertial(inertia=INERTIA.format(*values)))
    path, result = check(tmp_path, text)
    assert_exit(result, 1)
    got = moments(values)
    assert got[0] < 0
    listed = ", ".join(f"{v:.6g}" for v in got)
    message = (
        f"link 'arm': its inertia is not positive definite: principal moments {listed} "
        "kg m^2, one negative; no body has a negative moment of inertia"
    )
    assert located(path, text, "<inertia ", "error", message, 'name="arm"') in result.stderr


def test_a_rod_is_a_warning(tmp_path):
    values = (0.1, 0, 0, 0.1, 0, 0)
    text = arm(inertial(inertia=INERTIA.format(*values)))
    path, result = check(tmp_path, text)
    assert_exit(result, 0)
    listed = ", ".join(f"{v:.6g}" for v in moments(values))
    message = (
        f"link 'arm': its inertia is not positive definite: principal moments {listed} "
        "kg m^2, the smallest 0 to rounding (a point or a rod, with no extent about an "
        "axis); some simulators refuse it"
    )
    assert located(path, text, "<inertia ", "warning", message, 'name="arm"') in result.stderr
    assert result.stderr.endswith(": ok, 2 links, 1 joint (1 revolute); 1 warning\n")


@pytest.mark.parametrize(
    "values",
    [(2, 0, 0, 1, 0, 1), (1, 0, 0, 1, 0, 2), (1, 0.3, -0.2, 2, 0.1, 1.5), (1, 0, 0, 1, 0, 1.99995)],
)
def test_bodies_inertias_pass(tmp_path, values):
    a, b, c = moments(values)
    assert a > 0 and a + b >= c * (1 - 1e-4)  # a body's, by numpy
    _, result = check(tmp_path, arm(inertial(inertia=INERTIA.format(*values))))
    assert_exit(result, 0)
    assert "its inertia" not in result.stderr


# -- masses ----------------------------------------------------------------------------


def test_masses(tmp_path):
    text = robot(
        link("base", inertial()),
        link("arm", inertial(mass=0)),
        link("tool", inertial(mass=0)),
        link("weight", inertial(mass=-2)),
        joint("j1", "revolute", "base", "arm"),
        joint("fix", "fixed", "arm", "tool", ""),
        joint("fix2", "fixed", "tool", "weight", ""),
    )
    path, result = check(tmp_path, text)
    assert_exit(result, 1)
    zero = (
        "link 'arm' moves but has mass 0 kg: its joint drives nothing, and dynamics (dyn, "
        "path's torques) need a mass; give its mass in kg"
    )
    negative = "link 'weight' has a negative mass, -2 kg: no body has one"
    assert located(path, text, "<mass", "warning", zero, 'name="arm"') in result.stderr
    assert located(path, text, "<mass", "error", negative, 'name="weight"') in result.stderr
    assert "'tool'" not in result.stderr  # mass 0 on a fixed link is no finding


# -- centres of mass --------------------------------------------------------------------

BOX = '<visual><geometry><box size="0.1 0.2 0.4"/></geometry></visual>'


def test_centre_of_mass_far_outside_a_box(tmp_path):
    origin = '<origin xyz="0 0 1"/>'
    text = arm(inertial(origin=origin), BOX)
    path, result = check(tmp_path, text)
    assert_exit(result, 0)
    size = math.sqrt(0.1**2 + 0.2**2 + 0.4**2)
    outside = 1 - 0.2
    assert outside > size
    message = (
        f"link 'arm': its centre of mass (0, 0, 1 m) is {outside:.3g} m outside its geometry "
        f"(x -0.05 .. 0.05, y -0.1 .. 0.1, z -0.2 .. 0.2 m), farther than the geometry's "
        f"size ({size:.3g} m); is the <inertial>'s <origin> in the link's frame and in metres?"
    )
    assert located(path, text, "<origin", "warning", message, 'name="arm"') in result.stderr


def test_centre_of_mass_near_a_box_or_by_a_mesh_passes(tmp_path):
    _, result = check(tmp_path, arm(inertial(origin='<origin xyz="0 0 0.5"/>'), BOX))
    assert_exit(result, 0)
    assert "centre of mass" not in result.stderr
    mesh = '<visual><geometry><mesh filename="arm.stl"/></geometry></visual>'
    _, result = check(tmp_path, arm(inertial(origin='<origin xyz="0 0 9"/>'), BOX + mesh))
    assert "centre of mass" not in result.stderr  # a mesh is not read: no bounds


def test_centre_of_mass_against_a_turned_cylinder(tmp_path):
    # a cylinder 1 m long about z turned a quarter about y lies along x, 0.1 m thick in z
    turned = (
        '<collision><origin rpy="0 1.5707963267948966 0"/>'
        '<geometry><cylinder radius="0.05" length="1"/></geometry></collision>'
    )
    size = math.sqrt(1 + 0.1**2 + 0.1**2)
    text = arm(inertial(origin='<origin xyz="0 0 1.2"/>'), turned)
    path, result = check(tmp_path, text)
    assert 1.2 - 0.05 > size  # outside it, turned; within it upright (1.2 - 0.5 < size)
    line, col = at(text, "<origin", 'name="arm"')
    assert f"{path}:{line}:{col}: warning: link 'arm': its centre of mass" in result.stderr
    assert f"is {1.2 - 0.05:.3g} m outside" in result.stderr
    upright = turned.replace("0 1.5707963267948966 0", "0 0 0")
    _, result = check(tmp_path, arm(inertial(origin='<origin xyz="0 0 1.2"/>'), upright))
    assert "centre of mass" not in result.stderr


# -- joints ---------------------------------------------------------------------------


def test_zero_velocity_and_effort(tmp_path):
    limit = '<limit lower="-1" upper="1" effort="0" velocity="0"/>'
    text = arm(extra=limit)
    path, result = check(tmp_path, text)
    assert_exit(result, 0)
    message = (
        "joint 'j1' has a <limit> of velocity 0 rad/s and effort 0 N m: it can neither move "
        "nor exert a torque; give its maximum (URDF has no 'unlimited')"
    )
    assert located(path, text, "<limit", "warning", message) in result.stderr
    text = arm(kind="prismatic", extra='<limit lower="0" upper="1" effort="5" velocity="0"/>')
    path, result = check(tmp_path, text)
    message = (
        "joint 'j1' has a <limit> of velocity 0 m/s: it cannot move; give its maximum "
        "(URDF has no 'unlimited')"
    )
    assert located(path, text, "<limit", "warning", message) in result.stderr


def test_continuous_joint_with_limits(tmp_path):
    text = arm(kind="continuous")
    path, result = check(tmp_path, text)
    assert_exit(result, 0)
    message = (
        'continuous joint \'j1\' has position limits (lower="-1" upper="1"): a continuous '
        "joint turns without limits, and Pinocchio (and so robosim) ignores them; make it "
        "revolute to keep them, or remove them"
    )
    assert located(path, text, "<limit", "warning", message) in result.stderr
    _, result = check(tmp_path, arm(kind="continuous", extra='<limit effort="1" velocity="1"/>'))
    assert_exit(result, 0)
    assert "warning" not in result.stderr


def test_missing_limit_is_said_once_by_urdfdom(tmp_path):
    text = arm(extra="")
    path, result = check(tmp_path, text)
    assert_exit(result, 1)
    errors = [ln for ln in result.stderr.splitlines() if ": error: " in ln]
    assert len(errors) == 1 and "does not specify limits" in errors[0], result.stderr
    line, col = at(text, "<joint")
    assert errors[0].startswith(f"{path}:{line}:{col}: error: ")


def test_mimic_of_a_missing_joint_is_said_once(tmp_path):
    mimic = LIMIT + '<mimic joint="nope"/>'
    text = robot(
        link("base", inertial()),
        link("arm", inertial()),
        link("hand", inertial()),
        joint("j1", "revolute", "base", "arm"),
        joint("j2", "revolute", "arm", "hand", mimic),
    )
    path, result = check(tmp_path, text)
    assert_exit(result, 0)  # Pinocchio loads it: a warning, j2 moving on its own
    assert result.stderr.count("'nope'") == 1
    line, col = at(text, "<mimic")
    assert f"{path}:{line}:{col}: warning: joint 'j2' mimics unknown joint 'nope'" in result.stderr


def test_a_missing_drivers_valid_joints_are_those_that_can_drive(tmp_path):
    """jb mimics 'jx', which is no joint: the joints offered are the moving ones
    with no <mimic> of their own (ja, je), not the followers jc and jd, nor the
    fixed jf."""
    text = robot(
        *(link(n, inertial()) for n in ("base", "a", "b", "c", "d", "e", "f")),
        joint("ja", "revolute", "base", "a"),
        joint("jb", "revolute", "a", "b", LIMIT + '<mimic joint="jx"/>'),
        joint("jc", "revolute", "b", "c", LIMIT + '<mimic joint="ja"/>'),
        joint("jd", "prismatic", "c", "d", LIMIT + '<mimic joint="ja"/>'),
        joint("je", "prismatic", "d", "e"),
        joint("jf", "fixed", "e", "f", ""),
    )
    path, result = check(tmp_path, text)
    assert_exit(result, 0)
    root = ET.fromstring(text)
    can_drive = {
        j.get("name")
        for j in root.iter("joint")
        if j.get("type") in ("revolute", "continuous", "prismatic") and j.find("mimic") is None
    }
    (line,) = [x for x in result.stderr.splitlines() if "mimics unknown joint 'jx'" in x]
    listed = line.split("valid joints, closest first: ", 1)[1].split(";", 1)[0]
    assert set(listed.split(", ")) == can_drive == {"ja", "je"}, line


@pytest.mark.parametrize("command", ["check", "fk", "import", "export", "dyn"])
def test_a_urdf_without_links_is_an_error_at_its_robot(tmp_path, command):
    """urdfdom's "No link elements found" names no element: every command says
    robosim's error at the <robot>, as import does."""
    text = '<?xml version="1.0"?>\n<!-- nothing yet -->\n<robot name="r">\n</robot>\n'
    path = tmp_path / "nolink.urdf"
    path.write_text(text)
    out = {"import": ["-o", tmp_path / "n.lsp"], "export": ["-o", tmp_path / "n.glb"]}
    result = run_cli(command, path, *out.get(command, []))
    assert_exit(result, 1)
    line, col = at(text, "<robot")
    assert result.stderr.startswith(
        f"{path}:{line}:{col}: error: the URDF has no <link>: a robot needs at least one\n"
    ), result.stderr
    assert result.stderr.count("error") == 1 and "Pinocchio" not in result.stderr


# -- example-robot-data ------------------------------------------------------------------


@pytest.mark.parametrize("name", ["ur5_robot", "panda"])
def test_bundled_robots_check_without_a_crash(name):
    path = bundled_robots()[name]
    root = ET.parse(path).getroot()
    links, joints = len(root.findall("link")), len(root.findall("joint"))
    for spec in (path, name):
        result = run_cli("check", spec)
        assert_exit(result, 0)
        last = result.stderr.splitlines()[-1]
        assert last.startswith(f"{spec}: ok, {links} links, {joints} joints ("), last


def test_bundled_findings_are_located():
    # allegro's finger links: principal moments that no body has (by numpy below)
    path = bundled_robots()["allegro_left_hand"]
    result = run_cli("check", path)
    assert_exit(result, 1)
    root = ET.parse(path).getroot()
    bad = []
    for el in root.findall("link"):
        inertia = el.find("inertial/inertia")
        if inertia is None:
            continue
        values = [float(inertia.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")]
        a, b, c = moments(values)
        if a + b < c - 1e-4 * (a + b + c):
            bad.append(el.get("name"))
    assert bad
    for name in bad:
        assert f"link '{name}': its inertia breaks the triangle inequality" in result.stderr
    assert result.stderr.count("triangle inequality") == len(bad)


def test_extreme_numbers_give_no_false_finding(tmp_path):
    # 1e308 overflows a sum of moments; 1e-20 is rounding noise (icub's), read as 0
    _, result = check(tmp_path, arm(inertial(inertia=INERTIA.format(1e308, 0, 0, 1e308, 0, 1e308))))
    assert_exit(result, 0)
    assert "its inertia" not in result.stderr
    noise = (-1e-20, 0, 0, 1e-20, 0, 0)
    assert moments(noise)[0] < 0  # negative to numpy, but by 1e-20 kg m^2
    _, result = check(tmp_path, arm(inertial(inertia=INERTIA.format(*noise))))
    assert_exit(result, 0)
    assert "warning: link 'arm': its inertia is not positive definite" in result.stderr
    zero = '<visual><geometry><box size="0 0 0"/></geometry></visual>'
    _, result = check(tmp_path, arm(inertial(origin='<origin xyz="0 0 1"/>'), zero))
    assert_exit(result, 0)
    assert "centre of mass" not in result.stderr  # a geometry of no size bounds nothing


# -- review fixes: bundled names with a dot, xacro, shapes, rounding noise --------------


def test_a_bundled_robot_whose_name_has_a_dot(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no file of that name here
    dotted = sorted(name for name in bundled_robots() if "." in name)
    assert dotted  # alexander_v1.lowerBodyOnly, say
    name = dotted[0]
    root = ET.parse(bundled_robots()[name]).getroot()
    result = run_cli("check", name)
    assert_exit(result, 0)
    last = result.stderr.splitlines()[-1]
    assert last.startswith(f"{name}: ok, {len(root.findall('link'))} links, "), last


XACRO = """<?xml version="1.0"?>
<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="mass" default="1"/>
  <xacro:property name="m" value="$(arg mass)"/>
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="${m}"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""


def test_a_xacro_file_is_checked_as_it_expands(tmp_path):
    path = tmp_path / "robot.urdf.xacro"
    path.write_text(XACRO, encoding="utf-8")
    result = run_cli("check", path)  # its raw ${m} is no number: read unexpanded, an error
    assert_exit(result, 0)
    assert result.stderr == f"{path}: ok, 2 links, 1 joint (1 revolute)\n"
    result = run_cli("check", path, "--arg", "mass:=-2")
    assert_exit(result, 1)
    # the expansion's line of <mass>, as xacro (run here directly) writes it
    import xacro

    doc = xacro.process_file(str(path), mappings={"mass": "-2"})
    expanded = doc.toprettyxml(indent="  ")
    line = next(i for i, t in enumerate(expanded.splitlines(), 1) if "<mass" in t)
    told = f"{path} (as xacro expands it)"
    assert f"{told}:{line}:" in result.stderr, result.stderr
    assert "error: link 'arm' has a negative mass, -2 kg" in result.stderr
    # compile of it says to check it, and that is true
    result = run_cli("compile", path)
    assert_exit(result, 1)
    assert f"`robosim check {path}` checks it" in result.stderr


def test_xacro_args_are_usage_errors_where_import_has_them(tmp_path):
    path = tmp_path / "robot.urdf.xacro"
    path.write_text(XACRO, encoding="utf-8")
    result = run_cli("check", path, "--arg", "mass")
    assert_exit(result, 2)
    assert "is not NAME:=VALUE" in result.output
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(arm(), encoding="utf-8")
    result = run_cli("check", urdf, "--arg", "mass:=2")
    assert_exit(result, 2)
    assert "--arg is a xacro argument" in result.output


@pytest.mark.parametrize(
    "shape, message",
    [
        ('<box size="-1 1 1"/>', "<box> attribute 'size' is '-1 1 1': it must be positive"),
        ('<sphere radius="-0.1"/>', "<sphere> attribute 'radius' is '-0.1': it must be positive"),
        ("<sphere/>", "<sphere>"),
    ],
)
@pytest.mark.parametrize("kind", ["visual", "collision"])
def test_a_shape_the_drawing_commands_refuse_is_an_error(tmp_path, shape, message, kind):
    geometry = f"<{kind}><geometry>{shape}</geometry></{kind}>"
    text = arm(geometry=geometry)
    path, result = check(tmp_path, text)
    assert_exit(result, 1)
    line, col = at(text, shape)
    assert f"{path}:{line}:{col}: error: {message}" in result.stderr, result.stderr
    assert ": ok" not in result.stderr


def test_shapes_of_size_0_and_missing_meshes_are_warnings(tmp_path):
    zero = '<visual><geometry><sphere radius="0"/></geometry></visual>'
    mesh = '<collision><geometry><mesh filename="nothere.stl"/></geometry></collision>'
    text = arm(geometry=zero + mesh)
    path, result = check(tmp_path, text)
    assert_exit(result, 0)
    assert "warning: 1 shape of size 0 left out: it draws nothing\n" in result.stderr
    line, col = at(text, "<sphere")
    assert f"{path}:{line}:{col}: note:" in result.stderr
    assert "warning: 1 mesh not found (1 file: nothere.stl)" in result.stderr
    assert result.stderr.endswith(f"{path}: ok, 2 links, 1 joint (1 revolute); 2 warnings\n")


def test_rounding_noise_in_moments_prints_as_0(tmp_path):
    values = (3e-6, 0, 0, 3e-6, 0, -1e-22)  # a rod along z, its izz noise
    assert moments(values)[0] == -1e-22  # what numpy says, printed as it was before
    _, result = check(tmp_path, arm(inertial(inertia=INERTIA.format(*values))))
    assert_exit(result, 0)
    assert "principal moments 0, 3e-06, 3e-06 kg m^2, the smallest 0" in result.stderr
    assert "principal moments -1e-22" not in result.stderr
