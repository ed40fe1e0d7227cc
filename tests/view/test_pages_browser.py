"""The pages in a real browser: headless Chromium opens them from file://; no console
errors, nothing fetched, the 3-D canvas is drawn, the time slider moves the mechanism, and
every plot renders. Screenshots go to the test's tmp folder."""
from __future__ import annotations

import numpy as np
import pytest

import grmtool
from test_view_cli import PAPER, REACH, ROOT, SIZED, every_nth, ok, reported
from view_browser import OpenPage, browser, foreign_requests, need_browser, non_background_share

pytestmark = [pytest.mark.browser, pytest.mark.slow]
SPUR = ROOT / "mechanisms" / "spur-1dof.yaml"
SPUR_TRAJ = ROOT / "mechanisms" / "spur-1dof-swing.csv"


@pytest.fixture(scope="module")
def chromium():
    need_browser()
    with browser() as b:
        yield b


def _canvas(pg: OpenPage, div: str) -> np.ndarray:
    return pg.shot(f"#{div} .gl-container canvas")


def test_view_page_draws_and_its_slider_moves_the_mechanism(chromium, tmp_path):
    traj = every_nth(REACH, tmp_path, 20)
    page = tmp_path / "view.html"
    ok("view", PAPER, traj, "--out", page, "--frames", "20")
    pg = OpenPage(chromium, page)
    assert pg.errors == []
    assert foreign_requests(pg.requests) == []
    before = _canvas(pg, "view3d")
    assert non_background_share(before) > 0.02            # the mechanism is drawn
    pg.page.screenshot(path=str(tmp_path / "view-start.png"))
    rail = pg.page.locator("#view3d .slider-rail-rect").first.bounding_box()
    pg.page.mouse.click(rail["x"] + rail["width"] - 2, rail["y"] + rail["height"] / 2)
    pg.page.wait_for_function("document.querySelector('#view3d').layout.sliders[0].active > 10",
                              timeout=20_000)
    pg.page.wait_for_timeout(800)
    after = _canvas(pg, "view3d")
    pg.page.screenshot(path=str(tmp_path / "view-end.png"))
    assert before.shape == after.shape
    assert np.mean(np.any(before != after, axis=-1)) > 0.002   # the picture changed
    # the frames button shows the link frames (three traces become visible)
    def frames_visible():
        return pg.page.evaluate("document.querySelector('#view3d')._fullData.filter(t =>"
                                " t.name.startsWith('frames ') && t.visible === true).length")
    assert frames_visible() == 0
    pg.page.locator("#view3d .updatemenu-button").filter(has_text="show link frames").first.click()
    pg.page.wait_for_timeout(300)
    pg.page.screenshot(path=str(tmp_path / "view-frames.png"))
    assert frames_visible() == 3
    pg.page.locator("#view3d .updatemenu-button").filter(has_text="hide link frames").first.click()
    pg.page.wait_for_timeout(300)
    assert frames_visible() == 0
    assert pg.errors == []


def _assert_every_plot_rendered(pg: OpenPage) -> None:
    counts = pg.page.evaluate("""() => Array.from(document.querySelectorAll('.plot')).map(d => [
        d.id, (d._fullData || []).length,
        d.querySelectorAll('.scatterlayer .trace path.js-line').length,
        d.querySelectorAll('.gl-container canvas').length])""")
    assert counts, "no plots on the page"
    for div, traces, lines, canvases in counts:
        assert traces > 0, div
        assert lines > 0 or canvases > 0, f"{div} drew nothing"


def test_analysis_page_renders_every_plot(chromium, tmp_path):
    traj = every_nth(SPUR_TRAJ, tmp_path, 20)
    ok("analyze", SPUR, traj, "--out", tmp_path / "a")
    pg = OpenPage(chromium, tmp_path / "a" / "analysis.html")
    assert pg.errors == []
    assert foreign_requests(pg.requests) == []
    mech = grmtool.load_mechanism(SPUR)
    assert pg.plots == mech.n_actuators + mech.gears.count + mech.n_joints + 1   # and the 3-D view
    _assert_every_plot_rendered(pg)
    first = pg.page.locator("#plot1")
    first.screenshot(path=str(tmp_path / "motor.png"))
    # hover shows the value with its unit
    box = first.locator(".nsewdrag").first.bounding_box()
    pg.page.mouse.move(box["x"] + box["width"] * 0.45, box["y"] + box["height"] * 0.1)
    pg.page.wait_for_timeout(300)
    hover = pg.page.locator("#plot1 .hoverlayer").text_content()
    assert "N m" in hover
    assert non_background_share(_canvas(pg, f"plot{pg.plots}")) > 0.02


def test_report_page_renders_every_plot(chromium, tmp_path):
    traj = every_nth(REACH, tmp_path, 20)
    reported("report", SIZED, traj, "--out", tmp_path / "r")
    pg = OpenPage(chromium, tmp_path / "r" / "report.html")
    assert pg.errors == []
    assert foreign_requests(pg.requests) == []
    assert pg.plots == 4 + 7 + 3 * 2 + 1               # gears, bearings, motors (2 each), 3-D
    _assert_every_plot_rendered(pg)
    pg.page.locator(".verdict").screenshot(path=str(tmp_path / "verdict.png"))


def test_report_page_with_reducers(chromium, tmp_path):
    """The shipped reducer arm: the report page shows the reducers' section and table,
    every plot renders, no console errors."""
    arm = ROOT / "mechanisms" / "reducer-arm-sized.yaml"
    traj = every_nth(ROOT / "mechanisms" / "reducer-arm-pick.csv", tmp_path, 10)
    reported("report", arm, traj, "--out", tmp_path / "r")
    pg = OpenPage(chromium, tmp_path / "r" / "report.html")
    assert pg.errors == []
    assert foreign_requests(pg.requests) == []
    assert pg.page.locator("h2#reducers").count() == 1
    text = pg.page.locator("body").inner_text()
    for name in ("waist_rv", "shoulder_hd", "elbow_hd"):
        assert f"reducer {name}" in text
    _assert_every_plot_rendered(pg)
