"""Reports of one setup (distributions over runs, distances, maps side by side), coverage
curves ending at t_end, and several result folders reported as one."""

from __future__ import annotations

import base64
import json
import re
from html import unescape
from pathlib import Path

import pytest
from report_world import Sweep, make_sweep
from typer.testing import CliRunner

from mrscore.errors import ReportError
from mrscore.report import build_report

PAPER = ("exploration_time", "exploration_cost", "exploration_efficiency", "map_quality",
         "map_completeness")


@pytest.fixture(scope="module")
def one_setup(tmp_path_factory: pytest.TempPathFactory) -> Sweep:
    return make_sweep(tmp_path_factory.mktemp("one"), fleets=(2,), runs=3, fail_last=False)


@pytest.fixture(scope="module")
def one_setup_html(one_setup: Sweep, tmp_path_factory: pytest.TempPathFactory) -> str:
    out = build_report(one_setup.out, tmp_path_factory.mktemp("rep"), registry=one_setup.registry)
    return out.read_text()


def _svg(html: str, key: str) -> str:
    """The SVG text of the figure with id ``key``."""
    m = re.search(rf'<figure id="{re.escape(key)}">\s*<img src="data:image/svg\+xml;base64,'
                  r'([^"]+)"', html)
    assert m is not None, key
    return base64.b64decode(m.group(1)).decode("utf-8")


def test_one_setup_shows_distributions_not_fleet_sizes(one_setup_html: str) -> None:
    html = one_setup_html
    assert "<h2>Metrics over the runs</h2>" in html
    assert "against fleet size" not in html
    for name in PAPER:
        svg = _svg(html, f"fig-{name}")
        # One box per algorithm (two in this sweep), each carrying its series' id.
        assert sorted(re.findall(r'id="(box-\d+)"', svg)) == ["box-0", "box-1"]
    assert "over the runs (frontier+greedy: 3, frontier+probabilistic: 3)" in html


def test_one_setup_has_distance_bars_from_the_robot_distances(
    one_setup: Sweep, one_setup_html: str
) -> None:
    svg = _svg(one_setup_html, "fig-robot-distance")
    # Two robots x two algorithms, by the run folders' own scorecards.
    robots = {name.split("/", 1)[1] for card in one_setup.cards for name in card.metrics
              if name.startswith("robot_distance/")}
    assert robots == {"robot_0", "robot_1"}
    assert len(re.findall(r'id="bar-0"', svg)) == 2
    assert len(re.findall(r'id="bar-1"', svg)) == 2


def test_one_setup_shows_the_final_maps_side_by_side(one_setup_html: str) -> None:
    html = one_setup_html
    assert 'id="fig-maps"' in html and '<a href="#maps">Maps</a>' in html
    # The median run by map quality of each algorithm is named in the caption.
    caption = re.search(r'<figure id="fig-maps">.*?<figcaption>(.*?)</figcaption>', html, re.S)
    assert caption is not None
    assert "frontier+greedy: " in caption.group(1)
    assert "frontier+probabilistic: " in caption.group(1)


def test_the_median_run_by_map_quality_is_drawn(one_setup: Sweep) -> None:
    from mrscore.report.build import _representative_runs
    from mrscore.report.sweep import distinct_series
    from mrscore.scoring.results import read_results

    rows = distinct_series(read_results(one_setup.out / "results.parquet").to_pylist())
    chosen = _representative_runs(rows, ["frontier+greedy"])
    cards = [c for c in one_setup.cards if c.algorithm["merger"] == "greedy"]
    ranked = sorted(cards, key=lambda c: c.metrics["map_quality"].value or 0.0)
    assert chosen == {"frontier+greedy": ranked[1].run_id}


