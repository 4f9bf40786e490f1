"""The results table (results v1): long form, one row per run × metric, stored as Parquet.

Columns, in order: results_version, setup_id, setup_hash, sweep_id, terrain, fleet_size,
explorer, merger, algorithm, run_id, run_index, seed, status, metric, metric_version, value,
unit, censored (see ``spec/v1/results.md``).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from mrscore import _arrow
from mrscore._atomic import atomic_file
from mrscore.errors import ScoringError, SpecError, SpecVersionError, problem
from mrscore.spec.scorecard import ScoreCard
from mrscore.spec.setup import Setup

RESULTS_VERSION = 1

RESULTS_SCHEMA = pa.schema(
    [
        pa.field("results_version", pa.int64(), nullable=False),
        pa.field("setup_id", pa.string(), nullable=False),
        pa.field("setup_hash", pa.string(), nullable=False),
        pa.field("sweep_id", pa.string()),
        pa.field("terrain", pa.string(), nullable=False),
        pa.field("fleet_size", pa.int64(), nullable=False),
        pa.field("explorer", pa.string()),
        pa.field("merger", pa.string()),
        pa.field("algorithm", pa.string(), nullable=False),
        pa.field("run_id", pa.string(), nullable=False),
        pa.field("run_index", pa.int64()),
        pa.field("seed", pa.int64()),
        pa.field("status", pa.string(), nullable=False),
        pa.field("metric", pa.string(), nullable=False),
        pa.field("metric_version", pa.int64(), nullable=False),
        pa.field("value", pa.float64()),
        pa.field("unit", pa.string(), nullable=False),
        pa.field("censored", pa.bool_(), nullable=False),
    ],
    metadata={"mrscore.kind": "results", "mrscore.results_version": str(RESULTS_VERSION)},
)
COLUMNS = tuple(RESULTS_SCHEMA.names)

_VERSION_SUFFIX = re.compile(r"-v[0-9]+$")


def terrain_of(setup: Setup) -> str:
    """The terrain label: ``labels["terrain"]``, else the id's name without ``-vN``
    (``paper2015/maze-v1`` → ``maze``)."""
    label = setup.labels.get("terrain")
    if label:
        return label
    return _VERSION_SUFFIX.sub("", setup.id.split("/", 1)[-1])


def algorithm_name(algorithm: Mapping[str, str | None]) -> str:
    """The display name: the explicit name, else ``explorer+merger``."""
    name = algorithm.get("name")
    if name:
        return name
    parts = [p for p in (algorithm.get("explorer"), algorithm.get("merger")) if p]
    return "+".join(parts) if parts else "unknown"


def scorecards_to_table(
    cards: Iterable[ScoreCard],
    setups: Iterable[Setup] | Mapping[str, Setup],
    *,
    sweep_id: str | None = None,
) -> pa.Table:
    """The results table of ``cards``, one row per card × metric, in card order.

    Args:
        cards: ScoreCards.
        setups: the setups the cards were scored against (a mapping by id, or any iterable).
        sweep_id: recorded in every row; default each setup's ``labels["sweep_id"]`` if any.

    Raises:
        ScoringError: a card's setup is not among ``setups``.
    """
    by_id = dict(setups) if isinstance(setups, Mapping) else {s.id: s for s in setups}
    cols: dict[str, list[Any]] = {c: [] for c in COLUMNS}
    for card in cards:
        setup = by_id.get(card.setup_id)
        if setup is None:
            raise ScoringError(
                problem(
                    f"scorecard of run {card.run_id!r}",
                    "setup_id",
                    card.setup_id,
                    "no such setup was given",
                    "pass the setups the cards were scored against",
                )
            )
        row = {
            "results_version": RESULTS_VERSION,
            "setup_id": card.setup_id,
            "setup_hash": card.setup_hash,
            "sweep_id": sweep_id if sweep_id is not None else setup.labels.get("sweep_id"),
            "terrain": terrain_of(setup),
            "fleet_size": setup.fleet.size,
            "explorer": card.algorithm.get("explorer"),
            "merger": card.algorithm.get("merger"),
            "algorithm": algorithm_name(card.algorithm),
            "run_id": card.run_id,
            "run_index": card.run_index,
            "seed": card.seed,
            "status": card.status,
        }
        for key, mv in card.metrics.items():
            for c, v in row.items():
                cols[c].append(v)
            cols["metric"].append(key)
            cols["metric_version"].append(mv.version)
            cols["value"].append(mv.value)
            cols["unit"].append(mv.unit)
            cols["censored"].append(bool(mv.provenance.get("censored", False)))
    return _arrow.table(cols, RESULTS_SCHEMA)


def _atomic_write(table: pa.Table, path: Path) -> None:
    with atomic_file(path) as tmp:
        pq.write_table(table, tmp, compression="zstd")


def write_results(table: pa.Table, path: Path) -> Path:
    """Write a results table to ``path`` (Parquet) atomically; returns the path.

    Raises:
        SpecError: the table does not have the results v1 columns.
    """
    path = Path(path)
    _atomic_write(_conform(table, "<table>"), path)
    return path


def _conform(table: pa.Table, where: str) -> pa.Table:
    names = table.schema.names
    if tuple(names) != COLUMNS:
        missing = [c for c in COLUMNS if c not in names]
        extra = [c for c in names if c not in COLUMNS]
        what = (
            f"missing column {missing[0]!r}"
            if missing
            else f"unexpected column {extra[0]!r}"
            if extra
            else "columns are out of order"
        )
        raise SpecError(
            problem(where, "columns", None, what, f"results v1 columns: {', '.join(COLUMNS)}")
        )
    if table.schema.equals(RESULTS_SCHEMA):
        return table  # a cast, even to the same schema, imports pyarrow.compute (about 0.05 s)
    try:
        return table.cast(RESULTS_SCHEMA)
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError, ValueError) as exc:
        first = str(exc).splitlines()[0]
        raise SpecError(problem(where, "columns", None, f"has the wrong types ({first})")) from None


def read_results(path: Path) -> pa.Table:
    """Read and validate a results table.

    Raises:
        SpecError: missing or unreadable file, or columns that are not results v1.
        SpecVersionError: rows of a newer or unknown ``results_version``.
    """
    path = Path(path)
    if not path.is_file():
        raise SpecError(
            problem(path, None, None, "does not exist", "give the path of a results.parquet")
        )
    try:
        with pq.ParquetFile(path) as file:  # read_table imports pyarrow.dataset (0.05 s)
            table = file.read()
    except (OSError, pa.ArrowException):
        raise SpecError(problem(path, None, None, "is not a readable Parquet file")) from None
    if "results_version" in table.schema.names and table.num_rows:
        versions = set(table.column("results_version").to_pylist())
        bad = sorted(v for v in versions if v != RESULTS_VERSION and v is not None)
        if bad:
            newer = bad[-1] > RESULTS_VERSION
            raise SpecVersionError(
                problem(
                    path,
                    "results_version",
                    bad[-1],
                    f"is {'newer than' if newer else 'not'} the results version this mrscore "
                    f"reads ({RESULTS_VERSION})",
                    "upgrade mrscore: pip install --upgrade mrscore"
                    if newer
                    else "rewrite the table",
                )
            )
    return _conform(table.replace_schema_metadata(None), str(path))


def append_results(
    path: Path,
    cards: Sequence[ScoreCard],
    setups: Iterable[Setup] | Mapping[str, Setup],
    *,
    sweep_id: str | None = None,
) -> pa.Table:
    """Add the rows of ``cards`` to the table at ``path`` (created if missing), replacing the
    rows of runs already there, and write it back atomically. Returns the new table."""
    path = Path(path)
    new = scorecards_to_table(cards, setups, sweep_id=sweep_id)
    if path.exists():
        old = read_results(path)
        replaced = set(new.column("run_id").to_pylist())
        keep = [r not in replaced for r in old.column("run_id").to_pylist()]
        new = pa.concat_tables([old.filter(_arrow.array(keep, pa.bool_())), new])
    write_results(new, path)
    return new
