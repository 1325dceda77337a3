"""robosim workspace: known answers (a planar arm's annulus, a Cartesian robot's
box, the SCARA's reach), positions and manipulability against Pinocchio run
directly, the same map in this process, on a local cluster and on a cluster
started here (with a worker killed mid-run), outputs that parse back, the
four-viewport figure, and clear errors.

Expectations come from outside robosim: areas and reaches by formula, Pinocchio's
own forward kinematics and Jacobians on the URDF text.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pinocchio as pin
import pytest
from conftest import ROBOTS, assert_exit
from conftest import run_cli as run

from robosim_cli.kinematics.layer import Kinematics
from robosim_cli.sources.robot_source import bundled_robots
from robosim_cli.sources.urdf_tree import urdf_mimics
from robosim_cli.workspace.chain import chain_of
from robosim_cli.workspace.sampling import make_spec
from robosim_cli.workspace.spec import CHUNK, sample_values
from robosim_cli.workspace.summary import volumes_at
from robosim_cli.workspace.voxels import TreeReducer, run_local

L1, L2 = 1.0, 0.8  # the planar arm's links (m)
CEILING = 300.0  # s: a wait's ceiling, or a call's that must end (never how fast)


def planar_urdf(l1: float = L1, l2: float = L2) -> str:
    """Two continuous joints about z, links along x: the tip sweeps the annulus
    |l1 - l2| <= r <= l1 + l2 in the plane z = 0."""
    return f"""<?xml version="1.0"?>
<robot name="planar">
  <link name="base"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="tip"/>
  <joint name="j1" type="continuous">
    <parent link="base"/><child link="link1"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="link1"/><child link="link2"/><origin xyz="{l1} 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/><child link="tip"/><origin xyz="{l2} 0 0"/>
  </joint>
</robot>
"""


# A box of 0.6 x 0.7 x 0.8 m whose faces lie on voxel faces for a 0.02 m voxel
# (voxels are centred at multiples of the size, so faces are at odd multiples of 0.01).
BOX = {"x": (-0.29, 0.31), "y": (-0.15, 0.55), "z": (0.05, 0.85)}


def cartesian_urdf(box: dict[str, tuple[float, float]] = BOX) -> str:
    """Three prismatic joints along x, y and z, each over its (lower, upper) of `box`."""
    joints, parent = [], "base"
    for axis, (lo, hi) in box.items():
        xyz = {"x": "1 0 0", "y": "0 1 0", "z": "0 0 1"}[axis]
        joints.append(
            f'<link name="l{axis}"/><joint name="{axis}" type="prismatic"><parent link="{parent}"/>'
            f'<child link="l{axis}"/><axis xyz="{xyz}"/>'
            f'<limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/></joint>'
        )
        parent = f"l{axis}"
    return (
        f'<?xml version="1.0"?><robot name="cartesian"><link name="base"/>{"".join(joints)}</robot>'
    )


# Continuous, prismatic, an offset axis and a mimic joint (which follows j1) on one chain.
MIXED_URDF = """<?xml version="1.0"?>
<robot name="mixed">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="a"/><origin xyz="0 0 0.3" rpy="0.1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="a"/><child link="b"/><origin xyz="0.2 0 0" rpy="0 0.3 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.4" effort="1" velocity="1"/>
  </joint>
  <joint name="wheel" type="continuous">
    <parent link="b"/><child link="c"/><origin xyz="0 0.1 0"/><axis xyz="0.6 0 0.8"/>
  </joint>
  <joint name="follower" type="revolute">
    <parent link="c"/><child link="d"/><origin xyz="0.3 0 0.05"/><axis xyz="0 1 0"/>
    <mimic joint="j1" multiplier="-0.5" offset="0.2"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="d"/><child link="tip"/><origin xyz="0.15 0.02 0.01"/>
  </joint>
