"""The static site: only verified bundles, rankings of two submissions, baselines as anchors,
bundle text escaped."""

from __future__ import annotations

import os
import re
import shutil
import stat
from pathlib import Path
from typing import Any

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


# --- The summary: mean ranks, wins and coverage, counted by hand on a small table. ---

OTHER = ("exploration_cost", "exploration_efficiency", "map_completeness")


def _row(
    setup: str, entry: str, metric: str, value: float | None, run: int = 0
) -> dict[str, object]:
    terrain, fleet = {"s1": ("room", 1), "s2": ("room", 2), "s3": ("maze", 1)}[setup]
    return {"terrain": terrain, "setup_id": setup, "fleet_size": fleet, "algorithm": entry,
            "metric": metric, "value": value, "status": "success", "censored": False,
            "run_id": f"{setup}-{entry}-{run}", "unit": ""}


def _small_table() -> list[dict[str, object]]:
    """Three entries on three setups: Y did not run s3, Z did not run s2; Y ran s2 twice.

    exploration time (lower is better)  s1: X 10, Y 20, Z 10   s2: X 30, Y 20   s3: X 5, Z 7
    map quality (higher is better)      s1: X .9, Y .8, Z .9   s2: X .5, Y .7   s3: X .6, Z .8
    the other three metrics: 1.0 for every entry that ran the setup, except Y's efficiency on
    s1, which has no value.
    """
    time = {("s1", "X"): 10.0, ("s1", "Y"): 20.0, ("s1", "Z"): 10.0, ("s2", "X"): 30.0,
            ("s2", "Y"): 20.0, ("s3", "X"): 5.0, ("s3", "Z"): 7.0}
    quality = {("s1", "X"): 0.9, ("s1", "Y"): 0.8, ("s1", "Z"): 0.9, ("s2", "X"): 0.5,
               ("s2", "Y"): 0.7, ("s3", "X"): 0.6, ("s3", "Z"): 0.8}
    rows = []
    for (setup, entry), t in time.items():
        for run in range(2 if (setup, entry) == ("s2", "Y") else 1):
            rows.append(_row(setup, entry, "exploration_time", t, run))
            rows.append(_row(setup, entry, "map_quality", quality[(setup, entry)], run))
            for metric in OTHER:
                none = (setup, entry, metric) == ("s1", "Y", "exploration_efficiency")
                rows.append(_row(setup, entry, metric, None if none else 1.0, run))
    return rows


def _view(board: dict[str, Any], terrain: str, fleet: str) -> dict[str, dict[str, Any]]:
    views = [v for v in board["views"] if v["terrain"] == terrain and v["fleet_size"] == fleet]
    assert len(views) == 1
    return {r["entry"]: r for r in views[0]["rows"]}


def test_summary_ranks_wins_and_coverage_by_hand() -> None:
    from mrscore.leaderboard.summary import setup_ranks, summary

    rows = _small_table()
    ranks = setup_ranks(rows, ["X", "Y", "Z"])
    # Equal medians share the best place; no value is no rank (placed last by the summary).
    assert ranks[("s1", "exploration_time")] == {"X": 1, "Y": 3, "Z": 1}
    assert ranks[("s2", "exploration_time")] == {"X": 2, "Y": 1, "Z": None}
    assert ranks[("s3", "map_quality")] == {"X": 2, "Y": None, "Z": 1}
    assert ranks[("s1", "exploration_efficiency")] == {"X": 1, "Y": None, "Z": 1}

    board = summary(rows, ["X", "Y", "Z"])
    everything = board["views"][0]
    assert (everything["terrain"], everything["fleet_size"], everything["setups"]) == (
        "all", "all", 3)
    # Best first: mean ranks X 6/5, Z 26/15, Y 31/15 (missing setups at the last place, 3).
    assert [r["entry"] for r in everything["rows"]] == ["X", "Z", "Y"]
    assert [r["place"] for r in everything["rows"]] == [1, 2, 3]
    x, y, z = (_view(board, "all", "all")[e] for e in "XYZ")
    # time: X (1+2+1)/3, Y (3+1+3)/3, Z (1+3+2)/3; quality: X (1+2+2)/3, Y (3+1+3)/3,
    # Z (1+3+1)/3; efficiency: X 1, Y (3+1+3)/3, Z (1+3+1)/3; cost and completeness: X 1,
    # Y (1+1+3)/3, Z (1+3+1)/3.
    assert x["exploration_time"] == 1.3333 and y["exploration_time"] == 2.3333
    assert z["exploration_time"] == 2.0
    assert x["map_quality"] == 1.6667 and y["map_quality"] == 2.3333 and z["map_quality"] == 1.6667
    assert (x["exploration_efficiency"], y["exploration_efficiency"]) == (1.0, 2.3333)
    assert (x["exploration_cost"], y["exploration_cost"], z["map_completeness"]) == (
        1.0, 1.6667, 1.6667)
    assert (x["mean_rank"], y["mean_rank"], z["mean_rank"]) == (1.2, 2.0667, 1.7333)
    # Wins, the (setup, metric) pairs ranked 1: X 5+3+4, Y 2+5+0, Z 5+0+4.
    assert (x["wins"], y["wins"], z["wins"]) == (12, 7, 9)
    # Best overall (lowest sum of the five ranks among those that ran the setup):
    # s1 X=Z=5 < Y=11; s2 Y=5 < X=7; s3 X=Z=6.
    assert (x["best_overall"], y["best_overall"], z["best_overall"]) == (2, 1, 2)
    assert (x["setups_covered"], y["setups_covered"], z["setups_covered"]) == (3, 2, 2)
    assert {r["setups"] for r in everything["rows"]} == {3}
    assert (x["runs"], y["runs"], z["runs"]) == (3, 3, 2)


