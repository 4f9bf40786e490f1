"""What a single short ``mrscore run`` costs beyond its simulation.

Runs ``mrscore run SETUP --runs 1 --out DIR --no-progress`` in fresh processes (``--repeat``
times, the median printed), then, in fresh processes again, the parts of the same run one
by one: the imports the command needs, the simulation (:func:`mrscore.sim.simulate`, same seed),
writing the RunLog, scoring it and building the report of the run's folder (as ``mrscore run``
writes it, and with the figures that ``mrscore report`` draws), each in a process that has
imported everything already. The simulation is timed twice in the same process: the first call
loads the compiled kernels from numba's on-disk cache (numba's typing and target context
start then), the second is the simulation alone; ``import numba`` is timed on its own first,
so that numba's start (its import and the kernels' loading) is printed apart from the rest.
Prints seconds::

    python benchmarks/bench_run_cost.py [--setup paper2015/loop-n2-v1] [--repeat 5] [--bytecode]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The parts, measured in one fresh process (printed as JSON by ``--parts``).
PARTS = """
import json, sys, time
from pathlib import Path
t0 = time.perf_counter()
import numba
t_numba = time.perf_counter() - t0
import mrscore.cli.run, mrscore.sim, mrscore.scoring.score, mrscore.runlog.io, mrscore.report.build
from mrscore.runner import RunOptions
t_imports = time.perf_counter() - t0
from mrscore.setups.registry import default_registry
from mrscore.runlog.io import write_runlog
from mrscore.scoring.score import score_run
setup_id, out = sys.argv[1], Path(sys.argv[2])
t = time.perf_counter(); setup = default_registry().get(setup_id); t_setup = time.perf_counter() - t
t = time.perf_counter()
log = mrscore.sim.simulate(setup, explorer="nearest_frontier", merger="greedy",
                           seed=setup.protocol.seed_for(0), run_index=0)
t_sim = time.perf_counter() - t
# The same run again in this process: the kernels are loaded, numba's context is up.
t = time.perf_counter()
mrscore.sim.simulate(setup, explorer="nearest_frontier", merger="greedy",
                     seed=setup.protocol.seed_for(0), run_index=0)
t_warm = time.perf_counter() - t
t = time.perf_counter(); write_runlog(log, out / "runlog"); t_write = time.perf_counter() - t
t = time.perf_counter(); score_run(log, setup); t_score = time.perf_counter() - t
from mrscore.report import build_report
t = time.perf_counter()
build_report(Path(sys.argv[3]), out / "quick", run_pages=True, figures=False)
t_quick = time.perf_counter() - t
t = time.perf_counter()
build_report(Path(sys.argv[3]), out / "full", run_pages=True, figures=True)
t_full = time.perf_counter() - t
print(json.dumps({"imports": t_imports, "import numba": t_numba, "setup": t_setup,
                  "simulation": t_sim, "warm": t_warm, "write RunLog": t_write,
                  "scoring": t_score, "report": t_quick, "report with figures": t_full}))
"""


def _env() -> dict[str, str]:
    root = str(Path(__file__).resolve().parents[1])
    return {**os.environ, "PYTHONPATH": root + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _json(args: list[str]) -> dict[str, float]:
    out = subprocess.run(args, check=True, capture_output=True, text=True, env=_env()).stdout
    return dict(json.loads(out.strip().splitlines()[-1]))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setup", default="paper2015/loop-n2-v1")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument(
        "--bytecode",
        action="store_true",
        help="compile mrscore's modules to bytecode first (as a first run does wherever Python "
        "writes bytecode), so that every process reads it instead of compiling the sources",
    )
    args = parser.parse_args()
    if args.bytecode:
        import compileall

        compileall.compile_dir(Path(__file__).resolve().parents[1] / "mrscore", quiet=1)
    work = Path(tempfile.mkdtemp(prefix="mrscore-bench-"))
    try:
        walls: list[float] = []
        for i in range(args.repeat):
            out = work / f"run{i}"
            t = time.perf_counter()
            subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "mrscore",
                    "run",
                    args.setup,
                    "--runs",
                    "1",
                    "--out",
                    str(out),
                    "--no-progress",
                ],
                check=True,
                capture_output=True,
                env=_env(),
            )
            walls.append(time.perf_counter() - t)
        parts = [
            _json(
                [sys.executable, "-c", PARTS, args.setup, str(work / f"p{i}"), str(work / "run0")]
            )
            for i in range(args.repeat)
        ]
        python = []
        for _ in range(args.repeat):
            t = time.perf_counter()
            subprocess.run([sys.executable, "-c", "pass"], check=True, env=_env())
            python.append(time.perf_counter() - t)
    finally:
        shutil.rmtree(work, ignore_errors=True)

    def med(values: list[float]) -> float:
        return statistics.median(values)

    sim = med([p["simulation"] for p in parts])
    whole = med(walls)
    print(f"{args.setup}, medians of {args.repeat} fresh processes (seconds)")
    print(
        f"  whole command `mrscore run {args.setup} --runs 1`: {whole:.2f}"
        f"  (range {min(walls):.2f}-{max(walls):.2f})"
    )
    warm = med([p["warm"] for p in parts])
    print(f"  simulation (simulate(), same seed):            {sim:.2f}")
    print(f"    the same simulation again, warm:             {warm:.2f}")
    loading = sim - warm
    print(f"    so loading the compiled kernels:             {loading:.2f}")
    print(f"  the rest:                                      {whole - sim:.2f}")
    print(f"  the rest with the kernels' loading:            {whole - warm:.2f}")
    numba_import = med([p["import numba"] for p in parts])
    numba_start = numba_import + loading
    print(f"    of which numba's start (import, kernels):    {numba_start:.2f}")
    print(f"    so the rest without numba's start:           {whole - warm - numba_start:.2f}")
    rows = [
        ("python start-up", med(python)),
        ("imports (cli, runner, sim, scoring, report)", med([p["imports"] for p in parts])),
        ("  of which import numba", numba_import),
        ("setup from the database", med([p["setup"] for p in parts])),
        ("writing the RunLog", med([p["write RunLog"] for p in parts])),
        ("scoring", med([p["scoring"] for p in parts])),
        ("report of mrscore run (tables)", med([p["report"] for p in parts])),
        ("report with figures (mrscore report)", med([p["report with figures"] for p in parts])),
    ]
    for label, value in rows:
        print(f"    {label + ':':<45}{value:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
