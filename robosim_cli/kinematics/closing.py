"""Kinematics with closed loops: the home assembly, poses reached by continuation,
and what a user is told (in user units) when a loop cannot close.

`Kinematics.loops` is a `Closing` when the robot has closures; `loops.py` does
the solving. The home assembly is the home pose (every driven joint at home)
with the passive joints solved from their drawn values; a pose is reached from
it by continuation (see loops.py), so every command sees the same assembly mode.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import JointValueError, LoopError, Pos
from ..numbers import counted
from ..sources.urdf_closures import Closures
from . import mimic
from .values import get_q

BATCH_HALVINGS = 3  # close_rows: a row that does not close is given up on sooner


class Closing:
    """The loops of `kin` (a Kinematics, which owns this: its model, joints, mimics,
    home and notes)."""

    def __init__(self, kin: Any, closures: Closures, positions: Mapping[str, Pos]) -> None:
        # Imported here: every Kinematics imports this module, few robots have loops.
        from .loops import Loops

        self.kin = kin
        self.positions = dict(positions)
        self.loops = Loops(
            kin.model, kin.joints, kin.mimics, closures, kin.frame_id, kin.apply_mimics, positions
        )
        self.passive = frozenset(self.loops.passive)
        self.opened = 0.0  # metres: how far open the drawn home pose was
        self._driven_names = [n for n in self.loops.driven]

    # -- text -------------------------------------------------------------------------

    def loop_of(self, joint: str) -> str:
        """The first closure whose loop (tree path) the joint is on, else the first
        of the group it is in (a joint that drives a mimic on a loop)."""
        return self.loops.closure_of(joint)

    def passive_text(self, name: str) -> str:
        driven = [j.name for j in self.loops.joints if not j.passive]
        told = ", ".join(driven) if driven else "none"
        return (
            f"joint '{name}' is passive: loop '{self.loop_of(name)}' solves it from the "
            f"driven joints ({told}); set those instead"
        )

    def driven_text(
        self, q: np.ndarray, degrees: bool = True, given: Mapping[str, object] | None = None
    ) -> str:
        """The driven joints' values in q, as `-j` takes them (those in `given` as
        given: a continuous joint's 300 deg is not said as -60)."""
        parts = []
        for name in self._driven_names:
            info = self.kin.joint_info(name)
            if info.kind == "other":
                continue
            told = (given or {}).get(name)
            value = (
                told if isinstance(told, float | int) else info.user_value(get_q(q, info), degrees)
            )
            parts.append(f"{name} = {value:.10g} {info.unit(degrees)}")
        return ", ".join(parts)

    def widest(self, q: np.ndarray) -> tuple[str, float]:
        """The closure whose points are farthest apart at q, and that distance (m)."""
        r, _ = self.loops.evaluate(q, jacobian=False)
        count = len(self.loops.closures)
        gaps = [float(np.linalg.norm(r[6 * k : 6 * k + 3])) for k in range(count)]
        k = int(np.argmax(gaps))
        return self.loops.closures[k].name, gaps[k]

    # -- home ---------------------------------------------------------------------------

    def assemble_home(self, q: np.ndarray) -> np.ndarray:
        """The home pose q (mimics applied) with the loops closed from the drawn pose;
        checks each loop's driven joints against its degrees of freedom."""
        from .loops import CLOSED

        name, opened = self.widest(q)
        solved, size = self.loops.newton(q)
        if size >= CLOSED:
            name, gap = self.widest(self.loops.nearest(q, solved))
            raise LoopError(
                f"loop '{name}' cannot close at home: its points stay {gap:.6g} m apart "
                f"(the closest the passive joints bring them); check the link lengths",
                name,
                gap,
                pos=self.positions.get(name),
            )
        self._check_freedom(solved)
        self._wrap_turns(solved)
        if opened > CLOSED:
            self.opened = opened
            if self.kin.notify is not None:
                self.kin.notify(
                    f"loop '{name}' is drawn open at home (its points {opened:.6g} m apart); "
                    "assembled there by solving its passive joints"
                )
        return solved

    def _wrap_turns(self, q: np.ndarray) -> None:
        """Each passive revolute joint's home angle, solved, moved by whole turns (the
        same pose) to the one within its limits nearest the drawn 0: the solver may
        stop at -309.68 deg where 50.32 deg is the same assembly."""
        for name in self.passive:
            info = self.kin.joint_info(name)
            if info.kind != "revolute" or info.lower is None or info.upper is None:
                continue
            angle = float(q[info.idx_q])
            near = angle - 2 * np.pi * round(angle / (2 * np.pi))  # in [-pi, pi]
            turns = [near + 2 * np.pi * k for k in (-1, 0, 1)]
            within = [a for a in turns if info.lower <= a <= info.upper]
            if within and not info.lower <= angle <= info.upper:
                q[info.idx_q] = min(within, key=abs)

    def _check_freedom(self, q: np.ndarray) -> None:
        loops = self.loops
        for group, dof in loops.degrees_of_freedom(q).items():
            members = [j for j in loops.joints if group in j.groups]
            driven = [j for j in members if not j.passive]
            have = sum(j.nv for j in driven)
            if have == dof:
                continue
            first = loops.closures_of(group)[0]
            listing = ", ".join(j.name for j in driven) or "none"
            joints = ", ".join(j.name for j in members)
            if dof == 0:
                what = "remove (driven t): its closures hold it rigid, nothing can drive it"
            else:
                what = f"mark {dof} of its joints ({joints}) with (driven t)"
            raise LoopError(
                f"loop '{first.name}' has {counted(dof, 'degree')} of freedom but "
                f"{counted(have, 'driven joint')} ({listing}); {what}",
                first.name,
                pos=self.positions.get(first.name),
            )

    # -- poses --------------------------------------------------------------------------

    def close(
        self,
        q: np.ndarray,
        degrees: bool = True,
        start: np.ndarray | None = None,
        given: Mapping[str, object] | None = None,
    ) -> np.ndarray:
        """q with its passive joints solved by continuation from the home assembly
        (or from `start`, a closed configuration near q). Raises LoopError when
        the loop cannot close at q's driven values."""
        reach = self.loops.reach(self.kin.home() if start is None else start, q)
        if reach.open is None:
            return reach.q
        name, gap = self.widest(self.loops.nearest(q, reach.q))
        asked = self.driven_text(q, degrees, given)
        got = self.driven_text(reach.q, degrees)
        raise LoopError(
            f"loop '{name}' cannot close at {asked}: its points stay {gap:.6g} m apart "
            f"there (it closes as far as {got})",
            name,
            gap,
            pos=self.positions.get(name),
        )

    def close_as_far(self, q: np.ndarray, degrees: bool = True) -> tuple[np.ndarray, str | None]:
        """q closed, or where it cannot be, the closed configuration continuation
        reached on the way and the LoopError's message (the viewer stays there and
        says so)."""
        try:
            return self.close(q, degrees), None
        except LoopError as exc:
            return self.loops.reach(self.kin.home(), q).q, exc.message

    def close_rows(self, qs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """N x nq configurations closed, and which rows closed; rows that did not
        keep the values continuation reached. Each row is reached by continuation
        from the last row that closed (from the home assembly at first): rows in
        an order where each is near the one before (sorted) start near."""
        out, ok = qs.copy(), np.ones(len(qs), dtype=bool)
        last = self.kin.home()
        for i in range(len(qs)):
            reach = self.loops.reach(last, qs[i], BATCH_HALVINGS)
            out[i] = reach.q
            ok[i] = reach.open is None
            if ok[i]:
                last = reach.q
        return out, ok

    def close_many(self, qs: np.ndarray, degrees: bool = True) -> np.ndarray:
        """N x nq configurations closed; LoopError at the first row that cannot be."""
        out, ok = self.close_rows(qs)
        if not ok.all():
            row = int(np.argmin(ok))
            self.close(qs[row], degrees)  # raises with the row's values
        return out

    def velocity_map(self, q: np.ndarray) -> tuple[np.ndarray, list[str]]:
        """S (nv x d) and the names of its d columns: the velocity of every joint when
        the independent coordinates (every joint that is neither passive nor a mimic;
        a multi-dof one has NAME[k] columns) move, the loops kept closed:
        v = S v_d, with the passive joints' rows -pinv(C_p) C_d from the closure
        Jacobian C at the closed configuration q."""
        kin, loops = self.kin, self.loops
        passive = self.passive
        columns = [j for j in kin.joints if j.name not in kin.mimics]
        expansion = np.zeros((kin.model.nv, sum(j.nv for j in columns)))
        names: list[str] = []
        start: dict[str, int] = {}
        free: list[int] = []
        tied: list[int] = []
        k = 0
        for j in columns:
            start[j.name] = k
            for i in range(j.nv):
                expansion[j.idx_v + i, k] = 1.0
                (tied if j.name in passive else free).append(k)
                if j.name not in passive:
                    names.append(j.name if j.nv == 1 else f"{j.name}[{i}]")
                k += 1
        for name in kin.mimics:
            driver, factor, _ = mimic.chain(kin.mimics, name)
            if driver in start and kin.joint_info(driver).nv == 1:
                expansion[kin.joint_info(name).idx_v, start[driver]] += factor
        _, jac = loops.evaluate(q)
        c = jac @ expansion
        inner = np.zeros((expansion.shape[1], len(free)))
        inner[free, range(len(free))] = 1.0
        cols_t, cols_f = np.array(tied, dtype=int), np.array(free, dtype=int)
        inner[cols_t] = -np.linalg.pinv(c[:, cols_t]) @ c[:, cols_f]
        return expansion @ inner, names

    def check_limits(self, q: np.ndarray, degrees: bool = True) -> None:
        """A passive joint solved outside its limits is refused, with the driven
        values that ask for it, at the loop's closes slot."""
        for name in sorted(self.passive):
            info = self.kin.joint_info(name)
            if info.kind == "other":
                continue
            loop = self.loop_of(name)
            where = f"{name} is passive (loop '{loop}'), and at {self.driven_text(q, degrees)} "
            try:
                self.kin.check_value(info, get_q(q, info), degrees, where)
            except JointValueError as exc:
                exc.pos = self.positions.get(loop)
                raise
