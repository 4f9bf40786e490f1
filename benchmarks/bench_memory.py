"""Peak memory of one run as a sweep's worker executes it (simulate, write the RunLog, score).

For each setup (default: every ``large/`` setup of the reference database) a fresh process runs
the default task of ``mrscore run`` on the protocol's first seed and prints its peak resident
set size (``ru_maxrss``), with the peak after the simulation alone, with the greedy merger or
the one ``--merger`` names (the probabilistic merger keeps a map of every robot's own evidence
besides its map)::

    python benchmarks/bench_memory.py [--merger NAME] [SETUP ...]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

CHILD = """
import json, resource, sys, tempfile, time
from pathlib import Path
from mrscore.runlog.io import write_runlog
from mrscore.scoring.score import score_run
from mrscore.setups.registry import default_registry
from mrscore.sim import simulate

def peak_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

setup = default_registry().get(sys.argv[1])
t = time.perf_counter()
log = simulate(setup, explorer="nearest_frontier", merger=sys.argv[2],
               seed=setup.protocol.seed_for(0), run_index=0)
sim_s, after_sim = time.perf_counter() - t, peak_mib()
with tempfile.TemporaryDirectory() as tmp:
    write_runlog(log, Path(tmp) / "run")
    after_write = peak_mib()
    card = score_run(log, setup)
print(json.dumps({"sim_s": sim_s, "status": card.status, "after_sim": after_sim,
                  "after_write": after_write, "peak": peak_mib()}))
"""


def main(argv: list[str]) -> int:
    root = str(Path(__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": root + os.pathsep + os.environ.get("PYTHONPATH", "")}
    merger = "greedy"
    if argv[:1] == ["--merger"] and len(argv) > 1:
        merger, argv = argv[1], argv[2:]
    setups = argv
    if not setups:
        from mrscore.setups.registry import default_registry

        setups = sorted(i for i in default_registry().ids() if i.startswith("large/"))
    for setup_id in setups:
        out = subprocess.run([sys.executable, "-c", CHILD, setup_id, merger], check=True,
                             capture_output=True, text=True, env=env).stdout
        r = json.loads(out.strip().splitlines()[-1])
        print(f"{setup_id} ({merger}): peak {r['peak']:.0f} MiB "
              f"(after the simulation {r['after_sim']:.0f}, "
              f"after writing {r['after_write']:.0f}); simulated in {r['sim_s']:.0f} s, "
              f"{r['status']}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
