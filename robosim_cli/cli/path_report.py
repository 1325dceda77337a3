"""`robosim path`'s reports: the motion as a table (CSV, .npy), the animated robot
(GLB/glTF) and the figure (PNG) it writes, the summary printed after the motion, and
what each written file holds."""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..kinematics.transforms import quaternions
from ..numbers import num
from .boundary import warn

if TYPE_CHECKING:
    from ..kinematics.layer import Kinematics
    from ..motion.collision import CollisionScene
    from ..motion.path_checks import Report
    from ..motion.paths import Motion, Settings


def settable_columns(kin: Kinematics, motion: Motion) -> list[int]:
    """The columns of `motion.values` the outputs hold: the settable joints (drivers;
    mimics follow them), in `robosim joints` order."""
    index = {j.name: k for k, j in enumerate(motion.joints)}
    return [index[j.name] for j in kin.settable]


def path_table(kin: Kinematics, motion: Motion) -> np.ndarray:
    """(N, 1 + J + 7): t (s), the settable joints (SI), x y z, qx qy qz qw."""
    cols = settable_columns(kin, motion)
    quat = quaternions(motion.poses[:, :3, :3])
    return np.hstack([motion.t[:, None], motion.values[:, cols], motion.poses[:, :3, 3], quat])


def path_header(kin: Kinematics, degrees: bool) -> list[str]:
    joints = [f"{j.name} [{j.unit(degrees)}]" for j in kin.settable]
    # "frame ..." keeps the pose's columns apart from joints named x, y, z or qx
    pose = ["frame x [m]", "frame y [m]", "frame z [m]", *(f"frame q{c}" for c in "xyzw")]
    return ["t [s]", *joints, *pose]


def path_csv_text(kin: Kinematics, motion: Motion, degrees: bool) -> str:
    """One row per sample: t, every settable joint in user units (continuous ones
    unwrapped along the path), the frame's x y z and quaternion (x y z w, w >= 0);
    each unit in the header; numbers that read back to the same double (angles in
    degrees as the shortest decimal that converts back to the same radians)."""
    table = path_table(kin, motion).tolist()
    joints = kin.settable
    body = io.StringIO()
    body.write(",".join(path_header(kin, degrees)) + "\n")
    for row in table:
        values = [j.user_value(si, degrees) for j, si in zip(joints, row[1 : 1 + len(joints)])]
        cells = [row[0], *values, *row[1 + len(joints) :]]
        body.write(",".join(num(x) for x in cells) + "\n")
    return body.getvalue()


def path_npy_bytes(kin: Kinematics, motion: Motion) -> bytes:
    """The table as .npy (SI: seconds, radians, metres)."""
    buf = io.BytesIO()
    np.save(buf, path_table(kin, motion))
    return buf.getvalue()


def written_text(
    out: Path, kin: Kinematics, motion: Motion, degrees: bool, world: str | None
) -> str:
    """What the file `out` holds, for its `wrote OUT: ...` line."""
    n = len(motion.q)
    suffix = out.suffix.lower()
    joints = len(kin.settable)
    if suffix == ".csv":
        unit = "degrees" if degrees else "radians"
        return (
            f"{n} samples: t (s), {joints} joints ({unit}, metres), frame x y z (m) and quaternion"
        )
    if suffix == ".npy":
        return (
            f"{n} x {1 + joints + 7} array: t (s), {joints} joints in `robosim joints` order "
            "(rad, m), frame x y z (m), qx qy qz qw"
        )
    if suffix == ".png":
        return "start and end, 4 viewports each, with the frame's trace" + (
            "" if world is None else f" and the obstacles of {world}"
        )
    return f"{n} keyframes over {float(motion.t[-1]):.4g} s, the frame's trace as a line strip" + (
        "" if world is None else f", the obstacles of {world} under node 'obstacles'"
    )


