"""The kinematic chain of a workspace run, evaluated for many samples at once.

Each chunk task builds its chain once per process (`chain_of`, cached) from the
URDF text its spec carries. The chain is evaluated for a whole block of samples
at once in numpy, from Pinocchio's model: joint placements, axes, the frame's
placement; constant joints (those not sampled) are Pinocchio's own placements
at the held configuration. A mimic joint is driven by the sampled joint at the end
of its chain (kinematics/mimic.py).

Manipulability is Yoshikawa's, of the frame's position Jacobian J (3 x k, world
axes, one column per sampled joint, mimics folded into their drivers):
sqrt(det(J J^T)) when the frame moves in 3-D, and in general the product of J's
r non-zero singular values, r being the dimension the frame moves in (2 for a
planar arm, whose J J^T is singular everywhere).
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..kinematics import mimic
from ..kinematics.layer import Kinematics
from ..kinematics.transforms import skew
from . import measures as wm
from .loop_chain import LoopChain
from .measures import manipulability
from .spec import WorkspaceSpec


@dataclass
class _Step:
    R0: np.ndarray  # 3 x 3: the joint's placement (constant joints before it folded in)
    t0: np.ndarray  # 3
    kind: str  # "revolute" or "prismatic"
    axis: np.ndarray  # unit, in the joint's frame
    column: int  # the sampled joint that drives it
    factor: float  # q = factor * value + offset (1, 0 for a sampled joint)
    offset: float
    K: np.ndarray = field(init=False)
    K2: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.K = skew(self.axis)
        self.K2 = self.K @ self.K


class Chain:
    """The joints between the root and a frame, as numpy steps."""

    def __init__(self, kin: Kinematics, spec: WorkspaceSpec) -> None:
        import pinocchio as pin

        model = kin.model
        fid = kin.frame_id(spec.frame)
        frame = model.frames[fid]
        data = model.createData()
        q = np.asarray(spec.base_q, float)
        pin.forwardKinematics(model, data, q)
        columns = {name: k for k, name in enumerate(spec.joints)}
        self.k = len(spec.joints)
        self.steps: list[_Step] = []
        R, t = np.eye(3), np.zeros(3)  # constant transform not yet folded into a step
        by_id = {j.idx_q: j for j in kin.joints}
        for jid in list(model.supports[frame.parentJoint])[1:]:
            j = model.joints[jid]
            info = by_id[j.idx_q]
            drive = driver(kin.mimics, info.name, columns)
            if drive is None or info.kind not in ("revolute", "continuous", "prismatic"):
                M = data.liMi[jid]
                t = t + R @ M.translation
                R = R @ M.rotation
                continue
            M = model.jointPlacements[jid]
            kind = "prismatic" if info.kind == "prismatic" else "revolute"
            assert info.axis is not None
            self.steps.append(
                _Step(R @ M.rotation, t + R @ M.translation, kind, np.array(info.axis), *drive)
            )
            R, t = np.eye(3), np.zeros(3)
        P = frame.placement
        self.R_end, self.t_end = R @ P.rotation, t + R @ P.translation
        self.moving = {spec.joints[s.column] for s in self.steps}

    def evaluate(self, values: np.ndarray, rank: int = 3) -> tuple[np.ndarray, ...]:
        """Positions (m, 3), manipulability (m,) and orientation weights (m,:
        measures.orientation_weights) for (m, k) sampled values."""
        end, J = self.jacobian(values)
        return end, manipulability(J, rank), wm.orientation_weights(J, rank)

    def jacobian(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions (m, 3) and position Jacobians (3, k, m: component-major), world axes.

        Inside, arrays are component-major, R (3, 3, m) and p (3, m): each product
        by a constant matrix is nine vector expressions (no BLAS, no threads)."""
        m = values.shape[0]
        R = np.zeros((3, 3, m))
        for i in range(3):
            R[i, i] = 1.0
        p = np.zeros((3, m))
        moves = []
        for s in self.steps:
            p = p + _rmul(R, s.t0)
            R = _rmul(R, s.R0)
            w = _rmul(R, s.axis)
            x = s.factor * values[:, s.column] + s.offset
            if s.kind == "revolute":
                R = R + np.sin(x) * _rmul(R, s.K) + (1.0 - np.cos(x)) * _rmul(R, s.K2)
            else:
                p = p + w * x
            moves.append((s, w, p))
        end = p + _rmul(R, self.t_end)
        J = np.zeros((3, self.k, m))
        for s, w, o in moves:
            col = _cross(w, end - o) if s.kind == "revolute" else w
            J[:, s.column] += col if s.factor == 1.0 else s.factor * col
        return np.ascontiguousarray(end.T), J


def _rmul(R: np.ndarray, C: np.ndarray) -> np.ndarray:
    """R @ C for R (3, 3, m) and a constant C, (3, 3) -> (3, 3, m) or (3,) -> (3, m);
    terms whose coefficient is 0 are skipped, 1 taken as they are."""
    C2 = C.reshape(3, -1)
    out = np.empty((3, C2.shape[1], R.shape[2]))
    for j in range(C2.shape[1]):
        terms = [(k, float(C2[k, j])) for k in range(3) if C2[k, j] != 0.0]
        for i in range(3):
            if not terms:
                out[i, j] = 0.0
                continue
            k, c = terms[0]
            acc = R[i, k] if c == 1.0 else c * R[i, k]
            for k, c in terms[1:]:
                acc = acc + c * R[i, k]
            out[i, j] = acc
    return out if C.ndim == 2 else out[:, 0]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for (3, m) stacks."""
    return np.stack(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def driver(
    mimics: mimic.Mimics, name: str, columns: Mapping[str, int]
) -> tuple[int, float, float] | None:
    """(column, factor, offset) of the sampled joint that drives `name` (itself, or
    the end of its chain of mimics: value = factor * sampled + offset); None when
    no sampled joint does."""
    end, factor, offset = mimic.chain(mimics, name, stop=columns)
    if end not in columns:
        return None
    return columns[end], factor, offset


_CHAINS: dict[str, Chain] = {}  # per process: model key -> chain
MAX_CACHED = 4


def chain_of(spec: WorkspaceSpec):
    """The spec's chain, built once per process (per worker): a LoopChain for a
    robot with closed loops."""
    chain = _CHAINS.get(spec.model_key)
    if chain is None:
        if len(_CHAINS) >= MAX_CACHED:
            _CHAINS.pop(next(iter(_CHAINS)))
        chain = _CHAINS[spec.model_key] = make_chain(kinematics_of_text(spec), spec)
    return chain


def make_chain(kin: Kinematics, spec: WorkspaceSpec):
    """The numpy Chain, or a LoopChain when the robot has closed loops."""
    if kin.loops is not None:
        return LoopChain(kin, spec)
    return Chain(kin, spec)


def kinematics_of_text(spec: WorkspaceSpec) -> Kinematics:
    """Kinematics from the URDF text a task carries (checked before, by the client)."""
    import pinocchio as pin

    from ..sources.urdf_closures import read_closures
    from ..sources.urdf_model import captured_stderr

    text = zlib.decompress(spec.urdf_z).decode("utf-8")
    with captured_stderr():  # urdfdom's warnings were said once, by the client
        model = pin.buildModelFromXML(text)
    mimics = {n: (d, f, o) for n, d, f, o in spec.mimics}
    return Kinematics(model, "workspace", mimics, closures=read_closures(text))
