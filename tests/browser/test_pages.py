"""Reports and the leaderboard site in a real headless Chromium: every figure and table
renders, scripts run without a console error, nothing is fetched, bundle text stays text."""

from __future__ import annotations

import json
import os
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest
from conftest import EVIL, SCREENSHOTS, Browser, Pages

pytestmark = pytest.mark.browser


#: Set by the pages' script once every image has loaded (or failed).
READY = "document.documentElement.dataset.mrscoreReady === '1'"


def _open(browser: Browser, page: Path, *, ready: bool = True) -> None:
    """Load ``page``; with ``ready``, also wait for its script to report it ready."""
    browser.open(page.as_uri())
    if ready:
        browser.wait_until(READY)


def _rendered(browser: Browser) -> dict[str, object]:
    value = browser.evaluate("""(() => {
        const imgs = Array.from(document.images);
        return {
          images: imgs.length,
          loaded: imgs.filter(i => i.complete && i.naturalWidth > 0 && i.width > 50).length,
          tables: document.querySelectorAll("table").length,
          rows: document.querySelectorAll("tbody tr").length,
          scripts: document.scripts.length,
          ready: document.documentElement.dataset.mrscoreReady,
          errors: document.documentElement.dataset.mrscoreErrors,
          fetched: performance.getEntriesByType("resource")
                     .map(e => e.name).filter(n => !n.startsWith("data:")),
        };
    })()""")
    assert isinstance(value, dict)
    return value


def _assert_clean(browser: Browser, state: dict[str, object]) -> None:
    assert state["ready"] == "1"
    assert state["errors"] == "[]"
    assert state["fetched"] == []
    assert state["images"] == state["loaded"]
    assert browser.problems() == []


def test_sweep_report_renders(browser: Browser, pages: Pages) -> None:
    _open(browser, pages.sweep_report)
    state = _rendered(browser)
    _assert_clean(browser, state)
    assert state["images"] == 7  # five metrics against fleet size, two coverage figures
    assert state["tables"] == 3  # summary, significance, runs
    assert int(state["rows"]) > 20  # type: ignore[call-overload]
    assert state["scripts"] == 1


def _keep_screenshot(browser: Browser, name: str) -> None:
    folder = os.environ.get(SCREENSHOTS)
    if folder:
        browser.screenshot(Path(folder) / name)


def test_sweep_report_screenshot(browser: Browser, pages: Pages) -> None:
    _open(browser, pages.sweep_report)
    _keep_screenshot(browser, "sweep-report.png")
    heading = browser.evaluate("document.querySelector('#figures h2').textContent")
    assert heading == "Metrics against fleet size"


def test_single_setup_report_renders_its_figures(browser: Browser, pages: Pages) -> None:
    _open(browser, pages.setup_report)
    state = _rendered(browser)
    _assert_clean(browser, state)
    # Five distributions, the distance bars, the maps side by side, one coverage figure.
    assert state["images"] == 8
    ids = browser.evaluate("Array.from(document.querySelectorAll('figure')).map(f => f.id)")
    assert ids == ["fig-exploration_time", "fig-exploration_cost", "fig-exploration_efficiency",
                   "fig-map_quality", "fig-map_completeness", "fig-robot-distance", "fig-maps",
                   "fig-coverage-0"]
    widths = browser.evaluate(
        "Array.from(document.images).map(i => i.naturalWidth > 100 && i.naturalHeight > 100)"
    )
    assert all(widths)
    _keep_screenshot(browser, "single-setup-report.png")


def test_run_pages_of_a_sweep_render_and_link_back(browser: Browser, pages: Pages) -> None:
    _open(browser, pages.sweep_report)
    href = browser.evaluate("document.querySelector('#table-runs tbody a').href")
    assert href.startswith(pages.sweep_report.parent.as_uri() + "/runs/")
    _open(browser, Path(unquote(urlparse(href).path)))
    state = _rendered(browser)
    _assert_clean(browser, state)
    assert state["images"] == 3  # final map, coverage, distance per robot
    back = browser.evaluate("document.querySelector('nav a').href")
    assert back == pages.sweep_report.as_uri()


