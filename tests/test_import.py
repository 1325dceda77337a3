"""robosim import: URDF -> frame program -> URDF, compared with the original in
Pinocchio run directly (poses at seeded random configurations, joints, limits,
dynamics, inertias, visual and collision geometry), and the language additions
the import writes, each used by hand."""

from __future__ import annotations

import contextlib
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from click.testing import CliRunner

from robosim_cli.cli.app import cli
from robosim_cli.model.compile import compile_file
from robosim_cli.sources.robot_source import bundled_robots, package_dirs

REPO = Path(__file__).resolve().parent.parent
# paper_table2 and paper_table4 are the paper's listings with their errors (their
# diagnostics are tests/golden/*.err): every program that compiles.
PROGRAMS = [
    p
    for p in sorted((REPO / "robots").glob("*.lsp"))
    if not (REPO / "tests" / "golden" / f"{p.stem}.err").exists()
]
# meshes (ur5, panda), a mimic and a prismatic gripper (panda), repeated legs with
# joints not named as their links (solo12), a hand with mimics (talos_left_arm),
# continuous wheels (tiago_no_hand), a humanoid with / in names (romeo_small)
ROBOTS = ["ur5_robot", "panda", "solo12", "talos_left_arm", "tiago_no_hand", "romeo_small"]


def _models(urdf: Path):
    model = pin.buildModelFromUrdf(str(urdf))
    dirs = [str(urdf.parent), *(str(d) for d in package_dirs())]
    with contextlib.chdir(urdf.parent):  # relative mesh names are the URDF's folder's
        geoms = {
            kind: pin.buildGeomFromUrdf(model, str(urdf), kind, package_dirs=dirs)
            for kind in (pin.GeometryType.VISUAL, pin.GeometryType.COLLISION)
        }
    return model, geoms


def _joint_q(model, name, value):
    """The q entries of joint `name` at angle or length `value`."""
    j = model.joints[model.getJointId(name)]
    if j.nq == 2:  # continuous: cos, sin
        return [math.cos(value), math.sin(value)]
    return [value] * j.nq


def _configuration(model, values):
    q = pin.neutral(model)
    for name, value in values.items():
        j = model.joints[model.getJointId(name)]
        q[j.idx_q : j.idx_q + j.nq] = _joint_q(model, name, value)
    return q


def _geometry(model, geom, urdf: Path):
    """Per link: sorted (kind, sizes, mesh file, scale, placement) of its objects;
    shapes of size 0 left out (as the import leaves them out)."""
    out: dict[str, list] = {}
    for g in geom.geometryObjects:
        link = model.frames[g.parentFrame].name
        shape = g.geometry
        kind = type(shape).__name__
        if kind == "Box":
            size = tuple(2 * shape.halfSide)
        elif kind == "Cylinder":
            size = (shape.radius, 2 * shape.halfLength)
        elif kind == "Sphere":
            size = (shape.radius,)
        else:
            size = ()
        if size and 0 in size:
            continue  # a shape of size 0 draws nothing: the import leaves it out, warned
        mesh = str((urdf.parent / g.meshPath).resolve()) if not size else ""
        place = model.frames[g.parentFrame].placement * g.placement
        colour = tuple(g.meshColor.tolist())  # urdfdom's material resolution, per object
        out.setdefault(link, []).append(
            (kind, size, mesh, tuple(g.meshScale), place.homogeneous.round(9).tolist(), colour)
        )
    for v in out.values():
        v.sort(key=repr)
    return out


def _mimic_pose_problems(original: Path, compiled: Path, rng) -> list[str]:
    """Link poses with the mimics followed (Pinocchio's mimic=True): a mimic that
    follows another driver than the original's moves its links elsewhere."""
    import xml.etree.ElementTree as ET

    def mimics(urdf: Path) -> dict:
        out = {}
        for j in ET.parse(urdf).getroot().iter("joint"):
            if (m := j.find("mimic")) is not None and j.get("type") != "fixed":
                factor, offset = float(m.get("multiplier", 1)), float(m.get("offset", 0))
                out[j.get("name")] = (m.get("joint"), factor, offset)
        return out

    if mimics(original) != mimics(compiled):
        return [f"mimics differ: {mimics(original)} != {mimics(compiled)}"]
    try:
        m1 = pin.buildModelFromUrdf(str(original), mimic=True)
    except ValueError:  # Pinocchio follows only a driver above the mimic in the tree
        return []
    m2 = pin.buildModelFromUrdf(str(compiled), mimic=True)
    d1, d2 = m1.createData(), m2.createData()
    drivers = [n for n in list(m1.names)[1:] if m1.joints[m1.getJointId(n)].nq > 0]
    links = {f.name for f in m1.frames if f.type == pin.FrameType.BODY}
    for _ in range(10):
        values = {}
        for name in drivers:
            j = m1.joints[m1.getJointId(name)]
            lo, hi = m1.lowerPositionLimit[j.idx_q], m1.upperPositionLimit[j.idx_q]
            if j.nq == 2 or not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
                lo, hi = -math.pi, math.pi
            values[name] = float(rng.uniform(lo, hi))
        pin.framesForwardKinematics(m1, d1, _configuration(m1, values))
        pin.framesForwardKinematics(m2, d2, _configuration(m2, values))
        for link in links:
            p1 = d1.oMf[m1.getFrameId(link, pin.FrameType.BODY)].homogeneous
            p2 = d2.oMf[m2.getFrameId(link, pin.FrameType.BODY)].homogeneous
            if not np.allclose(p1, p2, rtol=0, atol=1e-9):
                return [
                    f"link {link} with mimics followed: pose differs by {np.abs(p1 - p2).max():g}"
                ]
    return []


