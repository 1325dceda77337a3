"""`robosim view`'s page: a `ViewerScene` as viser nodes and widgets.

One frame node per link (named by index: link names may hold '/'), placed at
the link's world pose J; its visuals are mesh and line nodes below it, in the
link frame, so a slider move only sets the link frames' transforms. Imports
viser, so only the view command loads this module.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import viser

from ..errors import RobosimError, format_diagnostic
from ..kinematics.transforms import quaternions
from .viewer import ViewerScene, markdown_block, markdown_text
from .viewer_look import NUMBER_FIELDS, stage

HIGHLIGHT = (255, 220, 40)
AXES_FRACTION = (
    0.08  # link-frame axes at "Frame and name size" 1, as a fraction of the robot's size
)
NAMES_MEET = 0.02  # link origins closer than this fraction of the robot's size share a label
PANEL_WIDTHS = ("medium", "large")  # viser's control panel widths
NAMES_HINT = (
    "Every link's name; links whose origins meet share one label. Off: only the picked link's name."
)
MODES = {"whole robot": "all", "this part alone": "part", "with its descendants": "from"}


@dataclass
class ViewOptions:
    """The View folder's state, kept across reloads."""

    frames: bool = False  # link frames
    names: bool = False  # every link's name (else the picked link's alone)
    collision: bool = False  # collision geometry instead of visual
    scale: float = 1.0  # "Frame and name size"
    width: str = PANEL_WIDTHS[0]  # the control panel's


def warnings_markdown(text: str) -> str:
    """The page's note of a load's warnings (empty without any), as the terminal
    prints them: a misspelt slot's location, source line and caret."""
    if not text:
        return ""
    return "**warning** (the robot is drawn as loaded)\n\n" + markdown_block(text)


def _rgb(rgba) -> tuple[int, int, int]:
    r, g, b = (int(round(255 * float(c))) for c in rgba[:3])
    return (r, g, b)


