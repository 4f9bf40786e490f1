"""Browser fixtures: a real headless Chromium and the pages under test, built from a tiny real
sweep.

Without Chromium the browser tests are skipped, with the install line; with
``MRSCORE_REQUIRE_BROWSER=1`` in the environment (as CI sets it) they fail instead, so that a
machine that lost its browser cannot pass them silently.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "report"))

from cdp import Browser, find_chromium  # noqa: E402
from report_world import make_sweep  # noqa: E402

EVIL = "<script>alert(1)</script>"

#: Set to 1 where the browser tests must run (CI): a missing Chromium then fails them.
REQUIRE_BROWSER = "MRSCORE_REQUIRE_BROWSER"


@dataclass(frozen=True)
class Pages:
    sweep_report: Path
    run_report: Path
    site_index: Path
    evil_submission: Path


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
    return Pages(sweep_report, run_report, index, evil_page)


@pytest.fixture(scope="session")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Browser]:
    exe = find_chromium()
    if exe is None:
        missing = (
            "no Chromium binary on PATH; install it with "
            "'apt-get update && apt-get install -y chromium'"
        )
        if os.environ.get(REQUIRE_BROWSER) == "1":
            pytest.fail(f"{REQUIRE_BROWSER}=1 and {missing}", pytrace=False)
        pytest.skip(missing)
    b = Browser(exe, tmp_path_factory.mktemp("chromium-profile"))
    yield b
    b.close()
