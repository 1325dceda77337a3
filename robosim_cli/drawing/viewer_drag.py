"""`robosim view`'s "drag the tool": a transform gizmo at a link's frame; dragging
it solves robosim's inverse kinematics (the `IkSolver` of `robosim ik`) for the
link at the gizmo's pose, warm-started from the pose drawn, and moves the sliders.

- The frame: a link picked in the page ("Drag frame"); by default the tool, the
  link at the end of the longest chain of joints (the last such link: a tool
  frame fixed after the last joint wins over that joint's link).
- Position and orientation when the link can take any orientation (its
  `IkSolver.freedom` turns about three axes and has six degrees of freedom);
  position only otherwise (a SCARA's or a planar arm's tool), and the gizmo has no
  rotation rings then.
- Warm start: the local solve from the pose drawn, without restarts, so the arm
  moves continuously; when it does not reach the target, a solve with restarts
  (as `robosim ik`) is tried, and taken only when it reaches it.
- Out of reach (a target the frame can never take, by `IkSolver.out_of_reach`, or
  one no solve reached): the arm goes to the closest pose found and the page says
  how far it is from the target, in the robot's length unit.
- Limits are the solver's (the slider ranges clamp as they always do), mimic
  joints follow their drivers, closed loops are closed by the solver at every
  step and again by the scene when the sliders move.

`ToolDrag` is the computation (no viser); `DragExtension` puts it in the page
through `ViewerApp.extend`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from ..motion.ik import IkSolver
from .viewer import ViewerScene, markdown_text

LOCAL_ITERATIONS = 100  # steps of the warm-started solve (no restarts)
RESTART_ITERATIONS = 200  # steps over all starts of the solve that may restart
RESTARTS = 4
GIZMO_FRACTION = 0.15  # the gizmo's size, as a fraction of the robot's
NONE = "(none)"


def default_tool(scene: ViewerScene) -> str | None:
    """The link at the end of the longest chain of joints (the last such link
    in the model's order); None for a robot without joints."""
    model = scene.kin.model
    best, depth = None, 0
    for name in scene.link_names():
        frame = model.frames[scene.kin.frame_id(name)]
        d = len(model.supports[frame.parentJoint]) - 1  # joints from the root
        if d >= depth and d > 0:
            best, depth = name, d
    return best


@dataclass(frozen=True)
class DragResult:
    values: dict[str, float]  # slider values (user units) of the pose reached
    reached: bool
    position_error: float  # length units
    angle_error: float  # radians (0 position only)
    text: str  # markdown for the page


def target_pose(position, wxyz) -> pin.SE3:
    """A pin.SE3 from a position and a w x y z quaternion (the gizmo's)."""
    w, x, y, z = (float(c) for c in wxyz)
    quat = pin.Quaternion(w, x, y, z)
    quat.normalize()
    return pin.SE3(quat.toRotationMatrix(), np.asarray(position, float))


class ToolDrag:
    """IK for one link of a scene, from the slider values drawn (see the module)."""

    def __init__(self, scene: ViewerScene, link: str) -> None:
        kin = scene.kin
        self.scene, self.link = scene, link
        self.frame_id = kin.frame_id(link)
        home = scene.configuration({})
        # (closest: dragged out of reach, the arm goes to the closest pose it finds)
        full = IkSolver(
            kin, self.frame_id, max_iterations=LOCAL_ITERATIONS, max_restarts=0, closest=True
        )
        self.freedom = full.freedom(home)
        self.position_only = self.freedom.dof < 6 or self.freedom.turns_about.shape[1] < 3
        self.movable = bool(full.unknowns)
        self.local = (
            IkSolver(
                kin,
                self.frame_id,
                position_only=True,
                max_iterations=LOCAL_ITERATIONS,
                max_restarts=0,
                closest=True,
            )
            if self.position_only
            else full
        )
        self.wide = IkSolver(
            kin,
            self.frame_id,
            position_only=self.position_only,
            max_iterations=RESTART_ITERATIONS,
            max_restarts=RESTARTS,
            closest=True,
        )
        self._names = {s.joint for s in scene.sliders()}

    def pose(self, values: dict[str, float]) -> np.ndarray:
        """The link's world pose (4 x 4) at the slider values."""
        q = self.scene.configuration(values)
        return self.scene.kin.poses(q, [self.frame_id])[0]

    def solve(self, values: dict[str, float], position, wxyz) -> DragResult:
        """The slider values putting the link at the gizmo's pose, from `values`."""
        target = target_pose(position, wxyz)
        seed = self.scene.configuration(values)
        unit = self.scene.length_unit
        if not self.movable:
            return DragResult(dict(values), False, 0.0, 0.0, self._fixed_text())
        result = self.local.solve(target, seed)
        impossible = self.local.out_of_reach(self.freedom, target)
        if not result.success and not impossible:
            wider = self.wide.solve(target, seed)
            if wider.success:
                result = wider
        kin = self.scene.kin
        user = kin.user_values(result.q, degrees=True)
        out = {n: v for n, v in user.items() if n in self._names}
        how = "position only" if self.position_only else "position and orientation"
        if result.success:
            text = f"Dragging **{markdown_text(self.link)}** ({how}): on target."
            return DragResult(out, True, result.position_error, result.angle_error, text)
        off = f"{result.position_error:.4g} {unit}"
        if not self.position_only:
            off += f", {np.degrees(result.angle_error):.3g} deg"
        why = (
            "the link can never take this pose"
            if impossible
            else "no pose of the joints within their limits reaches it"
        )
        text = (
            f"**out of reach**: {why}; {markdown_text(self.link)} stays at the closest "
            f"pose found, {off} from the target ({how})."
        )
        return DragResult(out, False, result.position_error, result.angle_error, text)

    def _fixed_text(self) -> str:
        return f"No joint moves **{markdown_text(self.link)}**: there is nothing to drag."


class DragExtension:
    """The "Drag" folder and the gizmo (see the module); the frame picked is kept
    over reloads while the robot has that link."""

    def __init__(self) -> None:
        self.link: str | None = None  # the link picked; None: the default tool
        self.off = False
        self.drag: ToolDrag | None = None
        self.gizmo: Any = None  # viser's TransformControlsHandle, once built
        self.status: Any = None  # the folder's markdown
        self._busy = False  # solving: the slider callbacks leave the gizmo where it is

    def __call__(self, app) -> None:
        self.gizmo = None  # the build's scene.reset() removed the last one
        scene = app.scene
        names = scene.link_names()
        if self.link not in names:
            self.link = default_tool(scene)
        gui = app.server.gui
        folder = gui.add_folder("Drag the tool", order=4)
        app.widgets.append(folder)
        with folder:
            pick = gui.add_dropdown(
                "Drag frame",
                [NONE, *names],
                initial_value=NONE if self.off or self.link is None else self.link,
                hint="The link the gizmo moves; the arm follows by inverse kinematics.",
            )
            self.status = gui.add_markdown("")
        pick.on_update(lambda _: self._pick(app, pick.value))
        for slider in app.sliders.values():
            slider.on_update(lambda _: self._follow(app))
        self._place(app)

    def _pick(self, app, value: str) -> None:
        with app.lock:
            self.off = value == NONE
            if not self.off:
                self.link = value
            self._place(app)

    def _place(self, app) -> None:
        """The gizmo at the picked link's pose (none when "(none)" is picked)."""
        if self.gizmo is not None:
            self.gizmo.remove()
            self.gizmo = None
        if self.off or self.link is None:
            self.drag = None
            self.status.content = "Pick a link to drag it."
            return
        self.drag = ToolDrag(app.scene, self.link)
        how = "position only" if self.drag.position_only else "position and orientation"
        self.status.content = (
            f"Drag the gizmo: **{markdown_text(self.link)}** follows ({how})."
            if self.drag.movable
            else self.drag._fixed_text()
        )
        gizmo = app.server.scene.add_transform_controls(
            "/drag_tool",
            scale=GIZMO_FRACTION * app.size,
            disable_rotations=self.drag.position_only,
            depth_test=False,
        )
        self.gizmo = gizmo
        self._to_link(app)
        gizmo.on_update(lambda event: self._dragged(app, event))

    def _to_link(self, app) -> None:
        if self.gizmo is None or self.drag is None:
            return
        pose = self.drag.pose(app.values)
        w, x, y, z = pin.Quaternion(pose[:3, :3]).coeffs()[[3, 0, 1, 2]]
        self.gizmo.position = tuple(pose[:3, 3])
        self.gizmo.wxyz = (float(w), float(x), float(y), float(z))

    def _follow(self, app) -> None:
        if not self._busy:
            self._to_link(app)

    def _dragged(self, app, event) -> None:
        with app.lock:
            if self.drag is None or self.gizmo is None or event.target is not self.gizmo:
                return
            self._busy = True
            try:
                result = self.drag.solve(app.values, self.gizmo.position, self.gizmo.wxyz)
                app.set_values(result.values)
                self.status.content = result.text
            finally:
                self._busy = False
            if getattr(event, "phase", "end") == "end":
                self._to_link(app)  # let go: the gizmo on the link where it stopped