</robot>
"""


def report_of(*args, stderr: list | None = None) -> dict:
    result = run("workspace", *args, "--format", "json")
    assert_exit(result, 0)
    if stderr is not None:
        stderr.append(result.stderr)
    return json.loads(result.stdout)


def kin_of(urdf: str) -> Kinematics:
    return Kinematics(pin.buildModelFromXML(urdf), "r", urdf_mimics(urdf))


def spec_of(urdf: str, frame: str, samples: int, voxel: float, seed: int = 0, joints=None):
    kin = kin_of(urdf)
    spec, _, _ = make_spec(kin, urdf, frame, joints, kin.configuration({}), voxel, samples, seed)
    return spec


# -- kinematics against Pinocchio --------------------------------------------------------


def pinocchio_expectation(urdf: str, frame: str, spec, values: np.ndarray):
    """Positions and sqrt(det(J J^T)) (or of J^T J below 3 columns) by Pinocchio directly."""
    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    fid = model.getFrameId(frame)
    mimics = {n: m for n, m in urdf_mimics(urdf).items() if m[0] in spec.joints}
    out_p, out_w = [], []
    for row in values:
        q = pin.neutral(model)
        for name, v in zip(spec.joints, row):
            j = model.joints[model.getJointId(name)]
            if j.nq == 2:
                q[j.idx_q : j.idx_q + 2] = math.cos(v), math.sin(v)
            else:
                q[j.idx_q] = v
        for name, (driver, f, o) in mimics.items():
            q[model.joints[model.getJointId(name)].idx_q] = f * row[spec.joints.index(driver)] + o
        pin.framesForwardKinematics(model, data, q)
        out_p.append(data.oMf[fid].translation.copy())
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        # Columns per sampled joint: a mimic's velocity column adds to its driver's.
        cols = np.zeros((3, len(spec.joints)))
        for k, name in enumerate(spec.joints):
            cols[:, k] += J[:, model.joints[model.getJointId(name)].idx_v]
        for name, (driver, f, _) in mimics.items():
            cols[:, spec.joints.index(driver)] += (
                f * J[:, model.joints[model.getJointId(name)].idx_v]
            )
        A = cols @ cols.T if cols.shape[1] >= 3 else cols.T @ cols
        out_w.append(math.sqrt(max(np.linalg.det(A), 0.0)))
    return np.array(out_p), np.array(out_w)


@pytest.mark.parametrize(
    "urdf,frame",
    [
        (bundled_robots()["ur5_robot"].read_text(), "tool0"),
        (bundled_robots()["panda"].read_text(), "panda_hand"),
        (MIXED_URDF, "tip"),
    ],
    ids=["ur5_robot", "panda", "mixed"],
)
def test_positions_and_manipulability_are_pinocchios(urdf, frame):
    spec = spec_of(urdf, frame, 300, 0.05, seed=7)
    values = sample_values(spec, 0)
    assert values.shape == (300, len(spec.joints))
    points, w, _ = chain_of(spec).evaluate(values, spec.rank)
    p_ref, w_ref = pinocchio_expectation(urdf, frame, spec, values)
    np.testing.assert_allclose(points, p_ref, atol=1e-12)
    np.testing.assert_allclose(w, w_ref, rtol=1e-9, atol=1e-12)
    assert spec.rank == 3


def test_samples_are_uniform_within_limits_and_a_full_turn_for_continuous_joints():
    spec = spec_of(MIXED_URDF, "tip", 1000, 0.05)
    assert spec.joints == ("j1", "slide", "wheel")  # the mimic follows j1
    assert (spec.lower, spec.upper) == ((-2.0, 0.0, -math.pi), (2.0, 0.4, math.pi))
    v = sample_values(spec, 0)
    rng = np.random.default_rng([0, 0])  # the per-chunk seed: [seed, chunk index]
    np.testing.assert_array_equal(
        v,
        np.array(spec.lower)
        + rng.random((1000, 3)) * (np.array(spec.upper) - np.array(spec.lower)),
    )


# -- known answers ------------------------------------------------------------------


def test_planar_arm_area_is_the_annulus(tmp_path):
    path = tmp_path / "planar.urdf"
    path.write_text(planar_urdf())
    voxel = 0.01
    rep = report_of(path, "--frame", "tip", "--samples", "1e6", "--voxel", voxel, "--workers", 1)
    area = rep["volume"] / voxel  # one layer of voxels: the arm stays in z = 0
    assert rep["measure"]["kind"] == "plane" and rep["measure"]["unit"] == "m^2"
    assert rep["measure"]["occupied"] == pytest.approx(area, rel=1e-12)
    # One layer of voxels has no interior voxel: a plane has no volume, and the
    # interior pixels of the plane are the lower bound of its area.
    assert rep["interior_volume"] == 0 and rep["volume_estimate"] == 0
    annulus_area = math.pi * ((L1 + L2) ** 2 - (L1 - L2) ** 2)
    assert rep["measure"]["interior"] < annulus_area < rep["measure"]["occupied"]
    for v in [rep["volume"], rep["interior_volume"], *(c["volume"] for c in rep["convergence"])]:
        assert len(repr(v)) <= 15, v  # a count times voxel^3, no float noise
    assert "unit m^2/rad^2" in rep["units"]["manipulability"]
    annulus = math.pi * ((L1 + L2) ** 2 - (L1 - L2) ** 2)
    assert abs(area / annulus - 1) < 0.01, (area, annulus)
    assert rep["bbox"]["min"][2] == rep["bbox"]["max"][2] == 0.0
    assert rep["max_reach"] == pytest.approx(L1 + L2, rel=1e-4)
    assert rep["max_reach"] <= L1 + L2 + 1e-12
    # Planar: the product of J's two singular values, l1 l2 |sin q2|.
    assert rep["manipulability"]["rank"] == 2
    assert rep["manipulability"]["max"] == pytest.approx(L1 * L2, rel=1e-4)
    assert rep["manipulability"]["mean"] == pytest.approx(L1 * L2 * 2 / math.pi, rel=0.01)
    volumes = [c["volume"] for c in rep["convergence"]]
    assert [c["samples"] for c in rep["convergence"]] == [250000, 500000, 1000000]
    assert volumes == sorted(volumes) and volumes[-1] == rep["volume"]


def test_cartesian_robot_volume_is_the_box_exactly(tmp_path):
    path = tmp_path / "cartesian.urdf"
    path.write_text(cartesian_urdf())
    voxel = 0.02
    rep = report_of(path, "--frame", "lz", "--samples", "1e6", "--voxel", voxel, "--workers", 1)
    sides = [hi - lo for lo, hi in BOX.values()]
    assert rep["voxels"] == round(sides[0] / voxel) * round(sides[1] / voxel) * round(
        sides[2] / voxel
    )
    assert rep["volume"] == pytest.approx(math.prod(sides), rel=1e-9)
    # Interior: the box less its outer layer of voxels.
    inner = math.prod(round(s / voxel) - 2 for s in sides)
    assert rep["interior_voxels"] == inner
    assert rep["interior_volume"] == pytest.approx(inner * voxel**3, rel=1e-12)
    lows, highs = [lo for lo, _ in BOX.values()], [hi for _, hi in BOX.values()]
    np.testing.assert_allclose(rep["bbox"]["min"], lows, atol=1e-4)
    np.testing.assert_allclose(rep["bbox"]["max"], highs, atol=1e-4)
    corner = math.dist((0, 0, 0), (0.31, 0.55, 0.85))  # the farthest corner, never passed
    assert corner * 0.99 < rep["max_reach"] <= corner + 1e-12
    assert rep["manipulability"]["max"] == pytest.approx(1.0)  # J = I
    assert rep["dexterous"]["voxels"] == rep["voxels"]


def test_scara_reach_is_its_analytic_reach(tmp_path):
    out = tmp_path / "scara.npy"
    err: list[str] = []
    args = [ROBOTS / "scara.lsp", "--frame", "tcp", "--samples", "1e6", "--voxel", 0.01]
    rep = report_of(*args, "--workers", 1, "-o", out, stderr=err)
    # From the program: arms of 0.35 and 0.30 m, elbow within +-145 deg, the tcp at
    # z = 0.21 with the quill up and 0.15 m of stroke; the base turns +-130 deg.
    l1, l2, elbow = 0.35, 0.30, math.radians(145)
    z_top, stroke = 0.21, 0.15
    assert rep["max_reach"] == pytest.approx(math.hypot(l1 + l2, z_top), rel=2e-3)
    assert rep["max_reach"] <= math.hypot(l1 + l2, z_top) + 1e-12
    assert rep["bbox"]["max"][2] == pytest.approx(z_top, abs=1e-3)
    assert rep["bbox"]["min"][2] == pytest.approx(z_top - stroke, abs=1e-3)
    assert rep["bbox"]["max"][0] == pytest.approx(l1 + l2, abs=1e-3)
    rho_min = math.sqrt(l1**2 + l2**2 + 2 * l1 * l2 * math.cos(elbow))
    # The set: an annular sector of 260 deg, 0.15 m tall. The occupied volume counts
    # the boundary voxels as full (an upper estimate), the interior ones a lower.
    exact = math.radians(260) / 2 * ((l1 + l2) ** 2 - rho_min**2) * stroke
    assert rep["interior_volume"] < exact < rep["volume"], (rep["interior_volume"], exact)
    table = np.load(out)
    rho = np.hypot(table[:, 0], table[:, 1])
    assert rho.min() >= rho_min - 0.01 * math.sqrt(2)
    assert rho.max() <= l1 + l2 + 0.01 * math.sqrt(2)
    assert rep["joints"]["arm1"] == [-130, 130] and rep["units"]["joints"]["quill"] == "m"
    # The tool's roll turns the tcp about its own origin: not sampled, a note says so.
    assert list(rep["joints"]) == ["arm1", "arm2", "quill"]
    assert "note: not sampled: tool (turning it does not move the origin of tcp)" in err[0]


def test_convergence_volumes_are_those_of_shorter_runs():
    """The first N/4 samples of a run are the samples of a run of N/4: the same chunks."""
    spec = spec_of(planar_urdf(), "tip", 400_000, 0.02)
    whole = run_local(spec)
    quarter = run_local(spec_of(planar_urdf(), "tip", 100_000, 0.02))
    assert volumes_at(whole, 0.02, 100_000) == len(quarter) * 0.02**3


# -- the same map whatever runs it -------------------------------------------------------


@pytest.fixture(scope="module")
def cluster():
    """A local cluster of two worker processes, started by the test."""
    from robosim_cli.workspace.engine import quiet

    quiet()
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=50,
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
        ) as lc,
        Client(lc, set_as_default=False) as client,
    ):
        yield lc, client


def test_same_map_in_process_on_two_workers_and_on_a_cluster(tmp_path, cluster):
    lc, _ = cluster
    path = tmp_path / "planar.urdf"
    path.write_text(planar_urdf())
    common = [path, "--frame", "tip", "--samples", 3 * CHUNK + 123, "--voxel", 0.02, "--seed", 3]
    outputs = {}
    reports = {}
    for name, engine in [
        ("one", ["--workers", 1]),
        ("two", ["--workers", 2]),
        ("cluster", ["--scheduler", lc.scheduler_address]),
    ]:
        out = tmp_path / f"{name}.npy"
        result = run("workspace", *common, *engine, "-o", out, "--format", "json")
        assert_exit(result, 0)
        outputs[name] = out.read_bytes()
        reports[name] = result.stdout
    assert outputs["one"] == outputs["two"] == outputs["cluster"]
    assert reports["one"] == reports["two"] == reports["cluster"]
    other_seed = tmp_path / "other.npy"
    assert_exit(run("workspace", *common[:-1], 4, "--workers", 1, "-o", other_seed), 0)
    assert other_seed.read_bytes() != outputs["one"]


def test_a_killed_worker_changes_nothing(cluster):
    from robosim_cli.workspace.engine import run_cluster

    _, client = cluster
    urdf = bundled_robots()["ur5_robot"].read_text()
    # Small chunks, many tasks: a chunk's size is part of the spec, fixed for a run.
    spec = dataclasses.replace(spec_of(urdf, "tool0", 12 * 2**15, 0.05, seed=11), chunk=2**15)
    expected = run_local(spec)
    pids = client.run(os.getpid)
    killed = []

    def kill_one(done: int) -> None:
        if not killed:
            victim = next(iter(pids.values()))
            os.kill(victim, signal.SIGKILL)
            killed.append((victim, done))

    got = run_cluster(spec, client, kill_one)
    assert killed and killed[0][1] < spec.samples  # killed while work was left
    for a, b in zip(
        (got.keys, got.count, got.wsum, got.wmax, got.first, got.second, got.wn, got.cells.hi),
        (
            expected.keys,
            expected.count,
            expected.wsum,
            expected.wmax,
            expected.first,
            expected.second,
            expected.wn,
            expected.cells.hi,
        ),
    ):
        np.testing.assert_array_equal(a, b)
    assert got.samples == spec.samples
    deadline = time.monotonic() + CEILING
    while len(client.nthreads()) < 2 and time.monotonic() < deadline:
        time.sleep(0.2)  # the nanny restarts the worker, for the tests after this one
    assert killed[0][0] not in client.run(os.getpid).values()


def test_tree_is_the_same_whatever_the_order_of_completion():
    """The tree depends on the number of leaves only: pairs, then collapsing from the
    right, written out for seven leaves."""
    tree = TreeReducer(lambda a, b: f"({a} {b})")
    for leaf in "abcdefg":
        tree.push(leaf)
    assert tree.result() == "(((a b) (c d)) ((e f) g))"


# -- outputs ------------------------------------------------------------------------


def test_outputs_parse_back(tmp_path):
    path = tmp_path / "planar.urdf"
    path.write_text(planar_urdf(0.5, 0.3))
    common = [path, "--frame", "tip", "--samples", 20000, "--voxel", 0.05, "--workers", 1]
    npy, csv_path, ply = tmp_path / "w.npy", tmp_path / "w.csv", tmp_path / "w.ply"
    for out in (npy, csv_path, ply):
        assert_exit(run("workspace", *common, "-o", out), 0)
    table = np.load(npy)
    assert table.ndim == 2 and table.shape[1] == 6
    assert table[:, 3].sum() == 20000  # every sample in one voxel
    assert (table[:, 4] <= table[:, 5] + 1e-15).all()
    np.testing.assert_allclose(table[:, :3] / 0.05, np.rint(table[:, :3] / 0.05), atol=1e-9)
    rows = list(csv.reader(io.StringIO(csv_path.read_text())))
    assert rows[0] == ["x_m", "y_m", "z_m", "count", "manipulability_mean", "manipulability_max"]
    np.testing.assert_array_equal(np.array(rows[1:], float), table)
    text = ply.read_text().splitlines()
    end = text.index("end_header")
    assert text[0] == "ply" and text[1] == "format ascii 1.0"
    assert f"element vertex {len(table)}" in text[:end]
    props = [line.split()[-1] for line in text[:end] if line.startswith("property")]
    assert props[:6] == ["x", "y", "z", "red", "green", "blue"]
    body = np.array([line.split() for line in text[end + 1 :]], float)
    assert body.shape == (len(table), 9)
    np.testing.assert_array_equal(body[:, :3], table[:, :3])
    assert ((body[:, 3:6] >= 0) & (body[:, 3:6] <= 255)).all()
    best = np.argmax(table[:, 5])
    assert body[best, 3:6].tolist() != body[np.argmin(table[:, 5]), 3:6].tolist()


def test_render_has_four_non_blank_viewports(tmp_path):
    from PIL import Image

    png = tmp_path / "ws.png"
    result = run(
        "workspace",
        ROBOTS / "scara.lsp",
        "--frame",
        "tcp",
        "--samples",
        50000,
        "--workers",
        1,
        "--render",
        png,
    )
    assert_exit(result, 0)
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    assert image.shape == (400, 1600, 3)
    background = np.array([0xF6, 0xF7, 0xF9])
    for k in range(4):
        tile = image[80:390, k * 400 + 5 : (k + 1) * 400 - 5]
        drawn = (np.abs(tile - background).max(axis=2) > 30).mean()
        assert drawn > 0.05, (k, drawn)
        assert len(np.unique(tile.reshape(-1, 3), axis=0)) > 20


# -- errors -------------------------------------------------------------------------


def test_bad_input_is_a_clear_error(tmp_path):
    path = tmp_path / "planar.urdf"
    path.write_text(planar_urdf())
    cases = [
        (["--frame", "tpi"], 1, "unknown frame 'tpi' (did you mean 'tip'?)"),
        (["--frame", "tip", "--voxel", "0"], 1, "--voxel 0: the voxel size must be a positive"),
        (["--frame", "tip", "--samples", "0"], 1, "--samples 0: give at least one sample"),
        (["--frame", "tip", "--samples", "1.5"], 2, "not a whole number of samples"),
        (["--frame", "tip", "--samples", "1e100"], 2, "'--samples': '1e100': at most 1e+15"),
        (["--frame", "tip", "--joints", "j3"], 1, "unknown joint 'j3'"),
        (["--frame", "link1", "--joints", "j2"], 1, "joint 'j2' does not move frame 'link1'"),
        (["--frame", "tip", "-j", "j1=10"], 2, "joint 'j1' is sampled and also given with -j"),
        (["--frame", "tip", "--voxel", "1e-9"], 1, "choose a larger voxel"),
        (  # memory: every sample might get a voxel of its own
            ["--frame", "tip", "--voxel", "1e-5", "--samples", "30000000"],
            1,
            "the map could hold 3e+07 voxels (each sample in a voxel of its own), more than",
        ),
        (["--frame", "tip", "-o", tmp_path / "w.txt"], 2, "written as .npy, .csv or .ply"),
        (["--frame", "tip", "--workers", 2, "--scheduler", "tcp://127.0.0.1:1"], 2, "not both"),
        (["--frame", "tip", "--seed", "-1"], 2, "'--seed': -1 is not in the range 0<=x<="),
        (["--frame", "tip", "--seed", 2**63], 2, "'--seed'"),
        (["--frame", "tip", "--voxel", "1e103"], 2, "'--voxel': 1e103: give a voxel of 1e-09 to"),
        (["--frame", "tip", "--voxel", "1e-10"], 2, "'--voxel'"),
        (["--frame", "tip", "--workers", 4 * (os.cpu_count() or 1) + 1], 2, "at most"),
    ]
    for args, code, message in cases:
        result = run("workspace", path, *args)
        assert_exit(result, code)
        assert message in result.stderr, (args, result.stderr)


def ends(check) -> None:
    """Run check() in a thread: it must end within CEILING s, and pass. A hang then
    fails the test instead of stopping the run, and no test asserts on how fast a
    call ends (a busy machine is slow). check's own failure is reported by pytest
    as the thread's unhandled exception, and fails here."""
    import threading

    passed = threading.Event()

    def checked() -> None:
        check()
        passed.set()

    thread = threading.Thread(target=checked, daemon=True)
    thread.start()
    thread.join(CEILING)
    assert not thread.is_alive(), f"still running after {CEILING} s"
    assert passed.is_set(), "the check failed (its error is the thread's exception above)"


