"""`robosim view` in a real browser: the command runs as a subprocess and headless
Debian Chromium, driven by Playwright, uses the page the way a person would. It
moves sliders with the keyboard, types into fields, picks from dropdowns and
edits the program on disk, and it checks the canvas's pixels and the page's
text. DEVELOPERS.md says how to run these tests and why Chromium gets the flags
below.

Playwright always runs the system Chromium (`executable_path`). No browser is
ever downloaded. A missing Chromium fails these tests (it is never a skip):
CI installs it in `.ci/run`. Every wait is for a condition, with one generous
ceiling (CEILING) so that a busy machine passes them, and every server is stopped
in a fixture finalizer, so a broken viewer fails the tests without hanging them.
No test asserts on elapsed time: how fast a save reaches the picture is
bench/bench_view.py's figure.

`ROBOSIM_DOCS_SCREENSHOT=1 python -m pytest tests/test_view_browser.py -k picking`
rewrites docs/viewer.png from the test browser.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_exit, run_cli, wait_until
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
PAPER_ROBOT = Path("robots/paper_robot.lsp")  # relative to ROOT, every command's folder
DOCS_PNG = ROOT / "docs" / "viewer.png"

CHROMIUM = os.environ.get("ROBOSIM_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
# Headless Chromium with WebGL on a machine with no GPU and no network (DEVELOPERS.md):
CHROMIUM_FLAGS = [
    "--no-sandbox",  # CI runs as root, and Chromium's sandbox refuses to start as root
    "--disable-gpu",  # no GPU process: WebGL runs on SwiftShader, the CPU rasterizer
    "--enable-unsafe-swiftshader",  # allow WebGL on SwiftShader (newer Chromium refuses it otherwise)
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",  # no update, safe-browsing or variations requests
    "--disable-component-update",
    "--disable-sync",
]
VIEWPORT = {"width": 1280, "height": 800}
# The page's own URL options (viser's client): a camera that frames the paper's robot,
# and a fixed pixel ratio (viser lowers it while frames are slow, as they are on a
# CPU rasterizer, and the same scene would then be drawn with different edges).
PAGE_OPTIONS = (
    "?initialCameraPosition=6.5,-4.5,6&initialCameraLookAt=1.2,1.6,3.4&initialCameraUp=0,0,1"
    "&fixedDpr=1&hideViserLogo"
)
# Hides every element but the 3-D canvas while a picture is taken: the control
# panel and notifications then can't make two pictures differ.
CANVAS_ONLY = "body *:not(:has(canvas)):not(canvas) { visibility: hidden !important; }"
# The ceiling of every wait: of a browser action, of the page answering, of a
# picture changing or settling. A first WebGL frame on the CPU rasterizer takes
# 11 to 15 s on the 2-core development machine with one core busy, and several
# times that when the machine is loaded (two busy loops beside the tests): waits
# end as soon as their condition holds, so the ceiling costs nothing when it passes.
CEILING = 300.0  # s
TIMEOUT_MS = int(CEILING * 1000)  # the same, for Playwright
STOP_WAIT = 30.0  # s: at teardown, from Ctrl+C to a kill (no test's outcome)

SLIDER_JOINTS = ["arm1", "arm2", "arm3", "arm4"]


# -- the server ------------------------------------------------------------------------


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Viewer:
    """One `robosim view SOURCE ARGS...` subprocess and its log (stdout and stderr)."""

    def __init__(self, source: Path, log: Path, *args: str) -> None:
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}/"
        self.log_path = log
        self._log = open(log, "w", encoding="utf-8")  # noqa: SIM115 (closed in stop)
        command = [sys.executable, "-m", "robosim_cli.cli", "view", str(source), *args]
        self.proc = subprocess.Popen(
            [*command, "--port", str(self.port)],
            cwd=ROOT,
            stdin=subprocess.DEVNULL,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )

    def log(self) -> str:
        return self.log_path.read_text(encoding="utf-8", errors="replace")

    def wait_until_served(self) -> None:
        deadline = time.monotonic() + CEILING
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                pytest.fail(f"robosim view exited with {self.proc.returncode}:\n{self.log()}")
            try:
                with urllib.request.urlopen(self.url, timeout=30) as answer:
                    if answer.status == 200:
                        return
            except OSError:
                time.sleep(0.1)
        pytest.fail(f"robosim view did not serve {self.url} in {CEILING} s:\n{self.log()}")

    def stop(self) -> None:
        """Ctrl+C, as a user stops it; killed if it does not stop in STOP_WAIT s."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=STOP_WAIT)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=CEILING)
        self._log.close()


