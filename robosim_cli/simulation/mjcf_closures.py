"""Closed loops in the MJCF: each `<robosim:closure>` of the URDF (sources/urdf_closures,
read with located errors into UrdfRobot.loops) as sites and equality constraints, so
MuJoCo simulates the mechanism.

The tree's bodies are the URDF's links (a link whose joint is fixed is still a body of
its own, welded), so a closure's points, given in the two link frames, are sites on
those two bodies:

- `ball`: the sites NAME_parent and NAME_child, one `connect` NAME (site-based: the two
  sites' positions coincide);
- `revolute`: those two and NAME_parent_axis, NAME_child_axis, a distance d along the
  axis from them, and two connects, NAME and NAME_axis: two points on the axis held
  together leave the turn about it free (the pair says the axis twice, one equation
  more than a hinge needs, which MuJoCo's soft constraints take). The child's axis is
  the closure's; the parent's is R_parent(0)^T R_child(0) axis_child, the axis the
  child has at q = 0 (every joint 0, the drawn pose). d is 10 % of the loop's size (the
  farthest link origin of the loop from the closure's point, at q = 0), so the pair is
  on the mechanism's scale; at least 1 mm;
- `weld`: the two sites and a site-based `weld` NAME. With sites MuJoCo ignores relpose
  and makes the two site frames coincide, so the parent's site is turned to the
  orientation the child's frame has in it at q = 0: the pose kept is the drawn one.

Every closure equality is stiff, as a mimic is: solref (2 timesteps, damping ratio 1),
the smallest time constant MuJoCo keeps stable, and solimp (0.99, 0.999, 0.001, 0.5, 2).

Inside a loop (the joints on the tree path between a closure's two links) a joint is
passive unless a `<robosim:driven>` names it: a passive joint gets no actuator.

MuJoCo starts from qpos0, every joint 0: the drawn pose. When that pose does not close
a loop (a gap above 1e-9 m), the passive joints are solved (Gauss-Newton on the closure
equalities' residuals, MuJoCo's own Jacobians) and the closed pose is the keyframe
`home`; the comment says how far the drawn pose was open.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..importing.reading import UrdfRobot
from ..kinematics.transforms import rpy_matrix
from ..sources.urdf_closures import Closure, Closures
from .mjcf_geoms import quat

WORLD = "world"
OPEN_GAP = 1e-9  # m: a drawn pose farther open than this gets an assembled keyframe
AXIS_FRACTION, MIN_AXIS_LENGTH = 0.1, 1e-3  # the revolute pair's spacing: of the loop, m
CLOSURE_SOLIMP = [0.99, 0.999, 0.001, 0.5, 2.0]


@dataclass
class Loops:
    closures: Closures = field(default_factory=Closures)
    passive: frozenset[str] = frozenset()  # joints inside loops that are not driven
    gaps: dict[str, float] = field(default_factory=dict)  # closure -> gap at q = 0, m
    home: list[float] | None = None  # the assembled qpos (None: q = 0 is closed)
    residual: float = 0.0  # m, of `home`

    def comment(self) -> list[str]:
        if not self.closures:
            return []
        lines = [" Closed loops (robosim:closure), as equality constraints between sites:"]
        for c in self.closures.loops:
            kind = {"ball": "connect", "revolute": "two connects", "weld": "weld"}[c.type]
            lines.append(
                f"   {c.name} ({c.type}): {kind}, {c.parent} to {c.child};"
                f" open by {self.gaps[c.name]:.6g} m at q = 0"
            )
        if self.passive:
            lines.append(f" Passive (no actuator): {', '.join(sorted(self.passive))}.")
        if self.home is not None:
            lines.append(
                " qpos0 (every joint 0, the drawn pose) does not close the loops: keyframe"
                f" 'home' is the pose closed by robosim (residual {self.residual:.3g} m)."
            )
        return lines


def _chain(robot: UrdfRobot, link: str) -> list[str]:
    """The link and its ancestors, up to the root."""
    out = [link]
    while out[-1] in robot.joints:
        out.append(robot.joints[out[-1]].parent)
    return out


def loop_links(robot: UrdfRobot, c: Closure) -> list[str]:
    """The links of the closure's loop whose joints are in it: those on the tree path
    between its two links, below their common ancestor."""
    up, down = _chain(robot, c.parent), _chain(robot, c.child)
    common = next(link for link in down if link in up)
    return up[: up.index(common)] + down[: down.index(common)]


def passive_joints(robot: UrdfRobot, closures: Closures) -> frozenset[str]:
    names = set()
    for c in closures.loops:
        for link in loop_links(robot, c):
            j = robot.joints[link]
            if j.type != "fixed" and j.mimic is None and j.name not in closures.driven:
                names.add(j.name)
    return frozenset(names)


def _poses(robot: UrdfRobot) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Each link frame in the root's at q = 0: (rotation, origin)."""
    poses = {robot.root: (np.eye(3), np.zeros(3))}
    stack = list(robot.children.get(robot.root, []))
    while stack:
        child = stack.pop()
        j = robot.joints[child]
        r, p = poses[j.parent]
        poses[child] = (r @ rpy_matrix(*j.rpy), p + r @ np.asarray(j.xyz, dtype=float))
        stack.extend(robot.children.get(child, []))
    return poses


