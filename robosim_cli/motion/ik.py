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
- Compiled: for a tree robot the starts run in C (_lm.c, packed by ik_kernel.py),
  the same loop step for step (the same iterations and restarts, q within
  rounding); restarts, their draws and the final check stay here. Robots with
  closed loops, and a checkout whose extension is not built, run the loop in
  Python (ik_search.py). Either way success is Pinocchio's verdict on the answer.
- Reach: a target farther from the chain's first moving joint than every offset
  of the chain at full length (reach.ChainReach) is unreachable: it is said at
  once with the seed as the answer, or, with `closest`, searched for the closest
  pose (the viewer's drag, path's waypoints). `IkResult.stop` says why a search
  ended (ik_search.Stop).

Degrees of freedom: `IkSolver.freedom` (see freedom.py).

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

import hashlib
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..kinematics import mimic
from ..kinematics.layer import Kinematics
from .freedom import Freedom, measure_freedom
from .ik_kernel import Chain
from .ik_loops import LoopSteps
from .ik_search import (
    DAMPING_FLOOR,
    DAMPING_WEIGHT,
    ROTATION_WEIGHT,
    STALL_GAIN,
    STALL_WINDOW,
    START_ITERATIONS,
    STEP_MAX,
    TURN,
    UNBOUNDED_SPAN,
    Restarts,
    Stop,
    compiled_search,
    python_search,
)
from .reach import ChainReach
from .unknowns import unknowns

_joint_jacobians = pin.computeJointJacobians
_frame_placement = pin.updateFramePlacement
_get_frame_jacobian = pin.getFrameJacobian


def _frame_jacobian(model: pin.Model, data: pin.Data, fid: int, frame: object) -> np.ndarray:
    """Pinocchio's frame Jacobian, always 6 x nv: it returns a 1-D array when nv == 1."""
    return _get_frame_jacobian(model, data, fid, frame).reshape(6, model.nv)


_log6 = pin.log6
_LOCAL, _WORLD_ALIGNED = pin.ReferenceFrame.LOCAL, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class IkResult:
    q: np.ndarray  # (nq,) Pinocchio configuration, within limits, mimics applied
    success: bool
    position_error: float  # length units, |p(q) - p_target|
    angle_error: float  # radians, |log3(R(q)^T R_target)|; 0.0 when position_only
    iterations: int
    restarts: int
    stop: str  # why the search ended: one of ik_search.Stop's


class IkSolver:
    """Solves for the settable joints that move frame `frame_id` (see the module)."""

    _q_run: slice | None  # the unknowns as one run of q (see _index), or None
    _v_run: slice | None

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
        compiled: bool = True,
        closest: bool = False,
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
        self.closest = closest  # search a target beyond the reach bound for the closest pose
        self._bits = np.random.PCG64(0)
        self._generator = np.random.Generator(self._bits)
        self.unknowns = unknowns(kin, frame_id)
        self._weigh(frame_id, tolerance, angle_tolerance)
        self._index(kin, frame_id)
        self._loops = LoopSteps(kin, self.names) if kin.loops is not None else None
        if self._loops is not None:  # q is closed after every step: no fast paths
            self._q_run = self._v_run = None
            self._fast_put = False
        self.reach = ChainReach.of(kin, frame_id)
        # The compiled loop (ik_kernel.py) where it can run the chain: tree robots.
        constants = (DAMPING_WEIGHT, DAMPING_FLOOR, STEP_MAX, (1 - STALL_GAIN) ** 2, TURN)
        self._chain = (
            Chain.of(self, constants, STALL_WINDOW, START_ITERATIONS) if compiled else None
        )

    def _weigh(self, frame_id: int, tolerance: float, angle_tolerance: float) -> None:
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

    def _index(self, kin: Kinematics, frame_id: int) -> None:
        """Where the unknowns sit in q and v, the mimics on the chain, the fast paths."""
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
            driver, factor, _ = mimic.chain(kin.mimics, name)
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
        if self._mimic_cols or self._loops is not None:
            self.kin.apply_mimics(q[None, :])
        if self._loops is not None:
            return self._loops.close(q)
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
        if self._loops is not None:
            return jac @ self._loops.columns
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
            stop = Stop.SOLVED if ok else Stop.CANNOT_MATCH
            return IkResult(q_seed.copy(), ok, position, angle, 0, 0, stop)
        beyond = self.beyond_reach(target, q_seed) is not None  # no search can succeed
        if beyond and not self.closest:  # said at once, the seed as the answer
            position, angle = self.residuals(q_seed, target)
            return IkResult(q_seed.copy(), False, position, angle, 0, 0, Stop.BEYOND_REACH)
        if self._loops is not None:  # continuation starts from the (closed) seed
            self._loops.last = q_seed
        clock, limit = self.clock, self.time_limit
        deadline = None if limit is None else clock() + limit
        x_seed = self.values(q_seed).clip(self.lower, self.upper)
        search = compiled_search if self._chain is not None else python_search
        best_x, iterations, restarts, stop = search(
            Restarts(self, target, q_seed, x_seed, deadline)
        )
        q_best = self.configuration(q_seed, best_x)
        position, angle = self.residuals(q_best, target)
        success = position <= self.tolerance and (
            self.position_only or angle <= self.angle_tolerance
        )
        if stop == Stop.SOLVED and not success:  # the compiled loop's rounding at the edge
            stop = Stop.ITERATIONS
        if beyond:
            stop = Stop.BEYOND_REACH
        return IkResult(q_best, success, position, angle, iterations, restarts, stop)

    def beyond_reach(self, target: pin.SE3, q_seed: np.ndarray) -> tuple[float, float] | None:
        """(the target's distance from the chain's first moving joint, the most the frame
        can be from it) when the target is farther than that bound plus the tolerance
        (see reach.ChainReach), else None; lengths in the robot's unit."""
        if self.reach is None:
            return None
        distance = self.reach.distance(target.translation, q_seed)
        if distance <= self.reach.bound + self.tolerance:
            return None
        return distance, self.reach.bound

    # -- what the frame can match ------------------------------------------------------

    def freedom(self, q_seed: np.ndarray) -> Freedom:
        """The frame's degrees of freedom in the unknowns, and the directions it never
        moves along (see Freedom), from its Jacobian at FREEDOM_SAMPLES configurations
        drawn within the limits by a fixed-seed generator (the others at q_seed)."""
        q_seed = np.asarray(q_seed, float)
        model, data, fid = self.model, self.data, self.frame_id
        pin.framesForwardKinematics(model, data, q_seed)
        home = data.oMf[fid].copy()
        if not self.unknowns:
            return Freedom(0, 0, np.zeros((3, 0)), np.zeros((3, 0)), home)

        def jacobian(x: np.ndarray) -> np.ndarray:
            _joint_jacobians(model, data, self._put(q_seed, x))
            _frame_placement(model, data, fid)
            jac = self._in_unknowns(_frame_jacobian(model, data, fid, _WORLD_ALIGNED))
            jac[3:] *= self.rotation_weight  # length units per radian, as the error's
            return jac

        box = self._restart_box(self.values(q_seed).clip(self.lower, self.upper))
        return measure_freedom(jacobian, *box, home)

    def out_of_reach(self, freedom: Freedom, target: pin.SE3) -> bool:
        """Whether no configuration can be within the tolerances of `target`, because
        the target asks for a position or orientation the frame can never take."""
        position, angle = freedom.mismatch(target)
        return position > self.tolerance or (
            not self.position_only and angle > self.angle_tolerance
        )


# -- targets and reports for `robosim ik` ------------------------------------------------
