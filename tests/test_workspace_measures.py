"""robosim workspace: areas, lengths and volumes that are true whatever the
orientation of the set, against the exact measures of sets written out here
(an annulus on a tilted base, a diagonal stroke, a sphere, a box, the SCARA's
annular sector with its elbow's sideways angle, a tilted arc), and the words
for the shape (plane, surface, line, curve).

The targets are the issue's: seed 0, the voxel and sample counts given with
each; the estimate within 2 or 3 % of the exact measure, the occupied and
interior measures on either side of it.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import ROBOTS, assert_exit
from conftest import run_cli as run
from test_workspace import cartesian_urdf


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    """URDF's fixed-axis roll, pitch, yaw: Rz(y) Ry(p) Rx(r), written out."""
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def planar_urdf(rpy: str | None = None, l1: float = 1.0, l2: float = 0.8) -> str:
    """Two continuous joints about the base's z, links along x; the base tilted by rpy."""
    tilt = (
        f'<link name="world"/><joint name="tilt" type="fixed"><parent link="world"/>'
        f'<child link="base"/><origin rpy="{rpy}"/></joint>'
        if rpy
        else ""
    )
    return f"""<?xml version="1.0"?>
<robot name="planar">{tilt}
  <link name="base"/><link name="link1"/><link name="link2"/><link name="tip"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="link1"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="continuous"><parent link="link1"/><child link="link2"/>
    <origin xyz="{l1} 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="link2"/><child link="tip"/><origin xyz="{l2} 0 0"/></joint>
</robot>"""


def line_urdf() -> str:
    a = repr(1 / math.sqrt(3))
    return f"""<?xml version="1.0"?><robot name="line"><link name="base"/><link name="slider"/>
<joint name="s" type="prismatic"><parent link="base"/><child link="slider"/>
<axis xyz="{a} {a} {a}"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>"""


def pan_tilt_urdf() -> str:
    """Pan about z (a full turn), tilt about y (+-90 deg), the tip 1 m out: a unit sphere."""
    return """<?xml version="1.0"?><robot name="pantilt">
<link name="base"/><link name="head"/><link name="arm"/><link name="tip"/>
<joint name="pan" type="continuous"><parent link="base"/><child link="head"/><axis xyz="0 0 1"/></joint>
<joint name="tilt" type="revolute"><parent link="head"/><child link="arm"/><axis xyz="0 1 0"/>
<limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1" velocity="1"/></joint>
<joint name="tip_joint" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="1 0 0"/></joint>
</robot>"""


def box_urdf(sides=(0.2, 0.3, 0.4)) -> str:
    return cartesian_urdf({axis: (0, side) for axis, side in zip("xyz", sides)})


def arc_urdf(radius: float, degrees: float) -> str:
    """One revolute joint about a skew axis, the tip `radius` from it: an arc."""
    lim = math.radians(degrees) / 2
    return f"""<?xml version="1.0"?><robot name="arc"><link name="base"/><link name="arm"/><link name="tip"/>
<joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin rpy="0.3 0.7 0.2"/>
<axis xyz="0 0 1"/><limit lower="{-lim!r}" upper="{lim!r}" effort="1" velocity="1"/></joint>
<joint name="tip_joint" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="{radius} 0 0.1"/></joint>
</robot>"""


def report(tmp_path, urdf: str, frame: str, samples, voxel, *extra, fmt="json"):
    path = tmp_path / "robot.urdf"
    path.write_text(urdf)
    result = run(
        "workspace",
        path,
        "--frame",
        frame,
        "--samples",
        samples,
        "--voxel",
        voxel,
        "--workers",
        1,
        *extra,
        "--format",
        fmt,
    )
    assert_exit(result, 0)
    return json.loads(result.stdout) if fmt == "json" else result.stdout


def scara_report(samples: str, voxel: float) -> dict:
    """The JSON report of robots/scara.lsp's tcp, in this process (--workers 1)."""
    result = run(
        "workspace",
        ROBOTS / "scara.lsp",
        "--frame",
        "tcp",
        "--samples",
        samples,
        "--voxel",
        voxel,
        "--workers",
        1,
        "--format",
        "json",
    )
    assert_exit(result, 0)
    return json.loads(result.stdout)


ANNULUS = math.pi * (1.8**2 - 0.2**2)  # 10.053 m^2


