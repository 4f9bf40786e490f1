"""build_report on real run folders, sweeps and results tables; escaping; the CLI."""

from __future__ import annotations

import base64
import hashlib
import re
import shutil
import sys
from html import unescape
from pathlib import Path

import pyarrow as pa
import pytest
from report_world import Sweep
from typer.testing import CliRunner

from mrscore.errors import ReportError
from mrscore.report import build_report, detect_input, to_csv, to_markdown
from mrscore.report.html import page_script
from mrscore.scoring.results import read_results, write_results

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "runner"))
from runner_helpers import HANG_S
from unprivileged import read_only, require_mode_bits, run_unprivileged


@pytest.fixture(scope="module")
def sweep_html(sweep: Sweep, tmp_path_factory: pytest.TempPathFactory) -> str:
    out = build_report(sweep.out, tmp_path_factory.mktemp("rep"), registry=sweep.registry)
    return out.read_text()


def _links(html: str) -> list[str]:
    return re.findall(r'(?:src|href)="([^"]*)"', html)


def test_detect_input(sweep: Sweep, tmp_path: Path) -> None:
    assert detect_input(sweep.out) == "sweep"
    assert detect_input(sweep.out / "results.parquet") == "table"
    assert detect_input(next((sweep.out / "runs").iterdir())) == "run"
    with pytest.raises(ReportError, match="does not exist"):
        detect_input(tmp_path / "nothing")
    with pytest.raises(ReportError, match=r"holds neither results.parquet .* nor runlog.json"):
        detect_input(tmp_path)
    (tmp_path / "x.csv").write_text("a")
    with pytest.raises(ReportError, match="is not a results table"):
        detect_input(tmp_path / "x.csv")


def test_sweep_report_has_the_papers_figures_and_tables(sweep_html: str) -> None:
    html = sweep_html
    for name in (
        "exploration_time",
        "exploration_cost",
        "exploration_efficiency",
        "map_quality",
        "map_completeness",
    ):
        assert f'id="fig-{name}"' in html
    assert html.count("<img ") == 5 + 2  # five metrics, one coverage figure per terrain
    assert "the paper&#39;s figure 4" in html
    for table in ("summary", "significance", "runs"):
        assert f'id="table-{table}"' in html
        assert f'download="{table}.csv"' in html
    assert "mann-whitney-u (two-sided)" in html
    # Self-contained: every link is a data: URI or an anchor.
    assert all(link.startswith(("data:", "#")) for link in _links(html))
    assert "http://" not in html and "https://" not in html


def test_csv_and_markdown_exports_hold_the_table(sweep: Sweep, sweep_html: str) -> None:
    from mrscore.report.sweep import summary_rows

    html = sweep_html
    rows = summary_rows(read_results(sweep.out / "results.parquet").to_pylist(), 0.95)
    uri = re.search(
        r'download="summary.csv" href="data:text/csv;charset=utf-8;base64,([^"]+)"', html
    )
    assert uri is not None
    assert base64.b64decode(uri.group(1)).decode() == to_csv(rows)
    md = re.search(r'<pre id="md-summary">(.*?)</pre>', html, re.S)
    assert md is not None
    assert md.group(1).replace("&amp;", "&").startswith(to_markdown(rows)[:200])


def test_failed_runs_are_counted(sweep_html: str) -> None:
    html = sweep_html
    # make_sweep fails every run of the second algorithm on the largest fleet, 2 terrains x 2.
    assert re.search(r"<dt>failed runs</dt><dd>4</dd>", html)


def test_run_report_shows_map_coverage_and_metrics(sweep: Sweep, tmp_path: Path) -> None:
    run_dir = sorted((sweep.out / "runs").iterdir())[0]
    html = build_report(run_dir, tmp_path, registry=sweep.registry).read_text()
    assert html.count("<img ") == 3
    assert 'id="run-map"' in html and 'id="run-coverage"' in html
    assert 'id="run-distance"' in html
    assert "map-error cells in red (2 cells inside the terrain)" in html
    for metric in (
        "exploration_time",
        "exploration_cost",
        "exploration_efficiency",
        "map_completeness",
        "map_quality",
    ):
        assert f"<td>{metric}</td>" in html
    assert "m2/m" in html


def test_run_report_without_the_setup_says_so(sweep: Sweep, tmp_path: Path) -> None:
    from mrscore.setups.registry import SetupDatabase

    run_dir = sorted((sweep.out / "runs").iterdir())[0]
    html = build_report(run_dir, tmp_path, registry=SetupDatabase(tmp_path / "empty")).read_text()
    assert "ground truth is not available here" in html
    assert html.count("<img ") == 2  # the coverage curve and the distances, no map


def test_results_table_input_and_default_out_dir(sweep: Sweep, tmp_path: Path) -> None:
    table = tmp_path / "t" / "results.parquet"
    table.parent.mkdir()
    table.write_bytes((sweep.out / "results.parquet").read_bytes())
    out = build_report(table, registry=sweep.registry, progress=True)
    assert out == table.parent / "report.html"
    assert 'id="fig-exploration_time"' in out.read_text()


def test_values_of_an_older_definition_are_named(sweep: Sweep, tmp_path: Path) -> None:
    table = read_results(sweep.out / "results.parquet")
    html = build_report(sweep.out / "results.parquet", tmp_path, registry=sweep.registry)
    assert "older metric definition" not in html.read_text()
    versions = table.column("metric_version").to_pylist()
    metrics = table.column("metric").to_pylist()
    old = [1 if m == "map_quality" else v for m, v in zip(metrics, versions, strict=True)]
    i = table.schema.get_field_index("metric_version")
    t = table.set_column(i, "metric_version", pa.array(old, pa.int64()))
    path = write_results(t, tmp_path / "old.parquet")
    n_runs = len(set(table.column("run_id").to_pylist()))
    html = build_report(path, tmp_path / "old", registry=sweep.registry).read_text()
    said = f"{n_runs} values of {n_runs} runs were computed under an older metric definition"
    assert said in html


