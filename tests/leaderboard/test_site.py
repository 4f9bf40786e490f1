"""The static site: only verified bundles, rankings of two submissions, baselines as anchors,
bundle text escaped."""

from __future__ import annotations

import os
import shutil
import stat
from pathlib import Path

import pytest
from report_world import Sweep

from mrscore.errors import BundleError
from mrscore.leaderboard.bundle import BundleMetadata, pack
from mrscore.leaderboard.site import build_site, ranking_rows, read_site, slug_of

EVIL = "<script>alert(1)</script>"


@pytest.fixture(scope="module")
def site(sweep: Sweep, tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("site")
    good = pack(
        sweep.out,
        tmp / "greedy.zip",
        BundleMetadata(
            algorithm=EVIL,
            version="1.0",
            authors=("A <b>bold</b>",),
            description="<img src=x onerror=alert(2)>",
        ),
        select="frontier+greedy",
    )
    other = pack(
        sweep.out,
        tmp / "prob",
        BundleMetadata(algorithm="Prob & Co", version="2", authors=("B",)),
        select="frontier+probabilistic",
    )
    bad = tmp / "tampered"
    shutil.copytree(other, bad)
    (bad / "extra.txt").write_text("not listed")
    return build_site(
        [good, other, bad],
        tmp / "out",
        baselines=sweep.out / "results.parquet",
        registry=sweep.registry,
    )


def test_site_is_a_fixed_tree(site: Path) -> None:
    root = site.parent
    files = sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file())
    assert files == [
        "data/rankings.csv",
        "data/results.csv",
        "index.html",
        "site.json",
        "submissions/01-script-alert-1-script-1-0.html",
        "submissions/02-prob-co-2.html",
    ]


def test_only_verified_bundles_are_shown_and_refusals_are_listed(site: Path) -> None:
    info = read_site(site.parent)
    assert [s["label"] for s in info["submissions"]] == [f"{EVIL} 1.0", "Prob & Co 2"]
    assert [r["bundle"] for r in info["refused"]] == ["tampered"]
    assert any("extra.txt" in p for p in info["refused"][0]["problems"])
    html = site.read_text()
    assert "Refused bundles" in html
    assert "extra.txt: is in the bundle but not in the manifest" in html


def test_bundle_text_is_escaped_everywhere(site: Path) -> None:
    for page in [site, *sorted((site.parent / "submissions").iterdir())]:
        html = page.read_text()
        assert EVIL not in html
        assert "<img src=x" not in html and "<b>bold</b>" not in html
        assert html.count("<script>") == 1
    sub = (site.parent / "submissions" / "01-script-alert-1-script-1-0.html").read_text()
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in sub
    assert "&lt;img src=x onerror=alert(2)&gt;" in sub
    assert 'href="../index.html"' in sub


def test_rankings_order_two_submissions_and_baselines(site: Path, sweep: Sweep) -> None:
    html = site.read_text()
    assert 'id="table-rank-0-exploration_time"' in html
    assert "baseline: frontier+greedy" in html
    assert html.count("<img ") == 5
    rows = [
        r
        for r in ranking_rows(_rows(site))
        if r["metric"] == "exploration_time" and r["terrain"] == "room" and r["fleet_size"] == 1
    ]
    # make_sweep: the second algorithm is faster (it explores at 1.3x the speed).
    assert [r["entry"] for r in rows if not r["baseline"]] == ["Prob & Co 2", f"{EVIL} 1.0"]
    assert [r["rank"] for r in rows] == [1, 1, 3, 3]  # each submission ties its baseline
    big = [
        r
        for r in ranking_rows(_rows(site))
        if r["metric"] == "exploration_time"
        and r["terrain"] == "room"
        and r["fleet_size"] == 2
        and not r["baseline"]
    ]
    # On the largest fleet the second algorithm fails every run: ranked last at the timeout.
    assert [r["entry"] for r in big] == [f"{EVIL} 1.0", "Prob & Co 2"]
    assert big[1]["median"] == 100.0 and big[1]["successes"] == 0


