"""Where an MJCF's robot starts: no two of its links colliding at home, and with
`--floating --scene` resting on the floor (build_mjcf calls these after compiling
the spec once, then compiles it again)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import mujoco

TOUCH = 1e-4  # geoms closer than this fraction of the model's extent touch (as in path)


def exclude_home_contacts(spec: mujoco.MjSpec, model: Any) -> list[tuple[str, str]]:
    """Excluded: the pairs of bodies whose collision geoms touch at home (every joint at
    0, brought within its range), as `robosim path` leaves such pairs out (and MoveIt
    an SRDF's): URDF collision meshes often overlap where two links nest (panda's link5
    and link7, its hand and link5), and MuJoCo would push them apart at every step,
    against the motors. Geoms closer than TOUCH of the model's extent count as touching
    (flat faces at distance 0, a closed loop's two bars stacked at their pin, make no
    contact at home but do one step later). The pairs, by body name."""
    import mujoco

    data = mujoco.MjData(model)
    for j in range(model.njnt):
        if model.jnt_limited[j]:
            a = model.jnt_qposadr[j]
            data.qpos[a] = np.clip(data.qpos[a], *model.jnt_range[j])
    margins = model.geom_margin.copy()
    model.geom_margin[:] = np.maximum(margins, TOUCH * model.stat.extent)
    try:
        mujoco.mj_forward(model, data)
    finally:
        model.geom_margin[:] = margins
    pairs: list[tuple[str, str]] = []
    for c in data.contact[: data.ncon]:
        b1, b2 = (int(model.geom_bodyid[g]) for g in (c.geom1, c.geom2))
        if b1 == 0 or b2 == 0:  # the floor (--scene) or the world's own geoms
            continue
        pair = (model.body(b1).name, model.body(b2).name)
        if pair not in pairs:
            pairs.append(pair)
            spec.add_exclude(bodyname1=pair[0], bodyname2=pair[1])
    return pairs


def on_floor(spec: mujoco.MjSpec, model: Any, root: str) -> float:
    """Lift the free root so that the lowest point of its collision geoms, with every
    joint at 0 (MuJoCo's qpos0), is on the floor (z = 0): the robot starts resting
    on it, not inside it. The lift, m (negative: lowered onto it)."""
    import mujoco

    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    lowest = lowest_collision_point(model, data)
    if lowest is None:
        return 0.0
    body = spec.body(root)
    body.pos = [body.pos[0], body.pos[1], body.pos[2] - lowest]
    return -lowest


def lowest_collision_point(model: Any, data: Any) -> float | None:
    """The lowest z (m) of the geoms that collide, other than planes, at `data`'s pose
    (after mj_kinematics): each shape's support point downwards."""
    import mujoco

    t = mujoco.mjtGeom
    low = None
    for g in range(model.ngeom):
        kind = model.geom_type[g]
        if kind == t.mjGEOM_PLANE or not (model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        z, rz, size = data.geom_xpos[g][2], data.geom_xmat[g].reshape(3, 3)[2], model.geom_size[g]
        if kind == t.mjGEOM_MESH:
            adr, n = (
                model.mesh_vertadr[model.geom_dataid[g]],
                model.mesh_vertnum[model.geom_dataid[g]],
            )
            depth = -float((model.mesh_vert[adr : adr + n] @ rz).min())
        elif kind == t.mjGEOM_SPHERE:
            depth = size[0]
        elif kind in (t.mjGEOM_CYLINDER, t.mjGEOM_CAPSULE):
            side = np.sqrt(max(0.0, 1.0 - rz[2] ** 2))
            cap = size[0] if kind == t.mjGEOM_CAPSULE else size[0] * side
            depth = abs(rz[2]) * size[1] + cap
        elif kind == t.mjGEOM_ELLIPSOID:
            depth = float(np.linalg.norm(rz * size))
        else:  # a box
            depth = float(np.abs(rz) @ size)
        low = z - depth if low is None else min(low, z - depth)
    return low
