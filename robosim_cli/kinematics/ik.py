"""Inverse kinematics: joint values that put one frame at a target pose.

`IkSolver(kin, frame_id).solve(target, q_seed)` runs a Levenberg-Marquardt
(damped least-squares) loop on Pinocchio's frame Jacobian:

- Unknowns: the settable joints (revolute, continuous, prismatic, not mimics)
  that move the frame: those on its chain, and the drivers of mimic joints on
  it. Everything else stays at the seed. A continuous joint is one angle
  (Pinocchio's q holds its cos and sin). A mimic joint on the chain adds its
  Jacobian column, times its multiplier, to its driver's (the chain rule), and
  q's mimics are set with `Kinematics.apply_mimics`.
- Error: the 6-vector log6(oMf^-1 * target) in the frame (LOCAL), whose
  Jacobian is -Jlog6(err^-1) . J_local; position only: p_target - p(q) with the rows
  0..2 of the LOCAL_WORLD_ALIGNED Jacobian.
- Step: dx = J^T (J J^T + lambda I)^-1 e, lambda = mu * |e|^2 + LAMBDA_MIN; a
  step is kept when it lowers |e| (mu shrinks), refused otherwise (mu grows).
  After each step every unknown is clamped into its limits (a mimic's limits
  bound its driver too).
- Restarts: when the error stalls (mu runs away, or the last STALL_WINDOW kept
  steps lowered |e| by less than STALL_GAIN), the loop starts again from a
  random configuration within the limits, as TRAC-IK's KDL-RR does. The best
  configuration seen over all starts is returned.

Deterministic: the restarts draw from np.random.default_rng seeded from the
solver's `seed`, the target and the seed configuration (their bytes), so one
call gives the same result whenever and however often it is made, alone or in
a batch. `max_iterations` (over all starts) and `max_restarts` bound the work;
`time_limit` (seconds, wall clock) is for benchmarks only, since it makes the
result depend on the machine's speed.

Units: SI inside (radians, the robot's length unit); tolerances in length
units and radians.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .layer import JointInfo, Kinematics

LAMBDA_MIN = 1e-9  # the smallest damping: keeps J J^T + lambda I invertible
MU_START = 1e-3  # lambda = mu * |e|^2 + LAMBDA_MIN at the first step
MU_MIN = 1e-8
STEP_MAX = 1.0  # radians or length units: the longest step of one joint
MAX_REJECTS = 5  # refused steps in a row: the loop is stuck, restart
STALL_WINDOW = 3  # kept steps over which the error must fall...
STALL_GAIN = 0.1  # ...by at least this fraction, or the loop restarts
UNBOUNDED_SPAN = math.pi  # restarts of a joint without limits: seed +- this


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
        self.seed = seed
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
            info = by_name[name]
            if self.model.getJointId(name) not in support:
                continue
            driver, factor = _driver(kin, name)
            if driver in column:
                self._mimic_cols.append((column[driver], info.idx_v, factor))
        self._has_mimics = bool(kin.mimics)

    # -- configurations ------------------------------------------------------------

    def values(self, q: np.ndarray) -> np.ndarray:
        """The unknowns' SI values in q (a continuous joint's angle in (-pi, pi])."""
        x = np.empty(len(self.unknowns))
        x[self._lin_x] = q[self._lin_q]
        x[self._cont_x] = np.arctan2(q[self._cont_q + 1], q[self._cont_q])
        return x

    def _put(self, base: np.ndarray, x: np.ndarray) -> np.ndarray:
        q = base.copy()
        q[self._lin_q] = x[self._lin_x]
        c = x[self._cont_x]
        q[self._cont_q], q[self._cont_q + 1] = np.cos(c), np.sin(c)
        if self._has_mimics:
            self.kin.apply_mimics(q[None, :])
        return q

    def _clamp(self, x: np.ndarray) -> np.ndarray:
        return np.minimum(np.maximum(x, self.lower), self.upper)

    def _random(self, rng: np.random.Generator, x_seed: np.ndarray) -> np.ndarray:
        lo = np.where(np.isfinite(self.lower), self.lower, x_seed - UNBOUNDED_SPAN)
        hi = np.where(np.isfinite(self.upper), self.upper, x_seed + UNBOUNDED_SPAN)
        return rng.uniform(lo, hi)

    def _rng(self, target: pin.SE3, q_seed: np.ndarray) -> np.random.Generator:
        words = np.concatenate(
            [
                np.ascontiguousarray(target.homogeneous, float).view(np.uint32).ravel(),
                np.ascontiguousarray(q_seed, float).view(np.uint32).ravel(),
            ]
        )
        return np.random.default_rng(np.random.SeedSequence([self.seed, *words.tolist()]))

    # -- the loop ------------------------------------------------------------------

    def _evaluate(
        self, q: np.ndarray, target: pin.SE3
    ) -> tuple[np.ndarray, np.ndarray, float, bool]:
        """Error vector e, minus its Jacobian in the unknowns (-de/dx: a step dx
        moves the frame by about red @ dx, so red @ dx = e closes the gap), |e|, and
        whether q is within the tolerances."""
        model, data, fid = self.model, self.data, self.frame_id
        if self.position_only:
            pin.computeJointJacobians(model, data, q)  # and the joints' placements
            pose = pin.updateFramePlacement(model, data, fid)
            jac = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
            e = target.translation - pose.translation
            done = bool(e @ e <= self.tolerance**2)
        else:
            pin.computeJointJacobians(model, data, q)
            pose = pin.updateFramePlacement(model, data, fid)
            jac = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL)
            err = pose.actInv(target)
            e = pin.log6(err).vector
            jac = pin.Jlog6(err.inverse()) @ jac
            p, w = err.translation, e[3:]  # log6's angular part is log3's
            done = bool(p @ p <= self.tolerance**2 and w @ w <= self.angle_tolerance**2)
        red = jac[:, self._v]
        for k, v, factor in self._mimic_cols:
            red[:, k] += factor * jac[:, v]
        return e, red, float(math.sqrt(e @ e)), done

    def residuals(self, q: np.ndarray, target: pin.SE3) -> tuple[float, float]:
        """(position error, angle error) of q; the angle error is 0.0 when position only."""
        pin.framesForwardKinematics(self.model, self.data, q)
        err = self.data.oMf[self.frame_id].actInv(target)
        position = float(np.linalg.norm(err.translation))
        angle = 0.0 if self.position_only else float(np.linalg.norm(pin.log3(err.rotation)))
        return position, angle

    @staticmethod
    def _step(jac: np.ndarray, e: np.ndarray, lam: float, eye: np.ndarray) -> np.ndarray:
        """The damped least-squares step: argmin |jac dx - e|^2 + lam |dx|^2, no
        coordinate longer than STEP_MAX."""
        if jac.shape[1] <= jac.shape[0]:
            dx = np.linalg.solve(jac.T @ jac + lam * eye, jac.T @ e)
        else:
            dx = jac.T @ np.linalg.solve(jac @ jac.T + lam * eye, e)
        longest = np.abs(dx).max()
        return dx * (STEP_MAX / longest) if longest > STEP_MAX else dx

    def solve(self, target: pin.SE3, q_seed: np.ndarray) -> IkResult:
        """Joint values putting the frame at `target` (a pin.SE3 in the world), starting
        from `q_seed` (nq,). The best configuration found if none is within tolerance."""
        q_seed = np.asarray(q_seed, float)
        if q_seed.shape != (self.model.nq,):
            raise ValueError(f"q_seed has shape {q_seed.shape}, expected ({self.model.nq},)")
        if not np.all(np.isfinite(target.homogeneous)) or not np.all(np.isfinite(q_seed)):
            raise ValueError("the target and the seed must be finite")
        deadline = None if self.time_limit is None else time.perf_counter() + self.time_limit
        x_seed = self._clamp(self.values(q_seed))
        x = x_seed
        q = self._put(q_seed, x)
        e, jac, norm, done = self._evaluate(q, target)
        best_x, best_norm = x, norm
        iterations = restarts = 0
        rng: np.random.Generator | None = None
        mu, rejected = MU_START, 0
        history = [norm]
        n = len(x)
        eye = np.eye(min(n, len(e)))
        while not done and iterations < self.max_iterations:
            if deadline is not None and time.perf_counter() > deadline:
                break
            iterations += 1
            lam = mu * norm * norm + LAMBDA_MIN
            x_new = x + self._step(jac, e, lam, eye)
            # A joint at a limit that the step pushes outwards is held there, and the
            # step is solved again without it (clamping alone crawls along the limit).
            held = ((x_new > self.upper) & (x >= self.upper)) | (
                (x_new < self.lower) & (x <= self.lower)
            )
            if held.any():
                free = jac.copy()
                free[:, held] = 0.0
                x_new = x + self._step(free, e, lam, eye)
            x_new = self._clamp(x_new)
            q_new = self._put(q_seed, x_new)
            e_new, jac_new, norm_new, done_new = self._evaluate(q_new, target)
            stalled = False
            if norm_new < norm:
                x, q, e, jac, norm, done = x_new, q_new, e_new, jac_new, norm_new, done_new
                mu = max(mu * 0.1, MU_MIN)
                history.append(norm)
                if norm < best_norm:
                    best_x, best_norm = x, norm
                if len(history) > STALL_WINDOW:
                    stalled = norm > (1 - STALL_GAIN) * history[-1 - STALL_WINDOW]
                rejected = 0
            else:
                mu *= 10.0
                rejected += 1
                stalled = rejected >= MAX_REJECTS
            if stalled and not done:
                if restarts >= self.max_restarts:
                    break
                restarts += 1
                rng = rng or self._rng(target, q_seed)
                x = self._random(rng, x_seed)
                q = self._put(q_seed, x)
                e, jac, norm, done = self._evaluate(q, target)
                if norm < best_norm:
                    best_x, best_norm = x, norm
                mu, rejected, history = MU_START, 0, [norm]
        if done:
            best_x = x
        q_best = self._put(q_seed, best_x)
        position, angle = self.residuals(q_best, target)
        success = position <= self.tolerance and (
            self.position_only or angle <= self.angle_tolerance
        )
        return IkResult(q_best, success, position, angle, iterations, restarts)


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
