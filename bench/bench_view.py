"""The live viewer's speed: start-up, live reload, slider moves.

    python bench/bench_view.py [--runs 3]

Figures:
  1. From command start to the robot served (the "robosim view: ... at URL" line,
     printed once the page is built), whole process, best of --runs:
     paper_robot.lsp (target < 2 s) and talos_full_v2 (target < 4 s).
     Anchor in the same run: `robosim fk` of the same source (load + Pinocchio).
  2. From a save of the program to the updated scene on the server (paper_robot,
     the file watcher of `robosim view` itself, in-process): target < 0.3 s.
  3. A slider move to updated link transforms on the server (talos_full_v2,
     in-process, mean of 200 moves): target < 20 ms.
  4. From a save of the program to a changed picture in the browser, what a user
     sees (paper_robot, `robosim view` as a subprocess, headless Chromium driven
     by Playwright as in tests/test_view_browser.py, median of the runs; each
     time includes the screenshot that sees the change): target < 2 s, the
     issue's bound. The browser test checks only that the picture changes, with
     a generous ceiling, so that a busy machine passes it; this is the figure.
     Needs Chromium (ROBOSIM_CHROMIUM, `chromium` on PATH or /usr/bin/chromium)
     and the playwright package; without them the row says SKIP.
  5. From command start to the robot drawn in Chromium (the first picture with
     the robot in it), paper_robot.lsp and talos_full_v2: target < 3 s; beside it,
     in the same run, viser's own URDF example doing the same (bench/
     viser_urdf_example.py: yourdfpy and viser.extras.ViserUrdf, offline). On a
     machine without a GPU, Chromium's first WebGL frame on its CPU rasterizer
     (SwiftShader) takes most of it, for both.
  6. A drag of the tool's gizmo to the arm at its new pose on the server (IK,
     sliders, link transforms; in-process, median of 20 moves of 2 % of the
     robot's size): target < 0.1 s per move. Beside it, viser's example's update of
     its robot for one slider move (ViserUrdf.update_cfg, median of 20), which
     has no IK to run.
"""

from __future__ import annotations

import argparse
import io
import os
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import print_summary, robosim_command, row, time_runs  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "robots" / "paper_robot.lsp"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def time_to_served(source: str) -> float:
    port = free_port()
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [*robosim_command(), "view", source, "--port", str(port)],
        stderr=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        text=True,
    )
    try:
        assert proc.stderr is not None
        for line in proc.stderr:
            if line.startswith("robosim view:") and " at http" in line:
                return time.perf_counter() - t0
        raise RuntimeError(f"robosim view {source} ended without serving")
    finally:
        proc.terminate()
        proc.wait(timeout=20)


def reload_latency(runs: int) -> list[float]:
    import viser

    from robosim_cli.cli.view import Watched, _watch
    from robosim_cli.drawing.viewer import ViewerScene
    from robosim_cli.drawing.viewer_app import ViewerApp
    from robosim_cli.kinematics.layer import kinematics_of
    from robosim_cli.sources.robot_source import resolve_source

    folder = Path(tempfile.mkdtemp(prefix="bench_view_"))
    program = folder / "paper_robot.lsp"
    shutil.copy(PAPER, program)
    text = program.read_text()

    def load() -> ViewerScene:
        src = resolve_source(str(program))
        return ViewerScene(src, kinematics_of(src))

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    app = ViewerApp(server, load, {}, lambda t: None)
    stop = threading.Event()
    watched = Watched(frozenset([program.resolve()]))
    threading.Thread(target=_watch, args=(app, lambda: watched, stop), daemon=True).start()
    time.sleep(1.0)  # the watcher is up
    out = []
    try:
        for k in range(runs):
            before = app.scene
            program.write_text(text.replace("(width 1)", f"(width {2 + k})"))
            t0 = time.perf_counter()
            while app.scene is before:
                if time.perf_counter() - t0 > 10:
                    raise RuntimeError("no reload within 10 s")
                time.sleep(0.002)
            out.append(time.perf_counter() - t0)
            time.sleep(0.3)
    finally:
        stop.set()
        server.stop()
        shutil.rmtree(folder, ignore_errors=True)
    return out