def add_closures(spec: Any, robot: UrdfRobot, closures: Closures, timestep: float) -> Loops:
    """The sites and equalities of every closure; the passive joints and the gaps."""
    import mujoco

    loops = Loops(closures, passive_joints(robot, closures))
    poses = _poses(robot)
    for c in closures.loops:
        (rp, pp), (rc, pc) = poses[c.parent], poses[c.child]
        at_parent, at_child = np.asarray(c.parent_xyz), np.asarray(c.child_xyz)
        a, b = pp + rp @ at_parent, pc + rc @ at_child
        loops.gaps[c.name] = float(np.linalg.norm(a - b))
        relative = rp.T @ rc  # the child frame's orientation in the parent's, at q = 0
        parent, child = _body(spec, c.parent), _body(spec, c.child)
        turn = quat(relative) if c.type == "weld" else [1.0, 0.0, 0.0, 0.0]
        parent.add_site(name=f"{c.name}_parent", pos=list(at_parent), quat=turn)
        child.add_site(name=f"{c.name}_child", pos=list(at_child))
        kind = mujoco.mjtEq.mjEQ_WELD if c.type == "weld" else mujoco.mjtEq.mjEQ_CONNECT
        pairs = [(c.name, f"{c.name}_parent", f"{c.name}_child")]
        if c.type == "revolute":
            d = _axis_length(b, [poses[link][1] for link in loop_links(robot, c)])
            axis = np.asarray(c.axis)
            parent.add_site(name=f"{c.name}_parent_axis", pos=list(at_parent + d * relative @ axis))
            child.add_site(name=f"{c.name}_child_axis", pos=list(at_child + d * axis))
            pairs.append((f"{c.name}_axis", f"{c.name}_parent_axis", f"{c.name}_child_axis"))
        for name, site1, site2 in pairs:
            eq = spec.add_equality(
                name=name, type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE, name1=site1, name2=site2
            )
            eq.solref = [2 * timestep, 1.0]
            eq.solimp = list(CLOSURE_SOLIMP)
    return loops


def _body(spec: Any, link: str) -> Any:
    return spec.worldbody if link == WORLD else spec.body(link)


def _axis_length(point: np.ndarray, origins: list[np.ndarray]) -> float:
    """10 % of the loop's size: the farthest of its link origins from the point."""
    size = max((float(np.linalg.norm(o - point)) for o in origins), default=0.0)
    return max(AXIS_FRACTION * size, MIN_AXIS_LENGTH)


def assemble(spec: Any, model: Any, loops: Loops) -> bool:
    """When q = 0 leaves a loop open, the passive joints solved to close it (from q = 0,
    so the mode drawn), as keyframe `home` (True: the spec has it); `loops.home` and
    `loops.residual` say it."""
    import mujoco

    if not loops.gaps or max(loops.gaps.values()) <= OPEN_GAP:
        return False
    names = {n for c in loops.closures.loops for n in (c.name, f"{c.name}_axis")}
    eqs = [i for i in range(model.neq) if model.eq(i).name in names]
    joints = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in sorted(loops.passive)]
    width = {mujoco.mjtJoint.mjJNT_BALL: 3, mujoco.mjtJoint.mjJNT_FREE: 6}
    dofs = [
        int(model.jnt_dofadr[j]) + k for j in joints for k in range(width.get(model.jnt_type[j], 1))
    ]
    data = mujoco.MjData(model)
    residual = np.inf
    for _ in range(100):
        mujoco.mj_forward(model, data)
        rows = [
            i
            for i in range(data.nefc)
            if data.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_EQUALITY and data.efc_id[i] in eqs
        ]
        r = data.efc_pos[rows]
        residual = float(np.abs(r).max()) if rows else 0.0
        if residual < 1e-13 or not dofs:
            break
        jac = _efc_jacobian(model, data)[np.ix_(rows, dofs)]
        step = np.zeros(model.nv)
        step[dofs] = np.linalg.lstsq(jac, -r, rcond=None)[0]
        mujoco.mj_integratePos(model, data.qpos, step, 1.0)  # a ball joint's quaternion too
    loops.home, loops.residual = [float(x) for x in data.qpos], residual
    spec.add_key(name="home", qpos=loops.home)
    return True


def _efc_jacobian(model: Any, data: Any) -> np.ndarray:
    """The constraint Jacobian as a dense (nefc, nv) array."""
    import mujoco

    if not mujoco.mj_isSparse(model):
        return data.efc_J.reshape(data.nefc, model.nv)
    dense = np.zeros((data.nefc, model.nv))
    for i in range(data.nefc):
        adr, n = data.efc_J_rowadr[i], data.efc_J_rownnz[i]
        dense[i, data.efc_J_colind[adr : adr + n]] = data.efc_J[adr : adr + n]
    return dense