def test_an_unreachable_scheduler_is_an_error_not_a_wait(tmp_path):
    path = tmp_path / "planar.urdf"
    path.write_text(planar_urdf())

    def check() -> None:
        result = run("workspace", path, "--frame", "tip", "--scheduler", "tcp://127.0.0.1:9")
        assert_exit(result, 1)
        assert (
            "--scheduler tcp://127.0.0.1:9 is not a Dask scheduler (or did not answer within 5 s)"
            in (result.stderr)
        )

    ends(check)
    assert not list(tmp_path.glob("*.npy"))


@pytest.fixture
def listener():
    """A TCP server on 127.0.0.1 that answers every connection with `reply` (None: it
    accepts and never answers, as an HTTP server waiting for a request line does)."""
    import socket
    import threading

    servers = []

    def start(reply: bytes | None) -> str:
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        s.listen()
        servers.append(s)

        def serve():
            while True:
                try:
                    c, _ = s.accept()
                except OSError:
                    return
                if reply is not None:
                    try:
                        c.recv(65536)
                        c.sendall(reply)
                    except OSError:
                        pass
                    c.close()
                else:
                    servers.append(c)

        threading.Thread(target=serve, daemon=True).start()
        return f"tcp://127.0.0.1:{s.getsockname()[1]}"

    yield start
    for s in servers:
        s.close()


