"""The robot moving under physics in MuJoCo: following a reference motion, holding a
pose, or left to gravity; what its joints did, what torques that took, and what
touched.

Control of the driven joints (the others follow by their mimic equality):
- servo: the MJCF's position servos, ctrl the reference position (their gains are
  the MJCF's, see actuators.py; with an explicit integrator, Euler or RK4, their
  natural frequency is halved, see _slow_servos), torque limited by each joint's
  effort;
- computed-torque: tau = M(q) (qdd_ref + kp e + kd e') + bias(q, q'), from MuJoCo's
  own inverse dynamics, with kp = w^2, kd = 2 w (w = 0.2 / timestep), limited by
  each joint's effort (a demand beyond it is said, with the time);
- passive: no control at all (no actuators), under gravity.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .actuators import OMEGA_TIMES_STEP

CONTROLS = ("servo", "computed-torque")
INTEGRATORS = ("implicitfast", "rk4", "euler", "implicit")
EXPLICIT = ("rk4", "euler")  # integrators that treat the servos' damping explicitly
EXPLICIT_OMEGA_TIMES_STEP = 0.1  # the servos' w dt with them (see _slow_servos)


@dataclass(frozen=True)
class Reference:
    """Joint positions (SI) of the driven joints over time, to follow (or hold)."""

    joints: tuple[str, ...]
    times: np.ndarray  # (N,) s, increasing
    q: np.ndarray  # (N, len(joints)) rad or m

    def grid(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions, velocities and accelerations at every time of `times`, (T, n)
        each: a cubic through the samples with zero velocity at both ends (the robot
        starts and ends at rest), held at the first sample before and the last after."""
        n = (len(times), len(self.joints))
        q, qd, qdd = np.empty(n), np.zeros(n), np.zeros(n)
        inside = (times >= self.times[0]) & (times <= self.times[-1])
        q[times < self.times[0]], q[times > self.times[-1]] = self.q[0], self.q[-1]
        if len(self.times) == 1:
            q[:] = self.q[0]
            return q, qd, qdd
        spline = self._spline()
        q[inside], qd[inside], qdd[inside] = (spline(times[inside], k) for k in range(3))
        return q, qd, qdd

    def _spline(self) -> Any:
        cached = self.__dict__.get("_cached")
        if cached is None:
            from scipy.interpolate import CubicSpline

            cached = CubicSpline(self.times, self.q, axis=0, bc_type="clamped")
            object.__setattr__(self, "_cached", cached)
        return cached


@dataclass(frozen=True)
class Settings:
    duration: float  # s
    timestep: float  # s
    control: str | None  # one of CONTROLS, or None: passive
    integrator: str = "implicitfast"


@dataclass
class Run:
    """What a simulation recorded, a row per step (the start included)."""

    joints: list[str]  # every moving joint, in MuJoCo's order
    kinds: list[str]  # hinge or slide
    t: np.ndarray
    q: np.ndarray  # (T, n)
    qd: np.ndarray
    tau: np.ndarray  # the actuator's torque or force on each joint (0 for followers)
    q_ref: np.ndarray | None = None  # (T, n), NaN for the joints not driven
    efforts: dict[str, float] = field(default_factory=dict)  # the driven joints' limits
    demanded: np.ndarray | None = None  # computed torque before its limit (None: no such)
    contacts: dict[tuple[str, str], float] = field(default_factory=dict)  # pair -> first t
    energy: np.ndarray | None = None  # (T, 2) potential and kinetic energy, J
    stopped: bool = False  # Ctrl+C
    damped: bool = False  # the model's joints have damping or frictionloss


class Unstable(Exception):
    """MuJoCo found accelerations that are not finite (and reset itself) in the step
    that starts at time `t` (s)."""

    def __init__(self, t: float) -> None:
        super().__init__(f"unstable at t = {t:g} s")
        self.t = t


