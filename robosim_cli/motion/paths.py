"""Checked paths (`robosim path`): waypoints to a sampled, timed motion, and its checks.

Waypoints, in order, from a start configuration:

- Cartesian (`--via "x y z [r p y]"`): the frame moves along the straight line
  from where it is to (x, y, z); its orientation turns by slerp (the shortest
  rotation, at a constant rate) to (r, p, y), or is left free when the
  waypoint gives none (position-only IK). The line is sampled every `step`
  length units (a rotation counts as its angle times the robot's size), and
  each sample is solved by IK seeded from the sample before it, so a smooth
  line gives a smooth joint sequence; to within a tenth of the step (IK's
  own tolerances at most), so that no two samples share a pose or a time.
- Joint space (`--via-joints "a=..,b=.."`): every given joint moves linearly in
  its value (a continuous joint the way the values say, never wrapped); the
  others keep theirs. Sampled so that no point of the robot moves much more
  than `step` between samples (an angle counts as the angle times the size).

Time: between two samples, every joint moves at a constant rate, and the
slowest joint of the interval runs at its velocity limit (the URDF's
`<limit velocity>`, a program's `(velocity V)`) times `speed`: dt = max over
joints of |dq_i| / (v_i * speed). A joint whose limit is 0, or that has none
(Pinocchio's infinite limit: a URDF joint without <limit>), is timed at 1 (rad
or length unit) per second and flagged by the velocity check.

Checks (each gives the time and sample of every violation; `first_violation`
orders them by time): joint limits at every sample (the passive joints of
closed loops too); closure (every loop closed, within CLOSED, at every sample:
joint-space segments close each sample by continuation from the one before,
Cartesian ones by IK, which keeps the loops closed); velocity limits over every
interval (finite differences); jumps (a joint moving more than `max_jump` rad,
or a prismatic joint more than `max_slide`, between two samples: an IK branch
flip); deviation of the frame from the straight line, at every sample of a
Cartesian segment and halfway between samples (the controller moves q
linearly between them); self-collisions and collisions with obstacles
(motion/collision.py) over the whole motion, between the samples too
(motion/sweep.py): the first contact at its time, q (and so the time)
linear between the two samples around it.

Units: SI inside (radians, length units, seconds); messages in the user's
units (degrees unless told otherwise).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..errors import InputError
from ..kinematics.layer import JointInfo, Kinematics, set_q
from ..numbers import num

if TYPE_CHECKING:
    pass

ZERO_LIMIT_RATE = 1.0  # rad/s or length units/s for a joint whose velocity limit is 0
VELOCITY_SLACK = 1e-9  # relative: rounding of dt, not a violation
DEFAULT_STEP_FRACTION = 100  # --step defaults to the robot's size / this
DEFAULT_TOLERANCE_FRACTION = 1000  # --tolerance defaults to the size / this
DEFAULT_MAX_JUMP_DEG = 10.0
SLIDE_STEPS = 10  # a prismatic joint jumps when it moves more than this many steps at once
IK_TOLERANCE = 1e-6  # length units: IK's default (`robosim ik`), or a tenth of a smaller step
IK_ANGLE_TOLERANCE = 1e-5  # rad: the same for the orientation
IK_STEP_SHARE = 0.1  # each sample is solved to within this share of the step
MIN_STEP_OF_SIZE = 1e-12  # doubles resolve a pose to about 1e-15 of the robot's size
MAX_SAMPLES = 1_000_000  # a path longer than this is a mistake (a tiny --step)

KINDS = (
    "joint limit",
    "velocity limit",
    "jump",
    "deviation",
    "closure",
    "self-collision",
    "collision",
)


class PathError(InputError):
    """A path that cannot be made (no IK solution on the way, too many samples)."""


# -- inputs -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Waypoint:
    """One waypoint: Cartesian (position, and a rotation unless position only) or
    joint space (joint values, SI). `label` names it for messages."""

    label: str
    position: np.ndarray | None = None  # (3,) length units
    rotation: np.ndarray | None = None  # (3, 3), None: the orientation is free
    joints: dict[str, float] | None = None  # SI values of settable joints

    @property
    def cartesian(self) -> bool:
        return self.joints is None


@dataclass(frozen=True)
class Settings:
    step: float  # length units between samples
    size: float  # the robot's size, length units (a rotation counts as angle * size)
    speed: float  # (0, 1]: fraction of every velocity limit
    tolerance: float  # length units: deviation allowed from a straight line
    max_jump: float  # rad: an angular joint's largest change between samples
    max_slide: float  # length units: a prismatic joint's largest change between samples
    ik_tolerance: float = IK_TOLERANCE  # length units: how close IK puts each sample
    ik_angle_tolerance: float = IK_ANGLE_TOLERANCE  # rad


def _count(length: float, step: float) -> int:
    """Samples over `length` at `step`: at least one for any length > 0, so a
    waypoint is never dropped however large the step."""
    if not length > 0:
        return 0
    return max(1, math.ceil(length / step - 1e-9))


def robot_size(kin: Kinematics) -> float:
    """The diagonal of the box around every frame origin at home (length units); 1
    for a robot whose frames all sit at one point."""
    q = kin.home()
    data = kin.model.createData()
    pin.framesForwardKinematics(kin.model, data, q)
    points = np.array([m.translation for m in data.oMf])
    size = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    return size if size > 1e-12 else 1.0


def default_settings(
    kin: Kinematics,
    step: float | None = None,
    speed: float = 1.0,
    tolerance: float | None = None,
    max_jump: float | None = None,
) -> Settings:
    """The path's settings; IK solves each sample to within a tenth of the step
    (so that two samples never share a pose, nor a time), IK's own tolerances at
    most. A step below what doubles resolve on a robot of this size is an error."""
    size = robot_size(kin)
    step = step if step is not None else size / DEFAULT_STEP_FRACTION
    if step < MIN_STEP_OF_SIZE * size:
        raise PathError(
            f"--step {num(step)} is below what IK resolves on this robot (its size is "
            f"{size:.4g} m): give at least {MIN_STEP_OF_SIZE * size:.3g}"
        )
    return Settings(
        step=step,
        size=size,
        speed=speed,
        tolerance=tolerance if tolerance is not None else size / DEFAULT_TOLERANCE_FRACTION,
        max_jump=max_jump if max_jump is not None else math.radians(DEFAULT_MAX_JUMP_DEG),
        max_slide=SLIDE_STEPS * step,
        ik_tolerance=min(IK_TOLERANCE, IK_STEP_SHARE * step),
        ik_angle_tolerance=min(IK_ANGLE_TOLERANCE, IK_STEP_SHARE * step / size),
    )


# -- the motion -------------------------------------------------------------------------


@dataclass(frozen=True)
class Segment:
    """The samples from one waypoint to the next: start (the sample it leaves
    from) .. stop (its last sample, the waypoint), inclusive."""

    waypoint: Waypoint
    start: int
    stop: int
    line: tuple[np.ndarray, np.ndarray] | None  # a Cartesian segment's straight line


@dataclass
class Motion:
    frame: str
    q: np.ndarray  # (N, nq) Pinocchio configurations, mimics applied
    values: np.ndarray  # (N, J) every 1-dof joint's SI value, continuous ones unwrapped
    joints: list[JointInfo]  # the columns of `values`
    t: np.ndarray  # (N,) seconds
    poses: np.ndarray  # (N, 4, 4) the frame's world pose
    segments: list[Segment]

    def segment_of(self, sample: int) -> Segment | None:
        """The segment that arrives at `sample` (None for the start)."""
        for s in self.segments:
            if s.start < sample <= s.stop:
                return s
        return None


def one_dof(kin: Kinematics) -> list[JointInfo]:
    return [j for j in kin.joints if j.kind != "other"]


def _values(q: np.ndarray, joints: Sequence[JointInfo], previous: np.ndarray | None) -> np.ndarray:
    """The joints' SI values in q; continuous angles unwrapped next to `previous`."""
    out = np.empty(len(joints))
    for k, j in enumerate(joints):
        if j.kind == "continuous":
            a = math.atan2(q[j.idx_q + 1], q[j.idx_q])
            if previous is not None:
                a = previous[k] + math.remainder(a - previous[k], 2 * math.pi)
            out[k] = a
        else:
            out[k] = q[j.idx_q]
    return out