@pytest.mark.parametrize("rpy", [None, "0.6 0.4 0", "1.5707963267948966 0 0.7853981633974483"])
def test_a_planar_arm_has_the_annulus_area_whatever_the_tilt(tmp_path, rpy):
    rep = report(tmp_path, planar_urdf(rpy), "tip", "4e6", 0.02)
    m = rep["measure"]
    assert m["kind"] == "plane" and m["unit"] == "m^2"
    assert abs(m["estimate"] / ANNULUS - 1) < 0.03, m
    assert m["interior"] < ANNULUS < m["occupied"], m
    normal = rpy_matrix(*map(float, (rpy or "0 0 0").split())) @ [0, 0, 1]
    assert abs(abs(np.dot(m["normal"], normal)) - 1) < 1e-9
    assert rep["volume_estimate"] == 0.0  # a plane has no volume
    assert rep["manipulability"]["rank"] == 2


def test_the_words_say_plane_or_surface_as_they_are(tmp_path):
    plane = report(tmp_path, planar_urdf("0.6 0.4 0"), "tip", "2e5", 0.05, fmt="table")
    assert "the frame moves in a plane (normal" in plane
    assert "surface" not in plane
    sphere = report(tmp_path, pan_tilt_urdf(), "tip", "2e5", 0.05, fmt="table")
    assert "the frame moves on a surface, not in a plane" in sphere
    assert "in a plane (" not in sphere


def test_a_diagonal_stroke_has_its_length(tmp_path):
    rep = report(tmp_path, line_urdf(), "slider", "1e6", 0.01)
    m = rep["measure"]
    assert m["kind"] == "line" and m["unit"] == "m"
    assert abs(m["estimate"] - 1.0) < 0.02, m
    np.testing.assert_allclose(np.abs(m["direction"]), [1 / math.sqrt(3)] * 3, atol=1e-9)


def test_a_sphere_has_its_area(tmp_path):
    rep = report(tmp_path, pan_tilt_urdf(), "tip", "4e6", 0.02)
    m = rep["measure"]
    assert m["kind"] == "surface" and m["unit"] == "m^2" and m["interior"] is None
    assert abs(m["estimate"] / (4 * math.pi) - 1) < 0.03, m
    # The voxel count alone overstates a surface by its orientation (|n|_1 up to sqrt 3).
    assert m["occupied"] > 1.3 * 4 * math.pi
    assert rep["max_reach"] == pytest.approx(1.0, abs=1e-12)


def test_a_tilted_arc_is_a_curve_with_its_length(tmp_path):
    radius, degrees = 0.5, 300
    rep = report(tmp_path, arc_urdf(radius, degrees), "tip", "2e5", 0.01)
    m = rep["measure"]
    assert m["kind"] == "curve" and m["unit"] == "m"
    exact = radius * math.radians(degrees)
    assert abs(m["estimate"] / exact - 1) < 0.02, (m, exact)


def test_a_cartesian_robot_has_its_box_volume(tmp_path):
    rep = report(tmp_path, box_urdf(), "lz", "1e6", 0.01)
    exact = 0.2 * 0.3 * 0.4
    assert rep["measure"]["kind"] == "volume"
    assert abs(rep["volume_estimate"] / exact - 1) < 0.02, rep["volume_estimate"]
    assert rep["interior_volume"] < exact < rep["volume"]
    assert rep["measure"]["estimate"] == rep["volume_estimate"]
    assert rep["convergence"][-1]["estimate"] == rep["volume_estimate"]


def test_a_box_whose_faces_lie_on_voxel_faces_is_still_its_volume(tmp_path):
    """Faces at odd multiples of half the voxel: each boundary voxel is full, and the
    extent of its samples says so (one half would be 10 % low)."""
    urdf = box_urdf().replace('lower="0"', 'lower="0.005"')
    urdf = urdf.replace('upper="0.2"', 'upper="0.205"').replace('upper="0.3"', 'upper="0.305"')
    urdf = urdf.replace('upper="0.4"', 'upper="0.405"')
    rep = report(tmp_path, urdf, "lz", "1e6", 0.01)
    assert abs(rep["volume_estimate"] / 0.024 - 1) < 0.02, rep["volume_estimate"]


def scara_volume() -> float:
    """The SCARA's tcp set, from the program: arms of 0.35 and 0.30 m, base +-130 deg,
    elbow +-145 deg, 0.15 m of stroke. At radius r the elbow bends by q2(r) (law of
    cosines) and turns the tool sideways by phi(r) = atan2(l2 sin q2, l1 + l2 cos q2);
    with both elbow signs the tool spans 260 deg + 2 phi(r), capped at a full turn."""
    from scipy.integrate import quad

    l1, l2, base, elbow, stroke = 0.35, 0.30, math.radians(130), math.radians(145), 0.15
    r_min = math.sqrt(l1**2 + l2**2 + 2 * l1 * l2 * math.cos(elbow))

    def span(r: float) -> float:
        q2 = math.acos(max(-1.0, min(1.0, (r * r - l1 * l1 - l2 * l2) / (2 * l1 * l2))))
        phi = math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
        return min(2 * math.pi, 2 * base + 2 * phi)

    area, _ = quad(lambda r: span(r) * r, r_min, l1 + l2, limit=200)
    return area * stroke