def _rows(site: Path) -> list[dict[str, object]]:
    import csv

    with (site.parent / "data" / "results.csv").open() as f:
        rows: list[dict[str, object]] = []
        for r in csv.DictReader(f):
            rows.append(
                {
                    **r,
                    "fleet_size": int(r["fleet_size"]),
                    "value": float(r["value"]) if r["value"] else None,
                    "censored": r["censored"] == "true",
                    "algorithm": r["algorithm"].removeprefix("'"),
                }
            )
    return rows


def test_nothing_to_show_is_an_error(tmp_path: Path, sweep: Sweep) -> None:
    with pytest.raises(BundleError, match="has nothing to show: no bundle passed the check"):
        build_site([tmp_path / "missing.zip"], tmp_path / "out", registry=sweep.registry)


def test_slugs_are_file_name_safe() -> None:
    assert slug_of("../../etc/passwd", 3) == "03-etc-passwd"
    assert slug_of("<<>>", 1) == "01-submission"


def _bundle(sweep: Sweep, tmp: Path, name: str, select: str) -> Path:
    meta = BundleMetadata(algorithm=name, version="1", authors=("X",))
    return pack(sweep.out, tmp / name, meta, select=select)


def _text(page: str) -> str:
    """The visible text of a page, entities decoded."""
    import html
    import re

    return html.unescape(" ".join(re.sub(r"<[^>]+>", " ", page).split()))


def test_the_minimum_of_runs_is_stated(sweep: Sweep, tmp_path: Path) -> None:
    a = _bundle(sweep, tmp_path, "a", "frontier+greedy")
    index = build_site([a], tmp_path / "default", registry=sweep.registry)
    assert read_site(index.parent)["min_runs"] is None
    assert "at least its protocol's number of runs (protocol.runs) of every setup" in _text(
        index.read_text())
    index = build_site([a], tmp_path / "two", registry=sweep.registry, min_runs=2)
    site = read_site(index.parent)
    assert site["min_runs"] == 2
    text = _text(index.read_text())
    assert "at least 2 runs of every setup (a stated minimum, not each setup's protocol)" in text
    assert "enough runs" not in text
    page = next((index.parent / "submissions").glob("*.html")).read_text()
    assert "at least 2 runs of every setup" in _text(page)
    assert "every run with its setup's protocol seed" in _text(page)


def test_a_rebuild_leaves_no_page_of_a_bundle_refused_now(sweep: Sweep, tmp_path: Path) -> None:
    a = _bundle(sweep, tmp_path, "a", "frontier+greedy")
    b = _bundle(sweep, tmp_path, "b", "frontier+probabilistic")
    out = tmp_path / "site"
    build_site([a, b], out, registry=sweep.registry)
    before = sorted(p.name for p in (out / "submissions").iterdir())
    assert before == ["01-a-1.html", "02-b-1.html"]
    (b / "extra.txt").write_text("not listed")  # b is refused from now on
    build_site([a, b], out, registry=sweep.registry)
    assert sorted(p.name for p in (out / "submissions").iterdir()) == ["01-a-1.html"]
    assert [r["bundle"] for r in read_site(out)["refused"]] == ["b"]
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no leftovers
    # Published with the usual permissions of a new folder, not a temporary folder's.
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o777 & ~umask


def test_a_site_never_replaces_another_folder(sweep: Sweep, tmp_path: Path) -> None:
    a = _bundle(sweep, tmp_path, "a", "frontier+greedy")
    home = tmp_path / "home"
    home.mkdir()
    (home / "thesis.tex").write_text("years of work")
    with pytest.raises(BundleError, match=r"home: is a folder that is not a leaderboard site"):
        build_site([a], home, registry=sweep.registry)
    assert [p.name for p in home.iterdir()] == ["thesis.tex"]
    (tmp_path / "file").write_text("x")
    with pytest.raises(BundleError, match=r"file: is not a folder"):
        build_site([a], tmp_path / "file", registry=sweep.registry)
    (tmp_path / "empty").mkdir()
    assert build_site([a], tmp_path / "empty", registry=sweep.registry).is_file()