def test_coverage_curves_end_at_each_runs_t_end(one_setup: Sweep) -> None:
    from mrscore.report.figures import clip_curve, coverage_figure

    for card in one_setup.cards:
        # t0 and t_end as the scorer wrote them into the run's scorecard file.
        run_dir = one_setup.out / "runs" / card.run_id
        end = json.loads((run_dir / "scorecard.json").read_text())["run_end"]
        t_span = end["t_end_s"] - end["t0_s"]
        curve = clip_curve(card.coverage_curve, t_span)
        fig = coverage_figure({"a": [curve]})
        (line,) = fig.axes[0].get_lines()
        assert float(line.get_xdata()[-1]) == pytest.approx(t_span)  # type: ignore[index]


def test_a_sweep_keeps_the_fleet_size_figures(sweep: Sweep, tmp_path: Path) -> None:
    html = build_report(sweep.out, tmp_path, registry=sweep.registry).read_text()
    assert "<h2>Metrics against fleet size</h2>" in html
    assert 'id="fig-maps"' not in html and 'id="fig-robot-distance"' not in html
    text = unescape(html)
    assert "ends at the run's t_end" in text and "median over the series' runs" in text


def test_several_result_folders_make_one_report(tmp_path: Path) -> None:
    first = make_sweep(tmp_path / "a", algorithms=(("frontier", "greedy"),), fleets=(2,))
    second = make_sweep(tmp_path / "b", algorithms=(("nearest", "greedy"),), fleets=(2,))
    out = build_report([first.out, second.out / "results.parquet"], tmp_path / "both",
                       registry=first.registry)
    html = out.read_text()
    assert "<dt>results combined</dt><dd>2</dd>" in html
    assert "<dt>runs</dt><dd>4</dd>" in html
    assert "<dt>algorithms</dt><dd>frontier+greedy, nearest+greedy</dd>" in html
    assert sorted(re.findall(r'id="(box-\d+)"', _svg(html, "fig-exploration_time"))) == [
        "box-0", "box-1"]


def test_several_results_refuse_a_run_seen_twice_a_run_folder_and_no_out(tmp_path: Path) -> None:
    world = make_sweep(tmp_path / "a", algorithms=(("frontier", "greedy"),), fleets=(1,),
                       runs=1)
    copy = tmp_path / "copy.parquet"
    copy.write_bytes((world.out / "results.parquet").read_bytes())
    with pytest.raises(ReportError, match=r"holds run '.*', which .* holds too"):
        build_report([world.out, copy], tmp_path / "o", registry=world.registry)
    run_dir = next((world.out / "runs").iterdir())
    with pytest.raises(ReportError, match="is a run folder, which is reported alone"):
        build_report([world.out, run_dir], tmp_path / "o", registry=world.registry)
    with pytest.raises(ReportError, match="give --out the folder"):
        build_report([world.out, copy], registry=world.registry)
    assert not (tmp_path / "o").exists()


def test_cli_takes_several_results(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import subprocess
    import sys

    import mrscore.setups.registry as registry_module
    from mrscore.cli import _load_verbs, app

    first = make_sweep(tmp_path / "a", algorithms=(("frontier", "greedy"),), fleets=(1,),
                       runs=1)
    second = make_sweep(tmp_path / "b", algorithms=(("nearest", "greedy"),), fleets=(1,),
                        runs=1)
    bad = subprocess.run(
        [sys.executable, "-m", "mrscore", "report", str(first.out), str(second.out)],
        capture_output=True, text=True, timeout=300,  # a safety net for a hang only
    )
    assert bad.returncode == 1
    assert bad.stderr.strip().count("\n") == 0 and "give --out" in bad.stderr
    assert "Traceback" not in bad.stderr
    monkeypatch.setattr(registry_module, "default_registry", lambda: first.registry)
    _load_verbs()
    ok = CliRunner().invoke(app, ["report", str(first.out), str(second.out),
                                  "--out", str(tmp_path / "r")])
    assert ok.exit_code == 0, ok.output
    assert Path(ok.stdout.strip()) == tmp_path / "r" / "report.html"
    assert "<dt>results combined</dt><dd>2</dd>" in (tmp_path / "r" / "report.html").read_text()