def test_the_scara_has_its_exact_volume(tmp_path):
    exact = scara_volume()
    assert exact == pytest.approx(0.1659, abs=1e-4)
    rep = scara_report("1e7", 0.01)
    assert abs(rep["volume_estimate"] / exact - 1) < 0.03, (rep["volume_estimate"], exact)
    assert rep["interior_volume"] < exact < rep["volume"]


# -- outputs checked before sampling, the figure, the default engine ---------------------


def run_process(*args, timeout=300):
    """robosim in a process of its own, with a ceiling: a check that came after
    sampling 10^12 samples would never return."""
    import subprocess
    import sys

    return subprocess.run(
        [sys.executable, "-m", "robosim_cli.cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def test_outputs_that_cannot_be_written_fail_before_sampling(tmp_path):
    path = tmp_path / "robot.urdf"
    path.write_text(planar_urdf())
    many = ["--frame", "tip", "--samples", "1e12", "--voxel", "0.5", "--workers", 1]
    for bad in (["-o", "/dev/null/w.npy"], ["--render", tmp_path]):
        proc = run_process("workspace", path, *many, *bad)
        assert proc.returncode in (1, 2), proc.stderr
        assert "cannot write" in proc.stderr or "is a directory" in proc.stderr, proc.stderr
        assert "Traceback" not in proc.stderr


def test_a_robot_whose_meshes_are_missing_fails_before_sampling(tmp_path):
    urdf = planar_urdf().replace(
        '<link name="link1"/>',
        '<link name="link1"><visual><geometry><mesh filename="package://nowhere/arm.stl"/>'
        "</geometry></visual></link>",
    )
    path = tmp_path / "robot.urdf"
    path.write_text(urdf)
    proc = run_process(
        "workspace",
        path,
        "--frame",
        "tip",
        "--samples",
        "1e12",
        "--voxel",
        "0.5",
        "--workers",
        1,
        "--render",
        tmp_path / "w.png",
    )
    assert proc.returncode == 1, proc.stderr
    assert "nothing to draw" in proc.stderr and "arm.stl" in proc.stderr
    assert not (tmp_path / "w.png").exists()


def test_a_robot_without_visuals_is_drawn_as_the_map_alone_and_keeps_o(tmp_path):
    from PIL import Image

    path = tmp_path / "robot.urdf"
    path.write_text(planar_urdf())
    png, npy = tmp_path / "w.png", tmp_path / "w.npy"
    result = run(
        "workspace",
        path,
        "--frame",
        "tip",
        "--samples",
        "1e5",
        "--voxel",
        0.05,
        "--workers",
        1,
        "--render",
        png,
        "-o",
        npy,
    )
    assert_exit(result, 0)
    assert "warning: --render: the robot has no visual geometry" in result.stderr
    assert np.load(npy).shape[1] == 6
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    assert image.shape == (400, 1600, 3)


def test_the_figure_has_a_colour_bar_under_each_view_and_no_black_density(tmp_path):
    from PIL import Image

    png = tmp_path / "ur5.png"
    result = run(
        "workspace",
        "ur5_robot",
        "--frame",
        "tool0",
        "--samples",
        "3e5",
        "--workers",
        1,
        "--render",
        png,
    )
    assert_exit(result, 0)
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    for k in range(4):
        bar = image[400 - 40 : 400 - 34, k * 400 + 60 : (k + 1) * 400 - 60].reshape(-1, 3)
        assert len(np.unique(bar, axis=0)) > 40, k  # a gradient, not a blank strip
    for k in range(3):  # density: the darkest drawn colour is a dark red, not black
        tile = image[60:340, k * 400 + 10 : (k + 1) * 400 - 10].reshape(-1, 3)
        drawn = tile[np.abs(tile - [0xF6, 0xF7, 0xF9]).max(axis=1) > 30]
        assert len(drawn) > 0.2 * len(tile)
        assert (drawn.sum(axis=1) > 40).mean() > 0.99, k


def test_a_short_run_stays_in_this_process_and_workers_still_means_workers(tmp_path):
    path = tmp_path / "robot.urdf"
    path.write_text(planar_urdf())
    common = ["workspace", path, "--frame", "tip", "--samples", 3 * 2**18, "--voxel", 0.05]
    short = run(*common)
    assert_exit(short, 0)
    assert "on 1 worker (this process, the default for a run of about" in short.stderr
    two = run(*common, "--workers", 2)
    assert_exit(two, 0)
    assert "on a local Dask cluster of 2 worker processes" in two.stderr
    assert two.stdout == short.stdout


def test_the_dexterous_estimate_lies_within_the_reachable_one(tmp_path):
    rep = scara_report("1e6", 0.02)
    dex = rep["dexterous"]
    assert dex["estimate"] <= rep["volume_estimate"] < rep["volume"]
    assert dex["estimate"] <= dex["volume"] <= rep["volume"]


def test_an_estimate_that_has_not_settled_is_said(tmp_path):
    """The SCARA at 1 cm and 10^6 samples: holes everywhere, the estimate still grows."""
    args = [ROBOTS / "scara.lsp", "--frame", "tcp", "--samples", "1e6", "--workers", 1]
    thin = run("workspace", *args, "--voxel", 0.01)
    assert_exit(thin, 0)
    assert "warning: the estimate changed by +" in thin.stderr
    assert "it has not settled; give more --samples or a larger --voxel" in thin.stderr
    auto = run("workspace", *args, "--format", "json")  # the default voxel for 10^6 samples
    assert_exit(auto, 0)
    assert "has not settled" not in auto.stderr
    rep = json.loads(auto.stdout)
    assert rep["samples"] / rep["voxels"] >= 20  # about 30 samples per voxel, or more
    assert abs(rep["volume_estimate"] / scara_volume() - 1) < 0.03


def test_sets_thinner_than_a_voxel_are_their_measure_and_above_their_lower_bound(tmp_path):
    """A slab 1 cm thick in 2 cm voxels, and a box inside one 5 m voxel: every voxel is
    on the boundary (the lower bound is 0), and the extents of the samples give the
    thickness."""
    slab = box_urdf((1.0, 1.0, 0.01)).replace(
        'lower="0" upper="0.01"', 'lower="-0.005" upper="0.005"'
    )
    rep = report(tmp_path, slab, "lz", "1e6", 0.02)
    assert rep["interior_volume"] == 0 < 0.01 < rep["volume"]
    assert abs(rep["volume_estimate"] / 0.01 - 1) < 0.02, rep["volume_estimate"]
    one = report(tmp_path, box_urdf(), "lz", "1e5", 5)
    assert one["interior_volume"] == 0 and one["volume"] == 125
    assert abs(one["volume_estimate"] / 0.024 - 1) < 0.02, one["volume_estimate"]


def test_the_default_voxel_does_not_depend_on_where_the_robot_stands(tmp_path):
    near = report(tmp_path, planar_urdf(), "tip", "1e6", "auto")
    far_urdf = planar_urdf("0 0 0").replace(
        '<origin rpy="0 0 0"/>', '<origin xyz="100.37 -55.11 20.005"/>'
    )
    far = report(tmp_path, far_urdf, "tip", "1e6", "auto")
    assert far["voxel"] == near["voxel"]
    for rep in (near, far):
        assert abs(rep["measure"]["estimate"] / ANNULUS - 1) < 0.03, rep["measure"]


def test_a_cylinder_with_edges_has_its_area(tmp_path):
    """A turn and a 0.4 m stroke, 0.5 m from the axis, on a tilted base: 2 pi 0.5 0.4.
    The voxels along its two edges hold half a patch each."""
    urdf = """<?xml version="1.0"?><robot name="cyl"><link name="world"/><link name="base"/>
<link name="a"/><link name="b"/><link name="tip"/>
<joint name="tilt" type="fixed"><parent link="world"/><child link="base"/><origin rpy="0.7 0.2 0"/></joint>
<joint name="rz" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
<joint name="pz" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit lower="0" upper="0.4" effort="1" velocity="1"/></joint>
<joint name="t" type="fixed"><parent link="b"/><child link="tip"/><origin xyz="0.5 0 0"/></joint></robot>"""
    rep = report(tmp_path, urdf, "tip", "4e6", 0.02)
    assert rep["measure"]["kind"] == "surface"
    assert abs(rep["measure"]["estimate"] / (2 * math.pi * 0.5 * 0.4) - 1) < 0.03, rep["measure"]


def test_workers_beyond_the_chunks_are_said(tmp_path):
    path = tmp_path / "robot.urdf"
    path.write_text(planar_urdf())
    result = run("workspace", path, "--frame", "tip", "--samples", "1e5", "--workers", 3)
    assert_exit(result, 0)
    assert (
        "note: --workers 3: 1 used, one per chunk of 262,144 samples (1 chunk here)"
        in result.stderr
    )