def test_a_server_that_is_not_a_scheduler_is_an_error(tmp_path, listener):
    from robosim_cli.errors import InputError
    from robosim_cli.workspace.engine import probe_scheduler

    path = tmp_path / "planar.urdf"
    path.write_text(planar_urdf())
    # An HTTP 400 answer read as a Dask frame header asks for exabytes (MemoryError).
    http400 = listener(
        b"HTTP/1.1 400 Bad Request\r\nconnection: close\r\ncontent-length: 0\r\n\r\n"
    )
    result = run("workspace", path, "--frame", "tip", "--samples", 10, "--scheduler", http400)
    assert_exit(result, 1)
    assert f"--scheduler {http400} is not a Dask scheduler" in result.stderr
    silent = listener(None)

    def check() -> None:  # a server that never answers: the probe gives up, and says so
        with pytest.raises(
            InputError, match="is not a Dask scheduler .or did not answer within 0.5"
        ):
            probe_scheduler(silent, timeout=0.5)

    ends(check)


def test_a_malformed_scheduler_address_is_a_usage_error(tmp_path):
    path = tmp_path / "planar.urdf"
    path.write_text(planar_urdf())
    for address in ["garbage", "", "tcp://", "tls://127.0.0.1:1", "ucx://127.0.0.1:1", "h:99999"]:
        result = run("workspace", path, "--frame", "tip", "--scheduler", address)
        assert_exit(result, 2)
        assert "--scheduler" in result.stderr, (address, result.stderr)


