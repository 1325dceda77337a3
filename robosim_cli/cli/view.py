"""`robosim view`: the robot live in a browser, with sliders, slots and live reload."""

from __future__ import annotations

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
from .options import joint_option, joint_values, load, source_options

DEBOUNCE_MS = 50  # edits closer than this are one reload


@click.command(
    epilog="""
\b
Examples:
  robosim view robots/paper_robot.lsp            then open http://127.0.0.1:8080
  robosim view ur5_robot -j shoulder_lift_joint=-90 --port 8090
  robosim view robot.urdf --open                 open the default browser too
  ssh -L 8080:127.0.0.1:8080 HOST                from a laptop, for a view on HOST
"""
)
@source_options
@joint_option
@click.option("--port", type=click.IntRange(1, 65535), default=8080, show_default=True)
@click.option(
    "--host",
    default="127.0.0.1",
    show_default=True,
    help="Address to listen on (0.0.0.0: every interface; mind who can reach it).",
)
@click.option("--open", "open_browser", is_flag=True, help="Open the page in the default browser.")
def view(source, root, rad, package_dirs, joint_specs, port, host, open_browser):
    """Serve SOURCE in a browser page: a slider per joint, link frames and names,
    collision geometry, a link's slots and pose, "this part alone", "save pose".

    Poses come from the same kinematics as fk, geometry from the same link
    geometry as export. On a save of the program, a file it includes, a mesh it
    references or a URDF source, the page is updated (slider values kept); an
    error is shown in the page and here, and the last good robot stays. Ctrl+C
    stops the server.
    """
    try:
        import viser  # noqa: F401
        import watchfiles  # noqa: F401
    except ImportError as exc:
        raise InputError(
            "robosim view needs viser and watchfiles (pip install viser watchfiles)"
        ) from exc
    from ..drawing.viewer import ViewerScene
    from ..drawing.viewer_app import ViewerApp

    _check_port(host, port)
    src, kin = load(source, root, package_dirs)
    values = joint_values(kin, joint_specs)
    if values:  # what fk refuses (limits, mimic followers driven outside theirs) too
        kin.configuration(values, degrees=not rad)
    if rad:
        values = {n: kin.joint(n).to_user(v, True) for n, v in values.items()}
    loader = Reloader(ViewerScene(src, kin, warn=warn), source, root, package_dirs)
    server = _server(host, port)
    stop = threading.Event()
    try:  # Ctrl+C at any moment from here on stops cleanly
        app = ViewerApp(server, loader, values, lambda text: click.echo(text, err=True))
        url = f"http://{'127.0.0.1' if host in ('0.0.0.0', '') else host}:{port}"
        click.echo(f"robosim view: {src.name} at {url} (Ctrl+C to stop)", err=True)
        if open_browser:
            webbrowser.open(url)
        thread = threading.Thread(
            target=_watch, args=(app, lambda: loader.watched, stop), daemon=True
        )
        thread.start()
        while True:
            time.sleep(0.2)
    except KeyboardInterrupt:
        click.echo("robosim view: stopped", err=True)
    finally:
        stop.set()
        server.stop()


def _check_port(host: str, port: int) -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        # as the server will: a port left in TIME-WAIT by a last run is free
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((host, port))
        except OSError as exc:
            raise InputError(
                f"port {port} on {host} is in use (or not allowed); choose another with --port"
            ) from exc


def _server(host: str, port: int):
    import rich  # viser's dependency: its banner and "Server stopped" ignore verbose=False
    import viser

    rich.get_console().quiet = True  # robosim says where the page is, once
    try:
        return viser.ViserServer(host=host, port=port, verbose=False)
    except OSError as exc:
        raise InputError(f"cannot serve on {host}:{port} ({exc.strerror}); try --port") from exc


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
        from ..drawing.geometry import source_inputs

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

    def __init__(self, first, source: str, root, package_dirs) -> None:
        self.first, self.source, self.root, self.package_dirs = first, source, root, package_dirs
        self.path = first.src.path  # the program or URDF file (its folder is watched)
        self.watched = Watched.of(first)

    def __call__(self):
        from ..drawing.viewer import ViewerScene

        if self.first is not None:  # the robot loaded at start, for the first build
            scene, self.first = self.first, None
            return scene
        try:
            src, kin = load(self.source, self.root, self.package_dirs)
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
            *roots, stop_event=stop, debounce=DEBOUNCE_MS, step=20, rust_timeout=500
        ):
            now = watched()
            if any(now.wants(Path(p).resolve()) for _, p in changes):
                if app.reload():
                    note("reloaded")
                    print_diagnostics(
                        app.scene.src.compiled.warnings if app.scene.src.compiled else []
                    )
            if watched().roots() != roots:
                break  # new includes, meshes or folders: watch them too