def roundtrip_problems(original: Path, compiled: Path, seed: int = 0) -> list[str]:
    """What differs between two URDFs as Pinocchio loads them ([] when equivalent)."""
    (m1, g1), (m2, g2) = _models(original), _models(compiled)
    problems = [] if m1.name == m2.name else [f"robot name {m1.name!r} != {m2.name!r}"]
    names1, names2 = list(m1.names)[1:], list(m2.names)[1:]
    if sorted(names1) != sorted(names2):
        return [f"joints differ: {sorted(set(names1) ^ set(names2))}"]
    for name in names1:
        a, b = m1.joints[m1.getJointId(name)], m2.joints[m2.getJointId(name)]
        if a.shortname() != b.shortname():
            problems.append(f"{name}: {a.shortname()} != {b.shortname()}")
            continue
        for field, idx in (
            ("lowerPositionLimit", "idx_q"),
            ("upperPositionLimit", "idx_q"),
            ("velocityLimit", "idx_v"),
            ("effortLimit", "idx_v"),
            ("damping", "idx_v"),
            ("friction", "idx_v"),
        ):
            n = a.nq if idx == "idx_q" else a.nv
            x = getattr(m1, field)[getattr(a, idx) : getattr(a, idx) + n]
            y = getattr(m2, field)[getattr(b, idx) : getattr(b, idx) + n]
            if not np.array_equal(x, y):
                problems.append(f"{name}: {field} {x} != {y}")
        i1, i2 = m1.inertias[m1.getJointId(name)], m2.inertias[m2.getJointId(name)]
        scale = max(1e-300, abs(i1.mass), np.abs(i1.inertia).max())
        if abs(i1.mass - i2.mass) > 1e-9 * max(abs(i1.mass), 1e-300):
            problems.append(f"{name}: mass {i1.mass} != {i2.mass}")
        if not np.allclose(i1.lever, i2.lever, rtol=1e-9, atol=1e-12):
            problems.append(f"{name}: centre of mass {i1.lever} != {i2.lever}")
        if not np.allclose(i1.inertia, i2.inertia, rtol=1e-9, atol=1e-9 * scale):
            problems.append(f"{name}: inertia {i1.inertia} != {i2.inertia}")
    links1 = {f.name for f in m1.frames if f.type == pin.FrameType.BODY}
    links2 = {f.name for f in m2.frames if f.type == pin.FrameType.BODY}
    if links1 != links2:
        problems.append(f"links differ: {sorted(links1 ^ links2)}")
    rng = np.random.default_rng(seed)
    d1, d2 = m1.createData(), m2.createData()
    for _ in range(20):
        values = {}
        for name in names1:
            j = m1.joints[m1.getJointId(name)]
            lo = m1.lowerPositionLimit[j.idx_q]
            hi = m1.upperPositionLimit[j.idx_q]
            if j.nq == 2 or not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
                lo, hi = -math.pi, math.pi
            values[name] = float(rng.uniform(lo, hi))
        pin.framesForwardKinematics(m1, d1, _configuration(m1, values))
        pin.framesForwardKinematics(m2, d2, _configuration(m2, values))
        for link in links1 & links2:
            p1 = d1.oMf[m1.getFrameId(link, pin.FrameType.BODY)].homogeneous
            p2 = d2.oMf[m2.getFrameId(link, pin.FrameType.BODY)].homogeneous
            if not np.allclose(p1, p2, rtol=0, atol=1e-9):
                problems.append(f"link {link}: pose differs by {np.abs(p1 - p2).max():g}")
                break
    problems += _mimic_pose_problems(original, compiled, rng)
    for kind in g1:
        a, b = _geometry(m1, g1[kind], original), _geometry(m2, g2[kind], compiled)
        if a.keys() != b.keys():
            problems.append(f"{kind}: links with geometry differ: {sorted(a.keys() ^ b.keys())}")
        for link in a.keys() & b.keys():
            if len(a[link]) != len(b[link]):
                problems.append(f"{kind} {link}: {len(a[link])} != {len(b[link])} elements")
                continue
            for x, y in zip(a[link], b[link]):
                same = x[:4] == y[:4] and np.allclose(x[4], y[4], rtol=0, atol=1e-9)
                same = same and (kind != pin.GeometryType.VISUAL or x[5] == y[5])
                if not same:
                    problems.append(f"{kind} {link}: {x} != {y}")
    return problems


def _import(runner, source: str, out: Path, *extra: str):
    result = runner.invoke(cli, ["import", source, "-o", str(out), *extra])
    assert result.exit_code == 0, result.output
    assert result.exception is None
    return result


def _compile(program: Path) -> Path:
    out = program.with_suffix(".urdf")
    compiled = compile_file(program, out_dir=out.parent)
    out.write_text(compiled.urdf.text)
    for path, data in compiled.urdf.files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    return out


@pytest.mark.parametrize("name", ROBOTS)
def test_example_robot_round_trips_exactly(name, tmp_path):
    runner = CliRunner()
    for flat in (False, True):
        program = tmp_path / ("flat" if flat else "factored") / f"{name}.lsp"
        _import(runner, name, program, *(["--flat"] if flat else []))
        assert roundtrip_problems(bundled_robots()[name], _compile(program)) == []


@pytest.mark.parametrize("program", PROGRAMS, ids=lambda p: p.stem)
def test_program_compile_import_compile_is_equivalent(program, tmp_path):
    first = tmp_path / "first" / f"{program.stem}.urdf"
    first.parent.mkdir()
    compiled = compile_file(program, out_dir=first.parent)
    first.write_text(compiled.urdf.text)
    for path, data in compiled.urdf.files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    again = tmp_path / "again" / f"{program.stem}.lsp"
    _import(CliRunner(), str(first), again)
    assert roundtrip_problems(first, _compile(again)) == []


