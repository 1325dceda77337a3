"""The viewer's scene, without a server: what `robosim view` shows and computes.

A `ViewerScene` holds one loaded robot (source, kinematics, link geometry) and
answers everything the page asks: the sliders (in fk's units, within limits,
mimic joints left out), the link poses at given slider values (the same
Pinocchio kinematics and mimic handling as fk), the `-j` string of a pose, a
link's panel (its object's slots as `robosim show` gives them, or a URDF
link's facts) and its world pose as fk prints it, the selection of `--part`
and `--from`, and the GLB `robosim export` writes at a pose. The server
(viewer_app.py) only turns these into viser nodes and widgets.
"""

from __future__ import annotations

import html
import math
import string
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..kinematics import mimic
from ..kinematics.layer import HUGE_LIMIT, LIMIT_TOLERANCE, JointInfo, Kinematics
from ..kinematics.transforms import pose_fields
from ..numbers import num
from ..sources.source import RobotSource
from .geometry import DEFAULT_SECTIONS, LinkGeometry, link_geometry
from .selection import Selection, link_poses, select

UNBOUNDED_PRISMATIC = 1.0  # length units either side, for a prismatic joint without limits
ANGLE_STEP = 0.1  # deg: what a slider shows and moves by
LENGTH_STEP = 1e-4  # length units: 0.1 mm when they are metres
FRAME_MARGIN = 1.05  # the camera's distance over the least that shows the whole robot

# Markdown that viser's page renders is trusted by it: raw HTML in it runs
# unsanitised. Every text robosim puts into markdown that comes from the user's
# files (names, slot values, URDF attributes, diagnostics with their source
# lines) goes through one of these two.
_MARKDOWN_PUNCTUATION = frozenset(string.punctuation) - set("&<>")


def markdown_text(text: str) -> str:
    """`text` as inline markdown that shows exactly it: & < > as HTML entities (no
    tag can start), every other ASCII punctuation mark backslash-escaped (no
    emphasis, link, code span or heading), line breaks and other control
    characters as spaces (no new block)."""
    out = []
    for c in text:
        if c in "&<>":
            out.append(html.escape(c))
        elif c in _MARKDOWN_PUNCTUATION:
            out.append("\\" + c)
        elif c < " " or c == "\x7f":
            out.append(" ")
        else:
            out.append(c)
    return "".join(out)


def markdown_block(text: str) -> str:
    """`text` as a preformatted block, line for line as it is: an HTML <pre> block
    with the text HTML-escaped (nothing in it can close the block or start a
    tag; a markdown code fence would show entities as written and can be closed
    by a run of backticks in the text)."""
    lines = text.replace("\r\n", "\n").replace("\r", "\n")
    # wrapped within the panel: no explanation cut off, no sideways scrolling (on the
    # code element: viser's page draws a <pre><code> block as one element, the code's)
    return f'<pre><code style="{WRAP}">' + html.escape(lines, quote=False) + "</code></pre>\n"


WRAP = "white-space: pre-wrap; overflow-wrap: anywhere; overflow-x: hidden"