class _Planner:
    def __init__(
        self,
        kin: Kinematics,
        frame_id: int,
        settings: Settings,
        degrees: bool,
        solver_factory: Callable[[bool], object] | None,
    ) -> None:
        self.kin, self.frame_id, self.settings, self.degrees = kin, frame_id, settings, degrees
        self.joints = one_dof(kin)
        self.column = {j.name: k for k, j in enumerate(self.joints)}
        self.data = kin.model.createData()
        self.qs: list[np.ndarray] = []
        self.values: list[np.ndarray] = []
        self.segments: list[Segment] = []
        self._solvers: dict[bool, object] = {}
        self._factory = solver_factory

    def solver(self, position_only: bool):
        if position_only not in self._solvers:
            if self._factory is not None:
                self._solvers[position_only] = self._factory(position_only)
            else:
                from .ik import IkSolver

                self._solvers[position_only] = IkSolver(
                    self.kin,
                    self.frame_id,
                    position_only=position_only,
                    tolerance=self.settings.ik_tolerance,
                    angle_tolerance=self.settings.ik_angle_tolerance,
                    closest=True,  # a waypoint out of reach: its closest pose is reported
                )
        return self._solvers[position_only]

    def pose(self, q: np.ndarray) -> pin.SE3:
        pin.framesForwardKinematics(self.kin.model, self.data, q)
        return self.data.oMf[self.frame_id].copy()

    def add(self, q: np.ndarray) -> None:
        previous = self.values[-1] if self.values else None
        self.qs.append(q)
        self.values.append(_values(q, self.joints, previous))
        if len(self.qs) > MAX_SAMPLES:
            raise PathError(f"the path has more than {MAX_SAMPLES:,} samples; give a larger --step")

    def joint_segment(self, wp: Waypoint) -> None:
        assert wp.joints is not None
        q0, v0 = self.qs[-1], self.values[-1]
        v1 = v0.copy()
        for name, si in wp.joints.items():
            v1[self.column[name]] = si
        delta = v1 - v0
        lever = np.array([self.settings.size if j.angular else 1.0 for j in self.joints])
        reach = float(np.max(np.abs(delta) * lever)) if len(delta) else 0.0
        n = _count(reach, self.settings.step)
        n = max(n, math.ceil(float(np.max(np.abs(delta), initial=0.0)) / math.pi - 1e-9))
        self._check_count(n, wp)
        start = len(self.qs) - 1
        settable = [self.column[j.name] for j in self.kin.settable if j.name in self.column]
        for k in range(1, n + 1):
            q = q0.copy()
            v = v0 + delta * (k / n)
            for c in settable:
                set_q(q, self.joints[c], float(v[c]))
            self.kin.apply_mimics(q[None, :])
            if self.kin.loops is not None:  # continuation from the sample before
                q = self.kin.loops.close(q, self.degrees, start=self.qs[-1])
            self.add(q)
        self.segments.append(Segment(wp, start, len(self.qs) - 1, None))

    def cartesian_segment(self, wp: Waypoint) -> None:
        assert wp.position is not None
        q0 = self.qs[-1]
        a = self.pose(q0)
        p0, r0 = a.translation.copy(), a.rotation.copy()
        p1 = np.asarray(wp.position, float)
        position_only = wp.rotation is None
        r1 = r0 if wp.rotation is None else np.asarray(wp.rotation, float)
        w = pin.log3(r0.T @ r1)
        length = max(float(np.linalg.norm(p1 - p0)), float(np.linalg.norm(w)) * self.settings.size)
        solver = self.solver(position_only)
        n = _count(length, self.settings.step)
        if n and self._arrived(solver, q0, pin.SE3(r1, p1)):
            n = 0  # already there (a repeated waypoint): no sample at the same time
        self._check_count(n, wp)
        start = len(self.qs) - 1
        q = q0
        for k in range(1, n + 1):
            s = k / n
            target = pin.SE3(r0 @ pin.exp3(w * s), p0 + (p1 - p0) * s)
            result = solver.solve(target, q)  # type: ignore[attr-defined]
            if not result.success:
                raise self._no_solution(wp, k, n, target, result, q, solver)
            q = np.asarray(result.q, float)
            self.add(q)
        self.segments.append(Segment(wp, start, len(self.qs) - 1, (p0, p1)))

    @staticmethod
    def _arrived(solver: object, q: np.ndarray, target: pin.SE3) -> bool:
        """Whether q already puts the frame at target within the solver's tolerances."""
        position, angle = solver.residuals(q, target)  # type: ignore[attr-defined]
        tolerance = solver.tolerance  # type: ignore[attr-defined]
        angle_tolerance = solver.angle_tolerance  # type: ignore[attr-defined]
        return bool(position <= tolerance and angle <= angle_tolerance)

    def _check_count(self, n: int, wp: Waypoint) -> None:
        if len(self.qs) + n > MAX_SAMPLES:
            raise PathError(
                f"{wp.label}: {n:,} samples at --step {num(self.settings.step)} m; a path "
                f"holds at most {MAX_SAMPLES:,}: give a larger --step"
            )

    def _no_solution(self, wp, k, n, target, result, q_seed, solver) -> PathError:
        frame = self.kin.model.frames[self.frame_id].name
        residual = _residual_text(result)
        xyz = " ".join(f"{c:.6g}" for c in target.translation)
        end = pin.SE3(
            wp.rotation if wp.rotation is not None else target.rotation,
            np.asarray(wp.position, float),
        )
        beyond = _beyond_freedom(frame, solver, q_seed, end)
        if k == n:
            return PathError(
                f"{wp.label}: no IK solution for frame '{frame}' at the waypoint itself; "
                f"best {residual}{beyond}"
            )
        alone = solver.solve(end, q_seed)
        if alone.success:
            why = (
                "the waypoint itself is reachable, but the straight line to it leaves "
                "the reachable space or the joint limits"
            )
        else:
            best = _residual_text(alone)
            why = f"the waypoint itself has no solution either (best {best}){beyond}"
        return PathError(
            f"{wp.label}: no IK solution for frame '{frame}' at sample {k} of {n} of the "
            f"straight line ({100 * k / n:.0f}% of the way, at {xyz} m); best "
            f"{residual}; {why}"
        )


