"""`robosim sim`'s pictures: an animated GLB of the motion (drawing/path_scene.py, as
`robosim path --glb` makes it) and a figure of the joints' errors and torques over
time (matplotlib, with units)."""

from __future__ import annotations

import io
import math

import numpy as np

from ..kinematics.layer import Kinematics, set_q
from ..simulation.sim import Run
from ..sources.source import RobotSource
from .sim_report import units

MAX_FRAMES = 2000  # keyframes of the animation at most (a 10 s run at 1 ms has 10,001 steps)


def _configurations(run: Run, kin: Kinematics, rows: np.ndarray) -> list[np.ndarray]:
    """Pinocchio's q at the recorded steps `rows`."""
    index = {n: k for k, n in enumerate(run.joints)}
    out = []
    for r in rows:
        q = kin.home().copy()
        for j in kin.joints:
            k = index.get(j.name)
            if k is not None and j.kind != "other":
                set_q(q, j, run.q[r, k])
        out.append(q)
    return out


def animation(run: Run, kin: Kinematics, src: RobotSource) -> bytes:
    """A GLB of the links moving as simulated, their origin's path traced."""
    from ..drawing.geometry import link_geometry
    from ..drawing.path_scene import path_gltf

    rows = np.unique(np.linspace(0, len(run.t) - 1, min(len(run.t), MAX_FRAMES)).astype(int))
    links = link_geometry(src, 24, lambda text: None)
    names = [g.name for g in links]
    ids = [kin.frame_id(n) for n in names]
    poses = [dict(zip(names, kin.poses(q, ids))) for q in _configurations(run, kin, rows)]
    last = names[-1]
    trace = np.array([p[last][:3, 3] for p in poses])
    return path_gltf(links, poses, run.t[rows], trace, "sim")


def figure(run: Run) -> bytes:
    """Two panels over time: each joint's difference from its reference (deg or mm)
    and its torque (N m or N), its effort limit dashed."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 6), dpi=100)
    err_ax, tau_ax = fig.subplots(2, 1, sharex=True)
    for k, (name, kind) in enumerate(zip(run.joints, run.kinds)):
        _, _, torque_unit, to_err = units(kind)
        if run.q_ref is not None and not np.all(np.isnan(run.q_ref[:, k])):
            err_ax.plot(run.t, (run.q[:, k] - run.q_ref[:, k]) * to_err, label=name)
        line = tau_ax.plot(run.t, run.tau[:, k], label=f"{name} [{torque_unit}]")[0]
        effort = run.efforts.get(name)
        if effort is not None and math.isfinite(effort):
            for sign in (1, -1):
                tau_ax.axhline(sign * effort, color=line.get_color(), linestyle="--", linewidth=0.8)
    err_ax.set_ylabel("error [deg, mm for prismatic]")
    tau_ax.set_ylabel("torque [N m, N for prismatic]")
    tau_ax.set_xlabel("t [s]")
    for ax in (err_ax, tau_ax):
        ax.grid(True, alpha=0.3)
    if run.joints:
        tau_ax.legend(fontsize=7, ncol=3, loc="upper right")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    return buf.getvalue()