def test_a_scheduler_without_workers_is_an_error():
    from distributed import LocalCluster

    from robosim_cli.errors import InputError
    from robosim_cli.workspace.engine import quiet, remote_client

    quiet()
    notes = []
    with LocalCluster(n_workers=0, processes=False, dashboard_address=None) as lc:
        with pytest.raises(InputError, match="the scheduler has no workers"):
            with remote_client(lc.scheduler_address, worker_wait=0.5, on_wait=notes.append):
                pass
    assert notes and "waiting for a worker" in notes[0]


def test_other_commands_do_not_import_dask():
    code = "import sys, robosim_cli.cli.app; print('dask' in sys.modules, 'distributed' in sys.modules)"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert proc.stdout.split() == ["False", "False"]


def test_joints_restrict_the_samples_and_the_others_stay_at_their_values():
    args = ["panda", "--frame", "panda_hand", "--samples", 20000, "--workers", 1]
    sampled = ["--joints", "panda_joint1,panda_joint2,panda_joint4"]
    rep = report_of(*args, *sampled, "-j", "panda_joint6=90")
    assert list(rep["joints"]) == ["panda_joint1", "panda_joint2", "panda_joint4"]
    assert rep["held"] == {"panda_joint6": 90.0}
    assert rep["units"]["joints"]["panda_joint6"] == "deg"
    home = report_of(*args, *sampled)
    assert home["bbox"] != rep["bbox"]  # the held wrist changes where the hand gets to
    # The same reach whatever the held joints that do not move the hand's origin.
    assert report_of(*args, *sampled, "-j", "panda_joint7=45")["bbox"] == home["bbox"]


