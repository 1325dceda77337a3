"""`robosim view`: the robot live in a browser, with sliders, slots and live reload."""

from __future__ import annotations

import errno
import ipaddress
import socket
import threading
import time
import webbrowser
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import click

from ..errors import InputError, RobosimError
from .boundary import note, print_diagnostics, warn
from .options import joint_names, joint_option, joint_values, load, source_options

# A save is reloaded once its files have been quiet this long: an editor (or a script)
# that saves in several writes is not reported half-written. SETTLE_MS caps the wait.
QUIET_MS = 200
SETTLE_MS = 2000


@click.command(
    epilog="""
\b
Examples:
  robosim view robots/paper_robot.lsp            then open http://127.0.0.1:8080
  robosim view ur5_robot -j shoulder_lift_joint=-90 --port 8090
  robosim view robot.urdf --open                 open the default browser too
  ssh -L 8080:127.0.0.1:8080 HOST                from a laptop, for a view on HOST

\b
Drag the tool: pick a link under "Drag the tool" (the last link of the longest
chain at start) and drag the gizmo; the arm follows by inverse kinematics.

\b
Play a motion, its trace, the obstacles and what collides at each sample:
  robosim path robots/paper_robot.lsp --frame arm4 --via-joints arm1=90 -o path.csv
  robosim view robots/paper_robot.lsp --play path.csv
  robosim view robot.lsp --play path.csv --world table.lsp
  robosim view robot.lsp --play run.csv          what robosim sim -o writes

\b
A workspace map, coloured by manipulability:
  robosim workspace robots/paper_robot.lsp --frame arm4 -o ws.ply
  robosim view robots/paper_robot.lsp --workspace ws.ply
"""
)
@source_options
@joint_option
@click.option("--port", type=click.IntRange(1, 65535), default=8080, show_default=True)
@click.option(
    "--host",
    default="127.0.0.1",
    show_default=True,
    help="Address or host name to listen on (IPv4 or IPv6: ::1); 0.0.0.0 or :: listen on "
    "every interface, where other machines reach the page (it has no login).",
)
@click.option("--open", "open_browser", is_flag=True, help="Open the page in the default browser.")
@click.option(
    "--play",
    type=click.Path(path_type=Path, dir_okay=False),
    help="A motion to play: the CSV of `robosim path -o` or `robosim sim -o` (t [s], "
    "then a column per joint); its frame's trace is drawn, and the link pairs that "
    "collide at each sample are highlighted.",
)
@click.option(
    "--world",
    metavar="FILE",
    help="Obstacles (a program or URDF, at its home pose), drawn, and checked against "
    "the robot at each sample of --play, as `robosim path --world` does.",
)
@click.option(
    "--workspace",
    type=click.Path(path_type=Path, dir_okay=False),
    help="A workspace map (the .ply of `robosim workspace -o`), shown as a point cloud "
    "coloured by manipulability.",
)
def view(
    source,
    root,
    rad,
    package_dirs,
    xacro_args,
    joint_specs,
    port,
    host,
    open_browser,
    play,
    world,
    workspace,
):
    """Serve SOURCE in a browser page: a slider per joint, link frames and names,
    collision geometry, a link's slots and pose, "this part alone", "save pose".

    Poses come from the same kinematics as fk, geometry from the same link
    geometry as export. On a save of the program, a file it includes, a mesh it
    references or a URDF source, the page is updated (slider values kept); an
    error is shown in the page and here, and the last good robot stays. A
    program that does not load at start is served too: the page shows its
    error until a save fixes it. Ctrl+C stops the server.

    Beside the robot: a gizmo that drags a link (the tool) by the inverse
    kinematics of `robosim ik`, and with --play, --world and --workspace a
    motion to play, obstacles and a workspace map.
    """
    _check_imports()
    from ..drawing.viewer import ViewerScene
    from ..drawing.viewer_app import ViewerApp

    addresses = _addresses(host, port)
    _check_port(host, port, addresses)
    joint_names(joint_specs)  # NAME=VALUE pairs: a usage error now, loaded or not
    values: dict[str, float] = {}
    pending = None
    first: ViewerScene | RobosimError
    try:
        src, kin = load(source, root, package_dirs, xacro_args)
    except RobosimError as exc:
        if not Path(source).is_file():  # no such file, an unknown robot: nothing to fix by a save
            raise
        # A program (or URDF) file that does not load: the page shows the error and the
        # robot is drawn once a save fixes it; -j is read against it then.
        first = exc
        name = Path(source).stem
        pending = _later_values(joint_specs, rad)
    else:
        values = _start_values(kin, joint_specs, rad)
        first, name = ViewerScene(src, kin, warn=warn), src.name
    extensions = _extensions(first, play, world, workspace, package_dirs)
    loader = Reloader(first, source, root, package_dirs, xacro_args)
    server = _server(host, port)
    stop = threading.Event()
    try:  # Ctrl+C at any moment from here on stops cleanly
        app = ViewerApp(server, loader, values, _echo, pending)
        app.extensions += extensions[:-1]
        app.extend(extensions[-1])  # one build of the page with every extension
        url, everywhere = _url(host, addresses, port)
        click.echo(f"robosim view: {name} at {url} (Ctrl+C to stop)", err=True)
        if app.scene is None:
            note(f"{source} does not load: the page shows why, and draws the robot on a save")
        if everywhere:
            note(
                f"--host {host} listens on every interface: the page (it has no login) is "
                "reachable from other machines at this machine's addresses"
            )
        if open_browser:
            _open(url)
        thread = threading.Thread(
            target=_watch, args=(app, lambda: loader.watched, stop), daemon=True
        )
        thread.start()
        _wait_for_ctrl_c()
    except KeyboardInterrupt:
        click.echo("robosim view: stopped", err=True)
    finally:
        stop.set()
        server.stop()


