"""Reversed limits (lower > upper), which Pinocchio loads: `import` writes them as the
URDF has them, with a warning at the <limit> in the file's units (radians, metres);
the program compiles back to the same limits; in the language they are a warning
at the `limits` slot, and commands refuse every value unless --no-limits."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import pinocchio as pin
from click.testing import CliRunner

from robosim_cli.cli.app import cli

URDF = """<?xml version="1.0"?>
<robot name="rev">
  <link name="base">
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
  </link>
  <link name="arm">
    <visual><geometry><box size="0.1 0.1 0.4"/></geometry></visual>
  </link>
  <link name="slider">
    <visual><geometry><box size="0.05 0.05 0.05"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="1.2" upper="-0.3" velocity="1" effort="10"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="arm"/><child link="slider"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.25" upper="0.05" velocity="0.5" effort="20"/>
  </joint>
</robot>
"""
# the lines of the <limit> elements above, in joint order
LIMIT_LINES = dict(
    zip(("j1", "j2"), (n for n, line in enumerate(URDF.splitlines(), 1) if "<limit" in line))
)

PROGRAM = """(base
  (draw (command "box" '(0 0 0) '(0.1 0.1 0.1)))
  (children (arm)))
(arm
  (model_point (0 0 0.1))
  (limits (30 -20))
  (draw (command "box" '(0 0 0) '(0.1 0.1 0.4))))
"""


def _run(*args: str):
    return CliRunner().invoke(cli, list(args))


def _limits(urdf: Path) -> dict[str, tuple[float, float]]:
    root = ET.parse(urdf).getroot()
    out = {}
    for j in root.iter("joint"):
        lim = j.find("limit")
        if lim is not None:
            out[j.get("name")] = (float(lim.get("lower")), float(lim.get("upper")))
    return out


def test_import_writes_reversed_limits_with_a_warning_in_the_files_units(tmp_path):
    urdf = tmp_path / "rev.urdf"
    urdf.write_text(URDF)
    program = tmp_path / "rev.lsp"
    result = _run("import", str(urdf), "-o", str(program))
    assert result.exception is None, result.output
    assert result.exit_code == 0
    warned = result.stderr
    assert (
        f"rev.urdf:{LIMIT_LINES['j1']}:5: warning: joint 'j1' has lower 1.2 rad > upper -0.3 rad"
        in warned
    )
    assert (
        f"rev.urdf:{LIMIT_LINES['j2']}:5: warning: joint 'j2' has lower 0.25 m > upper 0.05 m"
        in warned
    )
    assert "reversed" in warned and "no value lies within them" in warned
    assert "deg" not in warned  # the file's own units
    # compiled back: the same numbers as the file, read by the XML parser directly
    back = tmp_path / "back.urdf"
    result = _run("compile", str(program), "-o", str(back))
    assert result.exception is None, result.output
    assert result.exit_code == 0
    assert "reversed" in result.stderr  # the language's own warning, at the slot
    got, want = _limits(back), _limits(urdf)
    assert set(got) == set(want) == {"j1", "j2"}
    for name, (lo, hi) in want.items():
        assert math.isclose(got[name][0], lo, rel_tol=1e-12), name
        assert math.isclose(got[name][1], hi, rel_tol=1e-12), name
    # Pinocchio reads both files to the same limits
    a, b = pin.buildModelFromUrdf(str(urdf)), pin.buildModelFromUrdf(str(back))
    assert list(a.lowerPositionLimit) == list(b.lowerPositionLimit)
    assert list(a.upperPositionLimit) == list(b.upperPositionLimit)


def test_a_program_with_reversed_limits_warns_at_the_slot(tmp_path):
    program = tmp_path / "arm.lsp"
    program.write_text(PROGRAM)
    result = _run("check", str(program))
    assert result.exception is None, result.output
    assert result.exit_code == 0
    assert f"{program}:6:11: warning: 'limits' of 'arm' are reversed: 30 > -20 degrees" in (
        result.stderr
    )
    assert "no value lies within them" in result.stderr and "--no-limits" in result.stderr
    assert "    (limits (30 -20))\n            ^" in result.stderr
    out = tmp_path / "arm.urdf"
    result = _run("compile", str(program), "-o", str(out))
    assert result.exit_code == 0, result.output
    lo, hi = _limits(out)["arm"]
    assert math.isclose(lo, math.radians(30)) and math.isclose(hi, math.radians(-20))


def test_commands_refuse_values_unless_no_limits(tmp_path):
    program = tmp_path / "arm.lsp"
    program.write_text(PROGRAM)
    result = _run("fk", str(program), "-j", "arm=10")
    assert isinstance(result.exception, SystemExit) and result.exit_code == 1
    assert "arm = 10 deg is outside its limits" in result.stderr
    assert "reversed" in result.stderr
    result = _run("fk", str(program), "-j", "arm=10", "--no-limits")
    assert result.exception is None, result.output
    assert result.exit_code == 0
    row = next(line.split() for line in result.stdout.splitlines() if line.startswith("arm "))
    assert float(row[-1]) == 10.0  # yaw: a turn of 10 degrees about z
    # said once, at the slot: `joints` adds no second, unlocated warning
    result = _run("joints", str(program))
    assert result.exit_code == 0, result.output
    assert result.stderr.count("reversed") == 1
    assert "(reversed)" in result.stdout


ONE_SIDED = """<?xml version="1.0"?>
<robot name="g3">
  <link name="base"/>
  <link name="slide"/>
  <link name="slide2"/>
  <joint name="lin" type="prismatic">
    <parent link="base"/><child link="slide"/><axis xyz="1 0 0"/>
    <limit lower="-1e16" upper="0.5" effort="10" velocity="1"/>
  </joint>
  <joint name="lin2" type="prismatic">
    <parent link="slide"/><child link="slide2"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="1e16" effort="10" velocity="1"/>
  </joint>
</robot>
"""


def test_a_one_sided_gazebo_no_limit_keeps_the_other_side(tmp_path):
    """lower="-1e16" upper="0.5": the 1e16 is Gazebo's "no limit", 0.5 m still limits."""
    urdf = tmp_path / "g3.urdf"
    urdf.write_text(ONE_SIDED)
    model = pin.buildModelFromUrdf(str(urdf))
    bounds = {}
    for jid in range(1, model.njoints):
        q = model.joints[jid].idx_q
        bounds[model.names[jid]] = (model.lowerPositionLimit[q], model.upperPositionLimit[q])
    assert bounds == {"lin": (-1e16, 0.5), "lin2": (0.0, 1e16)}
    result = _run("joints", str(urdf), "--format", "json")
    assert result.exception is None and result.exit_code == 0, result.output
    rows = {r["name"]: r["limits"] for r in json.loads(result.stdout)}
    assert rows == {n: list(b) for n, b in bounds.items()}
    for value in ("lin=1", "lin2=-1"):  # beyond the limited side
        result = _run("fk", str(urdf), "-j", value)
        assert isinstance(result.exception, SystemExit) and result.exit_code == 1
        assert "is outside its limits" in result.stderr
        result = _run("path", str(urdf), "--frame", "slide2", "--via-joints", value, "--check")
        assert isinstance(result.exception, SystemExit) and result.exit_code == 1
        assert "path check failed: joint limit" in result.stderr
    result = _run("fk", str(urdf), "-j", "lin=-3,lin2=2")  # far on the unlimited sides
    assert result.exception is None and result.exit_code == 0, result.output
