"""Sweeps: joints moving together over the same keyframes (`export --sweep`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..errors import InputError

MAX_STEPS = 10_000  # keyframes of one sweep: enough for minutes of smooth motion
DEFAULT_STEPS = 30


@dataclass(frozen=True)
class Sweep:
    joint: str
    start: float  # user units: degrees or length units
    stop: float
    steps: int | None  # None: the default


def sweep_steps(sweeps: Sequence[Sweep], default: int = DEFAULT_STEPS) -> int:
    """The keyframe count all sweeps share."""
    given = {s.steps for s in sweeps if s.steps is not None}
    if len(given) > 1:
        raise InputError(
            f"--sweep: the joints move together over the same steps, got {sorted(given)} steps"
        )
    return given.pop() if given else default


def keyframe_values(
    base: dict[str, float], sweeps: Sequence[Sweep], steps: int
) -> list[dict[str, float]]:
    """The joint values of each keyframe: `base` with every swept joint interpolated."""
    out = []
    for k in range(steps):
        values = dict(base)
        for s in sweeps:
            values[s.joint] = s.start + (s.stop - s.start) * k / (steps - 1)
        out.append(values)
    return out