@dataclass(frozen=True)
class Slider:
    """A joint's slider: the values fk accepts for it, in fk's units."""

    joint: str
    unit: str  # "deg" or the length unit "m"
    lower: float  # in `unit`: the joint's limits, narrowed by its mimic followers' own
    upper: float
    home: float  # where it starts: fk's default (Kinematics.home) within [lower, upper]
    why: str = ""  # why the range is narrower than the joint's limits, or why it is fixed
    wraps: bool = False  # no limits: a value past ±180 deg is the same turn within them

    @property
    def fixed(self) -> bool:
        """No value but `home` (reversed or zero-width limits, or followers that no
        value keeps within theirs): the slider is disabled."""
        return self.lower == self.upper

    @property
    def step(self) -> float:
        """What the slider moves by: 0.1 deg, or 0.1 mm (1e-4 length units)."""
        return ANGLE_STEP if self.unit == "deg" else LENGTH_STEP

    @property
    def ends(self) -> tuple[float, float]:
        """The slider's ends as shown: the limits rounded inwards to the step
        (-166.0, not -166.003062), so every value shown is one fk accepts; the
        exact limits when no step fits between them (or the slider is fixed)."""
        lo = self._on_step(math.ceil(round(self.lower / self.step, 6)) * self.step)
        hi = self._on_step(math.floor(round(self.upper / self.step, 6)) * self.step)
        if self.fixed or lo > hi:
            return self.lower, self.upper
        return lo, hi

    def rounded(self, value: float) -> float:
        """`value` on the slider's step, within its ends: what the slider shows of
        it (the robot and the Pose text keep the exact value)."""
        lo, hi = self.ends
        return min(max(self._on_step(value), lo), hi)

    def _on_step(self, value: float) -> float:
        digits = 1 if self.unit == "deg" else 4
        return round(round(value / self.step) * self.step, digits) + 0.0

    def clamp(self, value: float) -> float:
        """The value the robot is drawn at for `value`: a turn past ±180 deg of a
        joint without limits wrapped (the same pose), anything else clamped into
        [lower, upper] (a slider cannot leave it; an old value after a reload may)."""
        if self.wraps and not -180.0 <= value <= 180.0:
            value = (value + 180.0) % 360.0 - 180.0
        return min(max(value, self.lower), self.upper)


SNAP = 1e-12  # SI: a bound shown as the short number this close to it (fk allows 1e-9)


def _short(j: JointInfo, si: float) -> float:
    """A slider bound in user units as the shortest decimal within SNAP of `si`:
    (30 deg - 10 deg) / -2 is -10, not -9.999999999999998."""
    x = j.to_user(si)
    for digits in range(1, 16):
        short = float(f"{x:.{digits}g}")
        if abs(j.from_user(short) - si) <= SNAP:
            return short + 0.0
    return x + 0.0


