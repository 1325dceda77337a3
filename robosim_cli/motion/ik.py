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
  LOCAL Jacobian, the angular rows weighted by ROTATION_WEIGHT times the
  chain's length per radian (the same solver in any length unit); position
  only: p_target - p(q) with the rows 0..2 of the LOCAL_WORLD_ALIGNED Jacobian.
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

Degrees of freedom: `IkSolver.freedom` takes the frame's Jacobian in the unknowns
(LOCAL_WORLD_ALIGNED) at FREEDOM_SAMPLES configurations drawn within the limits
by a fixed-seed generator. Its largest rank is the frame's degrees of freedom;
the linear and angular rows of all the samples side by side span the directions
the origin ever moves along and the axes the frame ever turns about. What they
leave out never changes (`Freedom`): a SCARA's tool turns about z only, so its
roll and pitch are those of any configuration. `IkSolver.out_of_reach` tells a
target that asks otherwise, for which no search can succeed.

Deterministic: the restarts draw from numpy's PCG64 generator (default_rng's)
whose state is a BLAKE2b digest of the solver's `seed`, the target and the seed
configuration (their bytes), so one call gives the same result whenever and
however often it is made, alone or in a batch. `max_iterations` (steps over all
starts) and `max_restarts` bound the work; `time_limit` (seconds by `clock`, wall
time unless told) is for benchmarks only, since it makes the result depend on
the machine's speed.

