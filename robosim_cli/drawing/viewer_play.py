"""`robosim view --play FILE.csv [--world FILE]`: a motion played in the page.

A `Recording` is the motion read from the CSV (the sliders' joints over time,
SI), the frame's trace (the CSV's own frame columns, as `robosim path -o` writes
them) and, per sample, the colliding pairs (robot link with robot link, robot
link with obstacle) that `CollisionScene.contacts` finds there: the first of
each kind, the pairs `robosim path --check` reports. Between samples the joints
are interpolated linearly; the pairs shown are those of the sample at or before
the time.

`PlayExtension` adds the "Play" folder (play/pause, a time slider in s, speed,
loop, what collides now) and draws the trace and the obstacles; playing runs in
one thread of its own, which only moves the time slider (its callback moves the
robot, as a user's drag would).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .viewer import ViewerScene, markdown_text

TICK = 1 / 30  # s between two frames of playing
SPEEDS = ("0.25", "0.5", "1", "2", "4")
COLLIDING = (230, 40, 40)
TRACE = (230, 120, 20)
OBSTACLE = (150, 160, 175)


@dataclass(frozen=True)
class Recording:
    joints: tuple[str, ...]  # slider joints
    times: np.ndarray  # (N,) s from 0
    q: np.ndarray  # (N, len(joints)) rad or m
    trace: np.ndarray | None = None  # (N, 3) the frame's positions, or None
    contacts: Sequence[Sequence[tuple[str, str, str]]] = ()  # per sample: (kind, a, b)
    source: str = ""  # the file, for the page

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def index_at(self, t: float) -> int:
        """The sample at or before time t."""
        return int(
            np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.times) - 1)
        )

    def values_at(self, scene: ViewerScene, t: float) -> dict[str, float]:
        """Slider values (user units) at time t, linear between samples."""
        t = float(np.clip(t, 0.0, self.duration))
        si = [np.interp(t, self.times, self.q[:, k]) for k in range(len(self.joints))]
        kin = scene.kin
        return {n: kin.joint(n).to_user(float(v), True) for n, v in zip(self.joints, si)}


def sample_contacts(
    scene: ViewerScene, rec: Recording, contacts: Callable[[np.ndarray], list]
) -> list[list[tuple[str, str, str]]]:
    """Per sample, the pairs `contacts(q)` (CollisionScene.contacts) finds there."""
    kin = scene.kin
    out = []
    for row in rec.q:
        values = {n: kin.joint(n).to_user(float(v), True) for n, v in zip(rec.joints, row)}
        found = contacts(scene.configuration(values))
        out.append([(c.kind, c.first, c.second) for c in found])
    return out


def contact_text(pairs: Sequence[tuple[str, str, str]]) -> str:
    if not pairs:
        return "no collision at this sample"
    said = [
        f"{markdown_text(a)} with {'obstacle ' if kind == 'world' else ''}{markdown_text(b)}"
        for kind, a, b in pairs
    ]
    return "**collision**: " + "; ".join(said)


def draw_world(server, world: ViewerScene) -> list:
    """The obstacles' visual geometry at their home pose, grey, under /world."""
    from ..kinematics.transforms import quaternions

    poses = world.poses({})
    nodes = []
    for i, geom in enumerate(world.geometry()):
        if geom.name not in poses:
            continue
        pose = poses[geom.name]
        x, y, z, w = quaternions(pose[None, :3, :3])[0]
        frame = server.scene.add_frame(
            f"/world/{i}", show_axes=False, wxyz=(w, x, y, z), position=pose[:3, 3]
        )
        nodes.append(frame)
        for k, v in enumerate(geom.visuals):
            if v.faces is None:
                continue
            mesh = server.scene.add_mesh_simple(
                f"/world/{i}/v{k}", v.vertices.astype(np.float32), v.faces, color=OBSTACLE
            )
            nodes.append(mesh)
    return nodes


