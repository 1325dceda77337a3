"""IkSolver's search (see ik.py's docstring): its constants, the damped step, the
restarts and the two loops that run it, compiled (ik_kernel.py and _lm.c) and in
Python (robots with closed loops, or where the extension is not built).

Both loops end a search for one reason (`Stop`): the frame within the tolerances;
the caps of iterations or restarts; or the time limit. A search that ends at a cap
after its last RECENT_STARTS starts lowered the best |e|^2 by less than
STAGNANT_GAIN of it (|e| by 5 %) is said to have stopped improving (more starts
are unlikely to help), which is what ends the searches for a target out of reach:
400 of them on the panda and the UR5, each within 2.5 ms (bench_ik.py). (The caps alone
end the search: a rule that stopped after 20 starts without improvement gave up
targets of the panda that later starts solved, 5 of 10,000.)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import pinocchio as pin

# The solver is ik.IkSolver, which imports this module (so it is not imported here).
IkSolver = Any

DAMPING_WEIGHT = 0.05  # lambda = DAMPING_WEIGHT * |e|^2 + DAMPING_FLOOR
DAMPING_FLOOR = 1e-9
STEP_MAX = 1.5  # the longest step (norm over the unknowns, radians and length units)
STALL_WINDOW = 3  # steps over which the error must fall...
STALL_GAIN = 0.1  # ...by at least this fraction, or the loop restarts
START_ITERATIONS = 50  # steps of one start at most
UNBOUNDED_SPAN = math.pi  # restarts of a joint without limits: seed +- this
TURN = 2 * math.pi
ROTATION_WEIGHT = 0.25  # per unit of the chain's length (see IkSolver)

RECENT_STARTS = 5  # starts that lower the best error by less than...
STAGNANT_GAIN = 0.1  # ...this fraction of |e|^2 (5 % of |e|): at a cap, it stopped improving
# A compiled start's status (ik_kernel.py): within the tolerances, stalled, budget spent.
REACHED, STALLED, SPENT = 1, 2, 3


class Stop:
    """Why a search ended (IkResult.stop)."""

    SOLVED = "solved"
    BEYOND_REACH = "beyond reach"  # farther than the chain's reach bound: not searched
    CANNOT_MATCH = "cannot match"  # a direction the frame never moves along: not searched
    STALLED = "stopped improving"
    ITERATIONS = "iteration cap"
    RESTARTS = "restart cap"
    TIME = "time limit"


def _lapack_solve():
    """numpy's LAPACK solve without np.linalg.solve's checks, which cost five times
    the 6 x 6 solve itself (a damped system is never singular); np.linalg.solve
    where the private gufunc is missing."""
    try:
        from numpy.linalg import _umath_linalg  # type: ignore[attr-defined]
    except ImportError:
        return np.linalg.solve
    return getattr(_umath_linalg, "solve1", np.linalg.solve)


_solve = _lapack_solve()
STEP_MAX_2 = STEP_MAX**2


def damped_step(jac: np.ndarray, e: np.ndarray, lam: float) -> np.ndarray:
    """The damped least-squares step dx = J^T (J J^T + lam I)^-1 e, solved as the
    smaller of that system and (J^T J + lam I) dx = J^T e, and cut to STEP_MAX (no
    step when it is not a number)."""
    jt = jac.T
    if jac.shape[1] <= jac.shape[0]:
        a = jt.dot(jac)
        a.ravel()[:: a.shape[0] + 1] += lam
        dx = _solve(a, jt.dot(e))
    else:
        a = jac.dot(jt)
        a.ravel()[:: a.shape[0] + 1] += lam
        dx = jt.dot(_solve(a, e))
    length2 = dx.dot(dx)
    if length2 <= STEP_MAX_2:
        return dx
    if not math.isfinite(length2):  # not a number: no step
        return np.zeros(jac.shape[1])
    return dx * (STEP_MAX / math.sqrt(length2))


class Restarts:
    """Where a search starts again, and when it stops instead (see the module)."""

    def __init__(
        self,
        solver: IkSolver,
        target: pin.SE3,
        q_seed: np.ndarray,
        x_seed: np.ndarray,
        deadline: float | None,
    ) -> None:
        self.solver, self.target, self.q_seed, self.x_seed = solver, target, q_seed, x_seed
        self.deadline = deadline
        self.count = 0
        self.stop = Stop.ITERATIONS
        self._rng: np.random.Generator | None = None
        self._box = (x_seed, x_seed)
        self._bests: list[float] = []  # the best error after each start

    def _stagnant(self, starts: int) -> bool:
        """Whether the last `starts` starts lowered the best error by less than
        STAGNANT_GAIN of it."""
        bests = self._bests
        return len(bests) > starts and bests[-1] >= (1 - STAGNANT_GAIN) * bests[-1 - starts]

    def at_cap(self, best_e2: float, cap: str) -> str:
        """Why a search that reached `cap` (Stop.ITERATIONS or Stop.RESTARTS) ended: it
        stopped improving when its last RECENT_STARTS starts did not improve the best."""
        self._bests.append(best_e2)
        return Stop.STALLED if self._stagnant(RECENT_STARTS) else cap

    def next(self, best_e2: float) -> np.ndarray | None:
        """The next start after one that stalled with the best |e|^2 at `best_e2`, or
        None with `stop` set: the restart cap (or no improvement), the time limit."""
        solver = self.solver
        if self.count >= solver.max_restarts:
            self.stop = self.at_cap(best_e2, Stop.RESTARTS)
            return None
        self._bests.append(best_e2)
        if self.deadline is not None and solver.clock() > self.deadline:
            self.stop = Stop.TIME
            return None
        self.count += 1
        if self._rng is None:
            self._rng = solver._rng(self.target, self.q_seed)
            self._box = solver._restart_box(self.x_seed)
        lo, span = self._box
        return self._rng.random(len(lo)) * span + lo


def compiled_search(restarts: Restarts) -> tuple[np.ndarray, int, int, str]:
    """The search by the compiled loop, one start at a time, restarted by `restarts`
    (which holds the solver, the target, the seeds and the deadline): (the best
    point, iterations, restarts, why it stopped)."""
    solver = restarts.solver
    chain = solver._chain
    assert chain is not None
    model = chain.at_seed(solver, restarts.q_seed)
    pose = np.ascontiguousarray(restarts.target.homogeneous)
    x: np.ndarray | None = restarts.x_seed.copy()
    best = restarts.x_seed.copy()
    best_e2 = math.inf
    iterations = 0
    while x is not None:
        status, steps, _, best_e2 = chain.start(
            model, pose, x, best, solver.max_iterations - iterations, best_e2
        )
        iterations += steps
        if status == REACHED:
            return best, iterations, restarts.count, Stop.SOLVED
        if status == SPENT:
            return best, iterations, restarts.count, restarts.at_cap(best_e2, Stop.ITERATIONS)
        x = restarts.next(best_e2)
    return best, iterations, restarts.count, restarts.stop


def python_search(restarts: Restarts) -> tuple[np.ndarray, int, int, str]:
    """The same search in Python: (the best point, iterations, restarts, why it stopped)."""
    solver, target, q_seed = restarts.solver, restarts.target, restarts.q_seed
    x_seed, deadline = restarts.x_seed, restarts.deadline
    clock: Callable[[], float] = solver.clock
    x = x_seed
    put, evaluate = solver._put, solver._evaluate
    e, jac, e2, done = evaluate(put(q_seed, x), target)
    best_x, best_e2 = x, e2
    iterations = started = 0
    history = [e2]
    lower, upper = solver.lower, solver.upper
    window, keep = STALL_WINDOW, (1 - STALL_GAIN) ** 2
    stop = Stop.SOLVED if done else Stop.ITERATIONS
    # (ndarray.dot and tobytes: numpy's @ and == .all() cost twice and ten times as
    # much on these small arrays, and the loop is mostly such calls.)
    while not done and iterations < solver.max_iterations:
        if deadline is not None and clock() > deadline:
            stop = Stop.TIME
            break
        iterations += 1
        lam = DAMPING_WEIGHT * e2 + DAMPING_FLOOR
        x_new = x + damped_step(jac, e, lam)
        clamped = x_new.clip(lower, upper)
        if clamped.tobytes() != x_new.tobytes():
            x_new = into_limits(solver, x, x_new, clamped, jac, e, lam)
        e, jac, e2, done = evaluate(put(q_seed, x_new), target)
        x = x_new
        history.append(e2)
        if e2 < best_e2 or done:
            best_x, best_e2 = x, e2
        if done:
            stop = Stop.SOLVED
            break
        since = iterations - started
        if (since >= window and e2 > keep * history[-1 - window]) or since >= START_ITERATIONS:
            start = restarts.next(best_e2)
            if start is None:
                stop = restarts.stop
                break
            x = start
            e, jac, e2, done = evaluate(put(q_seed, x), target)
            if e2 < best_e2 or done:
                best_x, best_e2 = x, e2
            stop = Stop.SOLVED if done else Stop.ITERATIONS
            history, started = [e2], iterations
    if stop == Stop.ITERATIONS:
        stop = restarts.at_cap(best_e2, Stop.ITERATIONS)
    return best_x, iterations, restarts.count, stop


def into_limits(
    solver: IkSolver,
    x: np.ndarray,
    x_new: np.ndarray,
    clamped: np.ndarray,
    jac: np.ndarray,
    e: np.ndarray,
    lam: float,
) -> np.ndarray:
    """The step x -> x_new, which `clamped` cuts, put back within the limits (see
    ik.py's docstring)."""
    lower, upper = solver.lower, solver.upper
    if solver._wide is not None:
        x_new = x_new + TURN * solver._wide * np.sign(clamped - x_new)
        clamped = x_new.clip(lower, upper)
        if clamped.tobytes() == x_new.tobytes():
            return clamped
    # Held: a joint the step pushes out of a limit it is at.
    free = (clamped != x) | (clamped == x_new)
    if free.all():
        return clamped
    return (x + damped_step(jac * free, e, lam)).clip(lower, upper)
