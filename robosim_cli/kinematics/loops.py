"""Closed loops: their constraints, the joints they tie together, and the passive
joints solved so that every loop closes.

A closure (sources/urdf_closures.py) joins a point of one link to a point of
another; the tree path between the two links is the loop. Its joints are the
loop's coordinates: those the program marks driven are given, the others are
passive and solved for. A mimic joint on the path follows its driver, whose
column it adds to (times the multiplier), as in IK.

Constraints, in the world at configuration q (P, C: the two link frames):
- every type: the child's point minus the parent's point (3 rows, metres);
- revolute: the cross product of the axis on both sides (3 rows of rank 2);
- weld: log3 of C's orientation against the one P had it at q = 0 (3 rows).
Their Jacobian is Pinocchio's frame Jacobians (LOCAL_WORLD_ALIGNED), shifted to
the points.

Solving: Levenberg-Marquardt on the passive columns (damping that vanishes
as the loop closes, so the last steps are Newton's; a step that does not lower
the sum of squares is halved) until every row is below TOLERANCE. A
pose is reached by continuation: from the home assembly, the driven joints move
in steps of at most STEP_ANGLE (STEP_LENGTH for prismatic ones), each step
predicted along the loops' tangent (the passive joints' first-order change) and
solved from there, so the mechanism stays in the assembly mode it is drawn
in and never jumps to the other.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import LoopError, Pos, UnknownNameError
from ..sources.urdf_closures import Closure, Closures
from . import mimic
from .transforms import skew

TOLERANCE = 1e-12  # a loop is closed when every residual row is below this (m, rad)
CLOSED = 1e-10  # what commands promise of a closed loop (fk refuses a pose above it)
STEP_ANGLE = math.radians(10.0)  # continuation: a driven joint turns at most this per step
STEP_LENGTH = 0.05  # ...or slides at most this fraction of the loop's size
NEWTON_ITERATIONS = 12  # per continuation step: it starts near the solution
LINE_HALVINGS = 6  # a Newton step that does not lower the residual is halved so often
HALVINGS = 10  # a continuation step the solver cannot follow is halved so often
DAMPING = 1e-3  # Levenberg-Marquardt: lambda = DAMPING x the sum of squares (0 when closed)
RANK_TOLERANCE = 1e-9  # singular values below this times the largest are zero
FREEDOM_PROBES = 3  # closed configurations near home where the rank is counted too
PROBE_STEP = 0.05  # rad (or m): how far each loop column is moved for a probe

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two 3-vectors (numpy's cross costs ten times as much on these)."""
    a0, a1, a2, b0, b1, b2 = (
        float(a[0]),
        float(a[1]),
        float(a[2]),
        float(b[0]),
        float(b[1]),
        float(b[2]),
    )
    return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))


@dataclass(frozen=True)
class Reach:
    """Where continuation got: the last closed configuration, the fraction of the
    way to the target it is at, and (when it stopped short) the configuration it
    could not close, passive joints at their best."""

    q: np.ndarray
    done: float
    open: np.ndarray | None


@dataclass(frozen=True)
class LoopJoint:
    """An independent joint of the loops: its name, velocity columns, and role."""

    name: str
    idx_q: int
    nq: int
    idx_v: int
    nv: int
    passive: bool
    groups: frozenset[int]  # the loop groups (see Loops.groups) it belongs to
    linear: bool = False  # prismatic (a multi-dof joint's steps are bounded as angles)