def test_text_from_results_is_escaped(sweep: Sweep, tmp_path: Path) -> None:
    t = read_results(sweep.out / "results.parquet")
    evil = "<script>alert(1)</script>"
    algos = [evil if a == "frontier+greedy" else a for a in t.column("algorithm").to_pylist()]
    t = t.set_column(t.schema.get_field_index("algorithm"), "algorithm", pa.array(algos))
    path = write_results(t, tmp_path / "evil.parquet")
    html = build_report(path, tmp_path, registry=sweep.registry).read_text()
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert evil not in html
    assert html.count("<script>") == 1


def test_the_policy_allows_exactly_the_pages_script(sweep_html: str) -> None:
    html = sweep_html
    script = re.search(r"<script>(.*?)</script>", html, re.S)
    assert script is not None and script.group(1) == page_script()
    digest = base64.b64encode(hashlib.sha256(script.group(1).encode()).digest()).decode()
    policy = re.search(r'http-equiv="Content-Security-Policy" content="([^"]*)"', html)
    assert policy is not None
    assert f"script-src 'sha256-{digest}'" in unescape(policy.group(1))
    assert "default-src 'none'" in unescape(policy.group(1))


def test_empty_results_table_is_an_error(sweep: Sweep, tmp_path: Path) -> None:
    t = read_results(sweep.out / "results.parquet").slice(0, 0)
    path = write_results(t, tmp_path / "empty.parquet")
    with pytest.raises(ReportError, match="holds no results"):
        build_report(path, tmp_path)


def test_cli_prints_the_report_path(
    sweep: Sweep, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import mrscore.setups.registry as registry_module
    from mrscore.cli import _load_verbs, app

    monkeypatch.setattr(registry_module, "default_registry", lambda: sweep.registry)
    _load_verbs()
    result = CliRunner().invoke(app, ["report", str(sweep.out), "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert result.stdout.strip().endswith("report.html")
    assert (tmp_path / "report.html").is_file()


def test_cli_bad_input_is_one_line(tmp_path: Path) -> None:
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-m", "mrscore", "report", str(tmp_path / "nope")],
        capture_output=True,
        text=True,
        timeout=HANG_S,  # a safety net for a hang; returns as soon as the command ends
    )
    assert proc.returncode == 1
    assert proc.stderr.strip().count("\n") == 0
    assert "does not exist" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.parametrize("where", ["the sweep folder", "a new folder in a read-only one",
                                   "the run pages' folder"])
def test_cli_read_only_output_is_one_line_and_writes_nothing(
    sweep: Sweep, tmp_path: Path, where: str
) -> None:
    copy = tmp_path / "sweep"
    shutil.copytree(sweep.out, copy)
    args = ["report", str(copy)]
    if where == "the sweep folder":
        denied = read_only(copy)  # the report goes next to the results by default
    elif where == "a new folder in a read-only one":
        denied = read_only(tmp_path / "ro")
        args += ["--out", str(denied / "new" / "reports")]
    else:
        denied = read_only(copy / "runs")
        args += ["--run-pages"]
    try:
        require_mode_bits(denied)
        before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
        proc = run_unprivileged([sys.executable, "-m", "mrscore", *args])
        assert proc.returncode == 1
        assert proc.stderr == (
            f"mrscore: error: {denied}: cannot be written (Permission denied); give --out a "
            "folder you can write\n"
        )
        assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
    finally:
        denied.chmod(0o755)


def test_series_sharing_a_name_are_told_apart_by_explorer_and_merger(
    tmp_path: Path,
) -> None:
    from report_world import make_sweep

    from mrscore.report.sweep import algorithms_of, distinct_series

    world = make_sweep(tmp_path / "w", fleets=(1,), runs=1, name="mrscore-sim")
    rows = read_results(world.out / "results.parquet").to_pylist()
    assert algorithms_of(rows) == ["mrscore-sim"]
    assert algorithms_of(distinct_series(rows)) == [
        "mrscore-sim (frontier+greedy)",
        "mrscore-sim (frontier+probabilistic)",
    ]


def test_run_pages_are_linked_from_the_sweep_report(tmp_path: Path) -> None:
    from report_world import make_sweep

    small = make_sweep(tmp_path / "w", fleets=(1,), runs=1)
    out = build_report(small.out, tmp_path, registry=small.registry, run_pages=True)
    pages = sorted((tmp_path / "runs").glob("*.html"))
    assert len(pages) == len(small.cards) == 2
    html = out.read_text()
    for page in pages:
        assert f'<a href="runs/{page.name}">' in html
    run_html = pages[0].read_text()
    assert 'href="../report.html"' in run_html and 'id="run-map"' in run_html


def test_a_run_without_scorecard_is_scored_or_refused(sweep: Sweep, tmp_path: Path) -> None:
    import shutil

    from mrscore.setups.registry import SetupDatabase

    run_dir = tmp_path / "run"
    shutil.copytree(sorted((sweep.out / "runs").iterdir())[0], run_dir)
    (run_dir / "scorecard.json").unlink()
    html = build_report(run_dir, tmp_path / "a", registry=sweep.registry).read_text()
    assert "<td>exploration_time</td>" in html
    with pytest.raises(ReportError, match=r"scorecard.json: is missing and setup 'tiny/"):
        build_report(run_dir, tmp_path / "b", registry=SetupDatabase(tmp_path / "empty"))