def test_summary_filters_select_setups() -> None:
    from mrscore.leaderboard.summary import summary

    board = summary(_small_table(), ["X", "Y", "Z"])
    assert board["terrains"] == ["room", "maze"] and board["fleet_sizes"] == [1, 2]
    # Every filter that selects a setup has a view; maze has no fleet of 2.
    assert [(v["terrain"], v["fleet_size"], v["setups"]) for v in board["views"]] == [
        ("all", "all", 3), ("all", "1", 2), ("all", "2", 1), ("room", "all", 2),
        ("room", "1", 1), ("room", "2", 1), ("maze", "all", 1), ("maze", "1", 1)]
    room = _view(board, "room", "all")  # s1 and s2
    assert [room[e]["exploration_time"] for e in "XYZ"] == [1.5, 2.0, 2.0]
    assert [room[e]["setups_covered"] for e in "XYZ"] == [2, 2, 1]
    maze = _view(board, "maze", "all")  # s3 alone: Y did not run it
    assert [maze[e]["map_quality"] for e in "XYZ"] == [2.0, 3.0, 1.0]
    assert [maze[e]["runs"] for e in "XYZ"] == [1, 0, 1]
    assert maze["Y"]["wins"] == 0 and maze["Y"]["best_overall"] == 0


def test_the_summary_is_the_first_table_and_is_in_site_json(site: Path) -> None:
    html = site.read_text()
    assert html.index('id="table-summary"') < html.index("<table") + 200
    assert html.index("<table") < html.index('id="table-submissions"')
    board = read_site(site.parent)["summary"]
    assert [s["setup_id"] for s in board["setups"]] == ["tiny/room-n1-v1", "tiny/room-n2-v1"]
    everything = board["views"][0]
    assert (everything["terrain"], everything["fleet_size"]) == ("all", "all")
    entries = [r["entry"] for r in everything["rows"]]
    assert sorted(entries) == sorted([f"{EVIL} 1.0", "Prob & Co 2", "baseline: frontier+greedy",
                                      "baseline: frontier+probabilistic"])
    by = {r["entry"]: r for r in everything["rows"]}
    # make_sweep: the second algorithm is faster on one robot (rank 1, tied with its baseline)
    # and fails every run on two (rank 3 behind the first algorithm and its baseline).
    assert by["Prob & Co 2"]["exploration_time"] == 2.0
    assert by[f"{EVIL} 1.0"]["exploration_time"] == 2.0  # (3 + 1) / 2
    assert by["Prob & Co 2"]["best_overall"] == 1 and by[f"{EVIL} 1.0"]["best_overall"] == 1
    assert {r["runs"] for r in everything["rows"]} == {4}
    # Each submission ties its baseline (the same runs): they share a place.
    assert [r["place"] for r in everything["rows"]] == [1, 1, 3, 3]
    # Only the unfiltered view's rows are shown before the page's script runs.
    shown = re.findall(r'<tr data-terrain="([^"]+)" data-fleet="([^"]+)">', html)
    assert shown == [("all", "all")] * 4
    assert html.count(' hidden><td class="num"') == 4 * (len(board["views"]) - 1)


def test_baselines_of_two_families_are_ranked_each_in_its_family(
    sweep: Sweep, tmp_path: Path
) -> None:
    """Two families share terrain names but not setups (paper2015/loop and
    paper2015-testbed/loop): a site showing both ranks each terrain within its family and
    gives each family's baselines entries of their own."""
    import pyarrow as pa

    from mrscore.scoring.results import read_results, write_results

    table = read_results(sweep.out / "results.parquet")
    ids = [f"other/{s.split('/', 1)[1]}" for s in table.column("setup_id").to_pylist()]
    other = table.set_column(
        table.schema.get_field_index("setup_id"), "setup_id", pa.array(ids, pa.string())
    )
    write_results(other, tmp_path / "other.parquet")
    site = build_site(
        [],
        tmp_path / "out",
        baselines=[sweep.out / "results.parquet", tmp_path / "other.parquet"],
        registry=sweep.registry,
    )
    rows = _rows(site)
    families = {str(r["setup_id"]).split("/")[0] for r in rows}
    assert len(families) == 2
    assert {str(r["terrain"]).split("/")[0] for r in rows} == families
    for r in rows:
        family = str(r["setup_id"]).split("/")[0]
        assert str(r["algorithm"]).endswith(f" ({family})")
    rankings = ranking_rows(rows)
    cells = {(r["terrain"], r["fleet_size"]) for r in rankings}
    for terrain, fleet in cells:
        entries = {
            str(r["entry"])
            for r in rankings
            if r["terrain"] == terrain and r["fleet_size"] == fleet
        }
        assert {e.rsplit(" (", 1)[1] for e in entries} == {f"{str(terrain).split('/')[0]})"}
    html = site.read_text()
    assert "baseline: frontier+greedy (other)" in html
