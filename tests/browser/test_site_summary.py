"""The leaderboard's summary in a real headless Chromium: it is the page's first table, and
its terrain and fleet-size filters (the page's own script, under the page's policy) hide the
rows of other terrains and fleet sizes."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import Browser, Pages
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select

pytestmark = pytest.mark.browser

READY = "document.documentElement.dataset.mrscoreReady === '1'"

#: What a visitor sees: per summary row its filter and entry, per ranking table its terrain
#: and the fleet sizes of its rows, only of what is rendered (not hidden).
SEEN = """(() => {
    const shown = e => e.getClientRects().length > 0;
    const summary = Array.from(document.querySelectorAll("#table-summary tbody tr"))
        .filter(shown).map(r => [r.dataset.terrain, r.dataset.fleet, r.cells[1].innerText]);
    const rankings = Array.from(document.querySelectorAll("#rankings details[data-terrain]"))
        .filter(shown).map(d => {
            const t = d.querySelector("table");
            const col = Array.from(t.tHead.rows[0].cells)
                .findIndex(c => c.textContent === "fleet_size");
            const sizes = Array.from(t.tBodies[0].rows).filter(shown)
                .map(r => r.cells[col].textContent.trim());
            return [d.dataset.terrain, Array.from(new Set(sizes)).sort()];
        });
    const empty = shown(document.getElementById("summary-empty"));
    return {summary: summary, rankings: rankings, empty: empty};
})()"""


def _open(browser: Browser, page: Path) -> None:
    browser.open(page.as_uri())
    browser.wait_until(READY)


def _choose(browser: Browser, terrain: str, fleet: str) -> dict[str, object]:
    Select(browser.driver.find_element(By.ID, "filter-terrain")).select_by_value(terrain)
    Select(browser.driver.find_element(By.ID, "filter-fleet")).select_by_value(fleet)
    browser.wait_until(f"document.documentElement.dataset.mrscoreFilter === '{terrain}/{fleet}'")
    seen = browser.evaluate(SEEN)
    assert isinstance(seen, dict)
    return seen


def test_the_summary_is_the_first_table(browser: Browser, pages: Pages) -> None:
    _open(browser, pages.site_index)
    first = browser.evaluate("document.querySelector('table').closest('.table').id")
    assert first == "table-summary"
    heads = browser.evaluate(
        "Array.from(document.querySelector('table').tHead.rows[0].cells).map(c => c.innerText)")
    assert heads[:3] == ["place", "entry", "exploration time"]
    assert "wins" in heads and "setups" in heads
    seen = browser.evaluate(SEEN)
    # Two submissions and two baselines, over every setup: the unfiltered view only.
    assert [s[:2] for s in seen["summary"]] == [["all", "all"]] * 4
    assert seen["rankings"] == [["maze", ["1", "2"]], ["room", ["1", "2"]]]
    assert not seen["empty"]
    md = browser.evaluate("document.getElementById('md-summary').textContent")
    assert md.startswith("| place | entry | exploration_time |")
    assert browser.problems() == []


def test_filters_hide_rows(browser: Browser, pages: Pages) -> None:
    _open(browser, pages.site_index)
    seen = _choose(browser, "room", "all")
    assert [s[:2] for s in seen["summary"]] == [["room", "all"]] * 4
    assert seen["rankings"] == [["room", ["1", "2"]]]  # the maze's tables are hidden
    seen = _choose(browser, "room", "2")
    assert [s[:2] for s in seen["summary"]] == [["room", "2"]] * 4
    assert seen["rankings"] == [["room", ["2"]]]  # rows of one robot are hidden
    # On two robots the second algorithm fails every run: its entries are last.
    assert [s[2] for s in seen["summary"]][2:] == sorted(
        ["Other 2", "baseline: frontier+probabilistic"])
    seen = _choose(browser, "all", "all")
    assert [s[:2] for s in seen["summary"]] == [["all", "all"]] * 4
    assert seen["rankings"] == [["maze", ["1", "2"]], ["room", ["1", "2"]]]
    assert browser.problems() == []
    errors = browser.evaluate("document.documentElement.dataset.mrscoreErrors")
    assert errors == "[]"  # nothing refused by the page's policy
