"""Inertials, collisions and mimics in the URDF; `robosim dyn` against formulas by hand."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from conftest import assert_exit, urdf_joints, urdf_link_poses, urdf_origin
from conftest import run_cli as run

from robosim_cli.errors import CompileError
from robosim_cli.primitives.cone import cone_stl

G = 9.81


def inertial(urdf_text: str, link: str):
    root = ET.fromstring(urdf_text)
    el = next(n for n in root.iter("link") if n.get("name") == link).find("inertial")
    com = [float(v) for v in el.find("origin").get("xyz").split()]
    mass = float(el.find("mass").get("value"))
    i = {k: float(v) for k, v in el.find("inertia").attrib.items()}
    tensor = np.array(
        [
            [i["ixx"], i["ixy"], i["ixz"]],
            [i["ixy"], i["iyy"], i["iyz"]],
            [i["ixz"], i["iyz"], i["izz"]],
        ]
    )
    return mass, np.array(com), tensor


ONE = "(base (children (part)))\n(part (parents (base)) {slots})\n"


def test_box_inertia_matches_the_formula(compile_text):
    a, b, c, rho = 0.4, 0.2, 0.1, 2700.0
    compiled = compile_text(
        ONE.format(
            slots=f"(a-kind-of (box0)) (width {a}) (length {b}) (height {c}) "
            f"(density {rho}) (local_point (0.1 0 0))"
        )
    )
    mass, com, tensor = inertial(compiled.urdf.text, "part")
    m = rho * a * b * c
    assert mass == pytest.approx(m)
    np.testing.assert_allclose(com, [a / 2 - 0.1, b / 2, c / 2])  # centre of the box, in J
    np.testing.assert_allclose(
        tensor,
        np.diag([m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12]),
        rtol=1e-12,
    )


def test_cylinder_and_cone_match_the_formulas(compile_text):
    r, h = 0.05, 0.3
    compiled = compile_text(ONE.format(slots=f"(a-kind-of (cyl)) (radius {r}) (depth {h})"))
    mass, com, tensor = inertial(compiled.urdf.text, "part")
    m = 1000 * math.pi * r * r * h  # default density 1000 kg/m^3
    assert mass == pytest.approx(m)
    np.testing.assert_allclose(com, [0, 0, h / 2])
    np.testing.assert_allclose(
        np.diag(tensor), [m * (3 * r * r + h * h) / 12] * 2 + [m * r * r / 2]
    )
    compiled = compile_text(ONE.format(slots=f"(a-kind-of (cone0)) (radius {r}) (depth {h})"))
    mass, com, tensor = inertial(compiled.urdf.text, "part")
    m = 1000 * math.pi * r * r * h / 3
    assert mass == pytest.approx(m)
    np.testing.assert_allclose(com, [0, 0, h / 4])
    ixx = 3 / 20 * m * r * r + 3 / 80 * m * h * h
    np.testing.assert_allclose(np.diag(tensor), [ixx, ixx, 3 / 10 * m * r * r])


def test_compound_link_uses_the_parallel_axis_theorem(compile_text):
    # A 1 x 1 x 1 box at the origin and a sphere of radius 0.5 centred at (3, 0.5, 0.5).
    slots = (
        '(draw (progn (command "box" \'(0 0 0) \'(1 1 1)) (command "sphere" \'(3 0.5 0.5) 0.5)))'
    )
    compiled = compile_text(ONE.format(slots=slots))
    mass, com, tensor = inertial(compiled.urdf.text, "part")
    m_box, m_sph = 1000.0, 1000 * 4 / 3 * math.pi * 0.125
    c_box, c_sph = np.array([0.5, 0.5, 0.5]), np.array([3.0, 0.5, 0.5])
    m = m_box + m_sph
    c = (m_box * c_box + m_sph * c_sph) / m
    i_box = np.eye(3) * m_box * (1 + 1) / 12
    i_sph = np.eye(3) * 2 / 5 * m_sph * 0.25

    def shifted(i, mi, d):
        return i + mi * (d @ d * np.eye(3) - np.outer(d, d))

    expected = shifted(i_box, m_box, c_box - c) + shifted(i_sph, m_sph, c_sph - c)
    assert mass == pytest.approx(m)
    np.testing.assert_allclose(com, c)
    np.testing.assert_allclose(tensor, expected, rtol=1e-12)


def test_mesh_mass_properties_come_from_trimesh(write, compile_text):
    import trimesh

    write("", "parts/.keep")
    trimesh.creation.box(extents=(0.2, 0.4, 0.6)).export(str(write("", "parts/block.stl")))
    compiled = compile_text(ONE.format(slots='(draw (mesh "parts/block.stl")) (density 500)'))
    mass, com, tensor = inertial(compiled.urdf.text, "part")
    m = 500 * 0.2 * 0.4 * 0.6
    assert mass == pytest.approx(m)
    np.testing.assert_allclose(com, 0, atol=1e-12)
    np.testing.assert_allclose(
        np.diag(tensor),
        [m * (0.16 + 0.36) / 12, m * (0.04 + 0.36) / 12, m * (0.04 + 0.16) / 12],
        rtol=1e-6,  # STL holds float32
    )


def test_inherited_density_and_mass(compile_text):
    program = """
    (aluminium (density 2700))
    (heavy (mass 5))
    (base (children (a b)))
    (a (a-kind-of (aluminium box0)) (parents (base)) (width 0.1) (length 0.1) (height 1))
    (b (a-kind-of (heavy a)) (parents (base)))
    """
    compiled = compile_text(program)
    m_a, _, i_a = inertial(compiled.urdf.text, "a")
    m_b, _, i_b = inertial(compiled.urdf.text, "b")
    assert m_a == pytest.approx(2700 * 0.01)
    assert m_b == pytest.approx(5)  # (mass 5) rescales the same box
    np.testing.assert_allclose(i_b, i_a * 5 / m_a, rtol=1e-12)


def test_given_inertia_and_com(compile_text):
    compiled = compile_text(
        ONE.format(
            slots="(a-kind-of (box0)) (width 1) (length 1) (height 1) (mass 2) "
            "(inertia (0.3 0.01 0 0.4 0 0.5)) (com (0.1 0.2 0.3)) (local_point (0 0 0.1))"
        )
    )
    mass, com, tensor = inertial(compiled.urdf.text, "part")
    assert mass == 2
    np.testing.assert_allclose(com, [0.1, 0.2, 0.2])  # given in D, written in J
    np.testing.assert_allclose(tensor, [[0.3, 0.01, 0], [0.01, 0.4, 0], [0, 0, 0.5]])


@pytest.mark.parametrize(
    "slots, slot, message",
    [
        ("(mass -1)", "mass", "'mass' of 'part' must be positive"),
        ("(density 0)", "density", "'density' of 'part' must be positive"),
        ("(mass 1) (inertia (1 1 3))", "inertia", "triangle inequality"),
        ("(mass 1) (inertia (1 -1 1))", "inertia", "not positive definite"),
        ("(mimic nothing)", "mimic", "'part' mimics 'nothing', which is not another movable joint"),
    ],
)
def test_physics_errors_are_located(errors_of, slots, slot, message):
    text = ONE.format(slots=f"(a-kind-of (box0)) (width 1) (length 1) (height 1) {slots}")
    errs = errors_of(text)
    ((line, col, msg),) = [e for e in errs if message in e[2]]
    source_line = text.splitlines()[1]
    assert line == 2
    assert col == source_line.index(f"({slot} ") + len(slot) + 3  # at the slot's value


def test_link_without_volume_gets_a_placeholder_and_a_warning(compile_text):
    compiled = compile_text(
        "(base (a-kind-of (box0)) (width 1) (length 1) (height 1) (children (tip)))\n"
        "(tip (parents (base)) (model_point (0 0 1)))"
    )
    (w,) = [w for w in compiled.warnings if "no volume" in w.message]
    assert "'tip'" in w.message and w.pos.line == 2
    mass, _, tensor = inertial(compiled.urdf.text, "tip")
    assert mass > 0 and np.all(np.linalg.eigvalsh(tensor) > 0)


def test_collisions_mirror_visuals_unless_told(compile_text):
    program = """
    (base (a-kind-of (box0)) (width 1) (length 1) (height 1) (children (a b)))
    (a (parents (base)) (a-kind-of (cyl)) (radius 0.1) (depth 1) (collision nil))
    (b (parents (base)) (a-kind-of (cyl)) (radius 0.1) (depth 1)
       (collision (command "box" '(-0.1 -0.1 0) '(0.1 0.1 1))))
    """
    root = ET.fromstring(compile_text(program).urdf.text)
    links = {n.get("name"): n for n in root.iter("link")}
    base_vis = ET.tostring(links["base"].find("visual/geometry")).decode()
    assert ET.tostring(links["base"].find("collision/geometry")).decode() == base_vis
    assert links["a"].find("collision") is None
    assert links["b"].find("collision/geometry/box").get("size") == "0.2 0.2 1"


def test_mimic_and_limit_attributes(compile_text):
    program = """
    (base (a-kind-of (box0)) (width 1) (length 1) (height 1) (children (f1 f2)))
    (f1 (parents (base)) (a-kind-of (box0)) (width 0.1) (length 0.1) (height 0.1)
        (joint prismatic) (limits (0 0.04)) (velocity 0.2) (effort 40))
    (f2 (a-kind-of (f1)) (parents (base)) (mimic (f1 -1 0.01)))
    (arm (a-kind-of (box0)) (width 1) (length 1) (height 1))
    """
    root = ET.fromstring(compile_text(program).urdf.text)
    joints = {j.get("name"): j for j in root.iter("joint")}
    limit = joints["f1"].find("limit").attrib
    assert limit == {"lower": "0", "upper": "0.04", "effort": "40", "velocity": "0.2"}
    assert joints["f2"].find("mimic").attrib == {
        "joint": "f1",
        "multiplier": "-1",
        "offset": "0.01",
    }


# -- dynamics -------------------------------------------------------------------------

ARM = """
(base (a-kind-of (box0)) (width 0.2) (length 0.2) (height 0.2) (children (arm)))
(arm (parents (base)) (a-kind-of (box0)) (width {l}) (length 0.05) (height 0.05)
     (local_point (0 0.025 0.025)) (model_point (0.1 0.1 0.3)) (axis (0 1 0)) (mass {m}))
