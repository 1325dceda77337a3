"""The degrees of freedom of a frame (`IkSolver.freedom`): the directions its
origin moves along and the axes it turns about, and what a target asks beyond
them.

Degrees of freedom: `IkSolver.freedom` takes the frame's Jacobian in the unknowns
(LOCAL_WORLD_ALIGNED) at FREEDOM_SAMPLES configurations drawn within the limits
by a fixed-seed generator. Its largest rank is the frame's degrees of freedom;
the linear and angular rows of all the samples side by side span the directions
the origin ever moves along and the axes the frame ever turns about. What they
leave out never changes (`Freedom`): a SCARA's tool turns about z only, so its
roll and pitch are those of any configuration. `IkSolver.out_of_reach` tells a
target that asks otherwise, for which no search can succeed.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

FREEDOM_SAMPLES = 8  # configurations at which IkSolver.freedom takes the Jacobian
FREEDOM_SEED = 0
RANK_TOLERANCE = 1e-8  # singular values below this fraction of the largest are zero
COMPONENTS = ("x", "y", "z", "roll", "pitch", "yaw")  # world axes; roll turns about x
_AXIS = 1e-6  # how close to 0 or 1 a world axis's share of a subspace must be


@dataclass(frozen=True)
class Freedom:
    """What a frame's unknowns can change (IkSolver.freedom).

    `dof` is the largest rank of the frame's 6 x n Jacobian (LOCAL_WORLD_ALIGNED,
    the angular rows weighted as the solver's error) over the sampled
    configurations: 6 for a general arm, 4 for a SCARA (x, y, z and yaw), 5 for a
    five-axis arm; `position_dof` that of its three linear rows. The linear and
    the angular rows of all the samples side by side span the world directions
    the origin ever moves along (`moves_along`, 3 x a orthonormal columns) and
    the world axes the frame ever turns about (`turns_about`, 3 x b). Along
    what `moves_along` leaves out, the origin's position never changes; when
    the frame turns about one axis only (b == 1), that axis seen from the frame
    (R^T axis) never changes; when it never turns (b == 0), its rotation never
    changes. `home` is the frame's pose at the seed, where those are read.
    """

    dof: int
    position_dof: int
    moves_along: np.ndarray
    turns_about: np.ndarray
    home: pin.SE3

    def mismatch(self, target: pin.SE3) -> tuple[float, float]:
        """How far `target` is from every pose the frame can take, by what never
        changes: (length units, radians). 0 where nothing tells (b >= 2)."""
        gap = target.translation - self.home.translation
        # along what the origin never moves (the complement of moves_along): taken
        # directly, not as gap less its part along, which far targets round to a gap
        position = float(np.linalg.norm(self._fixed_directions.T @ gap))
        b = self.turns_about.shape[1]
        if b == 0:
            angle = float(np.linalg.norm(pin.log3(self.home.rotation.T @ target.rotation)))
        elif b == 1:
            axis = self.turns_about[:, 0]
            here, there = self.home.rotation.T @ axis, target.rotation.T @ axis
            angle = math.atan2(np.linalg.norm(np.cross(here, there)), float(here @ there))
        else:
            angle = 0.0
        return position, angle

    @functools.cached_property
    def _fixed_directions(self) -> np.ndarray:
        """3 x (3 - a) orthonormal columns: the directions `moves_along` leaves out."""
        a = self.moves_along.shape[1]
        if a == 3:
            return np.zeros((3, 0))
        u, _, _ = np.linalg.svd(np.hstack([self.moves_along, np.zeros((3, 3 - a))]))
        return u[:, a:]

    def fixed(self, position_only: bool) -> int:
        """How many numbers of a target's pose never change: those `mismatch` checks."""
        rotation = 0 if position_only else {0: 3, 1: 2}.get(self.turns_about.shape[1], 0)
        return 3 - self.moves_along.shape[1] + rotation

    def moves(self) -> tuple[str, ...] | None:
        """The components of COMPONENTS the frame can change, when what it never
        changes lies along world axes (a SCARA: x, y, z, yaw); else None."""
        out = []
        for names, basis in (
            (COMPONENTS[:3], self.moves_along),
            (COMPONENTS[3:], self.turns_about),
        ):
            share = np.linalg.norm(basis, axis=1)  # of each world axis, in the subspace
            if np.any((share > _AXIS) & (share < 1 - _AXIS)):
                return None
            out += [name for name, s in zip(names, share) if s >= 1 - _AXIS]
        return tuple(out)


def measure_freedom(
    jacobian: Callable[[np.ndarray], np.ndarray],
    lower: np.ndarray,
    span: np.ndarray,
    home: pin.SE3,
) -> Freedom:
    """A frame's Freedom from `jacobian(x)` (6 x n: the frame's Jacobian in the n
    unknowns at their values x, the angular rows weighted as IK's error) at
    FREEDOM_SAMPLES values drawn in [lower, lower + span] by a fixed-seed generator."""
    rng = np.random.default_rng(FREEDOM_SEED)
    jacobians = [jacobian(rng.random(len(lower)) * span + lower) for _ in range(FREEDOM_SAMPLES)]
    scale = max(float(np.linalg.norm(j, 2)) for j in jacobians)
    tol = RANK_TOLERANCE * scale

    def rank(m: np.ndarray) -> int:
        return int((np.linalg.svd(m, compute_uv=False) > tol).sum())

    def span_of(rows: slice) -> np.ndarray:
        u, sv, _ = np.linalg.svd(np.hstack([j[rows] for j in jacobians]))
        u = u[:, : int((sv > tol).sum())]
        big = np.abs(u).argmax(axis=0)  # each column's largest entry positive
        return u * np.sign(u[big, np.arange(u.shape[1])])

    return Freedom(
        dof=max(rank(j) for j in jacobians),
        position_dof=max(rank(j[:3]) for j in jacobians),
        moves_along=span_of(slice(0, 3)),
        turns_about=span_of(slice(3, 6)),
        home=home,
    )
