"""IK on a robot with closed loops: after each step of the driven unknowns the
passive joints are solved (continuation from the configuration of the step
before, so the assembly mode is kept), and the frame's Jacobian is taken through
the loops: J S, with S the velocity map that keeps them closed
(Closing.velocity_map), restricted to the unknowns' columns."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..kinematics.layer import Kinematics


class LoopSteps:
    def __init__(self, kin: Kinematics, unknowns: Sequence[str]) -> None:
        assert kin.loops is not None
        self.closing = kin.loops
        self.names = list(unknowns)
        self.last: np.ndarray | None = None  # the last closed configuration
        self.columns = np.zeros((kin.model.nv, len(self.names)))

    def close(self, q: np.ndarray) -> np.ndarray:
        """q closed from the last closed configuration (home at first); where it
        cannot close, the closed configuration continuation reached."""
        start = self.closing.kin.home() if self.last is None else self.last
        reach = self.closing.loops.reach(start, q)
        self.last = reach.q
        s, names = self.closing.velocity_map(reach.q)
        index = {n: k for k, n in enumerate(names)}
        self.columns = s[:, [index[n] for n in self.names]]
        return reach.q