CHROMIUM_FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
]  # see DEVELOPERS.md
BROWSER_CEILING = 300.0  # s: any one wait of the browser figure
# The browser test's camera on the paper's robot and a fixed pixel ratio (viser's URL options)
PAGE_OPTIONS = (
    "?initialCameraPosition=6.5,-4.5,6&initialCameraLookAt=1.2,1.6,3.4&initialCameraUp=0,0,1"
    "&fixedDpr=1&hideViserLogo"
)


def chromium() -> str | None:
    found = os.environ.get("ROBOSIM_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
    return found if Path(found).is_file() else None


def _picture(page):
    """The canvas, the control panel hidden (as the browser test takes it)."""
    import numpy as np
    from PIL import Image

    png = page.screenshot(
        style="body *:not(:has(canvas)):not(canvas) { visibility: hidden !important; }",
        animations="disabled",
    )
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int16)


def _changed(a, b) -> float:
    return float((abs(a - b).max(axis=2) > 48).mean())


def _still(page, condition) -> object:
    """The picture once it meets `condition` and is the same 0.5 s later."""
    deadline = time.perf_counter() + BROWSER_CEILING
    last = _picture(page)
    while time.perf_counter() < deadline:
        time.sleep(0.5)
        now = _picture(page)
        if condition(now) and _changed(now, last) == 0:
            return now
        last = now
    raise RuntimeError(f"the picture did not settle in {BROWSER_CEILING} s")


def _wait_served(url: str, proc: subprocess.Popen) -> None:
    import urllib.request

    deadline = time.perf_counter() + BROWSER_CEILING
    while time.perf_counter() < deadline and proc.poll() is None:
        try:
            with urllib.request.urlopen(url, timeout=30) as answer:
                if answer.status == 200:
                    return
        except OSError:
            time.sleep(0.2)
    raise RuntimeError(f"robosim view did not serve {url}")