def test_the_sources_a_worker_is_checked_for_are_those_a_chunk_task_loads():
    """A fresh process that runs a chunk as a Dask worker does (the spec unpickled,
    chunk_map called) loads exactly engine.TASK_MODULES of robosim (besides the
    packages' __init__ files): a module left out could differ on a worker unseen."""
    import pickle

    from robosim_cli.workspace import engine

    spec = spec_of(MIXED_URDF, "tip", 1000, 0.05)  # with a mimic, a follower with limits
    assert spec.followers
    code = (
        "import pickle, sys\n"
        f"spec = pickle.loads({pickle.dumps(spec)!r})\n"
        "from robosim_cli.workspace.voxels import chunk_map\n"
        "chunk_map(spec, 0)\n"
        "for name, module in sorted(sys.modules.items()):\n"
        "    if name.startswith('robosim_cli') and not module.__file__.endswith('__init__.py'):\n"
        "        print(name)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=CEILING
    )
    assert proc.returncode == 0, proc.stderr
    # kinematics.loops is loaded only by chunks of a robot with closed loops
    # (kinematics/closing.py imports it then), which the list covers too
    only_loops = {"robosim_cli.kinematics.loops"}
    assert sorted(proc.stdout.split()) == sorted(set(engine.TASK_MODULES) - only_loops)
    assert only_loops <= set(engine.TASK_MODULES)


