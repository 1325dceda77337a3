"""Inverse kinematics: joint values that put one frame at a target pose.

`IkSolver(kin, frame_id).solve(target, q_seed)` runs a damped least-squares
(Levenberg-Marquardt) loop on Pinocchio's frame Jacobian:

- Unknowns: the settable joints (revolute, continuous, prismatic, not mimics)
  that move the frame: those on its chain, and the drivers of mimic joints on
  it. Everything else stays at the seed. A continuous joint is one angle
  (Pinocchio's q holds its cos and sin). A mimic joint on the chain adds its
  Jacobian column, times its multiplier, to its driver's (the chain rule), and
  q's mimics are set with `Kinematics.apply_mimics`.
- Error: the 6-vector log6(oMf^-1 * target) in the frame, with the frame's
  LOCAL Jacobian; position only: p_target - p(q) with the rows 0..2 of the
  LOCAL_WORLD_ALIGNED Jacobian.
- Step: dx = J^T (J J^T + lambda I)^-1 e (or its n x n form), with Sugihara's
  damping lambda = DAMPING_WEIGHT * |e|^2 + DAMPING_FLOOR (large far from the
  target, vanishing near it, so the last steps are Gauss-Newton's), at most
  STEP_MAX long. After each step the unknowns are put back into their limits
  (a mimic's limits bound its driver too): a revolute joint whose range spans
  a whole turn turns the other way round; a joint at a limit that the step
  pushes outwards is held there and the step is solved again without it
  (clamping alone would crawl along the limit); anything else is clamped.
- Restarts: when the error stalls (the last STALL_WINDOW steps lowered |e| by
  less than STALL_GAIN, or one start took START_ITERATIONS steps), the loop
  starts again from a random configuration within the limits, as TRAC-IK's
  KDL-RR does. The best configuration seen over all starts is returned.

Deterministic: the restarts draw from np.random.default_rng seeded from the
solver's `seed`, the target and the seed configuration (their bytes), so one
call gives the same result whenever and however often it is made, alone or in
a batch. `max_iterations` (steps over all starts) and `max_restarts` bound the
work; `time_limit` (seconds by `clock`, wall time unless told) is for
benchmarks only, since it makes the result depend on the machine's speed.

Units: SI inside (radians, the robot's length unit); tolerances in length
units and radians.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .layer import JointInfo, Kinematics

DAMPING_WEIGHT = 0.1  # lambda = DAMPING_WEIGHT * |e|^2 + DAMPING_FLOOR
DAMPING_FLOOR = 1e-9
STEP_MAX = 1.0  # the longest step (norm over the unknowns, radians and length units)
STALL_WINDOW = 3  # steps over which the error must fall...
STALL_GAIN = 0.1  # ...by at least this fraction, or the loop restarts
START_ITERATIONS = 50  # steps of one start at most
UNBOUNDED_SPAN = math.pi  # restarts of a joint without limits: seed +- this
TURN = 2 * math.pi
RESTART_CANDIDATES = 1

_joint_jacobians = pin.computeJointJacobians
_frame_placement = pin.updateFramePlacement
_frame_jacobian = pin.getFrameJacobian
_log6 = pin.log6
_LOCAL, _WORLD_ALIGNED = pin.ReferenceFrame.LOCAL, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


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


@dataclass(frozen=True)
class IkResult:
    q: np.ndarray  # (nq,) Pinocchio configuration, within limits, mimics applied
    success: bool
    position_error: float  # length units, |p(q) - p_target|
    angle_error: float  # radians, |log3(R(q)^T R_target)|; 0.0 when position_only
    iterations: int
    restarts: int


@dataclass(frozen=True)
class _Unknown:
    info: JointInfo
    lower: float  # -inf / inf when unbounded
    upper: float


class IkSolver:
    """Solves for the settable joints that move frame `frame_id` (see the module)."""

    def __init__(
        self,
        kin: Kinematics,
        frame_id: int,
        *,
        position_only: bool = False,
        tolerance: float = 1e-6,
        angle_tolerance: float = 1e-5,
        max_iterations: int = 1000,
        max_restarts: int = 100,
        time_limit: float | None = None,
        seed: int = 0,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        if not 0 <= frame_id < kin.model.nframes:
            raise ValueError(f"frame id {frame_id} is not a frame of {kin.name}")
        if not (tolerance > 0 and angle_tolerance > 0):
            raise ValueError("tolerances must be positive")
        self.kin = kin
        self.model = kin.model
        self.data = kin.model.createData()  # its own: solving never disturbs kin.data
        self.frame_id = frame_id
        self.position_only = position_only
        self.tolerance = tolerance
        self.angle_tolerance = angle_tolerance
        self.max_iterations = max_iterations
        self.max_restarts = max_restarts
        self.time_limit = time_limit
        self.clock = clock  # what time_limit is measured by (time.thread_time: CPU time)
        self.seed = seed
        self._tol2, self._atol2 = tolerance**2, angle_tolerance**2
        # |log6|^2 below this before the exact test: the linear part of log6 is
        # the position error turned and scaled by at most (1 + angle^2)
        self._close2 = 2 * (tolerance**2 + angle_tolerance**2)
        self.unknowns = _unknowns(kin, frame_id)
        u = self.unknowns
        self.names = [x.info.name for x in u]
        self.lower = np.array([x.lower for x in u])
        self.upper = np.array([x.upper for x in u])
        self._v = np.array([x.info.idx_v for x in u], dtype=int)
        lin = [k for k, x in enumerate(u) if x.info.kind != "continuous"]
        cont = [k for k, x in enumerate(u) if x.info.kind == "continuous"]
        self._lin_x, self._lin_q = np.array(lin, int), np.array([u[k].info.idx_q for k in lin], int)
        self._cont_x = np.array(cont, int)
        self._cont_q = np.array([u[k].info.idx_q for k in cont], int)
        column = {x.info.name: k for k, x in enumerate(u)}
        support = set(self.model.supports[self.model.frames[frame_id].parentJoint])
        by_name = {j.name: j for j in kin.joints}
        # (unknown's column, mimic's velocity index, multiplier) for mimics on the chain,
        # following mimics of mimics down to the settable driver.
        self._mimic_cols: list[tuple[int, int, float]] = []
        for name in kin.mimics:
            if self.model.getJointId(name) not in support:
                continue
            driver, factor = _driver(kin, name)
            if driver in column:
                self._mimic_cols.append((column[driver], by_name[name].idx_v, factor))
        # The common case, an arm: the unknowns are one run of q and of v, in order,
        # with no continuous joint and no mimic on the chain; then x is a slice of q.
        idx_q = [x.info.idx_q for x in u]
        self._q_run = self._v_run = None
        if u and not cont and idx_q == list(range(idx_q[0], idx_q[0] + len(u))):
            self._q_run = slice(idx_q[0], idx_q[0] + len(u))
        v = self._v.tolist()
        if u and not self._mimic_cols and v == list(range(v[0], v[0] + len(u))):
            self._v_run = slice(v[0], v[0] + len(u))
        self._fast_put = self._q_run is not None and not self._mimic_cols
        span = self.upper - self.lower
        wide = np.array([x.info.kind == "revolute" for x in u]) & (span >= TURN)
        self._wide = wide.astype(float) if wide.any() else None

    # -- configurations ------------------------------------------------------------

    def values(self, q: np.ndarray) -> np.ndarray:
        """The unknowns' SI values in q (a continuous joint's angle in (-pi, pi])."""
        x = np.empty(len(self.unknowns))
        x[self._lin_x] = q[self._lin_q]
        x[self._cont_x] = np.arctan2(q[self._cont_q + 1], q[self._cont_q])
        return x

    def configuration(self, q_seed: np.ndarray, x: np.ndarray) -> np.ndarray:
        """q_seed with the unknowns set to x, every mimic joint following its driver."""
        q = self._put(q_seed, x)
        if self.kin.mimics and not self._mimic_cols:
            self.kin.apply_mimics(q[None, :])
        return q

    def _put(self, base: np.ndarray, x: np.ndarray) -> np.ndarray:
        """base with the unknowns set to x; mimics are set only when they move the frame."""
        q = base.copy()
        if self._fast_put:
            q[self._q_run] = x
            return q
        q[self._lin_q] = x[self._lin_x]
        c = x[self._cont_x]
        q[self._cont_q], q[self._cont_q + 1] = np.cos(c), np.sin(c)
        if self._mimic_cols:
            self.kin.apply_mimics(q[None, :])
        return q

    def _clamp(self, x: np.ndarray) -> np.ndarray:
        return np.minimum(np.maximum(x, self.lower), self.upper)

    def _random(self, rng: np.random.Generator, x_seed: np.ndarray) -> np.ndarray:
        lo = np.where(np.isfinite(self.lower), self.lower, x_seed - UNBOUNDED_SPAN)
        hi = np.where(np.isfinite(self.upper), self.upper, x_seed + UNBOUNDED_SPAN)
        return rng.uniform(lo, hi)

    def _restart(
        self, rng: np.random.Generator, x_seed: np.ndarray, q_seed: np.ndarray, target: pin.SE3
    ) -> np.ndarray:
        """The best of RESTART_CANDIDATES random configurations (the smallest error)."""
        if RESTART_CANDIDATES <= 1:
            return self._random(rng, x_seed)
        best, best_e2 = x_seed, math.inf
        model, data, fid = self.model, self.data, self.frame_id
        for _ in range(RESTART_CANDIDATES):
            x = self._random(rng, x_seed)
            pin.forwardKinematics(model, data, self._put(q_seed, x))
            pose = _frame_placement(model, data, fid)
            if self.position_only:
                e = target.translation - pose.translation
            else:
                e = _log6(pose.actInv(target)).vector
            e2 = float(e @ e)
            if e2 < best_e2:
                best, best_e2 = x, e2
        return best

    def _rng(self, target: pin.SE3, q_seed: np.ndarray) -> np.random.Generator:
        """The restarts' generator: seeded from `seed`, the target and the seed
        configuration (a BLAKE2b digest of their bytes)."""
        digest = hashlib.blake2b(digest_size=16)
        digest.update(self.seed.to_bytes(8, "little", signed=True))
        digest.update(np.ascontiguousarray(target.homogeneous, float).tobytes())
        digest.update(np.ascontiguousarray(q_seed, float).tobytes())
        return np.random.default_rng(int.from_bytes(digest.digest(), "little"))

    # -- the loop ------------------------------------------------------------------

    def _evaluate(
        self, q: np.ndarray, target: pin.SE3
    ) -> tuple[np.ndarray, np.ndarray, float, bool]:
        """At q: the error e, the Jacobian J of the frame in the unknowns (a step dx
        moves the frame by about J dx, so J dx = e closes the gap), |e|^2, and
        whether q is within the tolerances."""
        model, data, fid = self.model, self.data, self.frame_id
        _joint_jacobians(model, data, q)  # and the joints' placements
        pose = _frame_placement(model, data, fid)
        if self.position_only:
            jac = _frame_jacobian(model, data, fid, _WORLD_ALIGNED)[:3]
            e = target.translation - pose.translation
            e2 = float(e @ e)
            done = e2 <= self._tol2
        else:
            # log6's derivative is -Jlog6(err^-1) J; Jlog6 is the identity at the
            # target, and leaving it out changed no figure of the benchmark's while
            # saving a sixth of each step.
            err = pose.actInv(target)
            e = _log6(err).vector
            jac = _frame_jacobian(model, data, fid, _LOCAL)
            e2 = float(e @ e)
            done = e2 <= self._close2 and self._within(err, e)
        if self._v_run is not None:
            return e, jac[:, self._v_run], e2, done
        red = jac[:, self._v]
        for k, v, factor in self._mimic_cols:
            red[:, k] += factor * jac[:, v]
        return e, red, e2, done

    def _within(self, err: pin.SE3, e: np.ndarray) -> bool:
        p, w = err.translation, e[3:]  # log6's angular part is log3's
        return float(p @ p) <= self._tol2 and float(w @ w) <= self._atol2

    def residuals(self, q: np.ndarray, target: pin.SE3) -> tuple[float, float]:
        """(position error, angle error) of q; the angle error is 0.0 when position only."""
        pin.framesForwardKinematics(self.model, self.data, q)
        err = self.data.oMf[self.frame_id].actInv(target)
        position = float(np.linalg.norm(err.translation))
        angle = 0.0 if self.position_only else float(np.linalg.norm(pin.log3(err.rotation)))
        return position, angle

    def solve(self, target: pin.SE3, q_seed: np.ndarray) -> IkResult:
        """Joint values putting the frame at `target` (a pin.SE3 in the world), starting
        from `q_seed` (nq,). The best configuration found if none is within tolerance."""
        q_seed = np.asarray(q_seed, float)
        if q_seed.shape != (self.model.nq,):
            raise ValueError(f"q_seed has shape {q_seed.shape}, expected ({self.model.nq},)")
        if not np.all(np.isfinite(target.homogeneous)) or not np.all(np.isfinite(q_seed)):
            raise ValueError("the target and the seed must be finite")
        clock, limit = self.clock, self.time_limit
        deadline = None if limit is None else clock() + limit
        x_seed = self._clamp(self.values(q_seed))
        x = x_seed
        e, jac, e2, done = self._evaluate(self._put(q_seed, x), target)
        best_x, best_e2 = x, e2
        iterations = restarts = started = 0
        rng: np.random.Generator | None = None
        history = [e2]
        n, m = len(x), len(e)
        eye = np.eye(min(n, m))
        tall = n <= m  # solve the n x n system; else the m x m one
        put, evaluate, solve = self._put, self._evaluate, _solve
        lower, upper = self.lower, self.upper
        window, keep = STALL_WINDOW, (1 - STALL_GAIN) ** 2
        step_max2 = STEP_MAX**2
        while not done and iterations < self.max_iterations:
            if deadline is not None and clock() > deadline:
                break
            iterations += 1
            lam = DAMPING_WEIGHT * e2 + DAMPING_FLOOR
            if tall:
                jt = jac.T
                dx = solve(jt @ jac + lam * eye, jt @ e)
            else:
                dx = jac.T @ solve(jac @ jac.T + lam * eye, e)
            length2 = float(dx @ dx)
            if length2 > step_max2:
                dx *= STEP_MAX / math.sqrt(length2) if math.isfinite(length2) else 0.0
            x_new = x + dx
            clamped = x_new.clip(lower, upper)
            if not (clamped == x_new).all():
                x_new = self._into_limits(x, x_new, clamped, jac, e, lam, eye)
            e, jac, e2, done = evaluate(put(q_seed, x_new), target)
            x = x_new
            history.append(e2)
            if e2 < best_e2 or done:
                best_x, best_e2 = x, e2
            if done:
                break
            since = iterations - started
            if (since >= window and e2 > keep * history[-1 - window]) or since >= START_ITERATIONS:
                if restarts >= self.max_restarts:
                    break
                restarts += 1
                rng = rng or self._rng(target, q_seed)
                x = self._restart(rng, x_seed, q_seed, target)
                e, jac, e2, done = evaluate(put(q_seed, x), target)
                if e2 < best_e2 or done:
                    best_x, best_e2 = x, e2
                history, started = [e2], iterations
        q_best = self.configuration(q_seed, best_x)
        position, angle = self.residuals(q_best, target)
        success = position <= self.tolerance and (
            self.position_only or angle <= self.angle_tolerance
        )
        return IkResult(q_best, success, position, angle, iterations, restarts)

    def _into_limits(
        self,
        x: np.ndarray,
        x_new: np.ndarray,
        clamped: np.ndarray,
        jac: np.ndarray,
        e: np.ndarray,
        lam: float,
        eye: np.ndarray,
    ) -> np.ndarray:
        """The step x -> x_new, which `clamped` cuts, put back within the limits (see
        the module)."""
        lower, upper = self.lower, self.upper
        if self._wide is not None:
            x_new = x_new + TURN * self._wide * np.sign(clamped - x_new)
            clamped = x_new.clip(lower, upper)
        # Held: a joint the step pushes out of a limit it is at.
        free = (clamped != x) | (clamped == x_new)
        if free.all():
            return clamped
        jac = jac * free
        if jac.shape[1] <= jac.shape[0]:
            dx = _solve(jac.T @ jac + lam * eye, jac.T @ e)
        else:
            dx = jac.T @ _solve(jac @ jac.T + lam * eye, e)
        length2 = float(dx @ dx)
        if length2 > STEP_MAX**2:
            dx *= STEP_MAX / math.sqrt(length2) if math.isfinite(length2) else 0.0
        return (x + dx).clip(lower, upper)


def _driver(kin: Kinematics, name: str) -> tuple[str, float]:
    """The settable joint a mimic follows at last, and the product of multipliers."""
    factor = 1.0
    seen = set()
    while name in kin.mimics and name not in seen:
        seen.add(name)
        name, f, _ = kin.mimics[name]
        factor *= f
    return name, factor


def _unknowns(kin: Kinematics, frame_id: int) -> list[_Unknown]:
    """The settable joints that move the frame, in the robot's joint order, with
    limits narrowed by the limits of the mimic joints they drive."""
    model = kin.model
    support = set(model.supports[model.frames[frame_id].parentJoint])
    settable = {j.name: j for j in kin.settable}
    wanted = {n for n in settable if model.getJointId(n) in support}
    for name in kin.mimics:
        if model.getJointId(name) in support:
            driver, _ = _driver(kin, name)
            if driver in settable:
                wanted.add(driver)
    out = []
    for j in kin.settable:
        if j.name not in wanted:
            continue
        lo = -math.inf if j.lower is None else j.lower
        hi = math.inf if j.upper is None else j.upper
        for name, (_, _, _) in kin.mimics.items():
            driver, _ = _driver(kin, name)
            if driver != j.name:
                continue
            m_lo, m_hi = _mimic_bounds(kin, name)
            lo, hi = max(lo, m_lo), min(hi, m_hi)
        if lo > hi:  # reversed limits, or mimics no value satisfies: left at the seed
            continue
        out.append(_Unknown(j, lo, hi))
    return out


def _mimic_bounds(kin: Kinematics, name: str) -> tuple[float, float]:
    """The driver values that keep mimic `name` within its own limits."""
    info = next(j for j in kin.joints if j.name == name)
    if info.lower is None or info.upper is None:
        return -math.inf, math.inf
    # Compose the chain of mimics: value = factor * driver + offset.
    factor, offset, cur = 1.0, 0.0, name
    seen = set()
    while cur in kin.mimics and cur not in seen:
        seen.add(cur)
        cur, f, off = kin.mimics[cur]
        factor, offset = factor * f, offset + factor * off
    if factor == 0:
        return -math.inf, math.inf
    a, b = (info.lower - offset) / factor, (info.upper - offset) / factor
    return min(a, b), max(a, b)