def test_run_report_renders(browser: Browser, pages: Pages) -> None:
    _open(browser, pages.run_report)
    state = _rendered(browser)
    _assert_clean(browser, state)
    assert state["images"] == 3 and state["tables"] == 1
    alts = browser.evaluate("Array.from(document.images).map(i => i.alt)")
    assert any("final map" in a for a in alts)


def test_site_renders_and_bundle_text_stays_text(browser: Browser, pages: Pages) -> None:
    for page in (pages.site_index, pages.evil_submission):
        _open(browser, page)
        state = _rendered(browser)
        _assert_clean(browser, state)
        assert state["scripts"] == 1  # only the page's own script
        text = browser.evaluate("document.body.innerText")
        assert EVIL in text  # shown literally, as text
        assert browser.evaluate("document.querySelectorAll('b, img[src=\"x\"]').length") == 0
    assert "<img src=x onerror=alert(2)>" in browser.evaluate("document.body.innerText")
    _open(browser, pages.site_index)
    assert _rendered(browser)["images"] == 5


def test_submission_page_links_back(browser: Browser, pages: Pages) -> None:
    _open(browser, pages.evil_submission)
    href = browser.evaluate("document.querySelector('nav a').href")
    assert href == pages.site_index.as_uri()


def test_sortable_tables_sort_numerically(browser: Browser, pages: Pages) -> None:
    _open(browser, pages.site_index)
    order = browser.evaluate("""(() => {
        const t = document.querySelector("#table-rank-0-exploration_time table");
        const col = Array.from(t.tHead.rows[0].cells).findIndex(c => c.textContent === "median");
        const values = () => Array.from(t.tBodies[0].rows).map(r => Number(r.cells[col].dataset.v));
        t.tHead.rows[0].cells[col].click();
        const up = values();
        t.tHead.rows[0].cells[col].click();
        return {up: up, down: values()};
    })()""")
    up, down = order["up"], order["down"]
    assert len(up) >= 4
    assert up == sorted(up) and down == sorted(down, reverse=True)
    assert browser.problems() == []


def test_copy_button_copies_the_markdown(browser: Browser, pages: Pages) -> None:
    _open(browser, pages.sweep_report)
    button = "document.querySelector('button.copy[data-target=\"md-summary\"]')"
    label_before = browser.evaluate(f"{button}.textContent")
    browser.evaluate(f"{button}.click()")
    # The label changes once the copy is done (or refused): wait for that change.
    label = browser.wait_until(
        f"{button}.textContent !== {json.dumps(label_before)} && {button}.textContent"
    )
    # Headless Chromium may deny the clipboard; the button then says so instead of failing.
    assert label in ("copied", "select and copy")
    md = browser.evaluate("document.getElementById('md-summary').textContent")
    assert md.startswith("| terrain | fleet_size | algorithm |")
    assert browser.problems() == []


def test_the_checks_see_an_alert_and_a_blocked_script(browser: Browser, tmp_path: Path) -> None:
    """Controls: the same checks fail on a page whose script runs an alert, and the page
    policy blocks a script that reached a page unescaped."""
    from markupsafe import Markup

    from mrscore.report.html import render_page

    plain = tmp_path / "alert.html"
    plain.write_text("<html><body><script>alert(1)</script></body></html>")
    # No page script here: wait for the alert itself, which then counts among the problems.
    _open(browser, plain, ready=False)
    browser.pump_until(lambda: browser.problems())
    assert "dialog: 1" in browser.problems()

    # As if a template had used |safe on bundle text.
    page = render_page("report.html", {
        "title": "t", "subtitle": Markup(EVIL), "version": "0", "source": "s", "facts": [],
        "sweep": None, "runs": [], "back": None,
    })
    injected = tmp_path / "injected.html"
    injected.write_text(page)
    _open(browser, injected)
    # The refusal is reported to the page (an event) and to the browser's log (a message).
    browser.wait_until("(document.documentElement.dataset.mrscoreErrors || '').includes('csp')")
    browser.pump_until(lambda: bool(browser.problems()))
    state = _rendered(browser)
    assert state["scripts"] == 2
    problems = browser.problems()
    assert problems and not any(p.startswith("dialog") for p in problems)
    assert "csp" in str(state["errors"])
