"""The compiled start of IkSolver's search (_lm.c), and the arrays it reads.

`Chain.of(solver)` packs a tree robot's chain to the solver's frame into two
arrays, once per solver; `chain.start(target, x, best, budget, best_e2)` runs
one start of the search in C (the Python loop of ik.py step for step, to
rounding) and returns (status, iterations, e2, best_e2): status 1 within the
tolerances, 2 stalled or a start's longest run, 3 the budget spent.

Layout, which _lm.c reads (both sides name their offsets the same):
  model (float64): the header (DAMPING_WEIGHT, DAMPING_FLOOR, STEP_MAX, keep, |tol|^2,
    |angle tol x weight|^2, the close bound, the rotation weight, a turn), then per
    joint of the chain R (9, row-major), p (3) of its placement in its parent's
    frame, its unit axis (3), the multiplier and offset of its value in its unknown
    (1 and 0, or a mimic's), then the frame's R (9) and p (3) on its joint, then the
    unknowns' lower (n) and upper (n) limits;
  ints (int64): m, n, position only, STALL_WINDOW, START_ITERATIONS, then per joint
    its kind (0 fixed at the seed, 1 revolute, 2 prismatic) and its unknown's column,
    then per unknown whether it turns the other way at a limit (a revolute joint
    whose range spans a turn).

Chains with joints that are neither 1-dof nor moved by the unknowns (a planar
base, say) hold them fixed at the seed's values (`Chain.at_seed`). Robots with
closed loops use the Python loop, which closes them after every step, and so do
chains with a mimic of a continuous joint (its angle is taken in (-pi, pi] on the
way, which no multiplier and offset say).

`None` from `Chain.of` when the extension is not built (a source checkout never
installed): the solver then runs its Python loop, which gives the same answers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from ..kinematics import mimic

# The solver is ik.IkSolver, which imports this module (so it is not imported here).
IkSolver = Any

try:
    from . import _lm  # type: ignore[attr-defined]
except ImportError:  # not built: the Python loop runs instead
    _lm = None

FIXED, REVOLUTE, PRISMATIC = 0, 1, 2
HEADER = 9
JOINT_WIDTH = 17
MAX_JOINTS = 64  # _lm.c's MAXJ: longer chains use the Python loop


class Chain:
    """A solver's chain as _lm.c reads it (see the module)."""

    def __init__(self, model: np.ndarray, ints: np.ndarray, fixed: list[tuple[int, int]]) -> None:
        self.model = model
        self.ints = ints
        self._fixed = fixed  # (row of the chain, joint id) of joints held at the seed
        self._start = _lm.start

    @staticmethod
    def of(solver: IkSolver, constants: Sequence[float], window: int, start: int) -> Chain | None:
        """The chain of `solver`'s frame, or None when the compiled loop cannot run it;
        `constants` are ik.py's DAMPING_WEIGHT, DAMPING_FLOOR, STEP_MAX, the stall's
        keep fraction and a turn; `window` and `start` its STALL_WINDOW and
        START_ITERATIONS."""
        if _lm is None or solver.kin.loops is not None or not solver.unknowns:
            return None
        rows = _joints(solver)
        if rows is None:
            return None
        n = len(solver.unknowns)
        damping, floor, step, keep, turn = constants
        header = [damping, floor, step, keep]
        header += [solver._tol2, solver._atol2, solver._close2, solver.rotation_weight, turn]
        frame = solver.model.frames[solver.frame_id].placement
        wide = solver._wide if solver._wide is not None else np.zeros(n)
        model = np.concatenate(
            [
                header,
                np.array([r[0] for r in rows], float).ravel(),
                frame.rotation.ravel(),
                frame.translation,
                solver.lower,
                solver.upper,
            ]
        )
        kinds = [r[1] for r in rows]
        ints = np.array(
            [len(rows), n, int(solver.position_only), window, start]
            + kinds
            + [r[2] for r in rows]
            + [int(w) for w in wide],
            dtype=np.int64,
        )
        fixed = [(i, r[3]) for i, r in enumerate(rows) if r[1] == FIXED]
        return Chain(np.ascontiguousarray(model), ints, fixed)

    def at_seed(self, solver: IkSolver, q_seed: np.ndarray) -> np.ndarray:
        """The model array with the joints held fixed at q_seed's values (their
        placements then include their motion); the packed array when there are none."""
        if not self._fixed:
            return self.model
        data = solver.data
        pin.forwardKinematics(solver.model, data, q_seed)
        model = self.model.copy()
        for row, jid in self._fixed:
            m = data.liMi[jid]
            at = HEADER + JOINT_WIDTH * row
            model[at : at + 9] = m.rotation.ravel()
            model[at + 9 : at + 12] = m.translation
        return model

    def start(
        self,
        model: np.ndarray,
        target: np.ndarray,
        x: np.ndarray,
        best: np.ndarray,
        budget: int,
        best_e2: float,
    ) -> tuple[int, int, float, float]:
        """One start from x (overwritten with its last point); best (n,) is overwritten
        when a point beats best_e2 (see the module)."""
        return self._start(model, self.ints, target, x, best, budget, best_e2)  # type: ignore[no-any-return]


def _joints(solver: IkSolver) -> list[tuple[list[float], int, int, int]] | None:
    """Per joint on the chain: (its placement, axis, multiplier and offset as 17 numbers,
    kind, unknown's column, joint id); None when the compiled loop cannot follow a joint
    (a mimic of a continuous joint, a multiplier that is not a number)."""
    kin, model = solver.kin, solver.model
    column = {name: k for k, name in enumerate(solver.names)}
    chain = list(model.supports[model.frames[solver.frame_id].parentJoint])[1:]
    if len(chain) > MAX_JOINTS or len(solver.unknowns) > MAX_JOINTS:
        return None
    rows = []
    for jid in chain:
        name = model.names[jid]
        info = kin.joint_info(name)
        driver, factor, offset = mimic.chain(kin.mimics, name)
        if _through_continuous(kin, name):  # a wrapped angle on the way: not linear in x
            return None
        k = column.get(driver)
        placement = model.jointPlacements[jid]
        kind = {"revolute": REVOLUTE, "continuous": REVOLUTE, "prismatic": PRISMATIC}.get(
            info.kind, FIXED
        )
        if k is None or kind == FIXED:
            kind, k, factor, offset = FIXED, 0, 0.0, 0.0
        axis = info.axis or (0.0, 0.0, 1.0)
        if not all(math.isfinite(v) for v in (factor, offset)):
            return None
        numbers = [
            *placement.rotation.ravel().tolist(),
            *placement.translation.tolist(),
            *axis,
            factor,
            offset,
        ]
        rows.append((numbers, kind, k, jid))
    if not any(r[1] != FIXED for r in rows):
        return None
    return rows


def _through_continuous(kin, name: str) -> bool:
    """Whether the mimic joint `name` follows a continuous joint, directly or through
    other mimics: Python's mimics take such a joint's angle in (-pi, pi], so the
    follower's value is not the multiplier times the unknown plus the offset."""
    seen = {name}
    cur = name
    while cur in kin.mimics:
        cur = kin.mimics[cur][0]
        if cur in seen:
            return False
        seen.add(cur)
        if kin.joint_info(cur).kind == "continuous":
            return True
    return False
