"""The figure of docs/reproduction.md: the paper's Fig. 5-7 panels (median exploration time,
cost and map quality against fleet size, per terrain and merger) for two sweeps side by side.

Usage: ``python benchmarks/reproduction_figure.py IDEAL_RESULTS TESTBED_RESULTS --out PNG``
(``results.parquet`` files or sweep folders of ``mrscore run``). Medians over the successful
runs of each setup, as the paper plots them; a setup without a successful run has no point.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from mrscore.scoring.results import read_results
from mrscore.stats.reproduction import runs_of

TERRAINS = ("loop", "cross", "zigzag", "maze")
METRICS = (
    ("exploration_time", "time (s)"),
    ("exploration_cost", "cost (m)"),
    ("map_quality", "map quality"),
)


def _table(path: Path) -> Path:
    return path / "results.parquet" if path.is_dir() else path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("ideal", type=Path)
    parser.add_argument("testbed", type=Path)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    families = (("paper2015", args.ideal), ("paper2015-testbed", args.testbed))
    fig, axes = plt.subplots(
        len(METRICS), len(TERRAINS), figsize=(13, 8), sharex=True, squeeze=False
    )
    styles = {
        ("paper2015", "greedy"): ("tab:red", "-", "s"),
        ("paper2015", "probabilistic"): ("tab:blue", "-", "o"),
        ("paper2015-testbed", "greedy"): ("tab:red", "--", "s"),
        ("paper2015-testbed", "probabilistic"): ("tab:blue", "--", "o"),
    }
    for family, path in families:
        runs = runs_of(read_results(_table(path)))
        for col, terrain in enumerate(TERRAINS):
            for row, (metric, label) in enumerate(METRICS):
                ax = axes[row][col]
                for merger in ("greedy", "probabilistic"):
                    sizes = sorted({r.n for r in runs.values() if r.terrain == terrain})
                    xs, ys = [], []
                    for n in sizes:
                        vals = [
                            r.values[metric]
                            for r in runs.values()
                            if r.terrain == terrain and r.n == n and r.merger == merger
                            and r.success and metric in r.values
                        ]  # fmt: skip
                        if vals:
                            xs.append(n)
                            ys.append(float(np.median(vals)))
                    colour, line, marker = styles[(family, merger)]
                    ax.plot(xs, ys, line, color=colour, marker=marker, markersize=3,
                            linewidth=1, label=f"{family} {merger}")  # fmt: skip
                if row == 0:
                    ax.set_title(terrain)
                if col == 0:
                    ax.set_ylabel(label)
                if row == len(METRICS) - 1:
                    ax.set_xlabel("fleet size")
                ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, frameon=False)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=80)
    print(args.out)


if __name__ == "__main__":
    main()