class ViewerScene:
    def __init__(
        self,
        src: RobotSource,
        kin: Kinematics,
        sections: int = DEFAULT_SECTIONS,
        warn: Callable[[str], None] = lambda message: None,
    ) -> None:
        self.src, self.kin, self.sections = src, kin, sections
        self.warnings: list[str] = []  # the geometry's warnings, for the page too

        def _warn(message: str) -> None:
            self.warnings.append(message)
            warn(message)

        self.warn = _warn
        self.visual = link_geometry(src, sections, warn)
        self._collision: list[LinkGeometry] | None = None
        self._sliders: list[Slider] | None = None
        self._info = {j.name: j for j in kin.joints}  # mimic joints too
        self.loop_note: str | None = None  # why the drawn pose is not the sliders' (loops)

    # -- what is drawn -----------------------------------------------------------------

    def geometry(self, collision: bool = False) -> list[LinkGeometry]:
        """Each link's visual (or collision) geometry in its own frame J."""
        if not collision:
            return self.visual
        if self._collision is None:
            self._collision = link_geometry(self.src, self.sections, self.warn, collision=True)
        return self._collision

    def missing_files(self) -> list[Path]:
        """Where each mesh left out as missing would be found (a URDF's relative,
        absolute and file:// names; package:// names in every folder searched), so
        that the page reloads when one appears."""
        from ..sources.packages import file_uri_path

        geometry = [*self.visual, *(self._collision or [])]
        out: list[Path] = []
        for filename in dict.fromkeys(m.filename for g in geometry for m in g.missing):
            if filename.startswith("package://"):
                rest = filename.split("://", 1)[1].lstrip("/")
                inner = rest.partition("/")[2]
                for d in (*self.src.user_package_dirs, *self.src.package_dirs):
                    out += [d / rest, d / inner] if inner else [d / rest]
            elif filename.startswith("file://"):
                if (absolute := file_uri_path(filename)) is not None:
                    out.append(absolute)
            elif filename:
                out.append(self.src.base_dir / filename)  # an absolute one stays as it is
        return out

    def link_names(self) -> list[str]:
        return self.kin.link_names()

    def download_name(self, mode: str, link: str | None) -> str:
        """The file name "Save pose" downloads: the robot's, or the picked part's
        (with "_and_descendants" for "from"), letters, digits, . - _ only."""
        name = f"{self.src.name}_pose"
        if mode in ("part", "from") and link is not None:
            name = f"{link}_and_descendants" if mode == "from" else link
        return "".join(c if c.isalnum() or c in "._-" else "_" for c in name) + ".glb"

    def warning_text(self) -> str:
        """Every warning of loading this robot, as the terminal shows them: the
        program's (`FILE:LINE:COL: warning: ...`, source line, caret), the source's
        and the kinematics', then the geometry's."""
        from ..errors import format_diagnostic

        compiled = self.src.compiled
        diags = [*(compiled.load_warnings if compiled else []), *self.src.warnings]
        diags += self.kin.warnings
        lines = [format_diagnostic(d) for d in diags]
        return "\n".join([*lines, *(f"warning: {m}" for m in self.warnings)])

    def name_groups(
        self, poses: Mapping[str, np.ndarray], links: list[str], near: float
    ) -> list[tuple[np.ndarray, str]]:
        """One label per place: the links of `links` whose origins lie within `near`
        of a group's first are named together ("panda_link7, panda_link8") at its
        origin, so that names do not pile up where frames meet."""
        groups: list[tuple[np.ndarray, list[str]]] = []
        for name in links:
            if name not in poses:
                continue
            origin = poses[name][:3, 3]
            for anchor, names in groups:
                if np.linalg.norm(origin - anchor) <= near:
                    names.append(name)
                    break
            else:
                groups.append((origin, [name]))
        return [(anchor, ", ".join(names)) for anchor, names in groups]

    def bounds(self, values: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
        """World-space corners (lo, hi) of the visual geometry at the slider values;
        the link origins when nothing has vertices."""
        poses = self.poses(values)
        points = []
        for geom in self.visual:
            pose = poses.get(geom.name)
            if pose is None:
                continue
            points.append(pose[:3, 3][None, :])
            for v in geom.visuals:
                if len(v.vertices):
                    points.append(v.vertices @ pose[:3, :3].T + pose[:3, 3])
        if not points:
            return np.zeros(3), np.zeros(3)
        pts = np.concatenate(points)
        pts = pts[np.isfinite(pts).all(axis=1)]
        if not len(pts):
            return np.zeros(3), np.zeros(3)
        return pts.min(axis=0), pts.max(axis=0)

    def framing(
        self, values: dict[str, float], fov: float = math.radians(75)
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """(camera position, look-at point, robot size): the whole robot in view,
        from the front-right and above as the paper's isometric viewport, and its
        size (the bounding box's diagonal; 1 length unit for a robot without one).
        The camera is just far enough for the box's bounding sphere to fit in a
        view `fov` (radians) high, with a 5 % margin."""
        lo, hi = self.bounds(values)
        size = float(np.linalg.norm(hi - lo)) or 1.0
        centre = (lo + hi) / 2
        direction = np.array([1.0, -1.0, 0.8]) / np.linalg.norm([1.0, -1.0, 0.8])
        distance = FRAME_MARGIN * (size / 2) / math.sin(fov / 2)
        return centre + distance * direction, centre, size

    def selection(self, mode: str = "all", link: str | None = None) -> Selection:
        """ "all", "part" (the link alone, where it is at the pose: the page's "this
        part alone") or "from" (the link and its descendants: --from)."""
        if mode == "part" and link is not None:
            return Selection(select(self.src, self.kin, link, None).links)
        if mode == "from" and link is not None:
            return select(self.src, self.kin, None, link)
        return select(self.src, self.kin, None, None)

    # -- joints ------------------------------------------------------------------------

    def sliders(self) -> list[Slider]:
        """A slider per settable joint (mimic joints follow their drivers), degrees for
        revolute and continuous joints, length units for prismatic ones, over exactly
        the values fk accepts: the joint's limits, narrowed so that every mimic
        follower stays within its own (fk refuses a pose that drives one outside)."""
        if self._sliders is None:
            self._sliders = [self._slider(j) for j in self.kin.settable]
        return self._sliders

    def _slider(self, j: JointInfo) -> Slider:
        unit = j.unit(True)
        problem = j.limits_problem
        if problem == "reversed":  # fk refuses every value; without one the joint is at 0
            why = f"{j.name} is fixed at 0 {unit}: {j.limits_text()}"
            return Slider(j.name, unit, 0.0, 0.0, 0.0, why)
        if j.lower is not None and j.upper is not None:
            lo, hi = j.lower, j.upper
            if max(abs(lo), abs(hi)) >= HUGE_LIMIT:  # one side a "no limit" placeholder
                far = math.pi if j.angular else UNBOUNDED_PRISMATIC
                lo, hi = max(lo, min(hi, 0.0) - far), min(hi, max(lo, 0.0) + far)
        elif j.angular:
            lo, hi = -math.pi, math.pi
        else:
            lo, hi = -UNBOUNDED_PRISMATIC, UNBOUNDED_PRISMATIC
        own = (lo, hi)
        why = ""
        if problem == "zero width":
            why = f"{j.name} is fixed: {j.limits_text()}"
        for follower, (factor, offset) in self._followers(j.name).items():
            f = self._info[follower]
            if f.kind == "continuous" or f.lower is None or f.upper is None:
                continue  # fk does not check these (see Kinematics.check_mimics)
            a, b = mimic.driver_range(f.lower, f.upper, factor, offset)
            if a > lo or b < hi:
                lo, hi = max(lo, a), min(hi, b)
                flo, fhi = f.user_value(f.lower), f.user_value(f.upper)
                why = (
                    f"{j.name} is limited so that {follower} ({self.kin.mimic_text(follower)}) "
                    f"stays within its limits [{flo:g}, {fhi:g}] {f.unit()}"
                )
                if hi < lo - LIMIT_TOLERANCE:  # fk refuses every pose
                    value = self._home_value(j)
                    why = (
                        f"{j.name} is fixed at {value:g} {unit}: no value keeps {follower} "
                        f"({self.kin.mimic_text(follower)}) within its limits "
                        f"[{flo:g}, {fhi:g}] {f.unit()}"
                    )
                    return Slider(j.name, unit, value, value, value, why)
                hi = max(hi, lo)
        # the joint's own limits exactly, a bound a follower sets as its short number
        lower = j.user_value(lo) if lo == own[0] else _short(j, lo)
        upper = j.user_value(hi) if hi == own[1] else _short(j, hi)
        home = min(max(self._home_value(j), lower), upper)
        wraps = j.angular and (lower, upper) == (-180.0, 180.0) and j.lower is None
        return Slider(j.name, unit, lower, upper, home, why, wraps)

    def _home_value(self, j: JointInfo) -> float:
        """Where the joint is when fk is given no value for it (`Kinematics.home`:
        0 or a program's (home V), brought within the limits), in degrees or m."""
        return self.kin.user_values(self.kin.home())[j.name]

    def _followers(self, driver: str) -> dict[str, tuple[float, float]]:
        """Every joint that follows `driver`, through chains of mimics too, as SI
        (factor, offset): follower = factor * driver + offset. A chain through a
        continuous joint is left out (its angle wraps)."""
        wraps = {n for n, info in self._info.items() if info.kind == "continuous"}
        return mimic.followers(self.kin.mimics, driver, stop=wraps)

    def pose_values(self, values: Mapping[str, float]) -> dict[str, float]:
        """Every slider's value the robot is drawn at, in joint order: the value
        given (clamped into the slider's range, see `Slider.clamp`) or its home."""
        return {
            s.joint: s.clamp(values[s.joint]) if s.joint in values else s.home
            for s in self.sliders()
        }

    def configuration(self, values: Mapping[str, float]) -> np.ndarray:
        """q at slider values (user units), the others at home (see `pose_values`).
        Closed loops are closed; driven values where one cannot close leave the
        robot where it last closed on the way there, and `loop_note` says why."""
        kin = self.kin
        q = kin.configuration(self.pose_values(values), degrees=True, limits=False, close=False)
        if kin.loops is None:
            return q
        q, self.loop_note = kin.loops.close_as_far(q)
        return q

    def poses(
        self, values: dict[str, float], sel: Selection | None = None
    ) -> dict[str, np.ndarray]:
        """World pose (4 x 4) of every selected link at the slider values."""
        return link_poses(self.kin, self.configuration(values), sel or self.selection())

    def random_values(self, rng: np.random.Generator) -> dict[str, float]:
        """A pose fk accepts, drawn uniformly within every slider's range and put on
        its step (-29.0 deg, not -29.04854026038845)."""
        return {s.joint: s.rounded(float(rng.uniform(*s.ends))) for s in self.sliders()}

    def joint_text(self, values: Mapping[str, float]) -> str:
        """The drawn pose as fk and export take it: -j a=10,b=0.2 (shortest exact
        numbers, joint order): the values given, clamped as drawn, and the homes
        that are not 0 (fk's default); a fixed joint at 0 is left out (fk refuses
        any value for one with reversed limits)."""
        drawn = self.pose_values(values)
        shown = {
            s.joint: drawn[s.joint]
            for s in self.sliders()
            if (s.joint in values or s.home != 0) and not (s.fixed and s.home == 0)
        }
        if not shown:
            return ""
        return "-j " + ",".join(f"{name}={num(v)}" for name, v in shown.items())

    # -- a link's panel ----------------------------------------------------------------

    def link_panel(self, link: str, values: dict[str, float]) -> str:
        """Markdown: the link's world pose as fk prints it, then its object's slots with
        where each comes from (programs), or its URDF facts."""
        (pose,) = self.kin.poses(self.configuration(values), [self.kin.frame_id(link)])
        p = pose_fields(pose)
        xyz = " ".join(f"{c:.6f}" for c in p["xyz"])
        rpy = " ".join(f"{c:.3f}" for c in p["rpy"])
        lines = [f"**{markdown_text(link)}**", "", f"world xyz ({self.length_unit}): {xyz}", ""]
        lines += [f"world roll pitch yaw (deg): {rpy}", ""]
        if self.src.compiled is not None and link in self.src.compiled.loaded.objects:
            from ..language.describe import describe_object, render_table

            report = describe_object(self.src.compiled.loaded, link, ())
            lines += [markdown_block(render_table(report))]
        else:
            lines += self._urdf_facts(link)
        return "\n".join(lines)

    @property
    def length_unit(self) -> str:
        return "m" if self.src.compiled is None else "length units"

    def _urdf_facts(self, link: str) -> list[str]:
        from ..sources.urdf_xml import urdf_root

        root = urdf_root(self.src.urdf_text)
        out = []
        for joint in root.iter("joint"):
            child = joint.find("child")
            if child is not None and child.get("link") == link:
                kind = joint.get("type", "?")
                name = markdown_text(joint.get("name", ""))
                out.append(f"joint **{name}**: {markdown_text(kind)}")
                axis = joint.find("axis")
                if kind != "fixed":
                    xyz = axis.get("xyz", "1 0 0") if axis is not None else "1 0 0"
                    out.append(f"axis: {markdown_text(xyz)}")
                limit = joint.find("limit")
                if limit is not None and kind in ("revolute", "prismatic"):
                    lo, hi = float(limit.get("lower", 0)), float(limit.get("upper", 0))
                    if kind == "revolute":
                        out.append(f"limits: {math.degrees(lo):.6g} .. {math.degrees(hi):.6g} deg")
                    else:
                        out.append(f"limits: {lo:.6g} .. {hi:.6g} m")
        for el in root.iter("link"):
            if el.get("name") == link:
                mass = el.find("inertial/mass")
                if mass is not None:
                    out.append(f"mass: {markdown_text(mass.get('value', '?'))} kg")
        return ["", *[f"- {line}" for line in out]] if out else ["", "(the root link)"]

    # -- save pose ---------------------------------------------------------------------

    def glb(self, values: dict[str, float], sel: Selection | None = None) -> bytes:
        """The GLB `robosim export` writes at this pose."""
        from .mesh_export import scene_bytes

        selection = sel or self.selection()
        return scene_bytes(".glb", self.visual, self.poses(values, selection), self.warn)