def browser_reload_latency(runs: int, browser_path: str) -> list[float]:
    """Seconds from each save of a copy of paper_robot.lsp to the first screenshot
    of the page that differs from the one before the save."""
    from playwright.sync_api import sync_playwright

    folder = Path(tempfile.mkdtemp(prefix="bench_view_browser_"))
    program = folder / "paper_robot.lsp"
    shutil.copy(PAPER, program)
    text = program.read_text()
    port = free_port()
    url = f"http://127.0.0.1:{port}/"
    proc = subprocess.Popen(
        [*robosim_command(), "view", str(program), "--port", str(port)],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    out = []
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(
                executable_path=browser_path, args=CHROMIUM_FLAGS, headless=True
            )
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.set_default_timeout(BROWSER_CEILING * 1000)
            _wait_served(url, proc)
            page.goto(url + PAGE_OPTIONS)
            page.get_by_text("arm1 (deg)", exact=True).first.wait_for()
            blank = _picture(page)[0, 0]
            before = _still(page, lambda pic: (abs(pic - blank).max(axis=2) > 48).mean() > 0.02)
            for k in range(runs):
                program.write_text(text.replace("(width 1)", f"(width {2 + (k % 2)})"))
                t0 = time.perf_counter()
                while _changed(_picture(page), before) <= 0.002:
                    if time.perf_counter() - t0 > BROWSER_CEILING:
                        raise RuntimeError(f"no change of the picture in {BROWSER_CEILING} s")
                out.append(time.perf_counter() - t0)
                before = _still(page, lambda pic, b=before: _changed(pic, b) > 0.002)
            browser.close()
    finally:
        proc.terminate()
        proc.wait(timeout=60)
        shutil.rmtree(folder, ignore_errors=True)
    return out


def slider_latency(moves: int) -> float:
    import numpy as np
    import viser

    from robosim_cli.drawing.viewer import ViewerScene
    from robosim_cli.drawing.viewer_app import ViewerApp
    from robosim_cli.kinematics.layer import kinematics_of
    from robosim_cli.sources.robot_source import resolve_source

    src = resolve_source("talos_full_v2")
    scene = ViewerScene(src, kinematics_of(src))
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        app = ViewerApp(server, lambda: scene, {}, lambda t: None)
        rng = np.random.default_rng(0)
        sliders = scene.sliders()
        times = []
        for _ in range(moves):
            s = sliders[int(rng.integers(len(sliders)))]
            value = float(rng.uniform(s.lower, s.upper))
            t0 = time.perf_counter()
            app.set_values({s.joint: value})
            times.append(time.perf_counter() - t0)
        return statistics.mean(times)
    finally:
        server.stop()


def talos_urdf() -> tuple[Path, list[Path]]:
    """talos_full_v2's URDF and the folder its package:// meshes are under."""
    from robosim_cli.sources.robot_source import resolve_source

    src = resolve_source("talos_full_v2")
    return Path(src.path), [Path(d) for d in src.package_dirs]


def paper_urdf(folder: Path) -> Path:
    out = folder / "paper_robot.urdf"
    subprocess.run([*robosim_command(), "compile", str(PAPER), "-o", str(out)], check=True)
    return out


def _drawn(pic, blank) -> bool:
    """The robot is in the picture: over 1 % of the canvas differs from the page's
    first picture (before the scene arrived) by more than shading noise. A faint
    difference counts: viser's example draws a white robot on white."""
    return float((abs(pic - blank).max(axis=2) > 8).mean()) > 0.01


def start_to_drawn(command: list[str], port: int, browser) -> float:
    """Seconds from starting `command` (a server on `port`) to the first picture
    of the page with the robot drawn, in a browser already running."""
    url = f"http://127.0.0.1:{port}/"
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    page.set_default_timeout(BROWSER_CEILING * 1000)
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        command, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        _wait_served(url, proc)
        page.goto(url + "?fixedDpr=1&hideViserLogo")
        blank = _picture(page)
        while not _drawn(_picture(page), blank):
            if time.perf_counter() - t0 > BROWSER_CEILING:
                raise RuntimeError(f"{command[:3]}: nothing drawn in {BROWSER_CEILING} s")
        return time.perf_counter() - t0
    finally:
        page.close()
        proc.terminate()
        proc.wait(timeout=60)


def drawn_rows(runs: int, browser_path: str) -> list:
    """Figure 5: robosim view and viser's example, start to robot drawn (best of runs)."""
    from playwright.sync_api import sync_playwright

    folder = Path(tempfile.mkdtemp(prefix="bench_view_drawn_"))
    example = [sys.executable, str(Path(__file__).resolve().parent / "viser_urdf_example.py")]
    urdf, packages = talos_urdf()
    cases = [
        ("paper_robot.lsp", [str(PAPER)], [str(paper_urdf(folder))]),
        (
            "talos_full_v2",
            ["talos_full_v2"],
            [str(urdf), *(f"--package-dir={d}" for d in packages)],
        ),
    ]
    rows = []
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(
                executable_path=browser_path, args=CHROMIUM_FLAGS, headless=True
            )
            for name, ours, theirs in cases:
                mine, viser_s = [], []
                for _ in range(runs):
                    port = free_port()
                    mine.append(
                        start_to_drawn(
                            [*robosim_command(), "view", *ours, "--port", str(port)], port, browser
                        )
                    )
                    port = free_port()
                    viser_s.append(
                        start_to_drawn([*example, *theirs, "--port", str(port)], port, browser)
                    )
                best, anchor = min(mine), min(viser_s)
                print(f"{name}: start to drawn {best:.2f} s (viser's example {anchor:.2f} s)")
                rows.append(
                    row(f"view {name}: start to robot drawn", f"{best:.2f} s", "< 3 s", best < 3.0)
                )
                rows.append(row(f"viser's URDF example, {name} (anchor)", f"{anchor:.2f} s"))
            browser.close()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return rows


def drag_latency(source: str, moves: int) -> list[float]:
    """Seconds per drag of the gizmo (a move of 2 % of the robot's size around a
    circle) to the arm drawn at the pose IK finds, on the server."""
    import numpy as np
    import viser

    from robosim_cli.drawing.viewer import ViewerScene
    from robosim_cli.drawing.viewer_app import ViewerApp
    from robosim_cli.drawing.viewer_drag import DragExtension
    from robosim_cli.kinematics.layer import kinematics_of
    from robosim_cli.sources.robot_source import resolve_source

    src = resolve_source(source)
    scene = ViewerScene(src, kinematics_of(src))
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        app = ViewerApp(server, lambda: scene, {}, lambda t: None)
        drag = DragExtension()
        app.extend(drag)
        start = np.array(drag.gizmo.position)
        event = type("Drag", (), {"target": drag.gizmo, "phase": "update"})()
        times = []
        for k in range(moves):
            angle = 2 * np.pi * (k + 1) / moves
            offset = 0.02 * app.size * np.array([np.cos(angle) - 1, np.sin(angle), 0.0])
            drag.gizmo.position = tuple(start + offset)
            t0 = time.perf_counter()
            drag._dragged(app, event)
            times.append(time.perf_counter() - t0)
        return times
    finally:
        server.stop()


def drag_rows(moves: int = 20) -> list:
    rows = []
    for source in (str(PAPER), "talos_full_v2"):
        median = statistics.median(drag_latency(source, moves))
        name = Path(source).name
        print(f"{name}: drag to new pose, median {median * 1000:.1f} ms")
        rows.append(
            row(
                f"view {name}: drag to new pose (median)",
                f"{median * 1000:.1f} ms",
                "< 100 ms",
                median < 0.1,
            )
        )
    urdf, packages = talos_urdf()
    from viser_urdf_example import update_latency

    anchor = statistics.median(update_latency(urdf, packages, moves, free_port()))
    print(f"viser's example, talos_full_v2: one slider's update, median {anchor * 1000:.1f} ms")
    rows.append(
        row("viser's example, talos_full_v2: slider update (anchor)", f"{anchor * 1000:.1f} ms")
    )
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    robosim = robosim_command()
    rows = []
    for source, target in ((str(PAPER), 2.0), ("talos_full_v2", 4.0)):
        served = min(time_to_served(source) for _ in range(args.runs))
        fk = time_runs([*robosim, "fk", source, "--format", "json"], args.runs)
        name = Path(source).name
        print(f"view {name}: served after {served:.3f} s (fk of it: {fk.best:.3f} s)")
        rows.append(
            row(
                f"view {name}: start to served",
                f"{served:.2f} s",
                f"< {target:g} s",
                served < target,
            )
        )
        rows.append(row(f"fk {name} (anchor)", f"{fk.best:.2f} s"))
    reloads = reload_latency(max(5, args.runs))
    best, median = min(reloads), statistics.median(reloads)
    print(f"save -> updated scene: best {best * 1000:.0f} ms, median {median * 1000:.0f} ms")
    rows.append(
        row(
            "paper_robot: save to updated scene (median)",
            f"{median * 1000:.0f} ms",
            "< 300 ms",
            median < 0.3,
        )
    )
    move = slider_latency(200)
    print(f"talos slider move -> transforms: {move * 1000:.2f} ms")
    rows.append(
        row(
            "talos_full_v2: slider move to transforms",
            f"{move * 1000:.1f} ms",
            "< 20 ms",
            move < 0.02,
        )
    )
    rows.append(browser_row(max(5, args.runs)))
    rows += drag_rows()
    path = chromium()
    if path is not None:
        rows += drawn_rows(args.runs, path)
    else:
        rows.append(row("start to robot drawn in Chromium", "-", "< 3 s", "SKIP"))
    return print_summary(f"best of {args.runs} for start-up", rows)


def browser_row(runs: int):
    figure = "paper_robot: save to changed picture in Chromium (median)"
    path = chromium()
    try:
        import playwright  # noqa: F401
    except ImportError:
        path = None
    if path is None:
        print("save -> changed picture in Chromium: no Chromium or no playwright (SKIP)")
        return (figure, "-", "< 2 s", "SKIP")
    times = browser_reload_latency(runs, path)
    median = statistics.median(times)
    shown = ", ".join(f"{t:.2f}" for t in times)
    print(f"save -> changed picture in Chromium: median {median:.2f} s ({shown} s)")
    return row(figure, f"{median:.2f} s", "< 2 s", median < 2.0)


if __name__ == "__main__":
    raise SystemExit(main())