class Loops:
    """The closed loops of one Pinocchio model (see the module).

    `joints` are Kinematics.joints (name, idx_q, nq, idx_v, nv, kind), `mimics`
    Kinematics.mimics, `apply_mimics` Kinematics.apply_mimics, `link_frame` gives a
    link's frame id. `positions` locates each closure (by name) for errors."""

    def __init__(
        self,
        model: pin.Model,
        joints: Sequence,
        mimics: Mapping[str, tuple[str, float, float]],
        closures: Closures,
        link_frame: Callable[[str], int],
        apply_mimics: Callable[[np.ndarray], None],
        positions: Mapping[str, Pos] | None = None,
    ) -> None:
        self.model, self.data = model, model.createData()
        self.closures: tuple[Closure, ...] = closures.loops
        self.positions = dict(positions or {})
        self._apply_mimics = apply_mimics
        self.frames = [self._frames(c, link_frame) for c in self.closures]
        self._reference()
        self._columns(joints, mimics, closures.driven)

    # -- structure -------------------------------------------------------------------

    def _frames(self, c: Closure, link_frame: Callable[[str], int]) -> tuple[int, int]:
        try:
            return link_frame(c.parent), link_frame(c.child)
        except UnknownNameError as exc:
            raise LoopError(
                f"closure '{c.name}' joins link '{exc.name}', which the robot does not have",
                c.name,
                pos=self.positions.get(c.name),
            ) from exc

    def _reference(self) -> None:
        """The two frames' relative orientation at q = 0, and the axis on the parent."""
        pin.framesForwardKinematics(self.model, self.data, pin.neutral(self.model))
        self.rotation_ref, self.axis_parent, self.points = [], [], []
        for c, (fp, fc) in zip(self.closures, self.frames, strict=True):
            ref = self.data.oMf[fp].rotation.T @ self.data.oMf[fc].rotation
            self.rotation_ref.append(ref)
            self.axis_parent.append(ref @ np.array(c.axis))
            self.points.append((np.array(c.parent_xyz), np.array(c.child_xyz)))

    def _path(self, fp: int, fc: int) -> set[int]:
        """The Pinocchio joints on the tree path between two frames' joints."""
        model = self.model
        a = set(model.supports[model.frames[fp].parentJoint])
        b = set(model.supports[model.frames[fc].parentJoint])
        return (a ^ b) - {0}

    def _columns(self, joints: Sequence, mimics: Mapping, driven: frozenset[str]) -> None:
        by_id = {self.model.getJointId(j.name): j for j in joints}
        unknown = sorted(driven - {j.name for j in joints})
        if unknown:
            first = self.closures[0].name
            raise LoopError(
                f"driven joint '{unknown[0]}' is no moving joint of the robot "
                f"(its moving joints: {', '.join(j.name for j in joints)})",
                first,
                pos=self.positions.get(first),
            )
        on_path: dict[str, set[int]] = {}
        for k, (fp, fc) in enumerate(self.frames):
            for jid in self._path(fp, fc):
                j = by_id[jid]
                name = mimic.chain(mimics, j.name)[0] if j.name in mimics else j.name
                on_path.setdefault(name, set()).add(k)
        groups = _groups(len(self.closures), on_path.values())
        by_name = {j.name: j for j in joints}
        self.joints: list[LoopJoint] = []
        for j in joints:  # in the robot's order
            if j.name not in on_path or j.name in mimics:
                continue
            own_path = any(
                self.model.getJointId(j.name) in self._path(*self.frames[k])
                for k in on_path[j.name]
            )
            passive = own_path and j.name not in driven
            member = frozenset(groups[k] for k in on_path[j.name])
            self.joints.append(
                LoopJoint(
                    j.name, j.idx_q, j.nq, j.idx_v, j.nv, passive, member, j.kind == "prismatic"
                )
            )
        self.groups = sorted(set(groups))
        placements = self.model.jointPlacements
        lengths = [float(np.linalg.norm(placements[jid].translation)) for jid in by_id]
        self.size = max(sum(lengths), 1e-9)  # a length of the mechanism's scale
        self._group_of = groups
        self._expansion(by_name, mimics)

    def _expansion(self, by_name: Mapping, mimics: Mapping) -> None:
        """E (nv x columns): a change of the loop columns as a change of v, a mimic
        follower's velocity moving with its driver's."""
        cols: list[int] = []
        self._passive_cols: list[int] = []
        start: dict[str, int] = {}
        for j in self.joints:
            start[j.name] = len(cols)
            if j.passive:
                self._passive_cols.extend(range(len(cols), len(cols) + j.nv))
            cols.extend(range(j.idx_v, j.idx_v + j.nv))
        e = np.zeros((self.model.nv, len(cols)))
        e[cols, range(len(cols))] = 1.0
        for name in mimics:
            driver, factor, _ = mimic.chain(mimics, name)
            if driver in start and by_name[driver].nv == 1:
                e[by_name[name].idx_v, start[driver]] += factor
        self.expansion = e
        self._passive_e = e[:, self._passive_cols]
        self._passive_q = [(j.idx_q, j.idx_q + j.nq) for j in self.joints if j.passive]

    @property
    def passive(self) -> list[str]:
        return [j.name for j in self.joints if j.passive]

    @property
    def driven(self) -> list[str]:
        """The joints of the loops that are given (marked driven, or outside the paths)."""
        return [j.name for j in self.joints if not j.passive]

    def closure_of(self, joint: str) -> str:
        """The first closure whose tree path the joint is on, else the first of its
        group (a joint that drives a mimic on a loop)."""
        jid = self.model.getJointId(joint)
        for c, frames in zip(self.closures, self.frames, strict=True):
            if jid in self._path(*frames):
                return c.name
        j = next(j for j in self.joints if j.name == joint)
        return self.closures_of(min(j.groups))[0].name

    def closures_of(self, group: int) -> list[Closure]:
        return [c for c, g in zip(self.closures, self._group_of, strict=True) if g == group]

    # -- constraints -----------------------------------------------------------------

    def evaluate(self, q: np.ndarray, jacobian: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """The residual (6 rows per closure: position, then orientation; zeros for a
        ball's orientation) and its Jacobian in v (rows x nv) at q."""
        model, data = self.model, self.data
        if jacobian:
            pin.computeJointJacobians(model, data, q)
        else:
            pin.forwardKinematics(model, data, q)
        n = len(self.closures)
        r, jac = np.zeros(6 * n), np.zeros((6 * n, model.nv))
        for k, c in enumerate(self.closures):
            fp, fc = self.frames[k]
            mp, mc = (
                pin.updateFramePlacement(model, data, fp),
                pin.updateFramePlacement(model, data, fc),
            )
            xp, xc = self.points[k]
            rp, rc = mp.rotation @ xp, mc.rotation @ xc
            r[6 * k : 6 * k + 3] = (mc.translation + rc) - (mp.translation + rp)
            jp = jc = np.zeros((6, model.nv))
            if jacobian:
                jp = pin.getFrameJacobian(model, data, fp, _LWA).reshape(6, model.nv)
                jc = pin.getFrameJacobian(model, data, fc, _LWA).reshape(6, model.nv)
                jac[6 * k : 6 * k + 3] = (jc[:3] - skew(rc) @ jc[3:]) - (jp[:3] - skew(rp) @ jp[3:])
            rows = slice(6 * k + 3, 6 * k + 6)
            if c.type == "revolute":
                ap, ac = mp.rotation @ self.axis_parent[k], mc.rotation @ np.array(c.axis)
                r[rows] = _cross(ap, ac)
                if jacobian:
                    sp, sc = skew(ap), skew(ac)
                    jac[rows] = sc @ sp @ jp[3:] - sp @ sc @ jc[3:]
            elif c.type == "weld":
                wanted = mp.rotation @ self.rotation_ref[k]
                r[rows] = pin.log3(mc.rotation @ wanted.T)
                if jacobian:
                    jac[rows] = jc[3:] - jp[3:]
        return r, jac

    def gap(self, q: np.ndarray) -> float:
        """The largest distance between two points a closure joins (metres)."""
        r, _ = self.evaluate(q, jacobian=False)
        return max(float(np.linalg.norm(r[6 * k : 6 * k + 3])) for k in range(len(self.closures)))

    def residual(self, q: np.ndarray) -> float:
        """The largest residual row (metres or radians): below CLOSED when closed."""
        r, _ = self.evaluate(q, jacobian=False)
        return float(np.abs(r).max())

    # -- solving -----------------------------------------------------------------------

    def newton(
        self, q: np.ndarray, damping: float = DAMPING, iterations: int = NEWTON_ITERATIONS
    ) -> tuple[np.ndarray, float]:
        """q with the passive joints solved from their values in q (the others kept),
        and the largest residual row left. A step is taken when it lowers the sum
        of squares, halved until it does."""
        q, size, _ = self._newton(q, damping, iterations)
        return q, size

    def _newton(
        self, q: np.ndarray, damping: float, iterations: int, columns: np.ndarray | None = None
    ) -> tuple[np.ndarray, float, np.ndarray]:
        """newton's, with the Jacobian at the configuration returned; `columns` (nv x
        k) the velocities it may move along (the passive joints' by default)."""
        q = q.copy()
        r, jac = self.evaluate(q)
        moves = self._passive_e if columns is None else columns
        if not moves.shape[1]:
            return q, float(np.abs(r).max()), jac
        for _ in range(iterations):
            if float(np.abs(r).max()) < TOLERANCE:
                break
            squares = float(r.dot(r))
            cp = jac @ moves
            normal = cp.T @ cp
            floor = 1e-14 * (1.0 + float(np.trace(normal)))  # singular configurations
            normal.ravel()[:: normal.shape[0] + 1] += damping * squares + floor
            step = moves @ np.linalg.solve(normal, -(cp.T @ r))
            for _ in range(LINE_HALVINGS):
                trial = pin.integrate(self.model, q, step)
                self._apply_mimics(trial[None, :])
                r_new, jac_new = self.evaluate(trial)
                if float(r_new.dot(r_new)) < squares:
                    break
                step = step / 2
            else:
                break  # no step lowers it: a minimum (closed, or as near as it comes)
            q, r, jac = trial, r_new, jac_new
        return q, float(np.abs(r).max()), jac

    def reach(self, start: np.ndarray, target: np.ndarray, halvings: int = HALVINGS) -> Reach:
        """Continuation from the closed configuration `start` to `target`'s driven
        values (see the module). Joints outside the loops take target's values. A
        step that does not close is halved, `halvings` times at most: how close
        to where the loop opens a failed continuation stops."""
        model = self.model
        dv = pin.difference(model, start, target)
        for j in self.joints:
            if j.passive:
                dv[j.idx_v : j.idx_v + j.nv] = 0.0
        dv[self._mimic_v(dv)] = 0.0
        steps = max(1, math.ceil(self._step_size(dv)))
        done, q = 0.0, start.copy()
        step = first = 1.0 / steps
        jac = self.evaluate(q)[1]
        while done < 1.0:
            s = min(1.0, done + step)
            trial = pin.integrate(model, start, s * dv)
            for a, b in self._passive_q:
                trial[a:b] = q[a:b]
            self._apply_mimics(trial[None, :])
            trial = self._predict(q, trial, jac)
            solved, size, solved_jac = self._newton(trial, DAMPING, NEWTON_ITERATIONS)
            if size < CLOSED:
                q, done, step, jac = solved, s, min(step * 2, first), solved_jac
                continue
            step /= 2
            if step < first / 2**halvings:
                return Reach(q, done, solved)
        return Reach(q, 1.0, None)

    def _predict(self, q: np.ndarray, trial: np.ndarray, jac: np.ndarray) -> np.ndarray:
        """trial with its passive joints moved along the loops' tangent at q (their
        first-order change for trial's driven change): Newton starts near."""
        if not self._passive_cols:
            return trial
        change = jac @ pin.difference(self.model, q, trial)
        cp = jac @ self._passive_e
        dx = np.linalg.lstsq(cp, -change, rcond=None)[0]
        predicted = pin.integrate(self.model, trial, self._passive_e @ dx)
        self._apply_mimics(predicted[None, :])
        return predicted

    def nearest(self, target: np.ndarray, passive_from: np.ndarray) -> np.ndarray:
        """target's driven values with the passive joints solved from passive_from's
        values: closed if it can be, else as near to closed as they come."""
        trial = target.copy()
        for a, b in self._passive_q:
            trial[a:b] = passive_from[a:b]
        self._apply_mimics(trial[None, :])
        # heavier damping: the least gap is a minimum where the Jacobian is singular
        return self.newton(trial, damping=1.0, iterations=50 * NEWTON_ITERATIONS)[0]

    def _mimic_v(self, dv: np.ndarray) -> np.ndarray:
        """Velocity indices that are mimic followers (set from their drivers)."""
        own = {v for j in self.joints for v in range(j.idx_v, j.idx_v + j.nv)}
        return np.array(
            [v for v in range(len(dv)) if self.expansion[v].any() and v not in own], dtype=int
        )

    def _step_size(self, dv: np.ndarray) -> float:
        """How many continuation steps the driven change dv needs: a turn of
        STEP_ANGLE or a slide of STEP_LENGTH of the loops' size is one."""
        worst = 0.0
        for j in self.joints:
            if j.passive or j.nv == 0:
                continue
            move = np.abs(dv[j.idx_v : j.idx_v + j.nv])
            unit = STEP_LENGTH * self.size if j.linear else STEP_ANGLE
            worst = max(worst, float(move.max()) / unit)
        return worst

    def degrees_of_freedom(self, q: np.ndarray) -> dict[int, int]:
        """Each loop group's degrees of freedom near the closed configuration q: its
        columns less the rank of its constraints' Jacobian, the largest rank at q
        and at FREEDOM_PROBES closed configurations near it (every loop column moved
        a little at random, seeded, then closed): a mechanism drawn at a singular
        pose (a four-bar's pivots and crank end on one line) has a lower rank there
        than anywhere it moves, and would count a freedom it does not have."""
        ranks = self._ranks(q)
        rng = np.random.default_rng(0)
        for _ in range(FREEDOM_PROBES):
            moved = pin.integrate(
                self.model, q, self.expansion @ rng.normal(0.0, PROBE_STEP, self.expansion.shape[1])
            )
            self._apply_mimics(moved[None, :])
            closed, size, _ = self._newton(moved, DAMPING, NEWTON_ITERATIONS, self.expansion)
            if size < CLOSED:
                ranks = {g: max(r, ranks[g]) for g, r in self._ranks(closed).items()}
        counts = {g: len(self._group_columns(g)) for g in self.groups}
        return {g: counts[g] - ranks[g] for g in self.groups}

    def _ranks(self, q: np.ndarray) -> dict[int, int]:
        """The rank of each group's constraint Jacobian (in its columns) at q."""
        _, jac = self.evaluate(q)
        full = jac @ self.expansion
        out = {}
        for g in self.groups:
            rows = [
                i for k, gk in enumerate(self._group_of) if gk == g for i in range(6 * k, 6 * k + 6)
            ]
            out[g] = _rank(full[np.ix_(rows, self._group_columns(g))])
        return out

    def _group_columns(self, group: int) -> list[int]:
        return [i for i, j in enumerate(self._column_joints()) if group in j.groups]

    def _column_joints(self) -> list[LoopJoint]:
        """The loop joint of each column (a multi-dof joint has several)."""
        return [j for j in self.joints for _ in range(j.nv)]


def _rank(m: np.ndarray) -> int:
    if m.size == 0:
        return 0
    s = np.linalg.svd(m, compute_uv=False)
    return int((s > RANK_TOLERANCE * max(float(s[0]), 1.0)).sum())


def _groups(n: int, memberships: Iterable[set[int]]) -> list[int]:
    """Closures that share a joint form one group: the group of each closure (the
    smallest closure index in it)."""
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for members in memberships:
        first, *rest = sorted(members)
        for k in rest:
            a, b = find(first), find(k)
            parent[max(a, b)] = min(a, b)
    return [find(i) for i in range(n)]