@pytest.fixture
def serve(tmp_path):
    """serve(source) -> a started Viewer of source (open_viewer waits until it
    serves); every one is stopped at teardown."""
    viewers: list[Viewer] = []

    def _serve(source: Path) -> Viewer:
        viewer = Viewer(source, tmp_path / f"view-{len(viewers)}.log")
        viewers.append(viewer)
        return viewer

    yield _serve
    for viewer in viewers:
        viewer.stop()


# -- the browser -----------------------------------------------------------------------


@pytest.fixture(scope="module")
def browser():
    """Debian's Chromium, headless. A fresh browser context (profile) for each test."""
    if not Path(CHROMIUM).is_file():
        pytest.fail(
            f"no Chromium at {CHROMIUM}: the browser tests need Debian's chromium "
            "(apt-get install -y chromium) or ROBOSIM_CHROMIUM=/path/to/chromium"
        )
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        # launch() starts Chromium with a fresh temporary --user-data-dir of its own
        b = playwright.chromium.launch(
            executable_path=CHROMIUM, args=CHROMIUM_FLAGS, headless=True, timeout=TIMEOUT_MS
        )
        yield b
        b.close()


@pytest.fixture
def page(browser):
    context = browser.new_context(viewport=VIEWPORT, device_scale_factor=1)
    context.set_default_timeout(TIMEOUT_MS)
    tab = context.new_page()
    yield tab
    context.close()


def open_viewer(page, viewer: Viewer) -> np.ndarray:
    """Load the viewer's page and wait until the robot is drawn and still; its picture."""
    viewer.wait_until_served()
    page.goto(viewer.url + PAGE_OPTIONS)
    row(page, "arm1 (deg)").wait_for()
    return settled(page, drawn)


def row(page, label: str):
    """The row of the control panel labelled `label` (a slider, a field, a dropdown)."""
    return page.locator(
        f'xpath=//label[normalize-space(.)="{label}"]'
        '/ancestor::div[contains(@class, "mantine-Flex-root")][1]'
    )


def pose_field(page):
    return row(page, "Pose").locator("input")


def pose_values(text: str) -> dict[str, str]:
    """'-j a=1,b=2' -> {'a': '1', 'b': '2'} (and anything else -> {})."""
    if not text.startswith("-j "):
        return {}
    return dict(item.split("=", 1) for item in text[3:].split(","))


# -- pictures --------------------------------------------------------------------------


def picture(page) -> np.ndarray:
    """The canvas as the page draws it now (height x width x 3), panels hidden."""
    png = page.screenshot(style=CANVAS_ONLY, animations="disabled", timeout=TIMEOUT_MS)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int16)


def changed(a: np.ndarray, b: np.ndarray) -> float:
    """The fraction of pixels that differ clearly (not by shading noise of a rebuild)."""
    return float((np.abs(a - b).max(axis=2) > 48).mean())


def robot_pixels(pic: np.ndarray) -> np.ndarray:
    """The pixels that are not the background (the colour of the top-left corner),
    the orientation gizmo in the bottom-left corner left out."""
    body = pic.copy()
    body[-150:, :150] = body[0, 0]
    flat = body.reshape(-1, 3)
    return flat[np.abs(flat - body[0, 0]).max(axis=1) > 48]


def colours(pixels: np.ndarray) -> int:
    """How many distinct colours."""
    return len(np.unique(pixels.astype(np.int64) @ np.array([1 << 16, 1 << 8, 1])))