def _check_imports() -> None:
    try:
        import viser  # noqa: F401
        import watchfiles  # noqa: F401
    except ImportError as exc:
        raise InputError(
            "robosim view needs viser and watchfiles (pip install viser watchfiles)"
        ) from exc


def _extensions(first, play: Path | None, world: str | None, workspace: Path | None, package_dirs):
    """What the page shows beside the robot: the drag gizmo, a motion to play, the
    obstacles, a workspace map; the files read now, so that their errors stop the
    command before it serves (a --play that does not fit a robot loaded later, or
    after a save, is said in the page)."""
    from ..drawing.viewer import ViewerScene
    from ..drawing.viewer_drag import DragExtension
    from . import view_inputs

    out: list = [DragExtension()]
    world_scene = view_inputs.load_world(world, package_dirs) if world is not None else None
    world_view = None if world_scene is None else ViewerScene(world_scene[1], world_scene[0])
    if play is not None:
        from ..drawing.viewer_play import PlayExtension

        recording = view_inputs.recording_reader(play, world_scene)
        if isinstance(first, ViewerScene):
            rec = recording(first)  # a bad file: its error, now
            note(f"--play {play}: {_play_text(rec)}")
        out.append(PlayExtension(recording, world_view))
    elif world_view is not None:
        from ..drawing.viewer_play import draw_world

        out.append(lambda app: draw_world(app.server, world_view))
    if workspace is not None:
        from ..drawing.viewer_cloud import CloudExtension

        out.append(CloudExtension(view_inputs.read_cloud(workspace)))
    return out


def _play_text(rec) -> str:
    """The samples, the duration and the collisions found at the samples."""
    hits = [k for k, pairs in enumerate(rec.contacts) if pairs]
    n = len(rec.times)
    text = f"{n} sample{'s' * (n != 1)} over {rec.duration:g} s; {len(hits)} with a collision"
    if hits:
        kind, a, b = rec.contacts[hits[0]][0]
        what = f"link '{a}' touches {'obstacle' if kind == 'world' else 'link'} '{b}'"
        text += f", the first at sample {hits[0]} (t={rec.times[hits[0]]:.4g} s): {what}"
    return text


def _echo(text: str) -> None:
    click.echo(text, err=True)


def _start_values(kin, joint_specs, rad: bool) -> dict[str, float]:
    """-j's values in the sliders' units (degrees, length units), refused as fk
    refuses them (limits, mimic followers driven outside theirs)."""
    values = joint_values(kin, joint_specs)
    if values:
        kin.configuration(values, degrees=not rad)
    if rad:
        values = {n: kin.joint(n).to_user(v, True) for n, v in values.items()}
    return values