@dataclass
class PlayExtension:
    """The "Play" folder (see the module). `recording(scene)` gives the motion for
    a (re)loaded robot, or raises RobosimError, shown in the page."""

    recording: Callable[[ViewerScene], Recording]
    world: ViewerScene | None = None
    t: float = 0.0
    playing: bool = False
    speed: float = 1.0
    loop: bool = True
    rec: Recording | None = None
    _world_nodes: dict = field(default_factory=dict)  # obstacle link -> its mesh nodes
    _thread: threading.Thread | None = None
    _coloured: set = field(default_factory=set)

    def __call__(self, app) -> None:
        from ..errors import RobosimError

        gui = app.server.gui
        folder = gui.add_folder("Play", order=5)
        app.widgets.append(folder)
        self._coloured = set()
        with folder:
            self.status = gui.add_markdown("")
            try:
                self.rec = self.recording(app.scene)
            except RobosimError as exc:
                self.rec = None
                self.status.content = "**cannot play**: " + markdown_text(
                    "; ".join(d.message for d in exc.diagnostics())
                )
                return
            self._widgets(app, gui, self.rec)
        self._draw(app, self.rec)
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, args=(app,), daemon=True)
            self._thread.start()
        self._show(app)

    def _widgets(self, app, gui, rec: Recording) -> None:
        step = max(rec.duration / 1000, 1e-3)
        self.button = gui.add_button("Pause" if self.playing else "Play")
        self.button.on_click(lambda _: self._toggle())
        self.time = gui.add_slider("time (s)", 0.0, max(rec.duration, step), step, self.t)
        self.time.on_update(lambda _: self._seek(app, self.time.value))
        speed = gui.add_dropdown("speed (x)", SPEEDS, initial_value=f"{self.speed:g}")
        speed.on_update(lambda _: setattr(self, "speed", float(speed.value)))
        loop = gui.add_checkbox("loop", self.loop)
        loop.on_update(lambda _: setattr(self, "loop", loop.value))
        self.collisions = gui.add_markdown("")

    def _draw(self, app, rec: Recording) -> None:
        if rec.trace is not None and len(rec.trace) > 1:
            points = np.stack([rec.trace[:-1], rec.trace[1:]], axis=1).astype(np.float32)
            app.server.scene.add_line_segments(
                "/play/trace", points, TRACE, thickness=3, thickness_units="screen"
            )
        self._world_nodes = {}
        if self.world is not None:
            for node in draw_world(app.server, self.world):
                name = node.name.split("/")[2]
                self._world_nodes.setdefault(name, []).append(node)

    def _toggle(self) -> None:
        self.playing = not self.playing
        if self.playing and self.rec is not None and self.t >= self.rec.duration:
            self.t = 0.0
        self.button.label = "Pause" if self.playing else "Play"

    def _seek(self, app, t: float) -> None:
        with app.lock:
            self.t = float(t)
            self._show(app)

    def _show(self, app) -> None:
        """The robot, the collision line and the highlights at time self.t."""
        rec = self.rec
        if rec is None or app.scene is None:
            return
        app.set_values(rec.values_at(app.scene, self.t))
        pairs = rec.contacts[rec.index_at(self.t)] if rec.contacts else []
        self.collisions.content = (
            f"{markdown_text(rec.source)}: t = {self.t:.3f} s of {rec.duration:.3f} s; "
            + (contact_text(pairs) if rec.contacts or pairs else "")
        )
        self._highlight(app, pairs)

    def _highlight(self, app, pairs) -> None:
        links = {a for _, a, _ in pairs} | {b for kind, _, b in pairs if kind == "self"}
        obstacles = {b for kind, _, b in pairs if kind == "world"}
        wanted = {("robot", n) for n in links} | {("world", n) for n in obstacles}
        if wanted == self._coloured:
            return
        colours = {g.name: [v.rgba for v in g.visuals] for g in app.scene.geometry()}
        for where, name in self._coloured | wanted:
            on = (where, name) in wanted
            nodes = app.mesh_nodes.get(name, []) if where == "robot" else []
            for node, rgba in zip(nodes, colours.get(name, [])):
                if hasattr(node, "color"):  # a mesh (line visuals keep their colour)
                    node.color = COLLIDING if on else tuple(int(round(255 * c)) for c in rgba[:3])
            if where == "world":
                for node in self._world_nodes.get(self._world_index(name), []):
                    if hasattr(node, "color"):
                        node.color = COLLIDING if on else OBSTACLE
        self._coloured = wanted

    def _world_index(self, link: str) -> str:
        for i, geom in enumerate(self.world.geometry() if self.world else []):
            if geom.name == link:
                return str(i)
        return ""

    def _run(self, app) -> None:
        last = time.perf_counter()
        while True:
            time.sleep(TICK)
            now = time.perf_counter()
            dt, last = now - last, now
            if not self.playing or self.rec is None:
                continue
            t = self.t + dt * self.speed
            if t > self.rec.duration:
                if self.loop:
                    t = t % self.rec.duration if self.rec.duration > 0 else 0.0
                else:
                    t = self.rec.duration
                    self.playing = False
                    self.button.label = "Play"
            with app.lock:
                self.time.value = min(t, self.time.max)  # its callback moves the robot
                self.t = t