def drawn(pic: np.ndarray) -> bool:
    """Not an empty scene (one background colour, the gizmo aside): at least 2 % of
    the canvas is drawn, in many shades."""
    pixels = robot_pixels(pic)
    return len(pixels) > 0.02 * pic.shape[0] * pic.shape[1] and colours(pixels) > 200


def settled(page, condition=lambda pic: True) -> np.ndarray:
    """The picture once it meets `condition` and two pictures 0.4 s or more apart
    are the same (it is still); fails after CEILING s."""
    deadline = time.monotonic() + CEILING
    last, since = picture(page), time.monotonic()
    while time.monotonic() < deadline:
        time.sleep(0.1)
        now = picture(page)
        if changed(now, last) > 0 or not condition(now):
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= 0.4:
            return now
    raise AssertionError(f"the picture did not settle as expected in {CEILING} s")


def picture_changes(page, before: np.ndarray, least: float = 0.002) -> None:
    """Wait until more than `least` of the picture differs from `before` (fails
    after CEILING s). How soon is bench/bench_view.py's figure, not a test's."""
    deadline = time.monotonic() + CEILING
    while changed(picture(page), before) <= least:
        if time.monotonic() > deadline:
            raise AssertionError(f"the picture did not change in {CEILING} s")
        time.sleep(0.02)


def stays_like(page, reference: np.ndarray, seconds: float = 0.6) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        assert changed(picture(page), reference) < 0.001
        time.sleep(0.1)


def robosim(*args: str, code: int = 0):
    """`robosim ARGS` in-process, from ROOT as the viewer runs (conftest's run_cli)."""
    here = Path.cwd()
    os.chdir(ROOT)
    try:
        result = run_cli(*args)
    finally:
        os.chdir(here)
    assert_exit(result, code)
    return result


# -- the tests -------------------------------------------------------------------------


