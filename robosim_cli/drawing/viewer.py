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
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..kinematics.layer import JointInfo, Kinematics
from ..kinematics.sources import RobotSource
from ..kinematics.transforms import pose_fields
from ..numbers import num
from .geometry import DEFAULT_SECTIONS, LinkGeometry, link_geometry
from .selection import Selection, link_poses, select

UNBOUNDED_PRISMATIC = 1.0  # length units either side, for a prismatic joint without limits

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
    return "<pre><code>" + html.escape(lines, quote=False) + "</code></pre>\n"


@dataclass(frozen=True)
class Slider:
    joint: str
    unit: str  # "deg" or the length unit "m"
    lower: float  # in `unit`
    upper: float
    home: float  # the value at q = 0 (clamped into the limits)

    @property
    def step(self) -> float:
        span = self.upper - self.lower
        return 0.1 if self.unit == "deg" else max(span / 1000, 1e-6)


class ViewerScene:
    def __init__(
        self,
        src: RobotSource,
        kin: Kinematics,
        sections: int = DEFAULT_SECTIONS,
        warn: Callable[[str], None] = lambda message: None,
    ) -> None:
        self.src, self.kin, self.sections, self.warn = src, kin, sections, warn
        self.visual = link_geometry(src, sections, warn)
        self._collision: list[LinkGeometry] | None = None

    # -- what is drawn -----------------------------------------------------------------

    def geometry(self, collision: bool = False) -> list[LinkGeometry]:
        """Each link's visual (or collision) geometry in its own frame J."""
        if not collision:
            return self.visual
        if self._collision is None:
            self._collision = link_geometry(self.src, self.sections, self.warn, collision=True)
        return self._collision

    def link_names(self) -> list[str]:
        return self.kin.link_names()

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

    def framing(self, values: dict[str, float]) -> tuple[np.ndarray, np.ndarray, float]:
        """(camera position, look-at point, robot size): the whole robot in view,
        from the front-right and above as the paper's isometric viewport, and its
        size (the bounding box's diagonal; 1 length unit for a robot without one)."""
        lo, hi = self.bounds(values)
        size = float(np.linalg.norm(hi - lo)) or 1.0
        centre = (lo + hi) / 2
        direction = np.array([1.0, -1.0, 0.8]) / np.linalg.norm([1.0, -1.0, 0.8])
        return centre + 1.4 * size * direction, centre, size

    def selection(self, mode: str = "all", link: str | None = None) -> Selection:
        """ "all", "part" (the link alone, in its own frame: --part) or "from" (the link
        and its descendants: --from)."""
        if mode == "part" and link is not None:
            return select(self.src, self.kin, link, None)
        if mode == "from" and link is not None:
            return select(self.src, self.kin, None, link)
        return select(self.src, self.kin, None, None)

    # -- joints ------------------------------------------------------------------------

    def sliders(self) -> list[Slider]:
        """A slider per settable joint (mimic joints follow their drivers), degrees for
        revolute and continuous joints, length units for prismatic ones."""
        out = []
        for j in self.kin.settable:
            lower, upper = self._range(j)
            home = min(max(0.0, lower), upper)
            out.append(Slider(j.name, j.unit(True), lower, upper, home))
        return out

    @staticmethod
    def _range(j: JointInfo) -> tuple[float, float]:
        if j.lower is not None and j.upper is not None and j.lower < j.upper:
            return j.to_user(j.lower), j.to_user(j.upper)
        if j.angular:
            return -180.0, 180.0
        return -UNBOUNDED_PRISMATIC, UNBOUNDED_PRISMATIC

    def configuration(self, values: dict[str, float]) -> np.ndarray:
        """q at slider values (user units); values outside a joint's range are clamped
        (a slider cannot leave it; an old value after a reload may)."""
        ranges = {s.joint: (s.lower, s.upper) for s in self.sliders()}
        clamped = {
            n: min(max(v, ranges[n][0]), ranges[n][1]) for n, v in values.items() if n in ranges
        }
        return self.kin.configuration(clamped, degrees=True, limits=False)

    def poses(
        self, values: dict[str, float], sel: Selection | None = None
    ) -> dict[str, np.ndarray]:
        """World pose (4 x 4) of every selected link at the slider values."""
        return link_poses(self.kin, self.configuration(values), sel or self.selection())

    def random_values(self, rng: np.random.Generator) -> dict[str, float]:
        return {s.joint: float(rng.uniform(s.lower, s.upper)) for s in self.sliders()}

    @staticmethod
    def joint_text(values: dict[str, float]) -> str:
        """The pose as fk and export take it: -j a=10,b=0.2 (shortest exact numbers)."""
        if not values:
            return ""
        return "-j " + ",".join(f"{name}={num(v)}" for name, v in values.items())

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
        from ..kinematics.urdf_xml import urdf_root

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
