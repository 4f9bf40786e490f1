"""Browser fixtures: a real headless Chromium driven by Selenium through Debian's
``chromium-driver``, and the pages under test, built from a tiny real sweep.

Without Chromium or its driver the browser tests are skipped, with the install line; with
``MRSCORE_REQUIRE_BROWSER=1`` in the environment (as CI sets it) they fail instead, so that a
machine that lost its browser cannot pass them silently.
"""

from __future__ import annotations

import os
import shutil
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
from selenium import webdriver
from selenium.common.exceptions import NoAlertPresentException
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.support.ui import WebDriverWait

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "report"))

from report_world import make_sweep  # noqa: E402

EVIL = "<script>alert(1)</script>"

#: Set to 1 where the browser tests must run (CI): a missing Chromium then fails them.
REQUIRE_BROWSER = "MRSCORE_REQUIRE_BROWSER"

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")

#: Only stops a hung test: every wait ends as soon as its condition holds.
HUNG_S = 300.0

#: A folder to save full-page screenshots of the reports into (PNG), when set.
SCREENSHOTS = "MRSCORE_SCREENSHOTS"


@dataclass
class Browser:
    """One headless Chromium with one window, and the problems its pages reported."""

    driver: webdriver.Chrome
    seen: list[str] = field(default_factory=list)

    def open(self, url: str) -> None:
        """Load ``url`` (Selenium returns after the load event) with a fresh problem list."""
        self._take_log()
        self.seen.clear()
        self.driver.get(url)

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page."""
        return self.driver.execute_script(f"return ({expression});")

    def pump_until(self, done: Callable[[], Any]) -> Any:
        """Wait until ``done()`` is truthy and return its value."""
        return WebDriverWait(self.driver, HUNG_S, poll_frequency=0.02).until(lambda _: done())

    def wait_until(self, condition: str) -> Any:
        """Wait until the JavaScript expression ``condition`` is truthy; return its value."""
        return self.pump_until(lambda: self.evaluate(condition))

    def screenshot(self, path: Path, width: int = 1280) -> Path:
        """Save a PNG of the whole current page (the window grown to the page's height)."""
        before = self.driver.get_window_size()
        height = int(self.evaluate("document.documentElement.scrollHeight"))
        self.driver.set_window_size(width, max(height, 600))
        path.parent.mkdir(parents=True, exist_ok=True)
        self.driver.save_screenshot(str(path))
        self.driver.set_window_size(before["width"], before["height"])
        return path

    def _take_log(self) -> None:
        # The browser log holds console errors and warnings, uncaught exceptions and
        # refusals by the page policy; reading it empties it, so keep what was read.
        for entry in self.driver.get_log("browser"):  # type: ignore[no-untyped-call]
            if entry["level"] in ("SEVERE", "WARNING"):
                self.seen.append(f"{entry['source']}: {entry['message']}")

    def problems(self) -> list[str]:
        """Console errors and warnings, uncaught exceptions, policy refusals and an open
        dialog (alert, which is then dismissed) of the current page so far."""
        try:
            alert = self.driver.switch_to.alert
        except NoAlertPresentException:
            pass
        else:
            self.seen.append(f"dialog: {alert.text}")
            alert.dismiss()
        self._take_log()
        return list(self.seen)


@dataclass(frozen=True)
class Pages:
    sweep_report: Path
    run_report: Path
    site_index: Path
    evil_submission: Path
    setup_report: Path


@pytest.fixture(scope="session")
def pages(tmp_path_factory: pytest.TempPathFactory) -> Pages:
    from mrscore.leaderboard.bundle import BundleMetadata, pack
    from mrscore.leaderboard.site import build_site
    from mrscore.report import build_report

    tmp = tmp_path_factory.mktemp("pages")
    sweep = make_sweep(tmp, terrains=("maze", "room"), runs=1)
    sweep_report = build_report(
        sweep.out, tmp / "sweep-report", registry=sweep.registry, run_pages=True
    )
    run_dir = sorted((sweep.out / "runs").iterdir())[0]
    run_report = build_report(run_dir, tmp / "run-report", registry=sweep.registry)
    evil = pack(
        sweep.out,
        tmp / "evil.zip",
        BundleMetadata(
            algorithm=EVIL,
            version="1",
            authors=("<b>x</b>",),
            description="<img src=x onerror=alert(2)>",
        ),
        select="frontier+greedy",
    )
    other = pack(
        sweep.out,
        tmp / "other",
        BundleMetadata(algorithm="Other", version="2", authors=("B",)),
        select="frontier+probabilistic",
    )
    index = build_site(
        [evil, other],
        tmp / "site",
        baselines=sweep.out / "results.parquet",
        registry=sweep.registry,
    )
    evil_page = next((index.parent / "submissions").glob("01-*.html"))
    one = make_sweep(tmp / "one", fleets=(2,), runs=3, fail_last=False)
    setup_report = build_report(one.out, tmp / "setup-report", registry=one.registry)
    return Pages(sweep_report, run_report, index, evil_page, setup_report)


@pytest.fixture(scope="session")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Browser]:
    exe = next(filter(None, map(shutil.which, BROWSERS)), None)
    driver_exe = shutil.which("chromedriver")
    if exe is None or driver_exe is None:
        missing = (
            f"no {'Chromium' if exe is None else 'chromedriver'} binary on PATH; install them "
            "with 'apt-get update && apt-get install -y chromium chromium-driver'"
        )
        if os.environ.get(REQUIRE_BROWSER) == "1":
            pytest.fail(f"{REQUIRE_BROWSER}=1 and {missing}", pytrace=False)
        pytest.skip(missing)
    options = webdriver.ChromeOptions()
    options.binary_location = exe
    for arg in (
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-extensions",
        "--mute-audio",
        # Any attempt to reach the network fails: pages must work offline.
        "--host-resolver-rules=MAP * ~NOTFOUND",
        f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}",
    ):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    # Leave an alert open for the test to see (Browser.problems) instead of closing it unseen.
    options.set_capability("unhandledPromptBehavior", "ignore")
    driver = webdriver.Chrome(options=options, service=Service(driver_exe))
    driver.set_script_timeout(HUNG_S)
    yield Browser(driver)
    driver.quit()