def test_page_loads_and_draws_the_robot(serve, page):
    viewer = serve(PAPER_ROBOT)
    pic = open_viewer(page, viewer)
    assert drawn(pic)
    assert f"at http://127.0.0.1:{viewer.port}" in viewer.log()
    # One slider per movable joint, in degrees, within the default limits.
    for joint in SLIDER_JOINTS:
        thumb = row(page, f"{joint} (deg)").get_by_role("slider")
        assert thumb.get_attribute("aria-valuemin") == "-180"
        assert thumb.get_attribute("aria-valuemax") == "180"
        assert thumb.get_attribute("aria-valuenow") == "0"
    # The robot is drawn in its links' colours: many pixels of each of several hues.
    pixels = robot_pixels(pic)
    hues = np.unique((pixels // 64).astype(np.int64) @ np.array([16, 4, 1]), return_counts=True)
    assert (hues[1] > 500).sum() >= 4, hues
    # "Link names" writes the names into the picture; turning it off takes them away.
    names = row(page, "Link names").locator("input")
    names.check()
    settled(page, lambda now: changed(now, pic) > 0.0002)
    names.uncheck()
    settled(page, lambda now: changed(now, pic) < 0.0001)


def test_a_slider_moves_the_robot_and_the_pose_text(serve, page):
    viewer = serve(PAPER_ROBOT)
    home = open_viewer(page, viewer)
    assert pose_field(page).input_value() == ""  # nothing moved yet
    # The slider's own keys (End: its maximum, Home: its minimum). Not the arrow
    # keys: viser's camera takes them too, even from a focused slider.
    arm2 = row(page, "arm2 (deg)").get_by_role("slider")
    arm2.press("End")
    expect_value(pose_field(page), "-j arm2=180")
    picture_changes(page, home)
    turned = settled(page, lambda now: changed(now, home) > 0.01)
    arm2.press("Home")
    expect_value(pose_field(page), "-j arm2=-180")
    assert row(page, "arm2 (deg)").get_by_role("textbox").input_value() == "-180"
    stays_like(page, turned)  # -180 degrees is the same pose as 180
    # A click on a slider's track, three quarters along: the pose text says the
    # value the slider shows.
    arm3 = row(page, "arm3 (deg)").get_by_role("slider")
    track = row(page, "arm3 (deg)").locator(".mantine-Slider-track").bounding_box()
    assert track is not None
    page.mouse.click(track["x"] + 0.75 * track["width"], track["y"] + track["height"] / 2)
    expect_value(pose_field(page), lambda text: "arm3" in pose_values(text))
    value = arm3.get_attribute("aria-valuenow")
    assert value is not None and 80 < float(value) < 100, value
    expect_value(pose_field(page), f"-j arm2=-180,arm3={value}")
    clicked = settled(page, lambda now: changed(now, turned) > 0.01)
    # The number field beside a slider is a control too.
    field = row(page, "arm1 (deg)").get_by_role("textbox")
    field.fill("60")
    field.press("Enter")
    expect_value(pose_field(page), lambda text: pose_values(text).get("arm1") == "60")
    settled(page, lambda now: changed(now, clicked) > 0.01)
    # "Home pose" puts every slider at 0 and the robot back where it was.
    page.get_by_role("button", name="Home pose").click()
    expect_value(
        pose_field(page), lambda text: pose_values(text) == dict.fromkeys(SLIDER_JOINTS, "0")
    )
    assert arm2.get_attribute("aria-valuenow") == "0"
    settled(page, lambda now: changed(now, home) < 0.001)


def test_live_reload_redraws_shows_a_located_error_and_clears_it(serve, page, tmp_path):
    program = tmp_path / "paper_robot.lsp"
    shutil.copy(ROOT / PAPER_ROBOT, program)
    text = program.read_text(encoding="utf-8")
    assert text.count("  (width 1)\n") == 1  # arm3's, which arm4 inherits
    viewer = serve(program)
    original = open_viewer(page, viewer)

    # A box size: the drawn robot changes after the save (how soon: bench/bench_view.py).
    program.write_text(text.replace("  (width 1)\n", "  (width 3)\n"), encoding="utf-8")
    picture_changes(page, original)
    wide = settled(page, lambda now: changed(now, original) > 0.005)

    # A syntax error: the diagnostic as the terminal gives it, and the last robot stays.
    broken = text.replace("  (width 1)\n", "  (width 3))\n")
    program.write_text(broken, encoding="utf-8")
    check = robosim("check", str(program), code=1)
    diagnostic = check.stderr.strip("\n").splitlines()
    location = diagnostic[0].split(": error:")[0]
    assert location == f"{program}:40:15", diagnostic  # FILE:LINE:COL
    message = page.locator("pre").filter(has_text=location)
    message.wait_for()
    shown = message.inner_text().strip("\n").splitlines()
    assert shown == diagnostic  # location and message, the source line, the caret
    error = page.locator("p").filter(has=page.locator("strong").get_by_text("error", exact=True))
    assert error.count() == 1  # the markdown starts with **error**
    assert changed(picture(page), wide) < 0.001
    stays_like(page, wide)

    # Fixed: the message goes, and the robot follows the program again.
    program.write_text(text.replace("  (width 1)\n", "  (width 2)\n"), encoding="utf-8")
    message.wait_for(state="detached")
    assert error.count() == 0
    picture_changes(page, wide)
    settled(page, lambda now: changed(now, wide) > 0.002 and changed(now, original) > 0.002)

    # Several saves in quick succession end in the state of the last one.
    for width in ("5", "4", "1"):
        program.write_text(text.replace("  (width 1)\n", f"  (width {width})\n"), encoding="utf-8")
        time.sleep(0.01)
    settled(page, lambda now: changed(now, original) < 0.001)
    stays_like(page, original)


def test_picking_a_link_shows_its_slots_as_show_prints_them(serve, page, tmp_path):
    viewer = serve(PAPER_ROBOT)
    # What show and fk say (computed while the server starts).
    show = robosim("show", str(PAPER_ROBOT), "arm3")  # the viewer's SOURCE, as it was given
    expected = show.stdout.strip("\n").splitlines()
    assert any(line.split()[:2] == ["width", "1"] for line in expected)  # a slot line
    pose = {"arm1": "30", "arm2": "-35", "arm3": "50"}
    home_xyz, posed_xyz = (
        " ".join(f"{c:.6f}" for c in json.loads(fk.stdout)["links"]["arm3"]["xyz"])
        for fk in (
            robosim("fk", str(PAPER_ROBOT), "--format", "json"),
            robosim("fk", str(PAPER_ROBOT), "-j", "arm1=30,arm2=-35,arm3=50", "--format", "json"),
        )
    )

    before = open_viewer(page, viewer)
    hint = page.get_by_text("Click a link, or pick it above")
    hint.wait_for()
    row(page, "Link").get_by_role("combobox").click()
    page.get_by_role("option", name="arm3", exact=True).click()
    table = page.locator("pre").filter(has_text="arm3  (")
    table.wait_for()
    assert table.inner_text().strip("\n").splitlines() == expected  # every slot, its origin
    page.get_by_text(f"world xyz (length units): {home_xyz}").wait_for()  # as fk gives it
    assert hint.count() == 0
    # The picked link is highlighted in the picture.
    picture_changes(page, before)

    # This page, posed and with the link names on, is docs/viewer.png (written there
    # only with ROBOSIM_DOCS_SCREENSHOT=1).
    for joint, value in pose.items():
        field = row(page, f"{joint} (deg)").get_by_role("textbox")
        field.fill(value)
        field.press("Enter")
    expect_value(pose_field(page), lambda text: pose_values(text) == pose)
    page.get_by_text(f"world xyz (length units): {posed_xyz}").wait_for()  # the panel follows
    row(page, "Link names").locator("input").check()
    for close in page.locator(".mantine-Notification-closeButton").all():
        close.click()  # "Software WebGL rendering detected": true here, not for a user
    page.locator(".mantine-Notification-root").wait_for(state="detached")
    settled(page, lambda now: drawn(now) and changed(now, before) > 0.01)
    shot = DOCS_PNG if os.environ.get("ROBOSIM_DOCS_SCREENSHOT") == "1" else tmp_path / "v.png"
    page.screenshot(path=str(shot), animations="disabled")
    with Image.open(shot) as image:
        assert image.size == (VIEWPORT["width"], VIEWPORT["height"])


# A link named as HTML that runs script, a slot value and program lines likewise.
HOSTILE_LINK = "<iframe srcdoc='<script>parent.document.title=`PWNED`</script>'></iframe>"
HOSTILE_IMAGE = "<img src=x onerror='document.title=`PWNED`'>"
HOSTILE_PROGRAM = f"""(base (a-kind-of (marker)) (children ("{HOSTILE_LINK}")))
("{HOSTILE_LINK}" (parents (base)) (a-kind-of (box0))
  (width 1) (length 1) (height 1) (note "{HOSTILE_IMAGE}"))
"""


def no_injected_html(page) -> None:
    assert page.locator("iframe").count() == 0
    assert page.locator('img[src="x"]').count() == 0
    assert page.locator("script", has_text="PWNED").count() == 0
    assert "PWNED" not in page.title()


def test_names_values_and_source_lines_are_shown_as_text_never_run(serve, page, tmp_path):
    program = tmp_path / "hostile.lsp"
    program.write_text(HOSTILE_PROGRAM, encoding="utf-8")
    show = robosim("show", str(program), HOSTILE_LINK)
    viewer = serve(program)
    viewer.wait_until_served()
    page.goto(viewer.url + PAGE_OPTIONS)
    page.get_by_role("button", name="Home pose").wait_for()
    # the slider's label and the dropdown's option: the name as text
    row(page, f"{HOSTILE_LINK} (deg)").wait_for()
    row(page, "Link").get_by_role("combobox").click()
    page.get_by_role("option", name=HOSTILE_LINK, exact=True).click()
    table = page.locator("pre").filter(has_text="note")
    table.wait_for()
    assert table.inner_text().strip("\n").splitlines() == show.stdout.strip("\n").splitlines()
    no_injected_html(page)
    # the panel's title (and wherever else the page names the link, as text too)
    page.locator("strong").get_by_text(HOSTILE_LINK, exact=True).first.wait_for()

    # A line of backticks, then an HTML line: the diagnostics quote both.
    program.write_text(HOSTILE_PROGRAM + f"```\n{HOSTILE_IMAGE}\n", encoding="utf-8")
    check = robosim("check", str(program), code=1)
    diagnostics = check.stderr.strip("\n").splitlines()[:-1]  # less the "N errors" line
    assert "  ```" in diagnostics and f"  {HOSTILE_IMAGE}" in diagnostics
    message = page.locator("pre").filter(has_text="expected an object definition")
    message.wait_for()
    assert message.inner_text().strip("\n").splitlines() == diagnostics
    no_injected_html(page)


def expect_value(field, wanted) -> None:
    """Wait until an input's value is `wanted` (a string, or a test of the string);
    fails after CEILING s."""
    test = wanted if callable(wanted) else (lambda text: text == wanted)
    deadline = time.monotonic() + CEILING
    value = field.input_value()
    while not test(value):
        if time.monotonic() > deadline:
            raise AssertionError(f"the field shows {value!r}, not {wanted!r}")
        time.sleep(0.05)
        value = field.input_value()


# -- what the page shows and the editing loop (issue 23) --------------------------------

NO_CAMERA = "?fixedDpr=1&hideViserLogo"  # the page's own camera, as a user opens it
FAR_CAMERA = (
    "?initialCameraPosition=60,-45,60&initialCameraLookAt=0,0,0&initialCameraUp=0,0,1"
    "&fixedDpr=1&hideViserLogo"
)


def test_the_robot_stands_on_a_ground_before_a_grey_sky_and_fit_view_frames_it(serve, page):
    from robosim_cli.drawing.viewer_look import BACKGROUND_BOTTOM, BACKGROUND_TOP

    viewer = serve(PAPER_ROBOT)
    viewer.wait_until_served()
    page.goto(viewer.url + NO_CAMERA)
    row(page, "arm1 (deg)").wait_for()
    framed = settled(page, drawn)  # the camera the page starts with frames the robot
    # the background is neither white nor black: white and black parts both stand out
    top, bottom = np.median(framed[2], axis=0), np.median(framed[-2], axis=0)  # lines aside
    for shown, wanted in ((top, BACKGROUND_TOP), (bottom, BACKGROUND_BOTTOM)):
        assert np.abs(shown - np.array(wanted)).max() <= 24, (shown, wanted)
    # the ground: its lines (and the robot's shadow on it) darker than the sky, in the
    # lower half of the picture beside the robot
    lower = framed[framed.shape[0] // 2 :, : framed.shape[1] // 4]
    assert (lower.max(axis=2) < min(BACKGROUND_BOTTOM) - 20).mean() > 0.0005  # thin lines
    # from far away the robot is small; "Fit view" frames it again, as large as at the start
    page.goto(viewer.url + FAR_CAMERA)
    row(page, "arm1 (deg)").wait_for()
    far = settled(page, lambda now: changed(now, framed) > 0.01)
    covered = len(robot_pixels(framed))  # how much of the picture the robot (and grid) take
    assert len(robot_pixels(far)) < 0.5 * covered
    page.get_by_role("button", name="Fit view").click()
    picture_changes(page, far)
    settled(page, lambda now: drawn(now) and len(robot_pixels(now)) > 0.7 * covered)


ODD_LIMITS = """(r (a-kind-of (box0)) (width 1) (length 1) (height 0.2) (children (a)))
(a (parents (r)) (a-kind-of (box0)) (width 0.2) (length 0.2) (height 2)
  (translation (0 0 0.2)) (limits (-166.003062 30.00007)))
"""


def test_slider_ends_and_values_read_rounded_where_the_pose_text_is_exact(serve, page, tmp_path):
    program = tmp_path / "odd.lsp"
    program.write_text(ODD_LIMITS, encoding="utf-8")
    viewer = serve(program)
    viewer.wait_until_served()
    page.goto(viewer.url + NO_CAMERA)
    slider = row(page, "a (deg)")
    thumb = slider.get_by_role("slider")
    thumb.wait_for()
    assert (thumb.get_attribute("aria-valuemin"), thumb.get_attribute("aria-valuemax")) == (
        "-166",
        "30",
    )
    ends = slider.locator(".mantine-Slider-markLabel").all_inner_texts()
    assert ends == ["-166", "30"]  # not -166.003062, 30.00007
    for _ in range(3):  # Random pose: on the slider's 0.1 deg step, as the slider shows it
        before = pose_field(page).input_value()
        page.get_by_role("button", name="Random pose").click()
        expect_value(pose_field(page), lambda text, before=before: text != before)
        value = pose_values(pose_field(page).input_value())["a"]
        assert len(value.partition(".")[2]) <= 1 and -166.003062 <= float(value) <= 30.00007
        assert float(slider.get_by_role("textbox").input_value()) == float(value)
    robosim("fk", str(program), "-j", f"a={value}")  # the Pose text reads back in fk
    # Letters typed into the number field are refused where they are typed, and said.
    field = slider.get_by_role("textbox")
    shown = field.input_value()
    field.click()
    field.press("End")
    field.press_sequentially("abc")
    page.get_by_role("alert").filter(has_text="is not part of a number").wait_for()
    assert field.input_value() == shown
    # A field emptied and left gets its value back, and says so.
    field.press("Control+a")
    field.press("Backspace")
    page.get_by_role("button", name="Home pose").focus()
    page.get_by_role("alert").filter(has_text="an empty field is not a number").wait_for()
    expect_value(field, shown)
    assert pose_values(pose_field(page).input_value())["a"] == value  # the pose unchanged


def test_warnings_reach_the_page_view_options_stay_and_messages_wrap(serve, page, tmp_path):
    program = tmp_path / "paper_robot.lsp"
    shutil.copy(ROOT / PAPER_ROBOT, program)
    text = program.read_text(encoding="utf-8")
    viewer = serve(program)
    original = open_viewer(page, viewer)
    frames = row(page, "Link frames").locator("input")
    frames.check()
    with_frames = settled(page, lambda now: changed(now, original) > 0.0002)

    # A misspelt slot: the warning as check prints it shows in the page, and the
    # view options stay as they were (the frames are still drawn).
    misspelt = text.replace("(arm2\n", "(arm2 (rotatx 5)\n", 1)
    program.write_text(misspelt, encoding="utf-8")
    check = robosim("check", str(program))
    warning = [line for line in check.stderr.splitlines() if ": warning:" in line]
    assert "rotatx" in warning[0]
    message = page.locator("pre").filter(has_text=warning[0])
    message.wait_for()
    assert page.locator("strong").get_by_text("warning", exact=True).count() == 1
    assert frames.is_checked()
    settled(page, lambda now: changed(now, with_frames) < 0.001)

    # A long error: wrapped in the panel, no explanation cut off, no sideways scroll
    long_line = "(arm2 (" + " ".join(["width"] * 30) + "\n"
    program.write_text(misspelt.replace("(arm2 (rotatx 5)\n", long_line, 1), encoding="utf-8")
    error = page.locator("pre").filter(has_text=f"{program}:")
    error.wait_for()
    assert error.evaluate("e => e.scrollWidth <= e.clientWidth + 1")
    program.write_text(text, encoding="utf-8")
    error.wait_for(state="detached")
    page.locator("pre").filter(has_text="rotatx").wait_for(state="detached")  # warning gone

    # The slot table of a picked link wraps too; a wider panel is a choice away.
    row(page, "Link").get_by_role("combobox").click()
    page.get_by_role("option", name="arm3", exact=True).click()
    table = page.locator("pre").filter(has_text="arm3  (")
    table.wait_for()
    assert table.evaluate("e => e.scrollWidth <= e.clientWidth + 1")
    button = page.get_by_role("button", name="Home pose")
    narrow = button.bounding_box()["width"]
    row(page, "Panel width").get_by_role("combobox").click()
    page.get_by_role("option", name="large", exact=True).click()
    wait_until(lambda: button.bounding_box()["width"] > narrow * 1.1, "the panel widening", CEILING)
