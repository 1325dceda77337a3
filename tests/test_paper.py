"""The paper's programs (Tables 2 and 4): errors where the paper has them,
a URDF that yourdfpy and Pinocchio load where it does not."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROBOTS, ROOT, assert_exit, run_cli

from robosim_cli.errors import CompileError
from robosim_cli.model.compile import compile_file

GOLDEN = ROOT / "tests" / "golden"


def run_in_root(monkeypatch, *args: str):
    monkeypatch.chdir(ROOT)  # golden diagnostics name files relative to the project root
    return run_cli(*args)


def test_table4_typo_is_a_located_error():
    with pytest.raises(CompileError) as info:
        compile_file(ROBOTS / "paper_table4.lsp")
    (d,) = info.value.diagnostics()
    assert (d.pos.line, d.pos.col) == (36, 4)
    assert "width1" in d.message and "(width 1)" in d.message


@pytest.mark.parametrize("name", ["paper_table4", "paper_table2"])
def test_paper_diagnostics_match_golden(monkeypatch, name):
    result = run_in_root(monkeypatch, "check", f"robots/{name}.lsp")
    assert_exit(result, 1)
    assert result.stderr == (GOLDEN / f"{name}.err").read_text()


def test_table2_names_undefined_children():
    with pytest.raises(CompileError) as info:
        compile_file(ROBOTS / "paper_table2.lsp")
    messages = sorted(d.message for d in info.value.diagnostics())
    assert messages == [
        "child 'body' of 'robot' is not defined",
        "child 'head' of 'robot' is not defined",
    ]


def test_table2_with_its_children_defined_compiles(write):
    text = (ROBOTS / "paper_table2.lsp").read_text()
    text += "\n(body (a-kind-of (box0)) (parents (robot)) (width 1) (length 1) (height 1))"
    text += "\n(head (a-kind-of (sphere0)) (parents (robot)) (radius 0.5) (model_point (0 0 8)))"
    compiled = compile_file(write(text))
    names = [link.name for link in compiled.robot.links]
    assert names == ["robot", "arm1", "arm2", "body", "head"]
    # arm2 is a kind of arm1 but does not inherit arm1's children.
    assert [j.name for j in compiled.robot.joints if j.parent == "arm2"] == []
    # robot inherits rect's draw: an open polyline of the 8 x 5 rectangle.
    (line,) = compiled.robot.links[0].primitives
    assert line.points[0] == (-2.5, -4.0, 0.0) and not line.closed
    assert compiled.urdf.polylines == 1


def test_paper_robot_matches_golden_urdf():
    compiled = compile_file(ROBOTS / "paper_robot.lsp")
    assert compiled.urdf.text == (GOLDEN / "paper_robot.urdf").read_text()


def test_paper_robot_loads_in_yourdfpy_and_pinocchio(tmp_path):
    import pinocchio as pin
    import yourdfpy

    compiled = compile_file(ROBOTS / "paper_robot.lsp", out_dir=tmp_path)
    out = tmp_path / "paper_robot.urdf"
    out.write_text(compiled.urdf.text)
    urdf = yourdfpy.URDF.load(str(out))
    assert urdf.validate()
    assert sorted(urdf.actuated_joint_names) == ["arm1", "arm2", "arm3", "arm4"]
    model = pin.buildModelFromUrdf(str(out))
    assert (model.nq, model.nv) == (4, 4)
    np.testing.assert_allclose(model.upperPositionLimit, np.pi)
    # yourdfpy's own FK agrees with Pinocchio's at a random pose.
    q = np.random.default_rng(3).uniform(-np.pi, np.pi, 4)
    urdf.update_cfg(dict(zip(["arm1", "arm2", "arm3", "arm4"], q)))
    data = model.createData()
    qp = np.zeros(4)
    for i, name in enumerate(["arm1", "arm2", "arm3", "arm4"]):
        qp[model.joints[model.getJointId(name)].idx_q] = q[i]
    pin.framesForwardKinematics(model, data, qp)
    fid = model.getFrameId("arm4", pin.FrameType.BODY)
    np.testing.assert_allclose(urdf.get_transform("arm4"), data.oMf[fid].homogeneous, atol=1e-12)


def test_paper_robot_boxes_are_where_the_paper_draws_them():
    compiled = compile_file(ROBOTS / "paper_robot.lsp")
    links = {link.name: link for link in compiled.robot.links}
    assert links["robot"].primitives[0].corner2 == (2.0, 3.0, 0.5)
    assert links["arm3"].primitives[0].corner2 == (1.0, 5.0, 0.5)
    assert links["arm4"].primitives[0].corner2 == (1.0, 5.0, 0.5)  # inherited from arm3
    assert links["arm1"].primitives[0].height == 5.0


def test_example_robots_compile(tmp_path):
    own = [p for p in sorted(ROBOTS.glob("*.lsp")) if not p.name.startswith("paper_table")]
    assert len(own) >= 3
    for path in own:
        compiled = compile_file(path, out_dir=tmp_path)
        assert not [w for w in compiled.warnings if w.severity == "warning"], path
        assert compiled.robot.joints, path
