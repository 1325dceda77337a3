"""A thin typed layer over Pinocchio: joints with units and limits, frame poses.

Values a user gives are in degrees for revolute and continuous joints (radians
with `degrees=False`) and in length units for prismatic ones; inside, q is
Pinocchio's (a continuous joint takes cos and sin: use nq/nv, never the joint
count).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import Diagnostic, JointValueError, Pos, UnknownNameError
from ..sources.source import RobotSource
from ..sources.urdf_closures import Closures, closure_positions, located_closures
from ..sources.urdf_model import build_model
from ..sources.urdf_tree import Mimic, urdf_mimics
from . import mimic
from .closing import Closing
from .values import JointInfo, get_q, set_q

LIMIT_TOLERANCE = 1e-9
HUGE_LIMIT = 1e10  # SI: a limit this far is a placeholder for none (Gazebo writes 1e16)


@dataclass(frozen=True)
class HomeClamp:
    """A joint whose home, 0, lies outside the values it may take: its own limits,
    narrowed so that its mimic followers stay within theirs. It is used at the
    nearest value that fits instead (SI throughout). A program's `(home V)` is
    never moved: V outside those values is the compiler's error at V
    (model.joints), as the same value typed with -j is."""

    joint: str
    home: float
    used: float
    lower: float
    upper: float
    follower: str | None = None  # the follower whose limits narrowed the range


def _kind(shortname: str) -> str:
    name = shortname.removeprefix("JointModel")
    if name in ("RX", "RY", "RZ", "RevoluteUnaligned"):
        return "revolute"
    if name in ("RUBX", "RUBY", "RUBZ", "RevoluteUnboundedUnaligned"):
        return "continuous"
    if name in ("PX", "PY", "PZ", "PrismaticUnaligned"):
        return "prismatic"
    return "other"


def _axis(kind: str, motion: np.ndarray) -> tuple[float, float, float] | None:
    """A 1-dof joint's unit axis in its own frame, from its motion subspace S
    (6 x 1, linear then angular): every joint model has one, also those whose
    Python binding shows no axis (RevoluteUnboundedUnaligned, RX...)."""
    if kind == "other":
        return None
    s = np.asarray(motion, float).reshape(6, -1)[:, 0]
    a = s[:3] if kind == "prismatic" else s[3:]
    return (float(a[0]) + 0.0, float(a[1]) + 0.0, float(a[2]) + 0.0)


class Kinematics:
    """Pinocchio model and data of one robot, with names and units.

    Mimic joints follow their driving joint, q_mimic = multiplier * q + offset,
    applied here rather than by Pinocchio's mimic parsing, which refuses robots
    whose mimicked joint comes later in the file (talos_full_v2)."""

    def __init__(
        self,
        model: pin.Model,
        name: str = "robot",
        mimics: Mapping[str, Mimic] | None = None,
        homes: Mapping[str, float] | None = None,
        closures: Closures | None = None,
        closure_positions: Mapping[str, Pos] | None = None,
    ) -> None:
        self.model = model
        self.homes = dict(homes or {})  # SI: a program's (home V), by joint name
        # Told each note about a home brought within the limits (once per joint).
        self.notify: Callable[[str], None] | None = None
        self._home: tuple[np.ndarray, list[HomeClamp]] | None = None
        self._said: set[str] = set()
        self.data = model.createData()
        self.name = name
        self.warnings: list[Diagnostic] = []  # what loading the robot went on past
        self.joints: list[JointInfo] = []
        pin.forwardKinematics(model, self.data, pin.neutral(model))  # each joint's S
        for jid in range(1, model.njoints):
            j = model.joints[jid]
            kind = _kind(j.shortname())
            lower = upper = None
            if kind in ("revolute", "prismatic"):
                lo, hi = model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]
                # Reversed and zero-width limits are kept as given: `joints` shows
                # them and values are checked against them (see limits_problem). A
                # Gazebo "no limit" (+-1e16) on both sides is none; on one side only,
                # the limits stay as Pinocchio has them: the other side still limits.
                if np.isfinite(lo) and np.isfinite(hi) and min(abs(lo), abs(hi)) < HUGE_LIMIT:
                    lower, upper = float(lo), float(hi)
            self.joints.append(
                JointInfo(
                    model.names[jid],
                    kind,
                    _axis(kind, self.data.joints[jid].S),
                    lower,
                    upper,
                    j.idx_q,
                    j.nq,
                    j.idx_v,
                    j.nv,
                )
            )
        self._by_name = {j.name: j for j in self.joints}
        self.mimics = {
            n: m for n, m in (mimics or {}).items() if n in self._by_name and m[0] in self._by_name
        }
        self.fixed_joints = {
            f.name for f in model.frames if f.type == pin.FrameType.FIXED_JOINT
        } - {"universe"}
        # Closed loops (None without): their passive joints are solved, not set.
        self.loops: Closing | None = None
        if closures:
            self.loops = Closing(self, closures, closure_positions or {})

    # -- names ---------------------------------------------------------------------

    @property
    def settable(self) -> list[JointInfo]:
        """Joints a user sets by one number: revolute, continuous, prismatic, not
        mimics, not the passive joints of closed loops."""
        passive = self.loops.passive if self.loops is not None else ()
        return [
            j
            for j in self.joints
            if j.kind != "other" and j.name not in self.mimics and j.name not in passive
        ]

    def mimic_text(self, name: str) -> str:
        other, factor, offset = self.mimics[name]
        info = self._by_name[name]
        shift = info.user_value(offset)
        return f"{name} = {factor:g} * {other}" + (f" + {shift:g} {info.unit()}" if shift else "")

    def joint(self, name: str) -> JointInfo:
        info = self._by_name.get(name)
        if info is None:
            if name in self.fixed_joints:
                raise JointValueError(f"joint '{name}' is fixed and takes no value", name)
            raise UnknownNameError("joint", name, [j.name for j in self.settable])
        if info.kind == "other":
            raise JointValueError(
                f"joint '{name}' is a multi-dof joint; only 1-dof joints take values", name
            )
        if self.loops is not None and name in self.loops.passive:
            raise JointValueError(self.loops.passive_text(name), name)
        if name in self.mimics:
            raise JointValueError(
                f"joint '{name}' mimics '{self.mimics[name][0]}' ({self.mimic_text(name)}); "
                f"set '{self.mimics[name][0]}' instead",
                name,
            )
        return info

    def joint_info(self, name: str) -> JointInfo:
        """Any joint's facts by name (mimic and multi-dof joints too; `joint` is for
        joints that take a value)."""
        info = self._by_name.get(name)
        if info is None:
            raise UnknownNameError("joint", name, list(self._by_name))
        return info

    def velocity_names(self) -> list[str]:
        """A name per velocity coordinate (nv): the joint's, or NAME[k] for a multi-dof one."""
        cols = [""] * self.model.nv
        for j in self.joints:
            for k in range(j.nv):
                cols[j.idx_v + k] = j.name if j.nv == 1 else f"{j.name}[{k}]"
        return cols

    def link_names(self) -> list[str]:
        return [f.name for f in self.model.frames if f.type == pin.FrameType.BODY]

    def frame_id(self, name: str) -> int:
        """A frame by name; a link wins over the joint of the same name."""
        if self.model.existFrame(name, pin.FrameType.BODY):
            return self.model.getFrameId(name, pin.FrameType.BODY)
        for i, f in enumerate(self.model.frames):
            if f.name == name:
                return i
        names = dict.fromkeys(f.name for f in self.model.frames)
        raise UnknownNameError("frame", name, names)

    # -- configurations ------------------------------------------------------------------

    def check_value(self, info: JointInfo, si: float, degrees: bool, where: str = "") -> None:
        if info.lower is None or info.upper is None:
            return
        if si < info.lower - LIMIT_TOLERANCE or si > info.upper + LIMIT_TOLERANCE:
            unit = info.unit(degrees)
            lo, hi = info.to_user(info.lower, degrees), info.to_user(info.upper, degrees)
            value = info.to_user(si, degrees)
            why = info.limits_text(degrees)
            raise JointValueError(
                f"{where}{info.name} = {value:.10g} {unit} is outside its limits "
                f"[{lo:.10g}, {hi:.10g}] {unit}"
                + (f": {why}; --no-limits ignores them" if why else ""),
                info.name,
                value,
                (lo, hi),
            )

    def configuration(
        self,
        values: Mapping[str, float | tuple],
        degrees: bool = True,
        limits: bool = True,
        elsewhere: Collection[str] = (),
        close: bool = True,
    ) -> np.ndarray:
        """q from user values; joints not given stay at home (see `home`), each one
        brought within its limits said once through `notify` (but those in
        `elsewhere`, which the caller sets itself: a batch's columns). A planar,
        floating or ball joint's value is a tuple of its numbers (multidof.py).
        Closed loops are closed (see closing.py) unless `close` is False."""
        q = self.home()
        several = {n: v for n, v in values.items() if isinstance(v, tuple)}
        for name, value in values.items():
            if isinstance(value, tuple):
                continue
            info = self.joint(name)
            si = info.from_user(value, degrees)
            if limits:
                self.check_value(info, si, degrees)
            set_q(q, info, si)
        self.apply_mimics(q[None, :])
        if several:  # planar, floating and ball joints: a tuple of numbers each
            from . import multidof

            for name, numbers in several.items():
                multidof.set_value(self, q, name, numbers, degrees)
        self.say_home(set(values) | set(elsewhere), degrees)
        if self.loops is not None and close:
            q = self.loops.close(q, degrees, given=values)
        if limits:
            self.check_mimics(q, degrees)
            if self.loops is not None:
                self.loops.check_limits(q, degrees)
        return q

    # -- home ------------------------------------------------------------------------------

    def home(self) -> np.ndarray:
        """The pose of every joint no value is given for: Pinocchio's neutral (q = 0)
        or a program's `(home V)`, each settable joint brought to the nearest value
        within its limits and its mimic followers' (see `home_clamps`), mimics
        applied. A new array each call."""
        if self._home is None:
            self._home = self._home_pose()
        return self._home[0].copy()

    def home_clamps(self) -> list[HomeClamp]:
        """The joints whose home is outside the values they may take, in joint order."""
        if self._home is None:
            self._home = self._home_pose()
        return list(self._home[1])

    def _home_pose(self) -> tuple[np.ndarray, list[HomeClamp]]:
        q = pin.neutral(self.model)
        clamps = []
        for j in self.settable:
            wanted = self.homes.get(j.name, 0.0)
            lo, hi, follower = self._home_range(j)
            used = min(max(wanted, lo), hi)
            if used != wanted:
                clamps.append(HomeClamp(j.name, wanted, used, lo, hi, follower))
            set_q(q, j, used)
        self.apply_mimics(q[None, :])
        if self.loops is not None:
            q = self.loops.assemble_home(q)
        return q, clamps

    def _home_range(self, j: JointInfo) -> tuple[float, float, str | None]:
        """The values of `j` within its limits that keep each mimic follower within
        its own; its own limits when no value does (fk refuses the pose then), and
        every value for reversed limits (no value is within them: home stays)."""
        if j.limits_problem == "reversed":
            return -math.inf, math.inf, None
        lo, hi = -math.inf, math.inf
        if j.lower is not None and j.upper is not None:
            lo, hi = j.lower, j.upper
        own, by = (lo, hi), None
        wraps = {n for n, info in self._by_name.items() if info.kind == "continuous"}
        for name, (factor, offset) in mimic.followers(self.mimics, j.name, wraps).items():
            f = self._by_name[name]
            if f.kind == "continuous" or f.lower is None or f.upper is None:
                continue  # not checked (see check_mimics)
            a, b = mimic.driver_range(f.lower, f.upper, factor, offset)
            if a > lo or b < hi:
                if max(lo, a) > min(hi, b):
                    return (*own, None)
                lo, hi, by = max(lo, a), min(hi, b), name
        return lo, hi, by

    def say_home(self, given: Collection[str], degrees: bool = True) -> None:
        """A note for each joint not in `given` that stands at its clamped home, once
        (a caller that learns later which joints it sets calls this itself)."""
        if self.notify is None:
            return
        for c in self.home_clamps():
            if c.joint in given or c.joint in self._said:
                continue
            self._said.add(c.joint)
            self.notify(self.home_text(c, degrees))

    def home_text(self, c: HomeClamp, degrees: bool = True) -> str:
        """What the note says of a home brought within the limits, in user units."""
        j = self._by_name[c.joint]
        unit = j.unit(degrees)

        def shown(si: float) -> str:
            return f"{j.user_value(si, degrees):.10g}"

        home = f"{c.joint}'s home {shown(c.home)} {unit}"
        if c.follower is None:
            why = f"{home} is outside its limits [{shown(c.lower)}, {shown(c.upper)}] {unit}"
        else:
            f = self._by_name[c.follower]
            flo, fhi = f.user_value(f.lower or 0.0, degrees), f.user_value(f.upper or 0.0, degrees)
            why = (
                f"{home} puts {c.follower} ({self.mimic_text(c.follower)}) outside its limits "
                f"[{flo:.10g}, {fhi:.10g}] {f.unit(degrees)}"
            )
        return f"{why}; using {shown(c.used)} {unit} (give -j to choose)"

    def check_mimics(self, q: np.ndarray, degrees: bool = True) -> None:
        """A mimic joint driven outside its own limits is refused like a value given
        for it (URDF limits hold for followers too)."""
        for name in self.mimics:
            info = self._by_name[name]
            if info.kind == "continuous":
                continue
            where = f"{name} follows {self.mimics[name][0]} ({self.mimic_text(name)}), so "
            self.check_value(info, float(q[info.idx_q]), degrees, where)

    def apply_mimics(self, qs: np.ndarray) -> None:
        """Set every mimic joint of the N x nq configurations from its driver, in place."""
        for _ in range(len(self.mimics)):  # a chain of mimics settles in as many passes
            for name, (other, factor, offset) in self.mimics.items():
                src, dst = self._by_name[other], self._by_name[name]
                if src.kind == "continuous":
                    si = np.arctan2(qs[:, src.idx_q + 1], qs[:, src.idx_q])
                else:
                    si = qs[:, src.idx_q]
                value = factor * si + offset
                if dst.kind == "continuous":
                    qs[:, dst.idx_q], qs[:, dst.idx_q + 1] = np.cos(value), np.sin(value)
                else:
                    qs[:, dst.idx_q] = value

    def user_values(
        self, q: np.ndarray, degrees: bool = True, given: Mapping[str, float] | None = None
    ) -> dict[str, float]:
        """Every 1-dof joint's value in q (mimics too), in user units: the value
        given for a joint in `given` as it was given, the others converted from
        q without conversion noise (see `JointInfo.user_value`)."""
        out = {}
        given = given or {}
        for j in (j for j in self.joints if j.kind != "other"):
            if j.name in given:
                out[j.name] = float(given[j.name])
                continue
            out[j.name] = j.user_value(get_q(q, j), degrees)
        return out

    # -- kinematics --------------------------------------------------------------------

    def poses(self, q: np.ndarray, frame_ids: Sequence[int]) -> list[np.ndarray]:
        pin.framesForwardKinematics(self.model, self.data, q)
        return [self.data.oMf[i].homogeneous.copy() for i in frame_ids]

    def jacobian(self, q: np.ndarray, frame_id: int) -> np.ndarray:
        """6 x nv, world-aligned axes at the frame's origin (LOCAL_WORLD_ALIGNED)."""
        jac = pin.computeFrameJacobian(
            self.model, self.data, q, frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return np.asarray(jac).reshape(6, self.model.nv)  # 1-D when nv == 1

    def batch_configurations(
        self,
        columns: Sequence[JointInfo],
        values: np.ndarray,
        degrees: bool,
        base_q: np.ndarray | None = None,
    ) -> np.ndarray:
        """N x nq from N x len(columns) user values (vectorised); other joints from base_q."""
        n = values.shape[0]
        base = self.home() if base_q is None else base_q
        q = np.tile(base, (n, 1))
        for k, info in enumerate(columns):
            si = np.radians(values[:, k]) if info.angular and degrees else values[:, k]
            if info.kind == "continuous":
                q[:, info.idx_q] = np.cos(si)
                q[:, info.idx_q + 1] = np.sin(si)
            else:
                q[:, info.idx_q] = si
        self.apply_mimics(q)
        if self.loops is not None:
            q = self.loops.close_many(q, degrees)
        return q

    def batch_poses(
        self,
        qs: np.ndarray,
        frame_ids: Sequence[int],
        progress: Callable[[int], None] | None = None,
        workers: int | None = 1,
    ) -> np.ndarray:
        """N x F x 4 x 4 world poses of the frames, bit for bit Pinocchio's
        framesForwardKinematics; in `workers` processes (kinematics/batch.py)."""
        from .batch import batch_poses

        return batch_poses(self.model, qs, frame_ids, workers=workers, progress=progress)


def kinematics_of(src: RobotSource) -> Kinematics:
    """The Kinematics of a source, with its URDF's mimic joints and a program's
    homes; what urdfdom reported on a URDF that still loads is in its `warnings`."""
    warnings: list[Diagnostic] = []
    homes = {}
    if src.compiled is not None:  # a program's (home V) slots: the URDF has no home
        homes = {j.name: j.home for j in src.compiled.robot.joints if j.home is not None}
    model = build_model(src, warnings)
    urdf_file = None if src.urdf_file is None else str(src.urdf_file)
    closures = located_closures(src.urdf_text, urdf_file)
    if src.compiled is not None:  # a program's closes slots locate its loops' errors
        positions = {c.name: c.pos for c in src.compiled.robot.closures if c.pos is not None}
    else:  # a URDF file's closure elements
        positions = closure_positions(src.urdf_text, urdf_file)
    kin = Kinematics(model, src.name, urdf_mimics(src.urdf_text), homes, closures, positions)
    kin.warnings = warnings
    return kin
