"""`robosim view`: the robot live in a browser, with sliders, slots and live reload."""

from __future__ import annotations

import socket
import threading
import time
import webbrowser
from pathlib import Path

import click

from ..errors import InputError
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
    first = [ViewerScene(src, kin, warn=warn)]
    watched = _inputs(src)

    def load_again() -> ViewerScene:
        if first:  # the robot loaded above, for the first build
            return first.pop()
        nonlocal watched
        again, kin_again = load(source, root, package_dirs)
        watched = _inputs(again)
        return ViewerScene(again, kin_again, warn=warn)

    server = _server(host, port)
    stop = threading.Event()
    try:  # Ctrl+C at any moment from here on stops cleanly
        app = ViewerApp(server, load_again, values, lambda text: click.echo(text, err=True))
        url = f"http://{'127.0.0.1' if host in ('0.0.0.0', '') else host}:{port}"
        click.echo(f"robosim view: {src.name} at {url} (Ctrl+C to stop)", err=True)
        if open_browser:
            webbrowser.open(url)
        thread = threading.Thread(target=_watch, args=(app, lambda: watched, stop), daemon=True)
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


def _inputs(src) -> list[Path]:
    """The files whose change reloads the page."""
    from ..drawing.geometry import source_inputs

    return sorted({Path(f).resolve() for f in source_inputs(src)})


def _watch(app, watched, stop: threading.Event) -> None:
    """Reload the page on a change of a watched file: their folders are watched
    (editors replace files), changes filtered to the files themselves."""
    import watchfiles

    while not stop.is_set():
        files = set(watched())
        folders = sorted({f.parent for f in files})
        for changes in watchfiles.watch(
            *folders, stop_event=stop, debounce=DEBOUNCE_MS, step=20, rust_timeout=500
        ):
            if any(Path(p).resolve() in files for _, p in changes):
                if app.reload():
                    note("reloaded")
                    print_diagnostics(
                        app.scene.src.compiled.warnings if app.scene.src.compiled else []
                    )
                if set(watched()) != files:
                    break  # new includes or meshes: watch them too
