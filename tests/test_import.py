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
from robosim_cli.kinematics.sources import bundled_robots, package_dirs
from robosim_cli.model.compile import compile_file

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
    """Per link: sorted (kind, sizes, mesh file, scale, placement) of its objects."""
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
        mesh = str((urdf.parent / g.meshPath).resolve()) if not size else ""
        place = model.frames[g.parentFrame].placement * g.placement
        out.setdefault(link, []).append(
            (kind, size, mesh, tuple(g.meshScale), place.homogeneous.round(9).tolist())
        )
    for v in out.values():
        v.sort(key=repr)
    return out


def roundtrip_problems(original: Path, compiled: Path, seed: int = 0) -> list[str]:
    """What differs between two URDFs as Pinocchio loads them ([] when equivalent)."""
    (m1, g1), (m2, g2) = _models(original), _models(compiled)
    problems = []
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