def _setup(model: Any, settings: Settings) -> None:
    import mujoco

    model.opt.timestep = settings.timestep
    model.opt.integrator = {
        "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
        "rk4": mujoco.mjtIntegrator.mjINT_RK4,
        "euler": mujoco.mjtIntegrator.mjINT_EULER,
        "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    }[settings.integrator]
    if settings.control is None:  # the energy drift is a passive run's figure (it costs)
        model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    if settings.integrator in EXPLICIT:
        _slow_servos(model, EXPLICIT_OMEGA_TIMES_STEP / OMEGA_TIMES_STEP)


def _slow_servos(model: Any, s: float) -> None:
    """The position servos' natural frequency times `s`: kp times s^2, kv times s.
    Their gains (w dt = 0.2) are stable when the integrator treats their damping
    implicitly (implicitfast, implicit); Euler and RK4 do not, and at w dt = 0.2 the
    UR5 and the Panda holding a pose reach their effort within milliseconds; at
    w dt = 0.1 both hold (measured)."""
    import mujoco

    affine = int(mujoco.mjtBias.mjBIAS_AFFINE)
    for a in range(model.nu):
        if model.actuator_biastype[a] == affine and model.actuator_biasprm[a, 1] != 0:
            model.actuator_gainprm[a, 0] *= s * s
            model.actuator_biasprm[a, 1] *= s * s
            model.actuator_biasprm[a, 2] *= s


class _Joints:
    """MuJoCo's moving joints by name: their qpos and dof addresses, and the actuator
    that drives each (if any)."""

    def __init__(self, model: Any) -> None:
        import mujoco

        hinge, slide = int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)
        ids = [j for j in range(model.njnt) if model.jnt_type[j] in (hinge, slide)]
        self.names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in ids]
        self.kinds = ["slide" if model.jnt_type[j] == slide else "hinge" for j in ids]
        self.qadr = np.array([model.jnt_qposadr[j] for j in ids], int)
        self.dadr = np.array([model.jnt_dofadr[j] for j in ids], int)
        self.actuator = {}
        for a in range(model.nu):
            if model.actuator_trntype[a] == int(mujoco.mjtTrn.mjTRN_JOINT):
                self.actuator[int(model.actuator_trnid[a, 0])] = a
        self.act = [self.actuator.get(j, -1) for j in ids]


def simulate(
    model: Any,
    settings: Settings,
    start: dict[str, float],
    reference: Reference | None = None,
    progress: Callable[[float], None] | None = None,
) -> Run:
    """Simulate `model` from the joint positions `start` (SI, by name; the others at
    0) for `settings.duration` s, following `reference` (None: hold `start`, or with
    no control, nothing)."""
    import mujoco

    _setup(model, settings)
    data = mujoco.MjData(model)
    js = _Joints(model)
    index = {n: k for k, n in enumerate(js.names)}
    for name, value in start.items():
        data.qpos[js.qadr[index[name]]] = value
    mujoco.mj_forward(model, data)
    if reference is None and settings.control is not None:
        driven = tuple(n for n, a in zip(js.names, js.act) if a >= 0)
        q0 = np.array([[data.qpos[js.qadr[index[n]]] for n in driven]])
        reference = Reference(driven, np.array([0.0]), q0)
    steps = int(round(settings.duration / settings.timestep))
    times = np.arange(steps + 1) * settings.timestep
    planned = reference.grid(times) if reference is not None else None
    rec = _Recorder(model, js, steps, reference, index)
    rec.passive = settings.control is None
    control = _Control(model, data, js, settings, reference, index, planned)
    control.apply(0)
    mujoco.mj_forward(model, data)  # the actuators' forces at the start, controlled
    rec.take(data, 0, control)
    bad = data.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)]  # a view: it counts live
    said = mujoco.get_mju_user_warning()
    # MuJoCo's own warnings would go to stderr and to a MUJOCO_LOG.TXT in the user's
    # folder; robosim says what they mean (Unstable), from the counts above
    mujoco.set_mju_user_warning(lambda message: None)
    try:
        for k in range(1, steps + 1):
            control.apply(k - 1)
            mujoco.mj_step(model, data)
            if bad.number:  # MuJoCo reset the state: nothing after it is the motion
                raise Unstable(float(times[k - 1]))
            rec.take(data, k, control)
            if progress is not None and k % 100 == 0:
                progress(data.time)
    except KeyboardInterrupt:
        rec.stopped = True
    finally:
        mujoco.set_mju_user_warning(said)
    return rec.run(planned[0] if planned is not None else None)


def _effort(model: Any, a: int) -> float:
    """An actuator's torque or force limit (inf: none)."""
    if model.actuator_forcelimited[a]:
        return float(model.actuator_forcerange[a, 1])
    if model.actuator_gaintype[a] == 0 and model.actuator_biastype[a] == 0:  # a motor
        if model.actuator_ctrllimited[a]:
            return float(model.actuator_ctrlrange[a, 1])
    return float("inf")


