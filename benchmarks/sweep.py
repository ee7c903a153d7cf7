"""Sweep throughput: experiment F6 (8 runs of 25 s on the full SRS plant) with 1 and 2 local
worker processes, runs per minute and the scaling efficiency.

Each configuration runs the sweep twice into fresh folders and keeps the faster; the
worker processes' start (imports, loading the compiled kernels) is part of the figure, as
it is for a user. Run ``uv run python -m benchmarks.sweep``; writes
``benchmarks/results/sweep.json``.
"""

from __future__ import annotations

import os
import tempfile
import time

from benchmarks.common import write
from hydrohex.experiments import EXPERIMENTS, run_sweep, tasks_of


def throughput(workers: int, repeats: int = 2) -> dict:
    tasks = tasks_of([EXPERIMENTS["F6"]])
    best = float("inf")
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            table = run_sweep(tasks, out, workers=workers, progress=False)
            best = min(best, time.perf_counter() - start)
            assert (table.status == "ok").all()
    return {"runs": len(tasks), "wall_s": best, "runs_per_minute": 60 * len(tasks) / best}


def main() -> dict:
    results = {str(w): throughput(w) for w in (1, 2)}
    efficiency = results["2"]["runs_per_minute"] / (2 * results["1"]["runs_per_minute"])
    path = write("sweep", {"experiment": "F6", "cores": os.cpu_count(),
                           "by_workers": results, "scaling_efficiency_2_workers": efficiency})
    for w, r in results.items():
        print(f"{w} worker(s): {r['runs']} runs in {r['wall_s']:.1f} s = "
              f"{r['runs_per_minute']:.1f} runs/min")
    print(f"scaling efficiency with 2 workers: {100 * efficiency:.0f} %; wrote {path}")
    return results


if __name__ == "__main__":
    main()
