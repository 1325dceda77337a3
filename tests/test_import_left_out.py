"""What `robosim import` leaves out is said, never silent: the names of visuals and
collisions (the language has no form for them yet) and the <dynamics> of fixed
joints (which act on nothing), each a warning at the first such element, counted
here from the file's own text."""

from __future__ import annotations

from conftest import assert_exit
from conftest import run_cli as run

URDF = """<?xml version="1.0"?>
<robot name="f">
  <link name="base"/>
  <link name="l1">
    <visual name="shell"><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
    <collision name="hull"><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
    <collision name="hull2"><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
  <link name="l2"/>
  <joint name="fix" type="fixed"><parent link="base"/><child link="l1"/>
    <dynamics damping="0.5" friction="0.1"/></joint>
  <joint name="turn" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/><dynamics damping="0.2"/></joint>
</robot>
"""


def where(text: str, needle: str) -> tuple[int, int]:
    before = text[: text.index(needle)]
    return before.count("\n") + 1, len(before) - before.rfind("\n")


def test_the_dynamics_of_fixed_joints_are_said_left_out_and_names_kept(tmp_path):
    path = tmp_path / "f.urdf"
    path.write_text(URDF)
    out = tmp_path / "f.lsp"
    result = run("import", path, "-o", out)
    assert_exit(result, 0)
    line, col = where(URDF, '<dynamics damping="0.5"')
    message = "1 <dynamics> of fixed joints left out: a fixed joint does not move"
    assert f"{path}:{line}:{col}: warning: {message}" in result.output
    assert "name(s) left out" not in result.output
    # the revolute joint's <dynamics> is imported, not said left out
    assert result.output.count("<dynamics>") == 1
    assert "(damping 0.2)" in out.read_text()
