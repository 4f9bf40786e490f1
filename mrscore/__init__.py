"""mrscore: benchmark setups, a reference simulator and a scorer for multi-robot exploration.

The metrics are those of Yan, Fabresse, Laval and Bouraqadi, "Metrics for Performance
Benchmarking of Multi-robot Exploration" (IROS 2015): exploration time, exploration cost,
exploration efficiency, map completeness and map quality.

The public API (``docs/api.md``); every name is imported on first use::

    import mrscore

    setup = mrscore.load_setup("paper2015/maze-n4-v1")     # an id or a setup file
    runlog = mrscore.simulate(setup, seed=setup.protocol.seed_for(0))
    card = mrscore.score_run(runlog, setup)                 # the five metrics and the extras
    card = mrscore.score_files(setup, trajectories=[("robot_0", "robot_0.tum")]).card
"""

import lazy_loader

from mrscore.errors import MrscoreError

__version__ = "0.1.0"

__getattr__, __dir__, _ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "setups.registry": ["load_setup"],
        "sim": ["simulate", "register_explorer", "register_merger", "explorers", "mergers"],
        "sim.explorers": ["Explorer"],
        "sim.mergers": ["Merger"],
        "scoring.score": ["score_run", "read_scorecard", "write_scorecard"],
        "scoring.foreign": ["score_files"],
        "metrics.registry": ["metric"],
        "metrics.catalog": ["registered_metrics"],
        "runlog.io": ["read_runlog", "write_runlog"],
        "runlog.model": ["RunLog"],
        "spec.setup": ["Setup"],
        "spec.scorecard": ["ScoreCard"],
        "registry": ["Registry"],
    },
)

__all__ = [
    "Explorer",
    "Merger",
    "MrscoreError",
    "Registry",
    "RunLog",
    "ScoreCard",
    "Setup",
    "__version__",
    "explorers",
    "load_setup",
    "mergers",
    "metric",
    "read_runlog",
    "read_scorecard",
    "register_explorer",
    "register_merger",
    "registered_metrics",
    "score_files",
    "score_run",
    "simulate",
    "write_runlog",
    "write_scorecard",
]