def _beyond_freedom(frame: str, solver, q_seed: np.ndarray, end: pin.SE3) -> str:
    """': FRAME has N degrees of freedom ... and the waypoint asks for a pose it
    never takes: ...' when that is why `end` has no solution (as `robosim ik` says
    it); else ""."""
    if not hasattr(solver, "freedom"):  # a solver_factory's solver
        return ""
    freedom = solver.freedom(q_seed)
    if not solver.out_of_reach(freedom, end):
        return ""
    from .freedom_text import cannot

    return f": {cannot(frame, freedom, solver, end, noun='waypoint')}"


def _residual_text(result) -> str:
    """The best residuals of a solve (an IkResult), in metres and degrees."""
    from .freedom_text import residual_text

    angle = math.degrees(result.angle_error) if result.angle_error else None
    return residual_text(result.position_error, angle)


def plan_path(
    kin: Kinematics,
    frame_id: int,
    q_start: np.ndarray,
    waypoints: Sequence[Waypoint],
    settings: Settings,
    degrees: bool = True,
    progress: Callable[[int], None] | None = None,
    solver_factory: Callable[[bool], object] | None = None,
    start_values: Mapping[str, float] | None = None,
) -> Motion:
    """The sampled, timed motion through the waypoints from q_start (see the module).
    `solver_factory(position_only)` gives the IK solver (default: IkSolver).
    `start_values` (SI, by joint name) are the values the user gave for q_start: a
    continuous joint starts from its unwrapped value (400 deg, not 40 deg)."""
    planner = _Planner(kin, frame_id, settings, degrees, solver_factory)
    planner.add(np.asarray(q_start, float).copy())
    for name, value in (start_values or {}).items():
        c = planner.column.get(name)
        if c is not None and planner.joints[c].kind == "continuous":
            planner.values[0][c] = value
    for k, wp in enumerate(waypoints):
        if wp.cartesian:
            planner.cartesian_segment(wp)
        else:
            planner.joint_segment(wp)
        if progress is not None:
            progress(k + 1)
    q = np.array(planner.qs)
    values = np.array(planner.values)
    t = timing(kin, q, settings.speed)
    poses = kin.batch_poses(q, [frame_id])[:, 0]
    frame = kin.model.frames[frame_id].name
    return Motion(frame, q, values, planner.joints, t, poses, planner.segments)


def joint_steps(kin: Kinematics, q: np.ndarray) -> np.ndarray:
    """(N-1, nv): each velocity coordinate's change between consecutive samples."""
    model = kin.model
    if len(q) < 2:
        return np.zeros((0, model.nv))
    return np.array([pin.difference(model, q[k], q[k + 1]) for k in range(len(q) - 1)])


def rate_limits(kin: Kinematics) -> np.ndarray:
    """(nv,) the velocity limit of each velocity coordinate (inf: none)."""
    return np.asarray(kin.model.velocityLimit, float).copy()


def timing(kin: Kinematics, q: np.ndarray, speed: float) -> np.ndarray:
    """(N,) sample times: each interval as long as its slowest joint needs at its
    velocity limit times `speed` (see the module)."""
    steps = np.abs(joint_steps(kin, q))
    limits = rate_limits(kin)
    usable = np.isfinite(limits) & (limits > 0)  # inf: no limit in the source
    rate = np.where(usable, limits, ZERO_LIMIT_RATE) * speed
    dt = (steps / rate).max(axis=1, initial=0.0) if len(steps) else np.zeros(0)
    return np.concatenate([[0.0], np.cumsum(dt)])