Units: SI inside (radians, the robot's length unit); tolerances in length
units and radians.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import CompileError, InputError, Pos, error, remember_source
from ..kinematics.layer import JointInfo, Kinematics
from ..kinematics.transforms import quaternions, rpy_matrix
from ..numbers import fixed_decimals, num, parse_number

DAMPING_WEIGHT = 0.05  # lambda = DAMPING_WEIGHT * |e|^2 + DAMPING_FLOOR
DAMPING_FLOOR = 1e-9
STEP_MAX = 1.5  # the longest step (norm over the unknowns, radians and length units)
STALL_WINDOW = 3  # steps over which the error must fall...
STALL_GAIN = 0.1  # ...by at least this fraction, or the loop restarts
START_ITERATIONS = 50  # steps of one start at most
UNBOUNDED_SPAN = math.pi  # restarts of a joint without limits: seed +- this
TURN = 2 * math.pi
ROTATION_WEIGHT = 0.25  # per unit of the chain's length (see IkSolver)

_joint_jacobians = pin.computeJointJacobians
_frame_placement = pin.updateFramePlacement
_get_frame_jacobian = pin.getFrameJacobian


def _frame_jacobian(model: pin.Model, data: pin.Data, fid: int, frame: object) -> np.ndarray:
    """Pinocchio's frame Jacobian, always 6 x nv: it returns a 1-D array when nv == 1."""
    return _get_frame_jacobian(model, data, fid, frame).reshape(6, model.nv)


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
        self._bits = np.random.PCG64(0)
        self._generator = np.random.Generator(self._bits)
        self.unknowns = _unknowns(kin, frame_id)
        # The angular error's weight against the linear one, in length units per
        # radian: ROTATION_WEIGHT times the chain's length (the offsets between
        # its joints and to the frame), so the solver is the same in any unit.
        chain = list(self.model.supports[self.model.frames[frame_id].parentJoint])[2:]
        length = sum(
            float(np.linalg.norm(self.model.jointPlacements[j].translation)) for j in chain
        )
        length += float(np.linalg.norm(self.model.frames[frame_id].placement.translation))
        self.rotation_weight = ROTATION_WEIGHT * length if length > 0 else 1.0
        self._tol2 = tolerance**2
        self._atol2 = (angle_tolerance * self.rotation_weight) ** 2  # on the weighted error
        # |e|^2 below this before the exact test: log6's linear part is the position
        # error turned and scaled by at most (1 + angle^2)
        self._close2 = 2 * (self._tol2 + self._atol2)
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
        self._cont_q1 = self._cont_q + 1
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
        # Revolute joints whose range spans a turn, and that drive no mimic on the chain
        # (a turn of theirs moves such a mimic by multiplier x a turn).
        drivers = {k for k, _, _ in self._mimic_cols}
        span = self.upper - self.lower
        wide = np.array(
            [x.info.kind == "revolute" and k not in drivers for k, x in enumerate(u)], dtype=bool
        ) & (span >= TURN)
        self._wide = wide.astype(float) if wide.any() else None

    # -- configurations ------------------------------------------------------------

    def values(self, q: np.ndarray) -> np.ndarray:
        """The unknowns' SI values in q (a continuous joint's angle in (-pi, pi])."""
        if self._q_run is not None:
            return q[self._q_run].copy()
        x = np.empty(len(self.unknowns))
        x[self._lin_x] = q[self._lin_q]
        x[self._cont_x] = np.arctan2(q[self._cont_q1], q[self._cont_q])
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
        q[self._cont_q], q[self._cont_q1] = np.cos(c), np.sin(c)
        if self._mimic_cols:
            self.kin.apply_mimics(q[None, :])
        return q

    def _restart_box(self, x_seed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Where restarts draw from: (lower end, span) per unknown; a joint without
        limits within UNBOUNDED_SPAN of its seed value."""
        lo = np.where(np.isfinite(self.lower), self.lower, x_seed - UNBOUNDED_SPAN)
        hi = np.where(np.isfinite(self.upper), self.upper, x_seed + UNBOUNDED_SPAN)
        return lo, hi - lo

    def _rng(self, target: pin.SE3, q_seed: np.ndarray) -> np.random.Generator:
        """The restarts' generator: numpy's PCG64 (default_rng's) whose state is a
        BLAKE2b digest of `seed`, the target and the seed configuration. (Setting
        the state costs a tenth of seeding through a SeedSequence.)"""
        digest = hashlib.blake2b(digest_size=32)
        digest.update(self.seed.to_bytes(8, "little", signed=True))
        digest.update(np.ascontiguousarray(target.homogeneous, float).tobytes())
        digest.update(np.ascontiguousarray(q_seed, float).tobytes())
        word = digest.digest()
        self._bits.state = {
            "bit_generator": "PCG64",
            "state": {
                "state": int.from_bytes(word[:16], "little"),
                "inc": int.from_bytes(word[16:], "little") | 1,
            },
            "has_uint32": 0,
            "uinteger": 0,
        }
        return self._generator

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
            e2 = e.dot(e)
            done = e2 <= self._tol2
        else:
            # log6's derivative is -Jlog6(err^-1) J; Jlog6 is the identity at the
            # target, and leaving it out changed no figure of the benchmark's while
            # saving a sixth of each step. The angular rows are weighted.
            err = pose.actInv(target)
            e = _log6(err).vector
            jac = _frame_jacobian(model, data, fid, _LOCAL)
            w = self.rotation_weight
            e[3:] *= w
            jac[3:] *= w
            e2 = e.dot(e)
            done = e2 <= self._close2 and self._within(err, e)
        if self._v_run is not None:
            return e, jac[:, self._v_run], e2, done
        return e, self._in_unknowns(jac), e2, done

    def _in_unknowns(self, jac: np.ndarray) -> np.ndarray:
        """A 6 x nv Jacobian's columns of the unknowns, a mimic's column on the chain
        added to its driver's times the multiplier."""
        if self._v_run is not None:
            return jac[:, self._v_run]
        red = jac[:, self._v]
        for k, v, factor in self._mimic_cols:
            red[:, k] += factor * jac[:, v]
        return red

    def _within(self, err: pin.SE3, e: np.ndarray) -> bool:
        p, w = err.translation, e[3:]  # log6's angular part is log3's (weighted here)
        return bool(p.dot(p) <= self._tol2 and w.dot(w) <= self._atol2)

    def residuals(self, q: np.ndarray, target: pin.SE3) -> tuple[float, float]:
        """(position error, angle error) of q; the angle error is 0.0 when position only."""
        pin.forwardKinematics(self.model, self.data, q)
        err = _frame_placement(self.model, self.data, self.frame_id).actInv(target)
        p = err.translation
        position = math.sqrt(p.dot(p))
        if self.position_only:
            return position, 0.0
        w = pin.log3(err.rotation)
        return position, math.sqrt(w.dot(w))

    def solve(self, target: pin.SE3, q_seed: np.ndarray) -> IkResult:
        """Joint values putting the frame at `target` (a pin.SE3 in the world), starting
        from `q_seed` (nq,). The best configuration found if none is within tolerance."""
        q_seed = np.asarray(q_seed, float)
        if q_seed.shape != (self.model.nq,):
            raise ValueError(f"q_seed has shape {q_seed.shape}, expected ({self.model.nq},)")
        # (A sum is finite when every term is, and costs a third of isfinite().all().)
        if not math.isfinite(q_seed.sum() + target.translation.sum() + target.rotation.sum()):
            raise ValueError("the target and the seed must be finite")
        if not self.unknowns:  # nothing moves the frame (Pinocchio's Jacobians need nv > 0)
            position, angle = self.residuals(q_seed, target)
            ok = position**2 <= self._tol2 and (
                self.position_only or (angle * self.rotation_weight) ** 2 <= self._atol2
            )
            return IkResult(q_seed.copy(), ok, position, angle, 0, 0)
        clock, limit = self.clock, self.time_limit
        deadline = None if limit is None else clock() + limit
        x_seed = self.values(q_seed).clip(self.lower, self.upper)
        x = x_seed
        e, jac, e2, done = self._evaluate(self._put(q_seed, x), target)
        best_x, best_e2 = x, e2
        iterations = restarts = started = 0
        rng: np.random.Generator | None = None
        box_lo = box_span = x_seed
        history = [e2]
        n, m = len(x), len(e)
        tall = n <= m  # solve the n x n system; else the m x m one
        diagonal = slice(None, None, min(n, m) + 1)
        put, evaluate, solve = self._put, self._evaluate, _solve
        lower, upper = self.lower, self.upper
        window, keep = STALL_WINDOW, (1 - STALL_GAIN) ** 2
        step_max2 = STEP_MAX**2
        # (ndarray.dot and tobytes: numpy's @ and == .all() cost twice and ten times as
        # much on these small arrays, and the loop is mostly such calls.)
        while not done and iterations < self.max_iterations:
            if deadline is not None and clock() > deadline:
                break
            iterations += 1
            lam = DAMPING_WEIGHT * e2 + DAMPING_FLOOR
            jt = jac.T
            if tall:
                a = jt.dot(jac)
                a.ravel()[diagonal] += lam
                dx = solve(a, jt.dot(e))
            else:
                a = jac.dot(jt)
                a.ravel()[diagonal] += lam
                dx = jt.dot(solve(a, e))
            length2 = dx.dot(dx)
            if not length2 <= step_max2:  # too long, or not a number: no step
                dx = dx * (STEP_MAX / math.sqrt(length2)) if math.isfinite(length2) else 0 * x
            x_new = x + dx
            clamped = x_new.clip(lower, upper)
            if clamped.tobytes() != x_new.tobytes():
                x_new = self._into_limits(x, x_new, clamped, jac, e, lam)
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
                if rng is None:
                    rng, (box_lo, box_span) = self._rng(target, q_seed), self._restart_box(x_seed)
                x = rng.random(n) * box_span + box_lo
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
    ) -> np.ndarray:
        """The step x -> x_new, which `clamped` cuts, put back within the limits (see
        the module)."""
        lower, upper = self.lower, self.upper
        if self._wide is not None:
            x_new = x_new + TURN * self._wide * np.sign(clamped - x_new)
            clamped = x_new.clip(lower, upper)
            if clamped.tobytes() == x_new.tobytes():
                return clamped
        # Held: a joint the step pushes out of a limit it is at.
        free = (clamped != x) | (clamped == x_new)
        if free.all():
            return clamped
        jac = jac * free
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
        if not length2 <= STEP_MAX**2:
            dx = dx * (STEP_MAX / math.sqrt(length2)) if math.isfinite(length2) else 0 * x
        return (x + dx).clip(lower, upper)

    # -- what the frame can match ------------------------------------------------------

    def freedom(self, q_seed: np.ndarray) -> Freedom:
        """The frame's degrees of freedom in the unknowns, and the directions it never
        moves along (see Freedom), from its Jacobian at FREEDOM_SAMPLES configurations
        drawn within the limits by a fixed-seed generator (the others at q_seed)."""
        q_seed = np.asarray(q_seed, float)
        model, data, fid = self.model, self.data, self.frame_id
        pin.framesForwardKinematics(model, data, q_seed)
        home = data.oMf[fid].copy()
        n = len(self.unknowns)
        if n == 0:
            return Freedom(0, 0, np.zeros((3, 0)), np.zeros((3, 0)), home)
        lo, span = self._restart_box(self.values(q_seed).clip(self.lower, self.upper))
        rng = np.random.default_rng(FREEDOM_SEED)
        jacobians = []
        for _ in range(FREEDOM_SAMPLES):
            q = self._put(q_seed, rng.random(n) * span + lo)
            _joint_jacobians(model, data, q)
            _frame_placement(model, data, fid)
            jac = self._in_unknowns(_frame_jacobian(model, data, fid, _WORLD_ALIGNED))
            jac[3:] *= self.rotation_weight  # length units per radian, as the error's
            jacobians.append(jac)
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

    def out_of_reach(self, freedom: Freedom, target: pin.SE3) -> bool:
        """Whether no configuration can be within the tolerances of `target`, because
        the target asks for a position or orientation the frame can never take."""
        position, angle = freedom.mismatch(target)
        return position > self.tolerance or (
            not self.position_only and angle > self.angle_tolerance
        )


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
        along = self.moves_along
        position = float(np.linalg.norm(gap - along @ (along.T @ gap)))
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


# -- targets and reports for `robosim ik` ------------------------------------------------


def quaternion_matrix(quat: Sequence[float]) -> np.ndarray:
    """The rotation of a quaternion x y z w, normalised; ValueError when it is zero."""
    x, y, z, w = (float(c) for c in quat)
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not norm > 1e-12 or not math.isfinite(norm):
        raise ValueError("a quaternion of length zero is no rotation")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def target_pose(xyz: Sequence[float], rotation: np.ndarray | None) -> pin.SE3:
    """A target as Pinocchio's SE3 (the identity rotation when only a position)."""
    rot = np.eye(3) if rotation is None else np.asarray(rotation, float)
    return pin.SE3(rot, np.asarray(xyz, float).copy())


@dataclass(frozen=True)
class Targets:
    """A batch of targets: N positions, N rotations (None: positions only), each
    row's line in a CSV file (None for .npy), and what the orientation was given as."""

    xyz: np.ndarray  # N x 3, length units
    rotations: np.ndarray | None  # N x 3 x 3
    lines: list[int] | None
    orientation: str | None  # "quat", "rpy" or None

    def pose(self, i: int) -> pin.SE3:
        return target_pose(self.xyz[i], None if self.rotations is None else self.rotations[i])

    def where(self, path: Path, i: int) -> str:
        return f"{path}:{self.lines[i]}" if self.lines else f"{path} row {i + 1}"


POSITION = ("x", "y", "z")
QUATERNION = ("qx", "qy", "qz", "qw")
RPY = ("roll", "pitch", "yaw")
TARGET_HEADER = "x,y,z[,qx,qy,qz,qw | roll,pitch,yaw] (or exactly x,y,z,r,p,y)"


def read_targets(path: Path) -> Targets:
    """Targets from a .csv (a header x,y,z[,qx,qy,qz,qw | roll,pitch,yaw], angles in
    degrees, positions in length units) or a .npy (N x 3 or N x 7: x y z qx qy qz qw,
    SI), with located errors."""
    suffix = path.suffix.lower()
    if suffix == ".npy":
        return _read_npy_targets(path)
    if suffix == ".csv":
        return _read_csv_targets(path)
    raise InputError(f"--batch {path}: expected a .csv or .npy file of targets")


def _read_npy_targets(path: Path) -> Targets:
    try:
        values = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise InputError(f"{path}: not a .npy array of numbers") from exc
    if values.ndim == 1 and values.shape[0] in (3, 7):
        values = values[None, :]
    if values.ndim != 2 or values.shape[1] not in (3, 7):
        raise InputError(
            f"{path}: expected an N x 3 (x y z) or N x 7 (x y z qx qy qz qw) array of "
            f"targets, got shape {values.shape}"
        )
    if not (np.issubdtype(values.dtype, np.integer) or np.issubdtype(values.dtype, np.floating)):
        raise InputError(f"{path}: expected real numbers, got dtype {values.dtype}")
    values = values.astype(float)
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        r, c = bad[0]
        names = (*POSITION, *QUATERNION)
        raise InputError(
            f"{path}: row {r + 1}, column {c + 1} ({names[c]}) is {values[r, c]}, "
            "not a finite number"
        )
    rotations = None
    if values.shape[1] == 7:
        rotations = np.empty((len(values), 3, 3))
        for i, quat in enumerate(values[:, 3:]):
            try:
                rotations[i] = quaternion_matrix(quat)
            except ValueError as exc:
                raise InputError(f"{path}: row {i + 1}: {exc}") from exc
    return Targets(values[:, :3].copy(), rotations, None, "quat" if rotations is not None else None)


SHORT_HEADER = ["x", "y", "z", "r", "p", "y"]  # the only header with r, p, y


def _header_names(header: list[str]) -> list[str]:
    """The header's names, lower case; r,p,y read as roll,pitch,yaw only in the header
    x,y,z,r,p,y exactly (elsewhere two columns named y would be ambiguous)."""
    out = [name.lower() for name in header]
    if out == SHORT_HEADER:
        return [*POSITION, *RPY]
    return out


def _read_csv_targets(path: Path) -> Targets:
    try:
        text = path.read_text(encoding="utf-8-sig")  # a spreadsheet's byte-order mark
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read {path}: {exc}") from exc
    remember_source(str(path), text)
    rows = list(csv.reader(io.StringIO(text)))
    lines = [i + 1 for i, r in enumerate(rows) if any(c.strip() for c in r)]
    rows = [r for r in rows if any(c.strip() for c in r)]
    if not rows:
        raise InputError(f"{path}: empty batch file (expected a header row {TARGET_HEADER})")
    raw = [c.strip() for c in rows[0]]
    names = _header_names(raw)

    def header_error(message: str, col: int = 0) -> CompileError:
        at = sum(len(c) + 1 for c in rows[0][:col]) + 1
        return CompileError([error(message, Pos(str(path), lines[0], at))])

    known = (*POSITION, *QUATERNION, *RPY)
    short = "r, p, y stand for roll, pitch, yaw only in the header x,y,z,r,p,y exactly"
    for c, name in enumerate(names):
        if name in ("r", "p"):
            raise header_error(f"column '{raw[c]}': {short}; else name them roll,pitch,yaw", c)
        if name not in known:
            raise header_error(f"unknown column '{raw[c]}'; the header is {TARGET_HEADER}", c)
        if names.count(name) > 1:
            hint = f" ({short})" if name == "y" else ""
            second = c + 1 + names[c + 1 :].index(name)
            raise header_error(f"column '{raw[second]}' is named twice{hint}", second)
    missing = [n for n in POSITION if n not in names]
    if missing:
        raise header_error(f"no column {', '.join(missing)}; the header is {TARGET_HEADER}")
    has_quat = [n for n in QUATERNION if n in names]
    has_rpy = [n for n in RPY if n in names]
    if has_quat and has_rpy:
        raise header_error("give the orientation as qx,qy,qz,qw or as roll,pitch,yaw, not both")
    for group, given in ((QUATERNION, has_quat), (RPY, has_rpy)):
        if given and len(given) != len(group):
            lacking = ", ".join(n for n in group if n not in given)
            raise header_error(f"the orientation lacks column {lacking}")
    columns = [names.index(n) for n in (*POSITION, *(has_quat or has_rpy))]
    values = np.empty((len(rows) - 1, len(columns)))
    for r, (row, line) in enumerate(zip(rows[1:], lines[1:])):
        if len(row) != len(names):
            raise CompileError(
                [
                    error(
                        f"row has {len(row)} values, the header names {len(names)} columns",
                        Pos(str(path), line, 1),
                    )
                ]
            )
        for k, c in enumerate(columns):
            value = parse_number(row[c])
            if value is None:
                col = sum(len(x) + 1 for x in row[:c]) + 1
                message = f"{row[c].strip()!r} is not a finite number"
                raise CompileError([error(message, Pos(str(path), line, col))])
            values[r, k] = value
    rotations = None
    if has_quat:
        rotations = np.empty((len(values), 3, 3))
        for i, quat in enumerate(values[:, 3:]):
            try:
                rotations[i] = quaternion_matrix(quat)
            except ValueError as exc:
                col = sum(len(x) + 1 for x in rows[i + 1][: names.index("qx")]) + 1
                raise CompileError([error(str(exc), Pos(str(path), lines[i + 1], col))]) from exc
    elif has_rpy:
        rotations = np.array([rpy_matrix(*np.radians(v[3:])) for v in values])
    kind = "quat" if has_quat else "rpy" if has_rpy else None
    return Targets(values[:, :3].copy(), rotations, lines[1:], kind)


def angle_si(info: JointInfo, si: float) -> float:
    """A continuous joint's angle in (-pi, pi]; others as they are."""
    if info.kind == "continuous" and si <= -math.pi:
        return si + TURN
    return si


def joint_si(kin: Kinematics, q: np.ndarray) -> dict[str, float]:
    """Every 1-dof joint's SI value in q; continuous joints in (-pi, pi]."""
    out = {}
    for j in kin.joints:
        if j.kind == "other":
            continue
        si = math.atan2(q[j.idx_q + 1], q[j.idx_q]) if j.kind == "continuous" else q[j.idx_q]
        out[j.name] = angle_si(j, float(si)) + 0.0
    return out


def canonical_seed(kin: Kinematics, q: np.ndarray) -> np.ndarray:
    """q as `Kinematics.configuration` builds it from the joint values it shows: the
    seed a solution gives the next target of a batch is then bit for bit the one
    its printed -j values give a single solve."""
    settable = {j.name for j in kin.settable}
    values = {n: v for n, v in joint_si(kin, q).items() if n in settable}
    base = q.copy()
    out = kin.configuration(values, degrees=False, limits=False)
    for j in kin.joints:  # multi-dof joints (a floating base) as they were
        if j.kind == "other":
            out[j.idx_q : j.idx_q + j.nq] = base[j.idx_q : j.idx_q + j.nq]
    return out


def ik_units(kin: Kinematics, degrees: bool, position_only: bool) -> dict:
    angle = "deg" if degrees else "rad"
    out: dict = {
        "joints": {j.name: j.unit(degrees) for j in kin.joints if j.kind != "other"},
        "position_error": "m",
        "target": {"xyz": "m"},
    }
    if not position_only:
        out["angle_error"] = angle
        out["target"]["quat"] = "x y z w, unit quaternion with w >= 0"
    return out


def solution_report(
    kin: Kinematics,
    solver: IkSolver,
    frame: str,
    target: pin.SE3,
    result: IkResult,
    degrees: bool,
) -> dict:
    """What `robosim ik` prints of one solve, in user units."""
    si = joint_si(kin, result.q)
    by_name = {j.name: j for j in kin.joints}
    joints = {n: by_name[n].user_value(v, degrees) for n, v in si.items()}
    report: dict = {
        "units": ik_units(kin, degrees, solver.position_only),
        "frame": frame,
        "target": {"xyz": [float(c) for c in target.translation]},
        "position_only": solver.position_only,
        "success": result.success,
        "position_error": result.position_error,
    }
    if not solver.position_only:
        report["target"]["quat"] = [float(c) + 0.0 for c in quaternions(target.rotation)]
        report["angle_error"] = math.degrees(result.angle_error) if degrees else result.angle_error
    report |= {
        "iterations": result.iterations,
        "restarts": result.restarts,
        "joints": joints,
        "solved": list(solver.names),
        "mimics": {n: kin.mimics[n][0] for n in kin.mimics},
    }
    return report


def joint_spec(report: dict, kin: Kinematics) -> str:
    """The settable joints' values as a -j string (numbers that read back exactly)."""
    settable = [j.name for j in kin.settable]
    return ",".join(f"{n}={num(report['joints'][n])}" for n in settable)


def residual_text(report: dict) -> str:
    units = report["units"]
    text = f"position error {report['position_error']:.3g} m"
    if "angle_error" in report:
        text += f", angle error {report['angle_error']:.3g} {units['angle_error']}"
    return text


def render_table(report: dict, kin: Kinematics) -> str:
    joints, units = report["joints"], report["units"]["joints"]
    solved = set(report["solved"])
    w = max([5, *(len(n) for n in joints)])
    lines = [f"{'joint':<{w}}  {'value':>12}  unit"]
    for name, value in joints.items():
        if name in report["mimics"]:
            why = f"  (follows {report['mimics'][name]})"
        else:
            why = "" if name in solved else "  (seed: does not move the frame)"
        lines.append(f"{name:<{w}}  {fixed_decimals(value, 6):>12}  {units[name]:<4}{why}".rstrip())
    how = "position only" if report["position_only"] else "position and orientation"
    lines.append(
        f"{report['frame']}: {how} within tolerance; {residual_text(report)}; "
        f"{report['iterations']} iterations, {report['restarts']} restarts"
    )
    lines.append(f"-j {joint_spec(report, kin)}")
    return "\n".join(lines)


def render_json(report: dict) -> str:
    return json.dumps(report, indent=2)


def batch_columns(kin: Kinematics, position_only: bool) -> list[str]:
    """The columns of a batch's rows: index, success, residuals, the settable joints."""
    residuals = ["position_error"] + ([] if position_only else ["angle_error"])
    return ["index", "success", *residuals, *(j.name for j in kin.settable)]


def batch_csv(
    kin: Kinematics, results: Sequence[IkResult], degrees: bool, position_only: bool
) -> str:
    """One CSV row per target: index, success (1 or 0), position error (length units),
    angle error (deg, or rad), the settable joints' values (deg or rad, length units)."""
    out = io.StringIO()
    out.write(",".join(batch_columns(kin, position_only)) + "\n")
    settable = kin.settable
    for i, r in enumerate(results):
        si = joint_si(kin, r.q)
        cells = [str(i), "1" if r.success else "0", repr(r.position_error)]
        if not position_only:
            cells.append(repr(math.degrees(r.angle_error) if degrees else r.angle_error))
        cells += [repr(j.user_value(si[j.name], degrees)) for j in settable]
        out.write(",".join(cells) + "\n")
    return out.getvalue()


def batch_array(kin: Kinematics, results: Sequence[IkResult]) -> np.ndarray:
    """N x (3 + settable joints): success (1.0 or 0.0), position error (length
    units), angle error (rad; 0 when position only), joint values (rad, length
    units) in `robosim joints` order: the last columns are a .npy batch for fk."""
    settable = kin.settable
    out = np.empty((len(results), 3 + len(settable)))
    for i, r in enumerate(results):
        si = joint_si(kin, r.q)
        out[i, :3] = (1.0 if r.success else 0.0, r.position_error, r.angle_error)
        out[i, 3:] = [si[j.name] for j in settable]
    return out


def solve_batch(
    solver: IkSolver,
    kin: Kinematics,
    targets: Targets,
    q_seed: np.ndarray,
    progress: Callable[[int], None] | None = None,
    freedom: Freedom | None = None,
) -> list[IkResult]:
    """Every target, each seeded from the last solution found (the first, and any
    before a solution, from q_seed): a dense sequence gives a smooth joint sequence.
    With `freedom`, a target the frame can never match (IkSolver.out_of_reach) is
    not searched: its result is the seed, unsolved, with the seed's residuals."""
    results = []
    seed = q_seed
    for i in range(len(targets.xyz)):
        target = targets.pose(i)
        if freedom is not None and solver.out_of_reach(freedom, target):
            position, angle = solver.residuals(seed, target)
            result = IkResult(seed.copy(), False, position, angle, 0, 0)
        else:
            result = solver.solve(target, seed)
        results.append(result)
        if result.success:
            seed = canonical_seed(kin, result.q)
        if progress is not None:
            progress(i + 1)
    return results