def test_workers_without_robosim_or_with_other_sources_are_an_error(monkeypatch):
    import cloudpickle
    from distributed import Client, LocalCluster

    from robosim_cli.errors import InputError
    from robosim_cli.workspace import engine as engine

    # The probe travels by value: it runs in a Python where robosim does not import.
    blob = cloudpickle.dumps(engine._probe())
    code = (
        "import sys, pickle; sys.modules['robosim_cli'] = None; "
        f"probe = pickle.loads({blob!r}); print(repr(probe({engine.TASK_MODULES!r})[0]), "
        f"probe({engine.TASK_MODULES!r})[1].split(':')[0])"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert proc.stdout.split() == ["None", "ModuleNotFoundError"]
    assert engine._probe()(engine.TASK_MODULES) == (engine.sources_digest(), "")

    engine.quiet()
    with (
        LocalCluster(n_workers=1, processes=False, dashboard_address=None) as lc,
        Client(lc, set_as_default=False) as client,
    ):
        engine.warm(client)
        monkeypatch.setattr(engine, "_probe", lambda: lambda names: (None, "ImportError: x"))
        with pytest.raises(InputError, match="install robosim .and its dependencies. where"):
            engine.warm(client)
        monkeypatch.setattr(engine, "_probe", lambda: lambda names: ("0" * 64, ""))
        with pytest.raises(InputError, match="runs another version of robosim"):
            engine.warm(client)


def test_joints_that_leave_the_origin_still_or_sit_outside_their_limits_are_errors(tmp_path):
    path = tmp_path / "planar.urdf"
    path.write_text(planar_urdf())
    # Turning j2 with the frame at j2's origin (link2) moves nothing: one point.
    result = run("workspace", path, "--frame", "link2", "--joints", "j2", "--workers", 1)
    assert_exit(result, 1)
    assert "its workspace is one point" in result.stderr
    limit = (
        '<joint name="j1" type="revolute"><limit lower="{}" upper="{}" effort="1" velocity="1"/>'
    )
    limited = planar_urdf().replace('<joint name="j1" type="continuous">', limit.format(0.5, 1))
    path.write_text(limited)
    args = ["--frame", "tip", "--joints", "j2", "--samples", 10, "--workers", 1]
    # j1, not sampled, stays at home: 0 brought within its limits, said once
    result = run("workspace", path, *args)
    assert_exit(result, 0)
    note = "note: j1's home 0 deg is outside its limits [28.64788976, 57.29577951] deg"
    assert result.stderr.count(note) == 1, result.stderr
    assert_exit(run("workspace", path, *args, "-j", "j1=40"), 0)
    # reversed limits: no value is within them, so its home is refused as -j's would be
    path.write_text(
        planar_urdf().replace('<joint name="j1" type="continuous">', limit.format(1, 0.5))
    )
    result = run("workspace", path, *args)
    assert_exit(result, 1)
    assert "j1 = 0 deg is outside its limits [57.29577951, 28.64788976] deg" in result.stderr
    assert "at home (not sampled; give it with -j)" in result.stderr


def test_samples_that_take_a_mimic_follower_beyond_its_limits_are_dropped(tmp_path):
    path = tmp_path / "mimic.urdf"
    limit = '<limit lower="{}" upper="{}" effort="1" velocity="1"/>'
    path.write_text(
        '<robot name="mm"><link name="base"/><link name="a"/><link name="b"/><link name="t"/>'
        '<joint name="q1" type="revolute"><parent link="base"/><child link="a"/>'
        f'<axis xyz="0 0 1"/>{limit.format(0, math.pi / 2)}</joint>'
        '<joint name="q2" type="revolute"><parent link="a"/><child link="b"/>'
        f'<origin xyz="1 0 0"/><axis xyz="0 0 1"/>{limit.format(-3, 3)}'
        '<mimic joint="q1" multiplier="2" offset="0"/></joint>'
        '<joint name="f" type="fixed"><parent link="b"/><child link="t"/>'
        '<origin xyz="1 0 0"/></joint></robot>'
    )
    n = 20000
    err: list[str] = []
    rep = report_of(path, "--frame", "t", "--samples", n, "--workers", 1, stderr=err)
    # q2 = 2 q1 stays within 3 rad while q1 <= 1.5 of its pi/2.
    p = (math.pi / 2 - 1.5) / (math.pi / 2)
    assert abs(rep["rejected"] / n - p) < 4 * math.sqrt(p * (1 - p) / n), rep["rejected"]
    # The same samples in process: the map holds the kept ones only.
    table = run_local(spec_of(path.read_text(), "t", n, 0.01))
    assert table.rejected == rep["rejected"] and table.samples == n - rep["rejected"]
    text = run("workspace", path, "--frame", "t", "--samples", n, "--workers", 1)
    assert f"{rep['rejected']} samples rejected: a mimic follower left its limits" in text.stdout
