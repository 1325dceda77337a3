"""What a frame cannot match (ik.Freedom), in words: the messages of `robosim ik`
and of `robosim path` when a target asks for more than the frame's degrees of
freedom give. Numbers in user units (metres, degrees); rounding noise below
NOISE written as 0."""

from __future__ import annotations

import math

import numpy as np

from ..kinematics.transforms import matrix_rpy

LABELS = {"roll": "roll about x", "pitch": "pitch about y", "yaw": "yaw about z"}
NOISE = 1e-12  # a vector's components below this are written as 0


def _deg(rad: float) -> str:
    """Degrees as a user types them back: rounding noise off, exact to 1e-9 deg."""
    return f"{round(math.degrees(rad), 9) + 0.0:.12g}"


def _num(c: float) -> str:
    """A coordinate (%.6g), below NOISE as 0."""
    return f"{(0.0 if abs(c) < NOISE else float(c)) + 0.0:.6g}"


def _vector(v) -> str:
    """A point or a direction as "x y z", components below NOISE as 0."""
    return " ".join(_num(c) for c in v)


def _listed(names) -> str:
    names = [LABELS.get(n, n) for n in names]
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} and {names[-1]}"


def _has(frame: str, freedom, position_only: bool) -> str:
    """'tool has 4 degrees of freedom (x, y, z and yaw about z)'."""
    dof = freedom.position_dof if position_only else freedom.dof
    moves = _moves(freedom, position_only)
    what = ""
    if moves and len(moves) == dof:
        what = f" ({_listed(moves)})"
    elif moves:
        what = f" (at most {dof} of {_listed(moves)} at once)"
    who = f"the origin of {frame}" if position_only else frame
    return f"{who} has {dof} degree{'' if dof == 1 else 's'} of freedom{what}"


def _moves(freedom, position_only: bool):
    moves = freedom.moves()
    if moves is not None and position_only:
        moves = tuple(n for n in moves if n in ("x", "y", "z"))
    return moves


def about_z(freedom) -> bool:
    axes = freedom.turns_about
    return axes.shape[1] == 1 and abs(abs(float(axes[2, 0])) - 1) < 1e-9


def position_free(freedom) -> bool:
    """Whether --position-only can match every position within reach."""
    return freedom.position_dof == 3 and freedom.moves_along.shape[1] == 3


def kept(freedom, solver, target, noun: str = "target") -> list[str]:
    """What the frame always keeps and the target asks otherwise (all it keeps when
    target is None), in user units."""
    position, angle = (math.inf, math.inf) if target is None else freedom.mismatch(target)
    out = []
    if position > solver.tolerance:
        out = _kept_position(freedom, target, position, solver.tolerance, noun)
    if not solver.position_only and angle > solver.angle_tolerance:
        out.append(_kept_orientation(freedom, target, angle, noun))
    return out


def _kept_position(freedom, target, distance: float, tolerance: float, noun: str) -> list[str]:
    home = freedom.home.translation
    moves = freedom.moves()
    along = freedom.moves_along
    if moves is None:  # a line or a plane off the world axes (a point or all: on them)
        if along.shape[1] == 1:
            shape = f"line through ({_vector(home)}) m along ({_vector(along[:, 0])})"
        else:
            normal = np.cross(along[:, 0], along[:, 1])
            normal *= np.sign(normal[np.abs(normal).argmax()])  # its largest entry positive
            shape = f"plane through ({_vector(home)}) m with normal ({_vector(normal)})"
        off = "" if target is None else f", {distance:.3g} m from the {noun}"
        return [f"its origin stays on a {shape}{off}"]
    fixed = [i for i, name in enumerate(("x", "y", "z")) if name not in moves]
    if target is not None:  # only those that do not match (the largest, if none alone)
        gap = np.abs(target.translation - home)
        fixed = [i for i in fixed if gap[i] > tolerance] or [max(fixed, key=lambda i: gap[i])]
    out = []
    for i in fixed:
        theirs = "" if target is None else f" (the {noun}'s: {_num(target.translation[i])} m)"
        out.append(f"its {'xyz'[i]} is always {_num(home[i])} m{theirs}")
    return out