def _later_values(joint_specs, rad: bool):
    """For a start on a program that does not load: -j read against the robot
    when it first loads; a value it refuses is said, and the sliders start at
    home. None without -j."""
    if not joint_specs:
        return None

    def values(scene) -> dict[str, float]:
        try:
            return _start_values(scene.kin, joint_specs, rad)
        except RobosimError as exc:
            print_diagnostics(exc.diagnostics())
            note("-j is left out: the sliders start at home")
            return {}

    return values


def _open(url: str) -> None:
    """The page in the default browser; a note when there is none to open."""
    try:
        opened = webbrowser.open(url)
    except webbrowser.Error:
        opened = False
    if not opened:
        note(f"--open: no browser could be opened here; open {url} by hand")


def _wait_for_ctrl_c() -> None:
    while True:
        time.sleep(0.2)


def _addresses(host: str, port: int) -> list[tuple]:
    """The socket addresses the server will bind for --host (as asyncio's server
    does: every address the name resolves to, IPv4 and IPv6)."""
    if not host.strip():
        # asyncio's server would take "" as every interface, silently
        raise click.BadParameter(
            f"{host!r} is not an address: give one (127.0.0.1, ::1; 0.0.0.0 for every "
            "interface, if you mean that)",
            param_hint="'--host'",
        )
    try:
        found = socket.getaddrinfo(host, port, 0, socket.SOCK_STREAM, 0, socket.AI_PASSIVE)
    except (socket.gaierror, UnicodeError) as exc:
        why = exc.strerror if isinstance(exc, socket.gaierror) else "not a host name"
        hint = "; the port goes in --port" if ":" in host and host.count(":") == 1 else ""
        raise InputError(
            f"--host {host!r} is not an address or a name of a host ({why}){hint}"
        ) from exc
    return list(dict.fromkeys((family, address) for family, _, _, _, address in found))


def _check_port(host: str, port: int, addresses: list[tuple]) -> None:
    """Bind each address as the server will (IPv6 ones alone, as asyncio does), so
    that a port in use is an error naming --port before anything is loaded."""
    for family, address in addresses:
        with socket.socket(family, socket.SOCK_STREAM) as probe:
            # as the server will: a port left in TIME-WAIT by a last run is free
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            if family == socket.AF_INET6:
                probe.setsockopt(socket.IPPROTO_IPV6, socket.IPV6_V6ONLY, 1)
            try:
                probe.bind(address)
            except OSError as exc:
                raise InputError(_bind_problem(host, port, address[0], exc)) from exc


def _bind_problem(host: str, port: int, address: str, exc: OSError) -> str:
    if exc.errno == errno.EADDRINUSE:
        return f"port {port} on {address} is in use; choose another with --port"
    if exc.errno == errno.EACCES:
        return (
            f"port {port} on {address} is not allowed (below 1024: root only); "
            "choose another with --port"
        )
    if exc.errno == errno.EADDRNOTAVAIL:
        return f"--host {host}: {address} is not an address of this machine"
    return f"cannot listen on {address} port {port} ({exc.strerror}); check --host and --port"


def _url(host: str, addresses: list[tuple], port: int) -> tuple[str, bool]:
    """The page's URL as this machine opens it, and whether --host listens on
    every interface (0.0.0.0, ::): then the URL is the loopback one."""
    shown = host
    everywhere = False
    for family, address in addresses:
        ip = ipaddress.ip_address(address[0].split("%")[0])
        if ip.is_unspecified:
            everywhere = True
            shown = "127.0.0.1" if family == socket.AF_INET else "::1"
            break
    try:
        literal = ipaddress.ip_address(shown.split("%")[0])
    except ValueError:
        literal = None  # a host name
    if literal is not None and literal.version == 6:
        shown = f"[{shown}]"
    return f"http://{shown}:{port}", everywhere


def _server(host: str, port: int):
    import rich  # viser's dependency: its banner and "Server stopped" ignore verbose=False
    import viser

    rich.get_console().quiet = True  # robosim says where the page is, once
    try:
        server = viser.ViserServer(host=host, port=port, verbose=False)
    except OSError as exc:
        raise InputError(f"cannot serve on {host}:{port} ({exc.strerror}); try --port") from exc
    bound = server.get_port()
    if bound != port:  # taken since the check: viser moves on to the next free port
        server.stop()
        raise InputError(
            f"port {port} on {host} was taken while robosim view started (the next free "
            f"one is {bound}); choose another with --port"
        )
    return server


