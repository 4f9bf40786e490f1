"""mrscore: benchmark setups, a reference simulator and a scorer for multi-robot exploration.

The metrics are those of Yan, Fabresse, Lozenguez and Bouraqadi, "Metrics for Performance
Benchmarking of Multi-robot Exploration" (IROS 2015): exploration time, exploration cost,
exploration efficiency, map completeness and map quality.
"""

from mrscore.errors import MrscoreError

__version__ = "0.1.0"

__all__ = ["MrscoreError", "__version__"]
