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
orders them by time): joint limits at every sample; velocity limits over every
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

from ..errors import Diagnostic, InputError, Note
from ..kinematics.layer import LIMIT_TOLERANCE, JointInfo, Kinematics, set_q
from ..numbers import num

if TYPE_CHECKING:
    from .collision import Contact
    from .sweep import Touch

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

KINDS = ("joint limit", "velocity limit", "jump", "deviation", "self-collision", "collision")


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
    q = pin.neutral(kin.model)
    kin.apply_mimics(q[None, :])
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
                f"{wp.label}: {n:,} samples at --step {num(self.settings.step)}; a path "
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
                f"best residual {residual}{beyond}"
            )
        alone = solver.solve(end, q_seed)
        if alone.success:
            why = (
                "the waypoint itself is reachable, but the straight line to it leaves "
                "the reachable space or the joint limits"
            )
        else:
            best = _residual_text(alone)
            why = f"the waypoint itself has no solution either (best residual {best}){beyond}"
        return PathError(
            f"{wp.label}: no IK solution for frame '{frame}' at sample {k} of {n} of the "
            f"straight line ({100 * k / n:.0f}% of the way, at {xyz}); best residual "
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
    text = f"{result.position_error:.3g} m"
    if result.angle_error:
        text += f" and {math.degrees(result.angle_error):.3g} deg"
    return text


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


# -- checks -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Violation:
    time: float  # s: the sample's time, or the start of the interval
    sample: int  # the sample (the later one of an interval)
    kind: str  # one of KINDS
    message: str
    interval: bool = False  # between sample-1 and sample
    end_time: float | None = None  # the interval's end; None: at `time` within it

    def where(self, motion: Motion) -> str:
        seg = motion.segment_of(self.sample)
        way = f", on the way to {seg.waypoint.label}" if seg is not None else " (the start)"
        if self.interval:
            when = f"{self.time:.4g}" + ("" if self.end_time is None else f"..{self.end_time:.4g}")
            return f"t={when} s, between samples {self.sample - 1} and {self.sample}{way}"
        return f"t={self.time:.4g} s, sample {self.sample}{way}"

    def text(self, motion: Motion) -> str:
        return f"{self.kind} at {self.where(motion)}: {self.message}"


def _earliest(found: list[tuple[Violation, int]]) -> tuple[Violation, int] | None:
    """The earliest of several (first violation, count) findings of one kind, with
    the count of them all."""
    if not found:
        return None
    first = min((v for v, _ in found), key=lambda v: (v.time, v.sample))
    return first, sum(n for _, n in found)


Finding = tuple[Violation, int]  # the first violation of a kind, and how many there are


def check_limits(motion: Motion, degrees: bool) -> Finding | None:
    found = []
    for c, j in enumerate(motion.joints):
        if j.lower is None or j.upper is None:
            continue
        v = motion.values[:, c]
        bad = np.flatnonzero((v < j.lower - LIMIT_TOLERANCE) | (v > j.upper + LIMIT_TOLERANCE))
        if not bad.size:
            continue
        k = int(bad[0])
        unit = j.unit(degrees)
        found.append(
            (
                Violation(
                    float(motion.t[k]),
                    k,
                    "joint limit",
                    f"{j.name} = {j.to_user(float(v[k]), degrees):.6g} {unit} is outside its "
                    f"limits [{j.to_user(j.lower, degrees):.6g}, "
                    f"{j.to_user(j.upper, degrees):.6g}] {unit}",
                ),
                int(bad.size),
            )
        )
    return _earliest(found)


def check_velocities(kin: Kinematics, motion: Motion, degrees: bool) -> Finding | None:
    steps = np.abs(joint_steps(kin, motion.q))
    if not len(steps):
        return None
    dt = np.diff(motion.t)
    limits = rate_limits(kin)
    names = kin.velocity_names()
    infos = {j.name: j for j in kin.joints}
    with np.errstate(divide="ignore", invalid="ignore"):
        rate = np.where(dt[:, None] > 0, steps / dt[:, None], np.where(steps > 0, np.inf, 0.0))
    unlimited = ~np.isfinite(limits)  # checked like a limit of 0 (and timed like one)
    over = rate > np.where(unlimited, 0.0, limits) * (1 + VELOCITY_SLACK) + 1e-12
    found = []
    for i in np.flatnonzero(over.any(axis=0)):
        rows = np.flatnonzero(over[:, i])
        k = int(rows[0])
        info = infos.get(names[i].split("[")[0])
        angular = info is not None and info.angular
        scale = math.degrees(1.0) if angular and degrees else 1.0
        unit = (info.unit(degrees) if info is not None else "") + "/s"
        if unlimited[i]:
            limit = (
                f"with no velocity limit in the source (timed at {ZERO_LIMIT_RATE:g} "
                f"{'rad' if angular else 'length unit'}/s, as for a limit of 0)"
            )
        else:
            limit = f"over its limit {limits[i] * scale:.6g} {unit}"
        found.append(
            (
                Violation(
                    float(motion.t[k]),
                    k + 1,
                    "velocity limit",
                    f"{names[i]} moves at {rate[k, i] * scale:.6g} {unit}, {limit}",
                    interval=True,
                    end_time=float(motion.t[k + 1]),
                ),
                int(rows.size),
            )
        )
    return _earliest(found)


def check_jumps(motion: Motion, settings: Settings, degrees: bool) -> Finding | None:
    if len(motion.values) < 2:
        return None
    steps = np.abs(np.diff(motion.values, axis=0))
    bound = np.array(
        [settings.max_jump if j.angular else settings.max_slide for j in motion.joints]
    )
    over = steps > bound
    rows = np.flatnonzero(over.any(axis=1))
    if not rows.size:
        return None
    k = int(rows[0])
    c = int(np.argmax(np.where(over[k], steps[k] / bound, 0.0)))
    j = motion.joints[c]
    unit = j.unit(degrees)
    limit = "--max-jump" if j.angular else f"{SLIDE_STEPS} x --step"
    first = Violation(
        float(motion.t[k]),
        k + 1,
        "jump",
        f"{j.name} changes by {j.to_user(float(steps[k, c]), degrees):.6g} {unit} between "
        f"two samples (more than {limit}, {j.to_user(float(bound[c]), degrees):.6g} {unit}): "
        "an IK branch flip",
        interval=True,
        end_time=float(motion.t[k + 1]),
    )
    return first, int(rows.size)


def _distance_to_line(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(M,) distances of the points p (M, 3) from the segment a-b."""
    d = b - a
    length2 = float(d @ d)
    if length2 == 0:
        return np.linalg.norm(p - a, axis=1)
    s = np.clip((p - a) @ d / length2, 0.0, 1.0)
    return np.linalg.norm(p - (a + s[:, None] * d), axis=1)


def deviations(kin: Kinematics, motion: Motion, frame_id: int) -> list[tuple[float, int, float]]:
    """(time, sample, distance) of every sample of a Cartesian segment and of every
    point halfway between two of its samples (q linear between them), by time."""
    model = kin.model
    out = []
    for seg in motion.segments:
        if seg.line is None or seg.stop == seg.start:
            continue
        a, b = seg.line
        samples = np.arange(seg.start + 1, seg.stop + 1)
        d = _distance_to_line(motion.poses[samples, :3, 3], a, b)
        out += [(float(motion.t[k]), int(k), float(x)) for k, x in zip(samples, d)]
        mids = np.array(
            [pin.interpolate(model, motion.q[k - 1], motion.q[k], 0.5) for k in samples]
        )
        kin.apply_mimics(mids)
        points = kin.batch_poses(mids, [frame_id])[:, 0, :3, 3]
        dm = _distance_to_line(points, a, b)
        times = (motion.t[samples - 1] + motion.t[samples]) / 2
        out += [(float(tm), int(k), float(x)) for tm, k, x in zip(times, samples, dm)]
    return sorted(out)


def check_deviation(
    kin: Kinematics, motion: Motion, frame_id: int, settings: Settings
) -> Finding | None:
    bad = [
        (time, k, d) for time, k, d in deviations(kin, motion, frame_id) if d > settings.tolerance
    ]
    if not bad:
        return None
    time, k, d = bad[0]
    where = "halfway to this sample" if time != motion.t[k] else "at this sample"
    first = Violation(
        time,
        k,
        "deviation",
        f"frame '{motion.frame}' is {d:.4g} m from the straight line {where} "
        f"(--tolerance {settings.tolerance:.4g} m)",
    )
    return first, len(bad)


Sweeper = Callable[..., "Sequence[tuple[Contact, Touch]]"]  # CollisionScene.sweep


def check_collisions(
    motion: Motion,
    sweep: Sweeper,
    world_name: str | None,
    progress: Callable[[int], None] | None = None,
    step: float | None = None,
) -> list[Finding]:
    """Self-collisions and collisions with obstacles over the whole motion, between
    the samples too: the first contact of each kind, at its time (q, and so the
    time, linear between two samples), and how many steps touch. A contact by
    the travel rule (closer than the step's travel lets the check prove clear,
    yet apart) says how close, and that a smaller `step` decides."""
    found = []
    for c, touch in sweep(motion.q, progress):
        k = touch.sample
        between = 0 < k and touch.fraction < 1.0
        time = float(motion.t[k])
        if between:
            time = float(motion.t[k - 1] + touch.fraction * (motion.t[k] - motion.t[k - 1]))
        near = ""  # a contact by the travel rule: how close, and what decides
        if touch.by_travel:
            at = "" if step is None else f" at --step {step:.4g}"
            near = f", closer than the check can prove clear{at} (a smaller --step decides)"
        within = f"within {_length_text(touch.distance)}"
        if c.kind == "self":
            pair = f"links '{c.first}' and '{c.second}'"
            text = f"{pair} come {within} of each other{near}" if near else f"{pair} touch"
            kind = "self-collision"
        else:
            obstacle = f"obstacle '{c.second}' (--world {world_name})"
            text = (
                f"link '{c.first}' comes {within} of {obstacle}{near}"
                if near
                else f"link '{c.first}' touches {obstacle}"
            )
            kind = "collision"
        found.append((Violation(time, k, kind, text, interval=between), touch.steps))
    return found


def _length_text(d: float) -> str:
    """A distance (m) for a message: in mm below a metre, else in m."""
    return f"{d * 1e3:.3g} mm" if d < 1 else f"{d:.4g} m"


@dataclass(frozen=True)
class Report:
    """Every check's findings: per kind, the first violation and how many there are
    (samples, or intervals between samples)."""

    findings: dict[str, Finding]

    @property
    def ok(self) -> bool:
        return not self.findings

    def earliest(self) -> Violation | None:
        if not self.findings:
            return None
        firsts = [v for v, _ in self.findings.values()]
        return min(firsts, key=lambda v: (v.time, KINDS.index(v.kind)))

    def in_time_order(self) -> list[Finding]:
        return sorted(self.findings.values(), key=lambda f: (f[0].time, KINDS.index(f[0].kind)))


class PathCheckError(PathError):
    """--check found a violation: the first one in time is the error; the first of
    each other kind follows as a note."""

    def __init__(self, motion: Motion, report: Report) -> None:
        first = report.earliest()
        assert first is not None
        count = report.findings[first.kind][1]
        more = f" ({count} in all)" if count > 1 else ""
        super().__init__(f"path check failed: {first.text(motion)}{more}")
        self.first = first
        self.notes = tuple(
            Note(None, f"also {v.text(motion)}" + (f" ({n} in all)" if n > 1 else ""))
            for v, n in report.in_time_order()
            if v is not first
        )

    def diagnostics(self) -> list[Diagnostic]:
        return [Diagnostic("error", self.message, None, self.notes)]


def check_path(
    kin: Kinematics,
    motion: Motion,
    frame_id: int,
    settings: Settings,
    degrees: bool = True,
    sweep: Sweeper | None = None,
    world_name: str | None = None,
    progress: Callable[[int], None] | None = None,
) -> Report:
    """Run every check; `sweep` (a CollisionScene's) adds the collision checks."""
    found = [
        check_limits(motion, degrees),
        check_velocities(kin, motion, degrees),
        check_jumps(motion, settings, degrees),
        check_deviation(kin, motion, frame_id, settings),
    ]
    if sweep is not None:
        found += check_collisions(motion, sweep, world_name, progress, settings.step)
    return Report({f[0].kind: f for f in found if f is not None})
