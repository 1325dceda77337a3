"""Mimic chains, walked in one place.

A URDF mimic joint follows another: value = multiplier * other + offset (SI).
The one it follows may itself be a mimic, so a follower's value is an affine
function of the joint at the end of its chain. IK (its unknowns and their
limits), the workspace (sampled joints and their followers) and the viewer
(slider ranges) all ask the two questions here: which joint drives this one,
and which joints follow that one.

`Mimics` is `Kinematics.mimics`: follower name -> (other, multiplier, offset).
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping

Mimics = Mapping[str, tuple[str, float, float]]


def chain(mimics: Mimics, name: str, stop: Collection[str] = ()) -> tuple[str, float, float]:
    """(driver, factor, offset) with value(name) = factor * value(driver) + offset.

    The walk goes from `name` to the joint it mimics, and on, until a joint that
    is no mimic, a joint in `stop` (past `name` itself) or a joint seen before (a
    cycle, which URDF diagnostics refuse; the walk still ends). `name` that is no
    mimic is its own driver: (name, 1, 0)."""
    factor, offset, cur = 1.0, 0.0, name
    seen: set[str] = set()
    while cur in mimics and cur not in seen and (cur == name or cur not in stop):
        seen.add(cur)
        cur, f, o = mimics[cur]
        # value(name) = factor * value(prev) + offset, value(prev) = f * value(cur) + o
        factor, offset = factor * f, factor * o + offset
    return cur, factor, offset


def followers(
    mimics: Mimics, driver: str, stop: Collection[str] = ()
) -> dict[str, tuple[float, float]]:
    """Every joint that follows `driver`, through chains of mimics too, as (factor,
    offset): follower = factor * driver + offset; nearest first (the walk goes out
    from the driver, a follower's own followers after it). The walk does not go on
    past a joint in `stop` (the viewer stops at continuous joints, whose angle
    wraps), though that joint itself is a follower."""
    out: dict[str, tuple[float, float]] = {}
    frontier = [(driver, 1.0, 0.0)]
    while frontier:
        name, m0, c0 = frontier.pop()
        for follower, (other, factor, offset) in mimics.items():
            if other != name or follower in out or follower == driver:
                continue
            out[follower] = (factor * m0, factor * c0 + offset)
            if follower not in stop:
                frontier.append((follower, *out[follower]))
    return out


def driver_range(lower: float, upper: float, factor: float, offset: float) -> tuple[float, float]:
    """The driver values that keep a follower (factor * driver + offset) within
    [lower, upper]. A follower with factor 0 sits at its offset: every value
    when that is within the limits, none (lo > hi) when it is not."""
    if factor == 0.0:
        return (-math.inf, math.inf) if lower <= offset <= upper else (1.0, -1.0)
    a, b = (lower - offset) / factor, (upper - offset) / factor
    return min(a, b), max(a, b)