def summary(motion: Motion, settings: Settings, report: Report, scene: CollisionScene) -> str:
    """The table of waypoints (the sample and time each is reached at) and a line
    on the motion and its checks."""
    rows = [("start", 0, 0.0)]
    for seg in motion.segments:
        rows.append((seg.waypoint.label, seg.stop, float(motion.t[seg.stop])))
    w = max(len(r[0]) for r in rows)
    lines = [f"{'waypoint':<{w}}  {'sample':>6}  {'t (s)':>9}"]
    for label, sample, t in rows:
        lines.append(f"{label:<{w}}  {sample:>6}  {t:>9.4f}")
    checked = f"{scene.geometry.ngeoms} collision object(s), {scene.pair_count} pair(s) checked"
    verdict = (
        "every check passed"
        if report.ok
        else f"{len(report.findings)} kind(s) of violation (warnings above)"
    )
    lines.append(
        f"(frame {motion.frame}: {len(motion.q)} samples, {float(motion.t[-1]):.4g} s at "
        f"{settings.speed:g} times the velocity limits, step {settings.step:.4g} m; "
        f"{checked}; {verdict})"
    )
    return "\n".join(lines)


def path_files(
    src, kin, world_scene, motion: Motion, degrees: bool, files_out: list[Path], figure: Path | None
) -> tuple[dict[Path, bytes], str | None]:
    """The bytes of every file to write (-o, --render), and the CSV text when one
    was made; `world_scene` is the obstacles' (kin, source) with --world."""
    files: dict[Path, bytes] = {}
    drawn: list = []  # the link geometry, read once for the GLB and the figure
    drawn_world: list = []  # the obstacles', the same
    csv_text = None
    for out in files_out:
        suffix = out.suffix.lower()
        if suffix == ".csv":
            csv_text = csv_text or path_csv_text(kin, motion, degrees)
            files[out] = csv_text.encode()
        elif suffix == ".npy":
            files[out] = path_npy_bytes(kin, motion)
        else:
            obstacles = _obstacles(world_scene, drawn_world)
            files[out] = _glb(src, kin, motion, suffix, _links(src, drawn), obstacles)
    if figure is not None:
        obstacles = _obstacles(world_scene, drawn_world)
        files[figure] = _figure(src, kin, motion, _links(src, drawn), obstacles)
    return files, csv_text


def _links(src, drawn: list) -> list:
    """The link geometry (visuals) of the source, read at the first call."""
    from ..drawing.geometry import DEFAULT_SECTIONS, link_geometry

    if not drawn:
        drawn.append(link_geometry(src, DEFAULT_SECTIONS, warn))
    return drawn[0]


def _obstacles(world_scene, drawn: list):
    """The obstacles' collision geometry and world poses (their home, as the
    collision checks place them), read at the first call; None without --world."""
    if world_scene is None:
        return None
    if not drawn:
        from ..drawing.geometry import DEFAULT_SECTIONS, link_geometry
        from ..drawing.selection import link_poses, select

        wkin, wsrc = world_scene
        q = wkin.configuration({}, limits=False)
        geometry = link_geometry(wsrc, DEFAULT_SECTIONS, warn, collision=True)
        drawn.append((geometry, link_poses(wkin, q, select(wsrc, wkin, None, None))))
    return drawn[0]


def _glb(src, kin, motion, suffix: str, links, obstacles) -> bytes:
    from ..drawing.path_scene import path_gltf
    from ..drawing.selection import link_poses, select

    sel = select(src, kin, None, None)
    poses = [link_poses(kin, q, sel) for q in motion.q]
    trace = motion.poses[:, :3, 3]
    name = f"path of {motion.frame}"
    return path_gltf(links, poses, motion.t, trace, name, suffix == ".glb", obstacles)


def _figure(src, kin, motion, links, obstacles) -> bytes:
    from ..drawing.path_scene import path_figure
    from ..drawing.selection import check_not_empty, link_poses, select

    sel = select(src, kin, None, None)
    check_not_empty(links, sel)
    end = float(motion.t[-1])
    rows = [
        ("start (t=0 s)", link_poses(kin, motion.q[0], sel)),
        (f"end (t={end:.4g} s)", link_poses(kin, motion.q[-1], sel)),
    ]
    title = f"{src.name}: path of {motion.frame}"
    return path_figure(links, rows, motion.poses[:, :3, 3], title, obstacles)