# -- the language additions, by hand ----------------------------------------------------


def _urdf_of(tmp_path: Path, text: str):
    program = tmp_path / "hand.lsp"
    program.write_text(text)
    compiled = compile_file(program, out_dir=tmp_path)
    import xml.etree.ElementTree as ET

    return compiled, ET.fromstring(compiled.urdf.text)


def test_rad_is_exact_where_degrees_cannot_be(tmp_path):
    r = -1.70167993878  # no double of degrees turns back into it through math.radians
    assert all(
        math.radians(d) != r
        for d in (
            math.degrees(r),
            math.nextafter(math.degrees(r), 0),
            math.nextafter(math.degrees(r), -1e9),
        )
    )
    _, root = _urdf_of(
        tmp_path,
        f"(base (children (arm)) (inertial nil))\n"
        f"(arm (rotatex (rad {r})) (rotatez 90) (limits ((rad {r}) 45)) (inertial nil))\n",
    )
    joint = root.find("joint")
    assert [float(x) for x in joint.find("origin").get("rpy").split()] == [r, 0, math.pi / 2]
    assert float(joint.find("limit").get("lower")) == r
    assert float(joint.find("limit").get("upper")) == math.radians(45)


def test_joint_name_damping_friction_and_no_limit(tmp_path):
    _, root = _urdf_of(
        tmp_path,
        "(base (children (wheel roller)) (inertial nil))\n"
        '(wheel (joint_name "wheel joint/1") (joint continuous) (velocity nil) (effort nil)\n'
        "  (damping 0.5) (friction 0.25) (inertial nil))\n"
        '(roller (joint continuous) (mimic ("wheel joint/1" 2 90)) (inertial nil))\n',
    )
    joints = {j.get("name"): j for j in root.findall("joint")}
    wheel = joints["wheel joint/1"]
    assert wheel.find("child").get("link") == "wheel"
    assert wheel.find("limit") is None
    assert wheel.find("dynamics").attrib == {"damping": "0.5", "friction": "0.25"}
    mimic = joints["roller"].find("mimic")
    assert mimic.get("joint") == "wheel joint/1"
    assert float(mimic.get("offset")) == math.pi / 2
    assert joints["roller"].find("limit") is not None  # velocity and effort by default


def test_place_moves_and_turns_a_primitive(tmp_path):
    compiled, root = _urdf_of(
        tmp_path,
        "(base (draw (place (0.1 0.2 0.3) (90 0 0)\n"
        '  (command "cylinder" (0 0 -0.5) 0.1 1))) (density 1000))\n',
    )
    visual = root.find("link").find("visual")
    assert visual.find("origin").attrib == {"xyz": "0.1 0.2 0.3", "rpy": "1.5707963267948966 0 0"}
    assert visual.find("geometry")[0].attrib == {"radius": "0.1", "length": "1"}
    # the cylinder lies along y now: its inertia about z is the long one
    m = 1000 * math.pi * 0.01
    inertial = compiled.robot.links[0].inertial
    assert inertial.mass == pytest.approx(m)
    assert np.allclose(inertial.com, (0.1, 0.2, 0.3))
    long_axis = m * (3 * 0.01 + 1) / 12
    assert np.allclose(np.diag(inertial.inertia), (long_axis, m * 0.01 / 2, long_axis))


def test_inertial_as_written_and_inertial_nil(tmp_path):
    _, root = _urdf_of(
        tmp_path,
        '(world (children ("1 tool")) (inertial nil))\n'
        '("1 tool" (joint fixed) (draw (command "box" (0 0 0) (1 1 1)))\n'
        "  (inertial (0 (1 2 3) (0 0 0 0 0 0))))\n",
    )
    links = {link.get("name"): link for link in root.findall("link")}
    assert links["world"].find("inertial") is None
    inertial = links["1 tool"].find("inertial")
    assert inertial.find("mass").get("value") == "0"
    assert inertial.find("origin").get("xyz") == "1 2 3"


# -- errors ------------------------------------------------------------------------