# Files whose change may make a failed load succeed: programs, URDFs, meshes.
ROBOT_SUFFIXES = frozenset({".lsp", ".urdf", ".stl", ".obj", ".dae", ".glb", ".gltf", ".ply"})
MISSING_UP = 2  # a missing file's folder may be missing too: watch this many levels up


@dataclass(frozen=True)
class Watched:
    """What a change of reloads the page: the files the last good load read (and
    the meshes it left out as missing, where they would be), and after a failed
    load also any program, URDF or mesh file below `folders` (the load does not
    say which files it tried: an include that does not exist yet, a mesh deleted)."""

    files: frozenset[Path]
    folders: frozenset[Path] = frozenset()

    @staticmethod
    def of(scene) -> Watched:
        from ..sources.meshes import source_inputs

        files = [*source_inputs(scene.src), *scene.missing_files()]
        return Watched(frozenset(Path(f).resolve() for f in files))

    def after_failure(self, exc: RobosimError, source: Path | None) -> Watched:
        """The files watched until now, and the folders of the source and of every
        file the diagnostics name."""
        named = [Path(d.pos.file) for d in exc.diagnostics() if d.pos is not None and d.pos.file]
        folders = {p.resolve().parent for p in named if p.is_absolute() or p.exists()}
        if source is not None:
            folders.add(source.resolve().parent)
        return Watched(self.files, self.folders | frozenset(folders))

    def wants(self, path: Path) -> bool:
        if path in self.files:
            return True
        if path.suffix.lower() not in ROBOT_SUFFIXES:
            return False
        return any(path.is_relative_to(folder) for folder in self.folders)

    def roots(self) -> list[Path]:
        """The folders to watch (editors replace files, so not the files): each
        file's, or the nearest that exists at most MISSING_UP levels above it."""
        roots = set()
        for folder in {f.parent for f in self.files} | set(self.folders):
            for candidate in [folder, *folder.parents][: MISSING_UP + 1]:
                if candidate.is_dir() and candidate != candidate.parent:  # never "/"
                    roots.add(candidate)
                    break
        return sorted(roots)


class Reloader:
    """The page's `load`: the scene loaded at start the first time, the source read
    again on every later call; `watched` follows each load, good or failed."""

    def __init__(self, first, source: str, root, package_dirs, xacro_args=None) -> None:
        """`first`: the scene loaded at start, or the error of a file that did not load."""
        self.first, self.source, self.root, self.package_dirs = first, source, root, package_dirs
        self.xacro_args = xacro_args
        if isinstance(first, RobosimError):
            self.path = Path(source)
            self.watched = Watched(frozenset()).after_failure(first, self.path)
        else:
            self.path = first.src.path  # the program or URDF file (its folder is watched)
            self.watched = Watched.of(first)

    def __call__(self):
        from ..drawing.viewer import ViewerScene

        if self.first is not None:  # what the start loaded, for the first build
            first, self.first = self.first, None
            if isinstance(first, RobosimError):
                raise first
            return first
        try:
            src, kin = load(self.source, self.root, self.package_dirs, self.xacro_args)
            scene = ViewerScene(src, kin, warn=warn)
        except RobosimError as exc:
            self.watched = self.watched.after_failure(exc, self.path)
            raise
        self.watched = Watched.of(scene)
        return scene


def _watch(app, watched: Callable[[], Watched], stop: threading.Event) -> None:
    """Reload the page on a change of a watched file. The folders are watched and
    the changes filtered; when a load changes what is watched, the watch restarts."""
    import watchfiles

    while not stop.is_set():
        roots = watched().roots()
        if not roots:
            stop.wait(0.5)
            continue
        for changes in watchfiles.watch(
            *roots, stop_event=stop, debounce=SETTLE_MS, step=QUIET_MS, rust_timeout=500
        ):
            now = watched()
            if any(now.wants(Path(p).resolve()) for _, p in changes):
                if app.reload():  # its warnings are printed by the load, once
                    note("reloaded")
            if watched().roots() != roots:
                break  # new includes, meshes or folders: watch them too