def _kept_orientation(freedom, target, angle: float, noun: str) -> str:
    r, p, y = matrix_rpy(freedom.home.rotation)
    theirs = [] if target is None else [_deg(a) for a in matrix_rpy(target.rotation)]
    if freedom.turns_about.shape[1] == 0:
        told = f" (the {noun}'s: {' '.join(theirs)} deg)" if theirs else ""
        return f"its roll, pitch and yaw are always {_deg(r)} {_deg(p)} {_deg(y)} deg{told}"
    if about_z(freedom):
        told = f" (the {noun}'s: {theirs[0]} and {theirs[1]} deg)" if theirs else ""
        return f"its roll and pitch are always {_deg(r)} and {_deg(p)} deg{told}"
    axis = _vector(freedom.turns_about[:, 0])
    off = f", and the {noun}'s orientation is {_deg(angle)} deg off" if theirs else ""
    return f"it turns about ({axis}) only{off}"


def instead(freedom, solver, batch: bool) -> str:
    """How to ask `robosim ik` for only what the frame can match ("" when there is
    no option)."""
    if solver.position_only:
        return ""
    r, p, y = (_deg(a) for a in matrix_rpy(freedom.home.rotation))
    ways = []
    free = freedom.dof + freedom.fixed(False) == 6  # what does change, changes freely
    if free and freedom.turns_about.shape[1] == 0:
        ways.append(f"roll,pitch,yaw columns of {r},{p},{y}" if batch else f'--rpy "{r} {p} {y}"')
        ways[-1] += " (degrees)"
    elif free and about_z(freedom):
        ways.append(f"roll,pitch columns of {r},{p}" if batch else f'--rpy "{r} {p} YAW"')
        ways[-1] += " (degrees, any yaw)"
    if position_free(freedom):
        ways.append("--position-only for the position alone")
    return f"; ask for only what it can match: {' or '.join(ways)}" if ways else ""


def cannot(frame: str, freedom, solver, target, noun: str = "target") -> str:
    """Why no configuration can match `target` (IkSolver.out_of_reach): 'tool has 4
    degrees of freedom (...) and the target asks for a pose it never takes: its roll
    and pitch are always 0 and 0 deg (the target's: 10 and 20 deg)'. With target
    None (a batch's rows), all it keeps, and `noun` in the plural."""
    what = "position" if solver.position_only else "pose"
    if target is None:
        asks = f"its {noun}s ask for {what}s it never takes"
    else:
        asks = f"the {noun} asks for a {what} it never takes"
    reasons = "; ".join(kept(freedom, solver, target, noun))
    return f"{_has(frame, freedom, solver.position_only)} and {asks}: {reasons}"


def too_few(frame: str, freedom, position_only: bool) -> str:
    """After a failed search: the frame's degrees of freedom when they are fewer
    than what the target asks it to change (the numbers it keeps match, else the
    target was refused), and what never changes does not account for them."""
    asked = 3 if position_only else 6
    dof = freedom.position_dof if position_only else freedom.dof
    fixed = freedom.fixed(position_only)
    if dof >= asked - fixed:
        return ""
    wanted = asked - fixed
    moves = _moves(freedom, position_only)
    listed = f"{_listed(moves)}; " if moves and len(moves) == wanted else ""
    others = "the other matches" if fixed == 1 else f"the {fixed} others match"
    why = f" ({listed}{others} what {frame} keeps)" if fixed else ""
    hint = ""
    if not position_only and position_free(freedom):
        hint = " (--position-only solves for the position alone)"
    return (
        f"; {_has(frame, freedom, position_only)} and the target asks for {wanted}{why}, "
        f"so most such targets are out of its reach{hint}"
    )


def residual_text(
    position_error: float, angle_error: float | None = None, unit: str = "deg"
) -> str:
    """How far a solve stayed from its target, as ik and path say it: 'position error
    0.0123 m, angle error 1.5 deg' (`angle_error` in `unit`; None: position only)."""
    text = f"position error {position_error:.3g} m"
    if angle_error is not None:
        text += f", angle error {angle_error:.3g} {unit}"
    return text
