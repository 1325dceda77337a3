"""`robosim view --play --workspace` and the drag gizmo in a real browser: the
command runs as a subprocess and headless Debian Chromium, driven by Playwright,
uses the page. The setup (Chromium, its flags, the ceilings, the server and its
teardown) is tests/test_view_browser.py's. Every wait is for a condition, with
one generous ceiling; no test asserts on elapsed time."""

from __future__ import annotations

import re
import time

import pytest
from conftest import wait_until
from test_view_browser import (  # noqa: F401 (browser, page: its fixtures, used by name)
    CEILING,
    PAGE_OPTIONS,
    PAPER_ROBOT,
    ROOT,
    Viewer,
    browser,
    changed,
    drawn,
    free_port,
    page,
    picture,
    picture_changes,
    robosim,
    row,
    settled,
)


@pytest.fixture
def serve_with(tmp_path):
    viewers: list[Viewer] = []

    def _serve(*args: str) -> Viewer:
        viewer = Viewer(PAPER_ROBOT, tmp_path / f"view-{len(viewers)}.log", *args)
        viewers.append(viewer)
        return viewer

    yield _serve
    for viewer in viewers:
        viewer.stop()


def wait_text(tab, pattern: str):
    """The first paragraph whose text matches `pattern` (a regular expression), once
    there is one; fails after CEILING s."""
    found = tab.locator("p").filter(has_text=re.compile(pattern)).first
    found.wait_for(timeout=int(CEILING * 1000))
    return found


def slider_value(tab, label: str) -> float:
    return float(row(tab, label).get_by_role("slider").get_attribute("aria-valuenow"))


def test_playing_a_path_moves_the_robot_and_its_sliders(serve_with, page, tmp_path):  # noqa: F811 (the fixture)
    path = tmp_path / "path.csv"
    robosim("path", str(PAPER_ROBOT), "--frame", "arm4", "--via-joints", "arm1=90", "-o", str(path))
    ws = tmp_path / "ws.ply"
    robosim("workspace", str(PAPER_ROBOT), "--frame", "arm4", "--samples", "5000", "-o", str(ws))
    viewer = serve_with("--play", str(path), "--workspace", str(ws))
    viewer.wait_until_served()
    page.goto(viewer.url + PAGE_OPTIONS)
    row(page, "arm1 (deg)").wait_for()
    wait_text(page, r"colour = the voxel's best manipulability")  # the map's legend
    wait_text(page, r"t = 0\.000 s of 0\.785 s")
    home = settled(page, drawn)
    page.get_by_role("button", name="Play", exact=True).click()
    # playing: the time and arm1's slider move on, and so does the picture
    wait_until(lambda: slider_value(page, "arm1 (deg)") > 0, "arm1's slider moving", CEILING)
    picture_changes(page, home)
    page.get_by_role("button", name="Pause", exact=True).click()
    paused = wait_text(page, r"t = [0-9.]+ s of 0\.785 s").inner_text()
    time.sleep(0.5)
    assert wait_text(page, r"t = [0-9.]+ s of 0\.785 s").inner_text() == paused
    # the workspace map off: the picture changes again
    before = settled(page)
    row(page, "Show the workspace map").locator("input").uncheck()
    settled(page, lambda now: changed(now, before) > 0.002)


def test_the_drag_gizmo_is_drawn_at_the_tool_and_can_be_put_away(serve_with, page):  # noqa: F811 (the fixture)
    viewer = serve_with()
    viewer.wait_until_served()
    page.goto(viewer.url + PAGE_OPTIONS)
    row(page, "arm1 (deg)").wait_for()
    wait_text(page, r"Drag the gizmo: arm4 follows \(position only\)")
    with_gizmo = settled(page, drawn)
    row(page, "Drag frame").get_by_role("combobox").click()
    page.get_by_role("option", name="(none)", exact=True).click()
    wait_text(page, r"Pick a link to drag it")
    without = settled(page, lambda now: changed(now, with_gizmo) > 0.0005)
    row(page, "Drag frame").get_by_role("combobox").click()
    page.get_by_role("option", name="arm2", exact=True).click()
    wait_text(page, r"Drag the gizmo: arm2 follows")
    settled(page, lambda now: changed(now, without) > 0.0005)
    assert picture(page).shape[0] > 0