def _urdf(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "bad.urdf"
    path.write_text(f'<?xml version="1.0"?>\n<robot name="r">\n{body}</robot>\n')
    return path


@pytest.mark.parametrize(
    ("body", "line", "message"),
    [
        ('<link name="a"/>\n<link name="b"/>\n', None, "several root links: a, b"),
        (  # an island hanging in a cycle c <-> d: at the first of its links
            '<link name="a"/>\n<link name="b"/>\n<link name="c"/>\n<link name="d"/>\n'
            '<joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>\n'
            '<joint name="j2" type="fixed"><parent link="c"/><child link="d"/></joint>\n'
            '<joint name="j3" type="fixed"><parent link="d"/><child link="c"/></joint>\n',
            5,
            "links 'c', 'd' are not reached from the root link 'a': their joints form a cycle",
        ),
        (  # urdfdom refuses a joint name or a link name given twice
            '<link name="a"/>\n<link name="b"/>\n<link name="c"/>\n'
            '<joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>\n'
            '<joint name="j1" type="fixed"><parent link="b"/><child link="c"/></joint>\n',
            7,
            "joint 'j1' is defined twice",
        ),
        ('<link name="a"/>\n<link name="a"/>\n', 4, "link 'a' is defined twice"),
        (  # urdfdom refuses a revolute or prismatic joint without <limit>
            '<link name="a"/>\n<link name="b"/>\n'
            '<joint name="r" type="revolute"><parent link="a"/><child link="b"/></joint>\n',
            5,
            "revolute joint 'r' has no <limit>: urdfdom refuses it",
        ),
        (
            '<link name="a"/>\n<link name="b"/>\n'
            '<joint name="p" type="prismatic"><parent link="a"/><child link="b"/></joint>\n',
            5,
            "prismatic joint 'p' has no <limit>: urdfdom refuses it",
        ),
        (  # a name the file system refuses: at the <mesh>
            '<link name="a">\n<visual><geometry><mesh filename="'
            + "x" * 300
            + '.stl"/></geometry></visual>\n</link>\n',
            4,
            "cannot be used: File name too long",
        ),
        (  # a joint whose parent is its child: at the joint
            '<link name="a"/>\n<link name="b"/>\n'
            '<joint name="j1" type="fixed"><parent link="a"/><child link="a"/></joint>\n',
            5,
            "joint 'j1' has link 'a' as both parent and child",
        ),
        (
            '<link name="a">\n<visual><geometry><mesh filename=""/></geometry></visual>\n</link>\n',
            4,
            "a <mesh> without a file name: it cannot be imported",
        ),
    ],
)
def test_what_cannot_be_imported_is_a_located_error(tmp_path, body, line, message):
    path = _urdf(tmp_path, body)
    result = CliRunner().invoke(cli, ["import", str(path), "-o", str(tmp_path / "out.lsp")])
    assert result.exit_code == 1
    assert isinstance(result.exception, SystemExit)
    assert message in result.output
    if line is not None:
        assert f"{path}:{line}:" in result.output
    assert not (tmp_path / "out.lsp").exists()


_A = (
    '<link name="a"><inertial><mass value="1"/>'
    '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>\n'
)


def _moving(joint: str, link: str, extra: str = "", limit: str = 'lower="-1" upper="1"') -> str:
    """A link on line n and, on line n + 1, the revolute joint that moves it."""
    return (
        f'<link name="{link}"><inertial><mass value="1"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>\n'
        f'<joint name="{joint}" type="revolute"><parent link="a"/><child link="{link}"/>'
        f'<axis xyz="0 0 1"/><limit {limit} effort="1" velocity="1"/>{extra}</joint>\n'
    )


def _drawn(geometry: str) -> str:
    return (
        f'<link name="v">\n<visual><geometry>{geometry}</geometry></visual>\n</link>\n'
        '<joint name="jv" type="fixed"><parent link="a"/><child link="v"/></joint>\n'
    )


@pytest.mark.parametrize(
    ("body", "line", "message"),
    [
        (_moving("j1", "b", '<origin xyz="2e9 0 0"/>'), 5, "beyond ±1e+09"),
        (_drawn('<mesh filename="m.stl" scale="0 1 1"/>'), 5, "mesh scale must be"),
        (
            _moving("j1", "b").replace('<mass value="1"/>', '<mass value="-2"/>'),
            4,
            "a mass in 0 .. 1e+30 kg",
        ),
    ],
)
def test_what_the_language_cannot_say_is_refused_at_the_urdf_element(tmp_path, body, line, message):
    """The program is compiled before it is written; what would not compile is an
    error at the URDF element its slot came from, and nothing is written."""
    import trimesh

    trimesh.creation.box((1, 1, 1)).export(tmp_path / "m.stl")
    path = _urdf(tmp_path, _A + body)
    for extra in ([], ["--flat"]):
        out = tmp_path / "out.lsp"
        result = CliRunner().invoke(cli, ["import", str(path), "-o", str(out), *extra])
        assert result.exit_code == 1, result.output
        assert isinstance(result.exception, SystemExit)
        assert "cannot be imported" in result.output and message in result.output
        assert f"{path}:{line}:" in result.output
        assert not out.exists()
    result = CliRunner().invoke(cli, ["import", str(path), "-o", "-"])
    assert result.exit_code == 1 and result.stdout == ""


def test_a_colour_above_one_is_clamped_with_a_warning(tmp_path):
    body = _drawn('<box size="1 1 1"/>').replace(
        "</geometry>", '</geometry><material name="x"><color rgba="2 0.5 0 1"/></material>'
    )
    path = _urdf(tmp_path, _A + body)
    result = CliRunner().invoke(cli, ["import", str(path), "-o", str(tmp_path / "out.lsp")])
    assert result.exit_code == 0 and result.exception is None
    assert f"{path}:5:" in result.output and "outside 0 .. 1" in result.output
    assert "(color (1 0.5 0 1))" in (tmp_path / "out.lsp").read_text()


def test_malformed_urdf_is_located(tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text('<robot name="r">\n<link name="a">\n</robot>\n')
    result = CliRunner().invoke(cli, ["import", str(path), "-o", "-"])
    assert result.exit_code == 1
    assert isinstance(result.exception, SystemExit)
    assert f"{path}:3:" in result.output and "not well-formed XML" in result.output


def test_odd_names_survive_and_the_input_is_never_overwritten(tmp_path):
    path = _urdf(
        tmp_path,
        '<link name="1"/>\n<link name="a b/c.d"/>\n<link name="nil"/>\n'
        '<joint name="2" type="fixed"><parent link="1"/><child link="a b/c.d"/></joint>\n'
        '<joint name="j;3" type="fixed"><parent link="a b/c.d"/><child link="nil"/></joint>\n',
    )
    out = tmp_path / "odd.lsp"
    _import(CliRunner(), str(path), out)
    urdf = _compile(out)
    import xml.etree.ElementTree as ET

    root = ET.parse(urdf).getroot()
    assert sorted(link.get("name") for link in root.findall("link")) == ["1", "a b/c.d", "nil"]
    assert sorted(j.get("name") for j in root.findall("joint")) == ["2", "j;3"]
    result = CliRunner().invoke(cli, ["import", str(path), "-o", str(path)])
    assert result.exit_code == 1
    assert isinstance(result.exception, SystemExit)


def test_repeated_legs_are_factored_into_frames(tmp_path):
    runner = CliRunner()
    _import(runner, "solo12", tmp_path / "f.lsp")
    _import(runner, "solo12", tmp_path / "flat.lsp", "--flat")
    factored, flat = (tmp_path / "f.lsp").read_text(), (tmp_path / "flat.lsp").read_text()
    assert "a-kind-of" in factored and "a-kind-of" not in flat
    # the legs are mirrored (left and right meshes, signs of offsets and of the
    # products of inertia): one frame per part of a leg, the mirrors as parameters
    assert len(factored) <= len(flat) / 2
    assert "(the 'mirror_y)" in factored and '(side "right")' in factored


def _mirrored_legs(tmp_path: Path) -> Path:
    """A body with four legs mirrored front/hind and left/right: offsets, centres of
    mass, products of inertia, joint limits, and mesh names leg_fl.stl ... leg_hr.stl."""
    import trimesh

    legs = []
    for side, sx, sy in (("fl", 1, 1), ("fr", 1, -1), ("hl", -1, 1), ("hr", -1, -1)):
        trimesh.creation.box((0.04, 0.03, 0.2 + 0.01 * len(legs))).export(
            tmp_path / f"leg_{side}.stl"
        )
        legs.append(
            f"""
  <link name="{side}_leg">
    <inertial><origin xyz="{0.01 * sx} {0.02 * sy} -0.1" rpy="0 0 0"/><mass value="0.7"/>
      <inertia ixx="0.003" ixy="{1e-05 * sx * sy}" ixz="{2e-05 * sx}" iyy="0.0031" iyz="{-3e-05 * sy}" izz="0.0004"/></inertial>
    <visual><origin xyz="0 {0.015 * sy} -0.1" rpy="{0.3 * sy} 0 0"/>
      <geometry><mesh filename="leg_{side}.stl"/></geometry></visual>
    <collision><origin xyz="0 0 -0.1" rpy="0 0 0"/><geometry><cylinder radius="0.02" length="0.2"/></geometry></collision>
  </link>
  <joint name="{side}_hip" type="revolute"><parent link="body"/><child link="{side}_leg"/>
    <origin xyz="{0.25 * sx} {0.12 * sy} 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="40" velocity="8"/></joint>"""
        )
    path = tmp_path / "quad.urdf"
    path.write_text(
        '<?xml version="1.0"?>\n<robot name="quad">\n  <link name="body">\n'
        '    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="5"/>'
        '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/></inertial>\n'
        "  </link>" + "".join(legs) + "\n</robot>\n"
    )
    return path


def test_mirrored_parts_are_one_frame_with_sign_and_side_parameters(tmp_path):
    urdf = _mirrored_legs(tmp_path)
    runner = CliRunner()
    program = tmp_path / "quad.lsp"
    _import(runner, str(urdf), program)
    _import(runner, str(urdf), tmp_path / "flat.lsp", "--flat")
    text = program.read_text()
    # one frame for the four legs: every mirrored number a sign parameter, the
    # mesh name a side parameter
    frames = [block for block in text.split("\n\n") if "(the 'mirror_x)" in block]
    assert len(frames) == 1 and frames[0].startswith("(leg_part")
    assert "(the 'mirror_y)" in frames[0] and "(the 'side)" in frames[0]
    assert "(* (the 'mirror_x) (the 'mirror_y) 1e-05)" in frames[0]  # ixy: both signs
    for leg, mx, my in (("fl", 1, 1), ("fr", 1, -1), ("hl", -1, 1), ("hr", -1, -1)):
        block = next(b for b in text.split("\n\n") if b.startswith(f"({leg}_leg"))
        assert "(a-kind-of (leg_part))" in block and f'(side "{leg}")' in block
        # a sign of 1 is the frame's own: only the mirrored legs set theirs
        assert ("(mirror_x -1)" in block) == (mx == -1)
        assert ("(mirror_y -1)" in block) == (my == -1)
        assert "(draw" not in block and "(inertial" not in block and "(limits" not in block
    # and it compiles to the URDF's numbers exactly
    assert roundtrip_problems(urdf, _compile(program)) == []


# -- regressions of the review ---------------------------------------------------


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


_SWAP = """<?xml version="1.0"?>
<robot name="swap">
  <link name="base"/>
  <link name="A"/>
  <link name="B"/>
  <link name="C"/>
  <joint name="B" type="revolute"><parent link="base"/><child link="A"/><axis xyz="0 0 1"/>
    <origin xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="A" type="revolute"><parent link="A"/><child link="B"/><axis xyz="0 1 0"/>
    <origin xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="jc" type="revolute"><parent link="B"/><child link="C"/><axis xyz="1 0 0"/>
    <origin xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
    <mimic joint="B" multiplier="2" offset="0"/></joint>
</robot>
"""


def test_a_mimic_follows_its_driver_when_joint_and_link_names_cross(tmp_path):
    # joint B moves link A and joint A moves link B: <mimic joint="B"> must stay B
    original = _write(tmp_path, "swap.urdf", _SWAP)
    program = tmp_path / "out" / "swap.lsp"
    _import(CliRunner(), str(original), program)
    compiled = _compile(program)
    import xml.etree.ElementTree as ET

    mimics = [j.find("mimic") for j in ET.parse(compiled).getroot().findall("joint")]
    assert [m.get("joint") for m in mimics if m is not None] == ["B"]
    assert _mimic_pose_problems(original, compiled, np.random.default_rng(1)) == []
    assert roundtrip_problems(original, compiled) == []


def test_an_output_onto_a_mesh_the_urdf_reads_is_refused(tmp_path):
    mesh = tmp_path / "meshes" / "arm.stl"
    mesh.parent.mkdir()
    mesh.write_bytes(b"solid arm\nendsolid arm\n")
    (tmp_path / "link.stl").symlink_to(mesh)
    path = _urdf(
        tmp_path,
        '<link name="a"><visual><geometry><mesh filename="meshes/arm.stl"/></geometry>'
        "</visual></link>\n",
    )
    for out in (mesh, tmp_path / "meshes" / ".." / "meshes" / "arm.stl", tmp_path / "link.stl"):
        result = CliRunner().invoke(cli, ["import", str(path), "-o", str(out)])
        assert result.exit_code == 1, result.output
        assert isinstance(result.exception, SystemExit)
        assert "is an input of this command" in result.output
        assert mesh.read_bytes() == b"solid arm\nendsolid arm\n"


def test_compile_refuses_to_write_over_the_urdf_a_program_was_imported_from(tmp_path):
    original = _write(tmp_path, "robot.urdf", _SWAP)
    before = original.read_bytes()
    runner = CliRunner()
    result = runner.invoke(cli, ["import", str(original)])  # -> robot.lsp beside it
    assert result.exit_code == 0, result.output
    assert result.exception is None
    program = tmp_path / "robot.lsp"
    assert program.read_text().splitlines()[0] == f'; robosim import of "{original.resolve()}"'
    assert "compile refuses to" in result.output and "-o OTHER.urdf" in result.output
    for args in ([str(program)], [str(program), "-o", str(tmp_path / "." / "robot.urdf")]):
        result = runner.invoke(cli, ["compile", *args])
        assert result.exit_code == 1, result.output
        assert isinstance(result.exception, SystemExit)
        assert f"{program}:1:1: error:" in result.output
        assert "is the URDF this program was imported from" in result.output
        assert original.read_bytes() == before
    result = runner.invoke(cli, ["compile", str(program), "-o", str(tmp_path / "rt.urdf")])
    assert result.exit_code == 0, result.output
    assert roundtrip_problems(original, tmp_path / "rt.urdf") == []
    # without its first line, the program is the user's to compile anywhere
    program.write_text("\n".join(program.read_text().splitlines()[1:]) + "\n")
    result = runner.invoke(cli, ["compile", str(program)])
    assert result.exit_code == 0, result.output


_COLOURS = """<?xml version="1.0"?>
<robot name="colours">
  <material name="grey"><color rgba="0.2 0.2 0.2 1"/></material>
  <material name="skin"><texture filename="skin.png"/></material>
  <link name="a">
    <visual><geometry><box size="1 1 1"/></geometry><material name="black"><color rgba="0 0 0 1"/></material></visual>
  </link>
  <link name="b">
    <visual><geometry><box size="1 1 1"/></geometry><material name="black"/></visual>
  </link>
  <link name="c">
    <visual><geometry><box size="1 1 1"/></geometry><material name="red"><color rgba="1 0 0 1"/></material></visual>
    <visual><geometry><sphere radius="1"/></geometry></visual>
  </link>
  <link name="d">
    <visual><geometry><box size="1 1 1"/></geometry><material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual>
  </link>
  <link name="e">
    <visual><geometry><box size="1 1 1"/></geometry><material name="skin"/></visual>
  </link>
  <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="j2" type="fixed"><parent link="a"/><child link="c"/></joint>
  <joint name="j3" type="fixed"><parent link="a"/><child link="d"/></joint>
  <joint name="j4" type="fixed"><parent link="a"/><child link="e"/></joint>
</robot>
"""


def _visual_colours(urdf: Path) -> list[tuple[str, list[float]]]:
    model = pin.buildModelFromUrdf(str(urdf))
    geom = pin.buildGeomFromUrdf(model, str(urdf), pin.GeometryType.VISUAL)
    return [(model.frames[g.parentFrame].name, g.meshColor.tolist()) for g in geom.geometryObjects]


def test_colours_round_trip_as_urdfdom_resolves_materials(tmp_path):
    # an inline material reused by name in a later link (b), a robot-level named
    # material winning over an inline colour of the same name (d), a visual without a
    # material beside a coloured one (c: each visual keeps its own, none for the bare
    # one), a texture (e: warned, left out)
    original = _write(tmp_path, "colours.urdf", _COLOURS)
    program = tmp_path / "out" / "colours.lsp"
    result = _import(CliRunner(), str(original), program)
    assert "has no material" not in result.output and "several colours" not in result.output
    assert f"{original}:4:" in result.output and "<texture> element(s) left out" in result.output
    compiled = _compile(program)
    expected = _visual_colours(original)
    assert _visual_colours(compiled) == expected
    assert dict(expected)["b"] == [0, 0, 0, 1] and dict(expected)["d"] == list(
        np.float32([0.2] * 3)
    ) + [1]
    c = [colour for link, colour in expected if link == "c"]
    assert c[0] == [1, 0, 0, 1] and c[1] != c[0]  # the bare visual: Pinocchio's default colour


_TRIANGLE_STL = b"""solid t
facet normal 0 0 1
outer loop
vertex 0 0 0
vertex 1 0 0
vertex 0 1 0
endloop
endfacet
endsolid t
"""


def test_a_symlinked_mesh_keeps_its_name_only_the_folder_is_resolved(tmp_path):
    store = tmp_path / "annex" / "objects"
    store.mkdir(parents=True)
    (store / "SHA256E-s123--abc").write_bytes(_TRIANGLE_STL)  # no suffix, as git-annex
    (tmp_path / "real_meshes").mkdir()
    (tmp_path / "real_meshes" / "link.stl").symlink_to(store / "SHA256E-s123--abc")
    (tmp_path / "meshes").symlink_to(tmp_path / "real_meshes")  # a symlinked folder
    original = _urdf(
        tmp_path,
        '<link name="a"><visual><geometry><mesh filename="meshes/link.stl"/></geometry>'
        "</visual></link>\n",
    )
    program = tmp_path / "out" / "a.lsp"
    _import(CliRunner(), str(original), program)
    text = program.read_text()
    assert '"../real_meshes/link.stl"' in text and "SHA256E" not in text
    assert roundtrip_problems(original, _compile(program)) == []


def test_an_empty_output_name_is_a_usage_error(tmp_path):
    path = _write(tmp_path, "robot.urdf", _SWAP)
    result = CliRunner().invoke(cli, ["import", str(path), "-o", ""])
    assert result.exit_code == 2, result.output
    assert isinstance(result.exception, SystemExit)
    assert "-o" in result.output and "is empty" in result.output
    assert not (tmp_path / "robot.lsp").exists()


# -- regressions of the second review ----------------------------------------------

_INERTIAL = (
    '<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>'
    "</inertial>"
)


@pytest.mark.parametrize(
    ("body", "line", "message"),
    [
        (  # a newline in a link name (it would split the program's line)
            f'<link name="a">{_INERTIAL}</link>\n<link name="x&#10;y">{_INERTIAL}</link>\n'
            '<joint name="j" type="fixed"><parent link="a"/><child link="x&#10;y"/></joint>\n',
            4,
            "link name 'x\\ny' holds a control character",
        ),
        (
            f'<link name="a">{_INERTIAL}</link>\n<link name="b">{_INERTIAL}</link>\n'
            '<joint name="j&#10;k" type="fixed"><parent link="a"/><child link="b"/></joint>\n',
            5,
            "joint name 'j\\nk' holds a control character",
        ),
        (
            '<link name="a">\n<visual><geometry><mesh filename="a&#10;b.stl"/></geometry>'
            "</visual>\n</link>\n",
            4,
            "mesh file name 'a\\nb.stl' holds a control character",
        ),
        (  # urdfdom refuses an inertial without a mass; Pinocchio would read I = 0
            '<link name="a">\n<inertial><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" '
            'izz="1"/></inertial>\n</link>\n',
            4,
            "<inertial> has no <mass>: urdfdom refuses it",
        ),
        (f"<link>{_INERTIAL}</link>\n", 3, "a <link> without a name: urdfdom refuses it"),
        ("", 2, "the URDF has no <link>"),
        (
            f'<link name="a">{_INERTIAL}</link>\n<link name="b">{_INERTIAL}</link>\n'
            '<joint name="" type="fixed"><parent link="a"/><child link="b"/></joint>\n',
            5,
            "a <joint> without a name: urdfdom refuses it",
        ),
    ],
)
def test_names_and_inertials_urdfdom_refuses_are_located(tmp_path, body, line, message):
    path = _urdf(tmp_path, body)
    result = CliRunner().invoke(cli, ["import", str(path), "-o", str(tmp_path / "out.lsp")])
    assert result.exit_code == 1, result.output
    assert isinstance(result.exception, SystemExit)
    assert message in result.output and f"{path}:{line}:" in result.output
    assert not (tmp_path / "out.lsp").exists()


def test_a_robot_name_with_a_newline_stays_in_its_comment(tmp_path):
    path = tmp_path / "r.urdf"
    path.write_text(
        f'<?xml version="1.0"?>\n<robot name="r&#10;(x)">\n<link name="a">{_INERTIAL}</link>\n'
        "</robot>\n"
    )
    program = tmp_path / "r.lsp"
    _import(CliRunner(), str(path), program)
    assert '; robot "r\\x0a(x)"' in program.read_text()
    compile_file(program, out_dir=tmp_path)  # one object, no stray program text


def test_elements_the_import_leaves_out_are_warned_about(tmp_path):
    path = _urdf(
        tmp_path,
        f'<link name="a">{_INERTIAL}\n<contact><lateral_friction value="1"/></contact>\n'
        '<collision><geometry><cylinder radius="0.1" length="0.2"/></geometry></collision>\n'
        '<collision_checking><capsule name="c"/></collision_checking>\n</link>\n',
    )
    result = CliRunner().invoke(cli, ["import", str(path), "-o", str(tmp_path / "out.lsp")])
    assert result.exit_code == 0 and result.exception is None
    for tag, line in (("contact", 4), ("collision_checking", 6)):
        assert f"{path}:{line}:" in result.output
        assert f"1 <{tag}> element(s) left out: the language has no form for them" in (
            result.output
        )
    # what is inside a left-out element is not looked at (a <contact>'s <damping> is
    # no joint's), and a collision's material, which URDF readers ignore, is no loss
    body = (
        f'<link name="a">{_INERTIAL}\n<contact><damping value="3"/><friction value="2"/>'
        "</contact>\n"
        '<collision><geometry><sphere radius="0.1"/></geometry><material name="m">'
        '<color rgba="1 0 0 1"/></material></collision>\n</link>\n'
    )
    result = CliRunner().invoke(
        cli, ["import", str(_urdf(tmp_path, body)), "-o", str(tmp_path / "out.lsp")]
    )
    assert result.exit_code == 0 and result.exception is None
    assert result.output.count("left out") == 1 and "1 <contact> element(s)" in result.output


def test_a_bare_name_imports_the_robot_even_beside_an_earlier_import(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    _import(runner, "ur5_robot", Path("ur5_robot.lsp"))
    first = Path("ur5_robot.lsp").read_text()
    # ./ur5_robot.lsp is a program: import reads URDFs, so the name is the robot's
    result = runner.invoke(cli, ["import", "ur5_robot"])
    assert result.exit_code == 0, result.output
    assert Path("ur5_robot.lsp").read_text() == first
    # a local NAME.urdf is what a bare NAME means, as in every command
    Path("mine.urdf").write_text(
        f'<?xml version="1.0"?>\n<robot name="mine"><link name="a">{_INERTIAL}</link></robot>\n'
    )
    Path("mine.lsp").write_text("(a)\n")
    result = runner.invoke(cli, ["import", "mine", "-o", "again.lsp"])
    assert result.exit_code == 0, result.output
    assert "mine.urdf" in Path("again.lsp").read_text().splitlines()[0]


def test_an_output_through_a_symlink_names_meshes_from_where_it_lands(tmp_path):
    urdf = _mirrored_legs(tmp_path)
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "here").mkdir()
    link = tmp_path / "here" / "quad.lsp"
    link.symlink_to(tmp_path / "elsewhere" / "quad.lsp")
    _import(CliRunner(), str(urdf), link)
    landed = tmp_path / "elsewhere" / "quad.lsp"
    assert landed.is_file() and link.is_symlink()
    assert '"../leg_' in landed.read_text() or '(dir "../")' in landed.read_text()
    assert roundtrip_problems(urdf, _compile(landed)) == []


def test_robot_name_names_the_urdf_robot(tmp_path):
    _, root = _urdf_of(tmp_path, '(base (robot_name "my robot") (children (arm)))\n(arm)\n')
    assert root.get("name") == "my robot"
    _, root = _urdf_of(tmp_path, "(base (children (arm)))\n(arm)\n")
    assert root.get("name") == "hand"  # the program's file name
    program = tmp_path / "bad.lsp"
    program.write_text("(base (robot_name 12) (children (arm)))\n(arm)\n")
    result = CliRunner().invoke(cli, ["compile", str(program), "-o", "-"])
    assert result.exit_code == 1 and isinstance(result.exception, SystemExit)
    assert f"{program}:1:19: error: 'robot_name' of 'base' must be a name, got 12" in (
        result.output
    )


def test_a_folder_as_source_is_told_as_a_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("robots_here").mkdir()
    for command in ("import", "fk"):
        result = CliRunner().invoke(cli, [command, "robots_here"])
        assert result.exit_code == 1 and isinstance(result.exception, SystemExit)
        assert "robots_here: error: this is a directory, not a program or URDF file" in (
            result.output
        )
    Path("panda").mkdir()  # a folder does not hide a robot of its name
    result = CliRunner().invoke(cli, ["fk", "panda"])
    assert result.exit_code == 0, result.output


def test_a_name_with_a_non_breaking_space_round_trips(tmp_path):
    path = tmp_path / "nb.urdf"
    path.write_text(
        f'<?xml version="1.0"?>\n<robot name="nb"><link name="a">{_INERTIAL}</link>'
        f'<link name="x\u00a0y">{_INERTIAL}</link><joint name="j\u200bk" type="fixed">'
        '<parent link="a"/><child link="x\u00a0y"/></joint></robot>\n'
    )
    program = tmp_path / "nb.lsp"
    _import(CliRunner(), str(path), program)
    assert roundtrip_problems(path, _compile(program)) == []


def test_the_default_output_replaces_an_earlier_import_only(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("solo12.lsp").write_text("; my own work\n(base)\n")
    result = CliRunner().invoke(cli, ["import", "solo12"])
    assert result.exit_code == 1 and isinstance(result.exception, SystemExit)
    assert "solo12.lsp: error: exists and is not a program robosim import wrote" in (result.output)
    assert Path("solo12.lsp").read_text() == "; my own work\n(base)\n"
    _import(CliRunner(), "solo12", Path("other.lsp"))  # -o is the user's choice
    Path("solo12.lsp").unlink()
    for _ in range(2):  # an earlier import is replaced
        result = CliRunner().invoke(cli, ["import", "solo12"])
        assert result.exit_code == 0, result.output


def test_robot_name_on_another_object_is_a_warning_and_meshes_keep_the_file_name(tmp_path):
    program = tmp_path / "arm.lsp"
    program.write_text(
        '(base (robot_name "big one") (children (tip)))\n'
        '(tip (robot_name other) (draw (command "cone" (0 0 0) 0.1 0.2)))\n'
    )
    result = CliRunner().invoke(cli, ["compile", str(program), "-o", str(tmp_path / "a.urdf")])
    assert result.exit_code == 0, result.output
    assert f"{program}:2:6: warning: 'robot_name' of 'tip' names nothing: it is read on " in (
        result.output
    )
    text = (tmp_path / "a.urdf").read_text()
    assert '<robot name="big one">' in text and 'filename="arm_meshes/' in text
    assert (tmp_path / "arm_meshes").is_dir()


def test_a_factored_program_that_fails_is_written_flat_with_a_warning(tmp_path, monkeypatch):
    """The factoring's own mistake (here a frame forced to give a zero axis) is not
    the URDF's: the flat program, which compiles, is written, and a warning says so."""
    from robosim_cli.importing import program as program_module
    from robosim_cli.importing.factoring import Frame

    def broken(objects, taken):
        movers = [name for name, slots in objects.items() if "axis" in slots]
        for name in movers:
            del objects[name]["axis"]
            objects[name]["a-kind-of"] = "(broken_part)"
        return [Frame("broken_part", movers, {"axis": "(0 0 0)"})]

    monkeypatch.setattr(program_module, "factor", broken)
    urdf = _mirrored_legs(tmp_path)
    program = tmp_path / "quad.lsp"
    result = CliRunner().invoke(cli, ["import", str(urdf), "-o", str(program)])
    assert result.exit_code == 0 and result.exception is None, result.output
    assert f"{urdf}: warning: the factored program did not compile" in result.output
    assert "a-kind-of" not in program.read_text()
    assert roundtrip_problems(urdf, _compile(program)) == []
