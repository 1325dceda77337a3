"""`robosim dyn`: mass, centre of mass, gravity torques and the mass matrix at a pose."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from .layer import Kinematics

GRAVITY = np.array([0.0, 0.0, -9.81])


def dynamics_report(
    kin: Kinematics,
    q: np.ndarray,
    degrees: bool = True,
    given: Mapping[str, float] | None = None,
) -> dict:
    """Pinocchio's generalized gravity g(q) (the torque that holds the pose, gravity
    -9.81 along world z) and joint-space mass matrix M(q), with the pose's joint
    values (`given` ones as given) and the units of everything. With closed loops,
    of the independent coordinates only (passive joints and mimics left out):
    S^T g and S^T M S, S the velocity map that keeps the loops closed (the
    null-space projection, Closing.velocity_map), so each torque is what that
    driven joint alone must apply to hold the pose."""
    model, data = kin.model, kin.data
    model.gravity.linear = GRAVITY
    tau = pin.computeGeneralizedGravity(model, data, q)
    mass_matrix = pin.crba(model, data, q)
    mass_matrix = np.triu(mass_matrix) + np.triu(mass_matrix, 1).T  # crba fills the upper half
    mass, com = total_mass_and_com(kin, q)
    names = kin.velocity_names()
    if kin.loops is not None:  # the driven coordinates' dynamics, the loops kept closed
        s, names = kin.loops.velocity_map(q)
        tau, mass_matrix = s.T @ tau, s.T @ mass_matrix @ s
    report = report_units(kin, degrees)  # a torque's unit for each joint reported
    report["gravity_torque"] = {n: report["gravity_torque"][n] for n in names}
    return {
        "units": report,
        "values": kin.user_values(q, degrees, given),
        "gravity": [float(g) for g in GRAVITY],
        "mass": mass,
        "com": None if com is None else [float(c) for c in com],
        "joints": names,
        "gravity_torque": {n: float(t) for n, t in zip(names, tau)},
        "mass_matrix": [[float(v) for v in row] for row in mass_matrix],
        "moves_no_mass": moves_no_mass(kin),
    }


def total_mass_and_com(kin: Kinematics, q: np.ndarray) -> tuple[float, np.ndarray | None]:
    """Every link's mass, the fixed base's too (Pinocchio keeps it on the universe
    joint, which computeTotalMass and centerOfMass leave out), and their centre;
    None for a robot without mass, which has no centre."""
    model, data = kin.model, kin.data
    pin.forwardKinematics(model, data, q)
    masses = np.array([model.inertias[i].mass for i in range(model.njoints)])
    centres = np.array([data.oMi[i].act(model.inertias[i].lever) for i in range(model.njoints)])
    mass = float(masses.sum())
    return mass, (masses @ centres) / mass if mass > 0 else None


def moves_no_mass(kin: Kinematics) -> list[str]:
    """The joints that move no mass: nothing below them has any (URDF links without
    <inertial>), so their gravity torque and their row of M(q) are 0."""
    model = kin.model
    return [
        j.name
        for j in kin.joints
        if sum(model.inertias[k].mass for k in model.subtrees[model.getJointId(j.name)]) == 0
    ]


def units(kin: Kinematics) -> dict[str, str]:
    """The unit of each generalized force: a torque (N·m) for a coordinate that
    turns (revolute and continuous joints, the rotations of floating and planar
    ones), a force (N) for one that slides (prismatic joints, their translations)."""
    from .joint_list import velocity_kinds

    unit = ["N·m" if k == "rotation" else "N" for k in velocity_kinds(kin)]
    return dict(zip(kin.velocity_names(), unit))


MASS_MATRIX_UNITS = (
    "kg·m² between rotational coordinates (revolute, continuous), kg between "
    "translational ones (prismatic; a floating or planar joint's x y z), kg·m between "
    "one of each"
)


def report_units(kin: Kinematics, degrees: bool) -> dict:
    """The units of a dynamics report, as its JSON carries them."""
    return {
        "values": {j.name: j.unit(degrees) for j in kin.joints if j.kind != "other"},
        "mass": "kg",
        "com": "m (world); null for a robot without mass",
        "gravity": "m/s² (world)",
        "gravity_torque": units(kin),
        "mass_matrix": MASS_MATRIX_UNITS,
    }