"""


@pytest.mark.parametrize("angle", [0, 30, -60])
def test_horizontal_arm_gravity_torque_is_m_g_l(write, angle):
    length, m = 0.8, 2.5
    src = write(ARM.format(l=length, m=m))
    result = run("dyn", src, "-j", f"arm={angle}", "--format", "json")
    assert_exit(result, 0)
    report = json.loads(result.stdout)
    # The arm's centre is l/2 out along x; rotating about +y by `angle` lifts it to
    # lever arm (l/2) cos(angle); holding it takes -m g (l/2) cos(angle) about +y.
    expected = -m * G * (length / 2) * math.cos(math.radians(angle))
    assert report["gravity_torque"]["arm"] == pytest.approx(expected, rel=1e-9)
    assert report["joints"] == ["arm"]
    m_base = 1000 * 0.2**3
    assert report["mass"] == pytest.approx(m_base + m)
    # M = I_yy about the joint = m (w^2 + l^2) / 12 + m (l/2)^2 for a box of l x w x w
    assert report["mass_matrix"][0][0] == pytest.approx(
        m * (0.05**2 + length**2) / 12 + m * (length / 2) ** 2
    )


def test_prismatic_gravity_force_is_m_g(write):
    src = write(
        "(base (a-kind-of (box0)) (width 1) (length 1) (height 1) (children (lift)))\n"
        "(lift (parents (base)) (a-kind-of (box0)) (width 0.2) (length 0.2) (height 0.2)"
        " (joint prismatic) (limits (0 1)) (mass 3))"
    )
    report = json.loads(run("dyn", src, "-j", "lift=0.5", "--format", "json").stdout)
    assert report["gravity_torque"]["lift"] == pytest.approx(3 * G)


def test_dyn_equals_pinocchio_directly_for_a_urdf_robot():
    from robosim_cli.sources.robot_source import bundled_robots

    path = bundled_robots()["ur5_robot"]
    movable = [j.get("name") for j in urdf_joints(path) if j.get("type") != "fixed"]
    assert len(movable) >= 3
    values = {movable[1]: -1.2, movable[2]: 0.7}  # shoulder lift and elbow in 6.0.0
    spec = ",".join(f"{k}={v}" for k, v in values.items())
    result = run("dyn", "ur5_robot", "--rad", "-j", spec, "--format", "json")
    assert_exit(result, 0)
    report = json.loads(result.stdout)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    q = np.zeros(model.nq)
    for name, v in values.items():
        q[model.joints[model.getJointId(name)].idx_q] = v
    tau = pin.computeGeneralizedGravity(model, data, q)
    np.testing.assert_allclose(list(report["gravity_torque"].values()), tau, atol=1e-9)
    mm = np.array(report["mass_matrix"])
    np.testing.assert_allclose(mm, mm.T)
    assert np.all(np.linalg.eigvalsh(mm) > 0)
    # Mass and centre of mass by hand from the URDF: every link's inertial, the fixed
    # base's included, placed by the joint transforms composed in conftest.
    poses = urdf_link_poses(path, values)
    total, moment = 0.0, np.zeros(3)
    for link in ET.parse(path).getroot().findall("link"):
        el = link.find("inertial")
        if el is None:
            continue
        m = float(el.find("mass").get("value"))
        centre = poses[link.get("name")] @ urdf_origin(el.find("origin"))[:, 3]
        total += m
        moment += m * centre[:3]
    assert report["mass"] == pytest.approx(total, rel=1e-12)
    np.testing.assert_allclose(report["com"], moment / total, atol=1e-9)


def test_dyn_table():
    from conftest import ROBOTS

    result = run("dyn", ROBOTS / "scara.lsp")
    assert result.exit_code == 0
    assert "gravity torque" in result.stdout and "mass matrix" in result.stdout
    assert " N" in result.stdout and "N·m" in result.stdout


def test_compile_error_for_bad_inertia_has_the_slot_line(write):
    src = write(ONE.format(slots="(mass 1)\n  (inertia (1 1 5))"))
    with pytest.raises(CompileError) as info:
        from robosim_cli.model.compile import compile_file

        compile_file(src)
    (d,) = [d for d in info.value.diagnostics() if d.severity == "error"]
    assert d.pos.line == 3 and "triangle inequality" in d.message


def test_cone_mesh_writer_volume():
    import io

    import trimesh

    mesh = trimesh.load(io.BytesIO(cone_stl(0.1, 0.3, 64)), file_type="stl")
    assert mesh.volume == pytest.approx(math.pi * 0.01 * 0.3 / 3, rel=0.01)


def test_overlapping_primitives_count_their_shared_volume_once(compile_text):
    # Two 1 x 1 x 1 boxes overlapping in a 0.5 x 1 x 1 slab: the union is 1.5 x 1 x 1.
    slots = (
        "(draw (progn (command \"box\" '(0 0 0) '(1 1 1)) (command \"box\" '(0.5 0 0) '(1.5 1 1))))"
    )
    mass, com, tensor = inertial(compile_text(ONE.format(slots=slots)).urdf.text, "part")
    m = 1000 * 1.5
    assert mass == pytest.approx(m)
    np.testing.assert_allclose(com, [0.75, 0.5, 0.5], atol=1e-9)
    np.testing.assert_allclose(
        np.diag(tensor), [m * 2 / 12, m * (1 + 2.25) / 12, m * (1 + 2.25) / 12], rtol=1e-9
    )


def test_cylinder_through_a_box_is_one_solid(compile_text):
    # A cylinder (r 0.1, h 1) standing through a 1 x 1 x 0.2 plate: the plate's
    # hole is filled once, so the mass is plate + the cylinder outside the plate.
    slots = (
        "(draw (progn (command \"box\" '(-0.5 -0.5 0) '(0.5 0.5 0.2)) "
        '(command "cylinder" \'(0 0 0) 0.1 1)))'
    )
    mass, _, _ = inertial(compile_text(ONE.format(slots=slots)).urdf.text, "part")
    plate = 1000 * 0.2
    outside = 1000 * math.pi * 0.01 * 0.8
    assert mass == pytest.approx(plate + outside, rel=1e-3)  # tessellated at 128 facets


def test_solid_properties_equal_trimesh_on_a_closed_mesh():
    import trimesh

    from robosim_cli.primitives.mass import solid_properties

    mesh = trimesh.creation.icosphere(subdivisions=3, radius=0.7)
    mesh.apply_transform(
        trimesh.transformations.random_rotation_matrix(np.random.default_rng(1).random(3))
    )
    mesh.apply_scale((1.0, 2.0, 0.5))
    mesh.apply_translation((0.3, -0.2, 1.0))
    mesh.density = 800
    got = solid_properties(np.asarray(mesh.vertices), np.asarray(mesh.faces), 800)
    assert got.mass == pytest.approx(mesh.mass, rel=1e-12)
    np.testing.assert_allclose(got.com, mesh.center_mass, atol=1e-12)
    np.testing.assert_allclose(got.inertia, mesh.moment_inertia, atol=1e-9)


@pytest.mark.parametrize("height", [0.4, -0.4])
def test_union_of_round_solids_approaches_the_formulas(height):
    from robosim_cli.model.inertia import union_properties
    from robosim_cli.model.mesh_files import MeshCache
    from robosim_cli.primitives import Cone, Cylinder

    meshes = MeshCache()
    for prim in (Cone((0.1, 0.2, 0.3), 0.15, height), Cylinder((0.1, 0.2, 0.3), 0.15, height)):
        exact = prim.mass_properties(1000, meshes)
        got = union_properties([prim], 1000, meshes)
        assert got.mass == pytest.approx(exact.mass, rel=2e-3)
        np.testing.assert_allclose(got.com, exact.com, atol=1e-6)
        np.testing.assert_allclose(np.diag(got.inertia), np.diag(exact.inertia), rtol=5e-3)
