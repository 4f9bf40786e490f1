"""Write the baselines shipped with mrscore from a full sweep of ``mrscore run``.

``python benchmarks/ship_baselines.py SWEEP_DIR`` reads the sweep's ``results.parquet``, keeps
the rows of the paper's five metrics and the collision count (the per-robot distances and the
other diagnostics stay in the sweep) and writes them, in the results format, to
``reference_setups/<family>/baselines.parquet`` for the family of the sweep's setups. The
leaderboard shows these tables as its baseline rows (``mrscore leaderboard build``), and
``tests/stats/test_shipped_baselines.py`` runs a sample of them again and checks the scores.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc

from mrscore.scoring.results import read_results, write_results
from mrscore.spec.scorecard import PAPER_METRICS

KEPT = (*PAPER_METRICS, "collisions")
ROOT = Path(__file__).resolve().parents[1] / "reference_setups"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", type=Path, help="a sweep folder of 'mrscore run'")
    args = parser.parse_args()
    table = read_results(args.sweep / "results.parquet")
    table = table.filter(pc.is_in(table.column("metric"), pa.array(KEPT)))
    families = {s.split("/")[0] for s in table.column("setup_id").to_pylist()}
    if len(families) != 1:
        raise SystemExit(f"{args.sweep}: expected one family of setups, got {sorted(families)}")
    out = ROOT / families.pop() / "baselines.parquet"
    write_results(table, out)
    runs = len(set(table.column("run_id").to_pylist()))
    print(f"{out}: {runs} runs, {table.num_rows} rows, {out.stat().st_size / 1000:.0f} kB")


if __name__ == "__main__":
    main()
