"""The runs of experiment S4 (SISO INDI stability, α = Ĝ/G) on a dask.distributed cluster.

Builds the tasks of S4 (the single-actuator rig under INDI with the controller's Ĝ scaled
by α = 0.45, 0.55, 1 and 2; thesis §4.3.2) and hands them to
:func:`hydrohex.experiments.run_sweep` with the executor of a dask client: a
``LocalCluster`` of two single-threaded worker processes, or the scheduler given with
``--scheduler`` (start one with ``dask scheduler`` and ``dask worker tcp://HOST:8786`` on
each machine; the workers need hydrohex installed). Each run writes its row and signals to
``--out-dir`` as it finishes; prints the metrics table and the thesis's finding, and plots
the force error between the square wave's steps against α.

    uv run python examples/sweep_on_dask.py [--scheduler tcp://HOST:8786] [--out-dir DIR] [--output fig.png]

The cluster's worker processes are started anew (spawned) and import this file again,
so everything that starts the cluster sits under ``if __name__ == "__main__":``.
"""  # noqa: E501

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd
from distributed import Client, LocalCluster

from hydrohex.experiments import EXPERIMENTS, run_sweep, tasks_of
from hydrohex.report.reproduce import level_table, verdicts


def main(argv: list[str] | None = None) -> pd.DataFrame:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                        help="address of a running dask scheduler (default: a LocalCluster "
                             "of 2 worker processes)")
    parser.add_argument("--out-dir", default="hydrohex-output/S4-dask",
                        help="folder of the runs' rows and signals")
    parser.add_argument("--output", default="sweep_on_dask.png", help="figure file")
    args = parser.parse_args(argv)
    experiment = EXPERIMENTS["S4"]
    tasks = tasks_of([experiment])
    if args.scheduler is None:
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None)
        client = Client(cluster)
    else:
        cluster, client = None, Client(args.scheduler, timeout=10)
    try:
        print(f"{len(tasks)} runs of S4 on {client.scheduler.address}")
        rows = run_sweep(tasks, args.out_dir, client.get_executor(), progress=False)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    print(rows[["level", "status", "force_error_rms", "force_error_between_steps", "pid",
                "wall_s"]].to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    table = level_table(rows, experiment)
    for v in verdicts(experiment, table):
        print(f"thesis: {v['thesis']}\n  ours: {v['ours']} ({v['criterion']}: "
              f"{'holds' if v['holds'] else 'does not hold'})")
    alphas = [t.settings["alpha"] for t in tasks]
    by_level = rows.set_index("level")
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    ax.plot(alphas, [by_level.loc[t.level, "force_error_between_steps"] for t in tasks], "o-")
    ax.axvline(0.5, color="k", ls="--", lw=0.8, label="stability boundary α = 0.5")
    ax.set_xlabel("α = Ĝ/G")
    ax.set_ylabel("RMS force error between the steps / (A_p P_s)")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    ax.set_title("S4 on dask: single-actuator rig, INDI with Ĝ = α G")
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output} and {args.out_dir}/metrics.parquet")
    return rows


if __name__ == "__main__":
    main()