class _Control:
    """What drives the joints at each step (see the module's docstring), from the
    reference planned on the step grid."""

    def __init__(self, model, data, js: _Joints, settings: Settings, ref, index, planned) -> None:
        import mujoco

        self.model, self.data, self.js, self.planned = model, data, js, planned
        self.kind = settings.control if ref is not None else None
        cols = [index[n] for n in ref.joints] if ref is not None else []
        self.cols = np.array(cols, int)
        self.act = np.array([js.act[c] for c in cols], int)
        self.qadr, self.dadr = js.qadr[self.cols], js.dadr[self.cols]
        omega = OMEGA_TIMES_STEP / settings.timestep
        self.kp, self.kd = omega**2, 2 * omega
        self.demanded = np.zeros(len(js.names))
        self.scratch: Any = mujoco.MjData(model) if self.kind == "computed-torque" else None
        self.followers = _followers(model, js, index)

    def apply(self, k: int) -> None:
        """The control of the step that starts at step k."""
        if self.kind is None:
            return
        q = self.planned[0][k]
        if self.kind == "servo":
            self.data.ctrl[self.act] = q
            return
        import mujoco

        s, data, js = self.scratch, self.data, self.js
        qd, qdd = self.planned[1][k], self.planned[2][k]
        s.qpos[:], s.qvel[:] = data.qpos, data.qvel
        qacc = np.zeros(self.model.nv)
        qacc[self.dadr] = (
            qdd + self.kp * (q - data.qpos[self.qadr]) + self.kd * (qd - data.qvel[self.dadr])
        )
        for f, (d, m) in self.followers.items():
            qacc[js.dadr[f]] = m * qacc[js.dadr[d]]
        s.qacc[:] = qacc
        mujoco.mj_inverse(self.model, s)
        tau = s.qfrc_inverse
        demand = tau[self.dadr].copy()
        for f, (d, m) in self.followers.items():  # a follower's torque comes from its driver
            demand[self.cols == d] += m * tau[js.dadr[f]]
        self.demanded[self.cols] = demand
        data.ctrl[self.act] = demand  # MuJoCo clamps it to the motor's ctrlrange (effort)


def _followers(model: Any, js: _Joints, index: dict[str, int]) -> dict[int, tuple[int, float]]:
    """Each mimic follower's column -> (its driver's column, the multiplier)."""
    import mujoco

    out = {}
    for e in range(model.neq):
        if model.eq_type[e] != int(mujoco.mjtEq.mjEQ_JOINT):
            continue
        f = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, model.eq_obj1id[e])
        d = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, model.eq_obj2id[e])
        if f in index and d in index:
            out[index[f]] = (index[d], float(model.eq_data[e, 1]))
    return out


class _Recorder:
    """Each step's state as MuJoCo has it (qpos, qvel, actuator_force copied whole,
    the cheapest copy there is); sorted into joints once, at the end."""

    def __init__(self, model, js: _Joints, steps: int, ref, index) -> None:
        self.model, self.js, self.ref, self.n = model, js, ref, 0
        self.t = np.zeros(steps + 1)
        self.qpos = np.zeros((steps + 1, model.nq))
        self.qvel = np.zeros((steps + 1, model.nv))
        self.force = np.zeros((steps + 1, model.nu))
        self.demanded: np.ndarray | None = None
        self.energy = np.zeros((steps + 1, 2))
        self.cols = [index[name] for name in ref.joints] if ref is not None else []
        self.acted = np.array([k for k, a in enumerate(js.act) if a >= 0], int)
        self.act = np.array([js.act[k] for k in self.acted], int)
        self.contacts: dict[tuple[str, str], float] = {}
        self.stopped = False
        self.passive = False

    def take(self, data, k: int, control: _Control) -> None:
        self.t[k] = data.time
        self.qpos[k] = data.qpos
        self.qvel[k] = data.qvel
        self.force[k] = data.actuator_force
        if self.passive:
            self.energy[k] = data.energy[:2]
        elif control.kind == "computed-torque":
            if self.demanded is None:
                self.demanded = np.zeros((len(self.t), len(self.js.names)))
            self.demanded[k] = control.demanded
        if data.ncon:
            self._contacts(data)
        self.n = k + 1

    def _contacts(self, data) -> None:
        import mujoco

        for i in range(data.ncon):
            c = data.contact[i]
            names = (
                mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom {g}"
                for g in (c.geom1, c.geom2)
            )
            a, b = sorted(names)
            self.contacts.setdefault((a, b), float(data.time))

    def run(self, planned_q: np.ndarray | None) -> Run:
        n, js = self.n, self.js
        efforts = {js.names[c]: _effort(self.model, js.act[c]) for c in self.acted}
        q, qd = self.qpos[:n][:, js.qadr], self.qvel[:n][:, js.dadr]
        tau = np.zeros_like(q)
        tau[:, self.acted] = self.force[:n][:, self.act]
        q_ref = None
        if planned_q is not None:
            q_ref = np.full_like(q, np.nan)
            q_ref[:, self.cols] = planned_q[:n]
        demanded = self.demanded[:n] if self.demanded is not None else None
        damped = bool(np.any(self.model.dof_damping > 0) or np.any(self.model.dof_frictionloss > 0))
        return Run(
            js.names,
            js.kinds,
            self.t[:n],
            q,
            qd,
            tau,
            q_ref,
            efforts,
            demanded,
            self.contacts,
            self.energy[:n] if self.passive else None,
            self.stopped,
            damped,
        )
