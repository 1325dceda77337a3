"""The checks of a planned motion (`robosim path --check`): joint limits, velocity
limits, jumps between samples, the tool's deviation from a straight line, closed
loops closed at every sample, self-collision and collision with a world; each
finding located at its sample and time, the earliest first (see paths.py for the
motion itself)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..errors import Diagnostic, Note
from ..kinematics.layer import LIMIT_TOLERANCE, Kinematics
from .paths import (
    KINDS,
    SLIDE_STEPS,
    VELOCITY_SLACK,
    ZERO_LIMIT_RATE,
    Motion,
    PathError,
    Settings,
    joint_steps,
    rate_limits,
)

if TYPE_CHECKING:
    from .collision import Contact
    from .sweep import Touch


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


def check_closure(kin: Kinematics, motion: Motion) -> Finding | None:
    """Every closed loop closed at every sample (its largest residual row within
    CLOSED, metres or radians)."""
    if kin.loops is None:
        return None
    from ..kinematics.loops import CLOSED

    residuals = np.array([kin.loops.loops.residual(q) for q in motion.q])
    bad = np.flatnonzero(residuals > CLOSED)
    if not bad.size:
        return None
    k = int(bad[0])
    name, gap = kin.loops.widest(motion.q[k])
    message = f"loop '{name}' is open by {gap:.6g} m (residual {residuals[k]:.3g})"
    return Violation(float(motion.t[k]), k, "closure", message), int(bad.size)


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
            at = "" if step is None else f" at --step {step:.4g} m"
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
        check_closure(kin, motion),
    ]
    if sweep is not None:
        found += check_collisions(motion, sweep, world_name, progress, settings.step)
    return Report({f[0].kind: f for f in found if f is not None})