class ViewerApp:
    """The page of one robot, rebuilt on every successful reload."""

    def __init__(
        self,
        server: viser.ViserServer,
        load: Callable[[], ViewerScene],
        values: dict[str, float],
        echo: Callable[[str], None],
        pending: Callable[[ViewerScene], dict[str, float]] | None = None,
    ) -> None:
        """`pending`, for a start on a robot that does not load: the slider values,
        read against the robot when it first loads (`values` until then)."""
        self.server, self.load, self.echo = server, load, echo
        self.pending = pending
        self.lock = threading.RLock()
        self.scene: ViewerScene | None = None
        self.values: dict[str, float] = dict(values)
        self.selected: str | None = None
        self.mode = "all"
        self.frames: dict[str, viser.FrameHandle] = {}  # link -> its frame node
        self.axes: list[viser.FrameHandle] = []
        self.labels: list[viser.LabelHandle] = []  # one per place where names are shown
        self._label_texts: list[str] = []
        # The View folder's state: kept across reloads as the sliders and the picked link are
        self.view = ViewOptions()
        self.mesh_nodes: dict[str, list] = {}
        self.size = 1.0  # the robot's size (bounding diagonal), for the axes and the camera
        self.widgets: list = []
        self.sliders: dict[str, viser.GuiSliderHandle] = {}
        self.error = server.gui.add_markdown("", order=0)
        server.gui.add_html(NUMBER_FIELDS, order=0)  # "abc" in a number field refused, said
        self.status = ""
        self._quiet = False
        # Called at the end of every build of the page (each reload), to add what the
        # page shows beside the robot (a motion to play, a workspace map, the drag
        # gizmo): each adds its nodes and widgets and appends the widgets to
        # `self.widgets`, so the next build removes them.
        self.extensions: list[Callable[[ViewerApp], None]] = []
        self.reload()

    # -- loading -----------------------------------------------------------------------

    def reload(self) -> bool:
        """Load the robot again; on an error keep the last good one and show the
        diagnostic (in the page and on the terminal). True when it loaded."""
        try:
            scene = self.load()
        except RobosimError as exc:
            text = "\n".join(format_diagnostic(d) for d in exc.diagnostics())
            shown = (
                "the last good robot is shown"
                if self.scene is not None
                else "nothing is drawn yet: save a fix and the robot appears"
            )
            # the diagnostic quotes the user's source lines: escaped, never markdown
            self.error.content = f"**error** ({shown})\n\n" + markdown_block(text)
            self.echo(text)
            self.status = text
            return False
        with self.lock:
            if self.pending is not None:  # the first robot after a start that did not load
                self.values, self.pending = self.pending(scene), None
            names = {s.joint for s in scene.sliders()}
            self.values = {n: v for n, v in self.values.items() if n in names}
            self.scene = scene
            if self.selected not in scene.link_names():
                self.selected = None
            self.error.content = warnings_markdown(scene.warning_text())
            self.status = ""
            self._build()
        return True

    def extend(self, extension: Callable[[ViewerApp], None]) -> None:
        """Add an extension (see `extensions`) and build the page again with it."""
        with self.lock:
            self.extensions.append(extension)
            if self.scene is not None:
                self._build()

    # -- building the page ---------------------------------------------------------------

    def _build(self) -> None:
        assert self.scene is not None
        for w in self.widgets:
            w.remove()
        self.widgets.clear()
        self.server.scene.reset()
        fov = self.server.initial_camera.fov
        position, look_at, self.size = self.scene.framing(self.values, fov)
        # the camera a new page starts from, and where "Reset view" goes back to
        self.server.initial_camera.position = tuple(position)
        self.server.initial_camera.look_at = tuple(look_at)
        self.server.initial_camera.up = (0.0, 0.0, 1.0)
        self.ground = stage(self.server, *self.scene.bounds(self.values), self.size)
        self.labels, self._label_texts = [], []
        self._build_nodes(collision=self.view.collision)
        self._show(self.axes, self.view.frames)
        self._joints_folder()
        self._view_folder()
        self._link_folder()
        for extend in self.extensions:
            extend(self)
        self._update()

    def _joints_folder(self) -> None:
        assert self.scene is not None
        gui = self.server.gui
        joints = gui.add_folder("Joints", order=1)
        self.widgets.append(joints)
        self.sliders = {}
        with joints:
            for s in self.scene.sliders():
                lower, upper = s.ends  # rounded for reading: -166.0, not -166.003062
                slider = gui.add_slider(
                    f"{s.joint} ({s.unit})",
                    lower,
                    upper,
                    s.step,
                    s.rounded(s.clamp(self.values.get(s.joint, s.home))),
                    disabled=s.fixed,  # no value but this one is within the limits
                    hint=s.why or None,
                    marks=((s.home, "fixed"),) if s.fixed else None,  # one mark, not two
                )
                slider.on_update(self._moved(s.joint, slider))
                self.sliders[s.joint] = slider
            # why a slider is fixed, or stops short of the joint's limits
            notes = [f"- {markdown_text(s.why)}" for s in self.scene.sliders() if s.why]
            self.limit_notes = gui.add_markdown("\n".join(notes), visible=bool(notes))
            home = gui.add_button("Home pose")
            home.on_click(lambda _: self._home())
            rand = gui.add_button("Random pose")
            rand.on_click(lambda _: self._random())
            # exact (it is pasted back into -j), where the sliders show rounded values
            self.joint_text = gui.add_text("Pose", "", disabled=True)

    def _view_folder(self) -> None:
        gui, view = self.server.gui, self.view
        folder = gui.add_folder("View", order=2)
        self.widgets.append(folder)
        with folder:
            fit = gui.add_button("Fit view")
            fit.on_click(lambda event: self.fit(event.client))
            frames = gui.add_checkbox("Link frames", view.frames)
            frames.on_update(lambda _: self._toggle("frames", frames.value))
            names = gui.add_checkbox("Link names", view.names, hint=NAMES_HINT)
            names.on_update(lambda _: self._toggle("names", names.value))
            collision = gui.add_checkbox("Collision geometry", view.collision)
            collision.on_update(lambda _: self._toggle("collision", collision.value))
            scale = gui.add_slider("Frame and name size", 0.25, 4.0, 0.25, view.scale)
            scale.on_update(lambda _: self._rescale(scale.value))
            width = gui.add_dropdown("Panel width", PANEL_WIDTHS, initial_value=view.width)
            width.on_update(lambda _: self._widen(width.value))
            self.toggles = (frames, names, collision)

    def _link_folder(self) -> None:
        assert self.scene is not None
        gui = self.server.gui
        links = gui.add_folder("Link", order=3)
        self.widgets.append(links)
        with links:
            options = ["(none)", *self.scene.link_names()]
            pick = gui.add_dropdown("Link", options, initial_value=self.selected or "(none)")
            pick.on_update(lambda _: self.select(None if pick.value == "(none)" else pick.value))
            self.pick = pick
            shown = next(k for k, v in MODES.items() if v == self.mode)
            mode = gui.add_dropdown("Draw", list(MODES), initial_value=shown)
            mode.on_update(lambda _: self._mode(MODES[mode.value]))
            self.panel = gui.add_markdown("")
            save = gui.add_button("Save pose (GLB)")
            save.on_click(lambda event: self._save(event.client))

    def _build_nodes(self, collision: bool) -> None:
        assert self.scene is not None
        self.frames, self.axes, self.mesh_nodes = {}, [], {}
        self._sent: dict[str, np.ndarray] = {}  # the pose each frame node has now
        scene = self.server.scene
        length = self._axes_length()
        for i, geom in enumerate(self.scene.geometry(collision)):
            frame = scene.add_frame(f"/robot/{i}", show_axes=False)
            self.frames[geom.name] = frame
            axes = scene.add_frame(
                f"/robot/{i}/axes",
                show_axes=True,
                axes_length=length,
                axes_radius=length / 16,
                origin_radius=length / 8,
            )
            axes.visible = False
            self.axes.append(axes)
            self.mesh_nodes[geom.name] = self._meshes(i, geom, geom.name == self.selected)

    def _axes_length(self) -> float:
        """Link-frame axes a fraction of the robot's size (visible on a 0.1 m gripper
        and a 10 m crane), times the "Frame and name size" slider."""
        return AXES_FRACTION * self.size * self.view.scale

    def _meshes(self, i: int, geom, highlight: bool) -> list:
        nodes: list[viser.MeshHandle | viser.LineSegmentsHandle] = []
        for k, v in enumerate(geom.visuals):
            colour = HIGHLIGHT if highlight else _rgb(v.rgba)
            if v.faces is not None:
                mesh = self.server.scene.add_mesh_simple(
                    f"/robot/{i}/v{k}", v.vertices.astype(np.float32), v.faces, color=colour
                )
                mesh.on_click(self._clicked(geom.name))
                nodes.append(mesh)
            else:
                points = v.vertices[v.segments].astype(np.float32)
                nodes.append(
                    self.server.scene.add_line_segments(f"/robot/{i}/v{k}", points, colour)
                )
        return nodes

    def _moved(self, joint: str, slider: viser.GuiSliderHandle) -> Callable[[object], None]:
        return lambda _event: self._set(joint, slider.value)

    def _clicked(self, name: str) -> Callable[[object], None]:
        return lambda _event: self.select(name)

    def _rebuild_nodes(self, collision: bool) -> None:
        with self.lock:
            for i in range(len(self.frames)):
                self.server.scene.remove_by_name(f"/robot/{i}")
            self._build_nodes(collision)
            self._show(self.axes, self.view.frames)
            self._update()

    def _toggle(self, option: str, on: bool) -> None:
        """A View checkbox: its state is kept for the next build (a reload)."""
        with self.lock:
            was = getattr(self.view, option)
            setattr(self.view, option, on)
            if option == "frames":
                self._show(self.axes, on)
            elif option == "names":
                self._update()
            elif option == "collision" and was != on:
                self._rebuild_nodes(on)

    def _rescale(self, scale: float) -> None:
        """The "Frame and name size" slider: axes and labels `scale` times their size."""
        with self.lock:
            self.view.scale = float(scale)
            length = self._axes_length()
            for axes in self.axes:
                axes.axes_length = length
                axes.axes_radius = length / 16
                axes.origin_radius = length / 8
            for label in self.labels:
                label.font_screen_scale = self.view.scale

    def _widen(self, width: str) -> None:
        """The "Panel width" dropdown: viser's control panel, medium or large."""
        self.view.width = width
        self.server.gui.configure_theme(control_width=width)  # type: ignore[arg-type]

    def fit(self, client=None) -> None:
        """ "Fit view": the camera of `client` (every client's without one) frames the
        whole robot at its pose now, as the page starts."""
        assert self.scene is not None
        fov = self.server.initial_camera.fov
        position, look_at, _ = self.scene.framing(self.values, fov)
        clients = [client] if client is not None else list(self.server.get_clients().values())
        for c in clients:
            with c.atomic():
                c.camera.up_direction = (0.0, 0.0, 1.0)
                c.camera.look_at = tuple(look_at)
                c.camera.position = tuple(position)

    # -- interaction ---------------------------------------------------------------------

    def _set(self, joint: str, value: float) -> None:
        if self._quiet:  # set_values moves the sliders itself: one update, not one each
            return
        self.set_values({joint: value})

    def set_values(self, values: dict[str, float]) -> None:
        """Move sliders (as a user would) and the robot with them. A value outside a
        slider's range (typed into a fixed slider's number field, or sent by a
        client) is clamped, and the slider shows the value drawn, rounded to its
        step (the Pose text keeps it exact)."""
        with self.lock:
            assert self.scene is not None
            ranges = {s.joint: s for s in self.scene.sliders()}
            self._quiet = True
            try:
                for name, value in values.items():
                    if name not in ranges:
                        continue
                    drawn = ranges[name].clamp(float(value))
                    self.values[name] = drawn  # exact: the Pose text reads it back
                    shown = ranges[name].rounded(drawn)  # on the slider's step
                    slider = self.sliders.get(name)
                    if slider is not None and slider.value != shown:
                        slider.value = shown  # type: ignore[misc]
            finally:
                self._quiet = False
            self._update()

    def _home(self) -> None:
        assert self.scene is not None
        self.set_values({s.joint: s.home for s in self.scene.sliders()})

    def _random(self) -> None:
        assert self.scene is not None
        self.set_values(self.scene.random_values(np.random.default_rng()))

    def _mode(self, mode: str) -> None:
        with self.lock:
            self.mode = mode
            self._update()

    def select(self, link: str | None) -> None:
        with self.lock:
            previous, self.selected = self.selected, link
            for name in {previous, link}:
                if name is not None:
                    self._recolour(name)
            if self.pick.value != (link or "(none)"):
                self.pick.value = link or "(none)"  # type: ignore[misc]
            self._update()

    def _recolour(self, name: str) -> None:
        assert self.scene is not None
        geometry = self.scene.geometry(self.view.collision)
        for i, geom in enumerate(geometry):
            if geom.name == name:
                for node in self.mesh_nodes.get(name, []):
                    node.remove()
                self.mesh_nodes[name] = self._meshes(i, geom, name == self.selected)

    def _save(self, client) -> None:
        assert self.scene is not None
        data = self.scene.glb(self.values, self._selection())
        target = client if client is not None else self.server
        name = self.scene.download_name(self.mode, self.selected)  # the part's, when alone
        target.send_file_download(name, data)

    @staticmethod
    def _show(nodes: list, on: bool) -> None:
        for n in nodes:
            n.visible = on

    # -- the state shown -----------------------------------------------------------------

    def _selection(self):
        assert self.scene is not None
        return self.scene.selection(self.mode, self.selected)

    def link_poses(self) -> dict[str, np.ndarray]:
        """The world pose of every drawn link now (what the page shows)."""
        assert self.scene is not None
        return self.scene.poses(self.values, self._selection())

    def _update(self) -> None:
        if self.scene is None:
            return
        poses = self.link_poses()
        # Only the frames that moved (a slider moves its joint's subtree) are sent.
        unsent = np.full((4, 4), np.nan)  # equal to no pose
        shown = [
            n
            for n in self.frames
            if n in poses and not np.array_equal(poses[n], self._sent.get(n, unsent))
        ]
        self._sent = {n: poses[n] for n in self.frames if n in poses}
        if shown:
            matrices = np.stack([poses[n] for n in shown])
            quats = quaternions(matrices[:, :3, :3])  # all at once: x y z w
        with self.server.atomic():
            for name, frame in self.frames.items():
                if frame.visible != (name in poses):
                    frame.visible = name in poses
            for k, name in enumerate(shown):
                x, y, z, w = quats[k]
                frame = self.frames[name]
                frame.wxyz = (w, x, y, z)
                frame.position = matrices[k, :3, 3]
        self._place_names(poses)
        self.joint_text.value = self.scene.joint_text(self.values)  # type: ignore[misc]
        note = self.scene.loop_note
        said = f"**the loop does not close** — {markdown_text(note)}\n\n" if note else ""
        if self.selected is not None:
            self.panel.content = said + self.scene.link_panel(self.selected, self.values)
        else:
            self.panel.content = said + "Click a link, or pick it above, to see its slots."

    def _place_names(self, poses: dict[str, np.ndarray]) -> None:
        """The link names: every drawn link's with "Link names" (one label where
        origins meet), else the picked link's alone; a label's corner at the origin,
        so that it does not hide the frame."""
        assert self.scene is not None
        links = list(poses) if self.view.names else [self.selected] if self.selected else []
        groups = self.scene.name_groups(poses, links, NAMES_MEET * self.size)
        texts = [text for _, text in groups]
        if texts != self._label_texts:
            for label in self.labels:
                label.remove()
            self.labels = [
                self.server.scene.add_label(
                    f"/names/{k}",
                    text,
                    position=tuple(origin),
                    font_screen_scale=self.view.scale,
                    anchor="bottom-left",
                )
                for k, (origin, text) in enumerate(groups)
            ]
            self._label_texts = texts
            return
        for label, (origin, _) in zip(self.labels, groups, strict=True):
            if not np.array_equal(label.position, origin):
                label.position = origin
