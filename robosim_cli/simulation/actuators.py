"""The actuators of an MJCF: one per driven joint (a joint that moves, is no mimic
follower and is not passive: inside a closed loop, a joint no `<robosim:driven>`
names), named after the joint.

- position (the default): a servo, ctrl the joint's target in rad or m, ctrlrange the
  joint's limits, forcerange its effort. Its gains make each joint a critically
  damped second-order system of natural frequency w = 0.2 / timestep (100 rad/s at
  MuJoCo's default 2 ms): kp = I w^2, kv = 2 I w, with I the joint's inertia at home
  (the diagonal of MuJoCo's mass matrix at q = 0). w times the timestep stays 0.2,
  well inside the stability of MuJoCo's integrators (the model uses implicitfast,
  which treats the servo's damping implicitly).
- motor: ctrl a torque (N m) or force (N), ctrlrange the effort.
- velocity: ctrl a joint velocity (rad/s, m/s), ctrlrange the velocity limit, kv = I w.
- none: no actuators.
The gains are said in the file's comment.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..importing.reading import Joint, UrdfRobot

OMEGA_TIMES_STEP = 0.2  # the servo's natural frequency times the timestep
HINGE_UNITS = {"kp": "N m/rad", "kv": "N m s/rad", "i": "kg m^2", "tau": "torque in N m"}
SLIDE_UNITS = {"kp": "N/m", "kv": "N s/m", "i": "kg", "tau": "force in N"}


def driven(robot: UrdfRobot, passive: frozenset[str] = frozenset()) -> list[Joint]:
    """The joints an actuator drives: moving (not fixed, nor planar, floating or
    ball: no motor moves one), no mimic follower and not `passive` (a
    joint inside a closed loop that no `<robosim:driven>` names), in tree order."""
    order, stack = [], list(reversed(robot.children.get(robot.root, [])))
    while stack:
        child = stack.pop()
        j = robot.joints[child]
        moving = j.type not in ("fixed", "planar", "floating", "ball")  # no motor for these
        if moving and j.mimic is None and j.name not in passive:
            order.append(j)
        stack.extend(reversed(robot.children.get(child, [])))
    return order


def joint_inertias(spec: Any, joints: list[Joint]) -> dict[str, float]:
    """Each joint's inertia at q = 0 (kg m^2 or kg): the diagonal of the mass matrix of
    the model compiled so far."""
    import mujoco

    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    out = {}
    for j in joints:
        dof = model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j.name)]
        out[j.name] = float(full[dof, dof])
    return out


def add_actuators(
    spec: Any, robot: UrdfRobot, kind: str, timestep: float, passive: frozenset[str] = frozenset()
) -> list[str]:
    """The actuators of `kind` for the driven joints (none for a `passive` one); a line
    per actuator for the file's comment, saying its gains."""
    import mujoco

    joints = driven(robot, passive)
    if kind == "none" or not joints:
        return []
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    inertia = joint_inertias(spec, joints)
    omega = OMEGA_TIMES_STEP / timestep
    said = []
    for j in joints:
        lim = j.limit or {}
        effort, velocity = lim.get("effort", 0.0), lim.get("velocity", 0.0)
        a = spec.add_actuator(name=j.name, target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        i = inertia[j.name]
        u = SLIDE_UNITS if j.type == "prismatic" else HINGE_UNITS
        if kind == "position":
            kp, kv = i * omega**2, 2 * i * omega
            a.set_to_position(kp=kp, kv=kv)
            lo, hi = lim.get("lower", 0.0), lim.get("upper", 0.0)
            if j.type != "continuous" and lo < hi:  # a joint of no range has no limits
                a.ctrlrange = [lo, hi]
                a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            said.append(
                f"{j.name}: position servo kp={kp:.6g} {u['kp']} kv={kv:.6g} {u['kv']} "
                f"(I={i:.6g} {u['i']}, w={omega:g} rad/s)"
            )
        elif kind == "motor":
            a.set_to_motor()
            if effort > 0:
                a.ctrlrange = [-effort, effort]
                a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            said.append(f"{j.name}: motor, ctrl the {u['tau']}")
        else:
            kv = i * omega
            a.set_to_velocity(kv=kv)
            if velocity > 0:
                a.ctrlrange = [-velocity, velocity]
                a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            said.append(f"{j.name}: velocity servo kv={kv:.6g} {u['kv']} (I={i:.6g} {u['i']})")
        if effort > 0 and kind != "motor":
            a.forcerange = [-effort, effort]
            a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    return said
